# Thesis Fig 4.3.2 and the linear curve of Fig 4.3.3 ("modified" rotor-bearing model):
# as cases/thesis_stability_fig431.yaml but with the stiffer bump foil, compliance 0.01
# (thesis 4.3), delta = 0.2 and 0.4. Linear approach only: the nonlinear curve of
# Fig 4.3.3 is in cases/thesis_stability_fig433.yaml.
# The unexcited linear model loses stability at about 13.3e3 rad/s here (Guyan rotor).
# Run:  gfb run cases/thesis_stability_fig432.yaml --out out/ --jobs 2
name: thesis_stability_fig432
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
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 0.01, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
analyses:
  - {name: campbell, type: campbell, speed_range: [200.0, 3000.0], n_speeds: 29, modes: 8}
  - name: branches_d02
    type: continuation
    model: linear
    speed_range: [9000.0, 18000.0]
    excitation_frequencies: [400.0, 550.0, 700.0]
    deltas: [0.2]
    outputs: [bearing.gfb1.x]
  - name: branches_d04
    type: continuation
    model: linear
    speed_range: [9000.0, 18000.0]
    excitation_frequencies: [400.0, 550.0, 700.0]
    deltas: [0.4]
    outputs: [bearing.gfb1.x]
  - name: map
    type: stability_map
    model: linear
    speed_range: [9000.0, 18000.0]
    excitation_frequency_range: [100.0, 1500.0]
    n_excitation_frequencies: 29
    deltas: [0.2, 0.4]
    campbell: campbell
    boundary: true
    boundary_max_steps: 60
