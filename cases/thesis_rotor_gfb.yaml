# Thesis reference rotor (geometry of cases/thesis_rotor_linear.yaml) on two gas foil
# bearings of Tables 4.1.1/4.1.3 (alpha_f = 1, eta = 0.1), LINEAR approach (thesis 2.2):
# each bearing's K, C at its static reaction (12.3 N) tabulated over speed at synchronous
# whirl and interpolated (B-splines); Campbell diagram, critical speeds and the threshold
# speed of instability (first log decrement through zero).
# Run: gfb run cases/thesis_rotor_gfb.yaml  (about a minute: 25 bearing equilibria per
# table, 32 whirl frequencies per equilibrium for campbell_own_whirl)
name: thesis_rotor_gfb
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
  reduction: {method: component_modes, masters: [5, 11, 17, 23], modes: 8}
bearings:
  - name: gfb1
    node: 5
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 5.0e-4}
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 5.0e-4}
analyses:
  - {name: campbell, type: campbell, speed_range: [100.0, 14000.0], n_speeds: 140, modes: 8}
  # the same modes with each mode's K, C at its own whirl frequency (issue 14; within 1 %
  # of the nonlinear model's threshold for the axial-mean foil, tests/analysis/
  # test_own_whirl.py); the local foil here gives about 2.4 krad/s
  - {name: campbell_own_whirl, type: campbell, speed_range: [100.0, 5000.0], n_speeds: 50,
     modes: 8, bearing_whirl: modal}
  - {name: coeffs_gfb1, type: coefficients, bearing: gfb1,        # load: the static reaction
     speeds: [1000.0, 2000.0, 4000.0, 8000.0, 12000.0]}
# Below about 1000 rad/s (bearing number 0.25) the local-foil bearing cannot carry its
# 12.3 N (the film closes at the undeflected edges); the Campbell tables hold the
# coefficients of the lowest speed that carries it. The threshold found here
# (about 10.8 krad/s, synchronous coefficients) is far above the 2.4 krad/s of the
# nonlinear model's linearisation (cases/thesis_rotor_gfb_nonlinear.yaml, analysis
# 'stability'): the thesis's synchronous-whirl coefficients misjudge the subsynchronous
# first mode (whirl ratio about 0.07 at threshold); campbell_own_whirl does not.
