# Thesis Fig 4.3.3: the linear and the nonlinear stability threshold of the "modified"
# rotor-bearing system (cases/thesis_stability_fig432.yaml: the thesis reference rotor,
# Guyan-reduced to the bearing and disk nodes, on two GFBs with the stiffer bump foil,
# compliance 0.01, loss factor 0.1), delta = 0.2 (a) and 0.4 (b).
#  - map_linear: the linear approach, bearing coefficients modulated by
#    (1 + delta sin(Omega_ex t)) (thesis 2.3.1-2.3.2), as the map of fig432.
#  - map_nonlinear: the nonlinear approach (thesis 2.5.6-2.5.8): the transient
#    Galerkin-reduced Reynolds model of each bearing with its foil base moved by the
#    deformable ring (bearings[i].ring, the ring of cases/thesis_bearing_excited.yaml);
#    delta is each ring's dh/c of (2.3.4) (the thesis's ring amplitude for the nonlinear
#    curve is not in the text): 0.1 and 0.2. At dh/c = 0.4 this stiff foil leaves no
#    film: from 0.32 on, the orbit at 1800 rad/s (journal 14-20 um peak to peak in a
#    31 um clearance) goes unstable and no orbit is found from 0.36 on. Plot
#    stability_map_compare: both thresholds divided by their unexcited thresholds
#    (delta 0.2 in both). The nonlinear model loses stability far below the linear
#    approach (about 2.1e3 against 13.3e3 rad/s): the linear approach takes the
#    coefficients at synchronous whirl, the nonlinear model has the film's own dynamics.
# Run:  gfb run cases/thesis_stability_fig433.yaml --out out/ --jobs 2   (about 9 min)
#       (--resume continues an interrupted run where it stopped)
name: thesis_stability_fig433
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
    foil: {compliance: 0.01, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11,
           poisson_ratio: 0.3}
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 0.01, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11,
           poisson_ratio: 0.3}
analyses:
  - {name: campbell, type: campbell, speed_range: [200.0, 3000.0], n_speeds: 29, modes: 8}
  - name: map_linear
    type: stability_map
    model: linear
    speed_range: [9000.0, 18000.0]
    excitation_frequency_range: [100.0, 1500.0]
    n_excitation_frequencies: 29
    deltas: [0.2, 0.4]
    campbell: campbell
  - name: map_nonlinear
    type: stability_map
    model: nonlinear
    speed_range: [1800.0, 3800.0]
    excitation_frequency_range: [150.0, 870.0]
    n_excitation_frequencies: 13
    deltas: [0.1, 0.2]
    ds: 100.0
    ncol: 4
    max_frequency: 1500.0
    compare_with: map_linear
    campbell: campbell
