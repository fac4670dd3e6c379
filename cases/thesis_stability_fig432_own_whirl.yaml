# The stability map of cases/thesis_stability_fig432.yaml (linear curve of Fig 4.3.3: the reference rotor,
# Guyan-reduced, on two GFBs of compliance 0.01, loss factor 0.1, linear approach) with the
# bearings' K and C taken at the whirl frequency of the unexcited rotor's critical mode
# (bearing_whirl: modal: the mode that turns unstable first, each mode at its own
# whirl frequency; README "The thesis's question with three models") instead of at the
# rotor speed. That moves the unexcited
# threshold from above 10 krad/s to near the nonlinear model's (about 2-2.5 krad/s), hence
# the speed range. Compare the anti-resonance with the synchronous map of
# cases/thesis_stability_fig432.yaml and the nonlinear maps of
# cases/thesis_stability_fig433.yaml.
# Run:  gfb run cases/thesis_stability_fig432_own_whirl.yaml --out out/ --jobs 2  (minutes)
name: thesis_stability_fig432_own_whirl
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
  - {name: campbell, type: campbell, speed_range: [200.0, 3000.0], n_speeds: 29, modes: 8,
     bearing_whirl: modal}
  - name: map
    type: stability_map
    model: linear
    bearing_whirl: modal
    speed_range: [1000.0, 6000.0]
    excitation_frequency_range: [100.0, 2500.0]
    n_excitation_frequencies: 49
    deltas: [0.2, 0.4]
    campbell: campbell
