# Issue 14's check of the linear approach against the nonlinear model, from the CLI: the
# thesis reference rotor on two GFBs (cases/thesis_rotor_gfb.yaml) with the axial-mean
# foil (the transient model's foil, 2.1.7), so that both routes model the same film.
#  - campbell_synchronous: the thesis's coefficients at synchronous whirl (no threshold
#    below 3.5 krad/s; 10.8 krad/s);
#  - campbell_own_whirl: each mode's K, C at its own whirl frequency (bearing_whirl:
#    modal);
#  - modes_own_whirl: the same at 500, 1500, 2500 rad/s;
#  - nonlinear: the equilibrium of the 2-D transient film on the same mesh (bearing_model:
#    full, 1144 states) and the eigenvalues of its linearisation; its max_real_part
#    attribute threshold_speed.
# Measured: threshold 2286 rad/s (own whirl) against 2302 rad/s (nonlinear), modes within
# 0.3 % in frequency and 1.3 % in log decrement (damping ratio < 0.25; docs/numerics.md).
# Run: gfb run cases/thesis_rotor_gfb_own_whirl.yaml --out out/  (a few minutes)
name: thesis_rotor_gfb_own_whirl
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
    model: {couette: central, subambient_forces: discard, clamp_width: 5.0e-4,
            foil_model: axial_mean}
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    model: {couette: central, subambient_forces: discard, clamp_width: 5.0e-4,
            foil_model: axial_mean}
analyses:
  - {name: campbell_synchronous, type: campbell, speed_range: [500.0, 3500.0], n_speeds: 13,
     modes: 8}
  - {name: campbell_own_whirl, type: campbell, speed_range: [500.0, 3500.0], n_speeds: 13,
     modes: 8, bearing_whirl: modal}
  - {name: modes_own_whirl, type: modal, speeds: [500.0, 1500.0, 2500.0], modes: 8,
     bearing_whirl: modal}
  - name: nonlinear
    type: equilibrium
    speeds: [500.0, 750.0, 1000.0, 1250.0, 1500.0, 1750.0, 2000.0, 2250.0, 2500.0, 2750.0,
             3000.0, 3250.0, 3500.0]
    modes: 8
    bearing_model: full
