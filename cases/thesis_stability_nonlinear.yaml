# The nonlinear stability map of the thesis's Fig 4.3.1 system (cases/
# thesis_stability_fig431.yaml: the thesis reference rotor, Guyan-reduced, on two GFBs of
# compliance 1, loss factor 0.1) for delta = 0.2, 0.3 and 0.4, beside the linear map:
# the nonlinear counterpart of Fig 4.3.3 for the softer foil.
#  - branches_nonlinear: periodic branches of the nonlinear model (as Fig 4.3.1).
#  - map_linear: the linear approach (as the map of fig431).
#  - map_nonlinear: the transient GFB models with the rings moving the foil base
#    (thesis 2.5.6-2.5.8); delta is each ring's dh/c of (2.3.4). Its unexcited threshold
#    is about 2.3e3 rad/s (linear approach: 10.8e3), see cases/thesis_stability_fig433.yaml.
# Run:  gfb run cases/thesis_stability_nonlinear.yaml --out out/ --jobs 2  (about 5 min: 277-288 s measured)
name: thesis_stability_nonlinear
rotor:
  materials:
    aluminium: {youngs_modulus: 70.0e9, poisson_ratio: 0.33, density: 2720.0}
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7800.0}
  shaft:                        # from the left end
    - {length: 0.111, outer_diameter: 0.0296, elements: 5, material: aluminium}           # nodes 0-5
    - {length: 0.12333333333333, outer_diameter: 0.0296, elements: 6, material: aluminium} # nodes 5-11
    - {length: 0.12333333333334, outer_diameter: 0.0296, elements: 6, material: aluminium} # nodes 11-17
    - {length: 0.12333333333333, outer_diameter: 0.0296, elements: 6, material: aluminium} # nodes 17-23
    - {length: 0.111, outer_diameter: 0.0296, elements: 5, material: aluminium}           # nodes 23-28
  disks:
    - {node: 11, outer_diameter: 0.08, inner_diameter: 0.0296, width: 0.0207, material: steel}
    - {node: 17, outer_diameter: 0.08, inner_diameter: 0.0296, width: 0.0207, material: steel}
  rayleigh: {alpha: 0.0, beta: 1.0e-5}
  gravity: 9.81                 # static reactions 12.3 N per bearing (W_bar = 0.55)
  # Guyan reduction to the bearing and disk nodes, as in the thesis (2.4.25-2.4.30):
  # 16 DOFs, 32 states; keeps the Floquet problem small for maps of many branches.
  reduction: {method: guyan, masters: [5, 11, 17, 23]}
bearings:
  - name: gfb1
    node: 5
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11,
           poisson_ratio: 0.3}
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11,
           poisson_ratio: 0.3}
analyses:
  # Fig 4.3.1 for the nonlinear model: periodic branches (max/min of the journal's x in
  # GFB 1), delta 0.2, at three excitation frequencies
  - name: branches_nonlinear
    type: continuation
    model: nonlinear
    speed_range: [2000.0, 3200.0]
    excitation_frequencies: [175.0, 345.0, 760.0]
    deltas: [0.2]
    ds: 100.0
    ncol: 4
    max_frequency: 1500.0
    max_steps: 700             # the 175 rad/s branch turns at 12 sharp folds (400-500 points)
    outputs: [bearing.gfb1.x]
  # after branches_nonlinear, whose long 175 rad/s branch then starts at once with
  # --jobs N (the analyses run side by side in case order; campbell runs in-process)
  - {name: campbell, type: campbell, speed_range: [200.0, 3000.0], n_speeds: 29, modes: 8}
  - name: map_linear
    type: stability_map
    model: linear
    speed_range: [6000.0, 14000.0]
    excitation_frequency_range: [100.0, 1500.0]
    n_excitation_frequencies: 29
    deltas: [0.2, 0.3, 0.4]
    campbell: campbell
  - name: map_nonlinear
    type: stability_map
    model: nonlinear
    speed_range: [2000.0, 4500.0]
    excitation_frequency_range: [150.0, 870.0]
    n_excitation_frequencies: 13
    deltas: [0.2, 0.3, 0.4]
    ds: 100.0
    ncol: 4
    max_frequency: 1500.0
    compare_with: map_linear
    campbell: campbell
