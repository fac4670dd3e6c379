# Beyond the thesis (its open question, issue 15): the unbalanced, parametrically excited
# rotor. The thesis reference rotor (Guyan-reduced, two GFBs of compliance 1, loss factor
# 0.1, rings; the rotor and bearings of cases/thesis_stability_nonlinear.yaml) with an ISO
# 1940 G1 unbalance at disk node 11 (phase 0): with the unbalance at the rotor speed and
# the ring excitation at Omega_ex the steady response is quasi-periodic, an invariant
# 2-torus, continued in rotor speed with and without the excitation (delta 0 and delta >
# 0), at the anti-resonance excitation frequency of each model (README "The thesis's
# question with three models": 445 rad/s for the linear approach, 339 rad/s for the
# nonlinear model).
#  - unbalance_linear: the synchronous unbalance response (no excitation) of the full FE
#    rotor; the tori use the Guyan-reduced rotor, whose response at node 5 is 30-43 %
#    lower at 9-11 krad/s (160-206 nm against 228-360 nm: the reduction's error at these
#    speeds); with the same rotor the delta = 0 torus equals it to 1e-8 (test).
#  - qp_linear: linear approach (coefficients tabulated over the speed range, modulated
#    by 1 + delta sin(Omega_ex t)), delta 0 and 0.3, up to and past the unexcited
#    threshold (10.8e3 rad/s): the response amplitude, stability, and the energy
#    exchange of the critical mode and the mode coupled to it whose gap is nearest
#    Omega_ex.
#  - qp_nonlinear: the transient GFB models whose foil base the rings move (delta: each
#    ring's dh/c), delta 0 and 0.2, below and past its unexcited threshold (2.3e3 rad/s).
# Measured (bearing.gfb1.x): linear, the torus loses stability at 10772 rad/s without
# and 10925 rad/s with the excitation (+153 rad/s, as the periodic orbits); the
# synchronous (unbalance) harmonic is the same to 1e-5 with and without it (160-243 nm),
# while the ring under the rotor's weight adds a response at Omega_ex that makes the
# half peak-to-peak 1.5-2.6 um against 0.16-0.24 um. Nonlinear: stability lost at 2348
# rad/s without the excitation, kept up to the end of the branch (2725 rad/s) with dh/c
# 0.2; the synchronous harmonic changes by -31 % to +19 % (the rings' mean deformation
# moves the journal's mean from 12.7 to 16.6 um and shifts the resonance near 2000 rad/s),
# the half peak-to-peak is 6-8 um against 0.15-1.9 um.
# Run:  gfb run cases/thesis_rotor_gfb_unbalance_excited.yaml --out out/  (about 6 min:
# 93 s linear, 256 s nonlinear, measured on a shared 2-core machine; 146 s and 402 s
# under a heavier load)
name: thesis_rotor_gfb_unbalance_excited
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
  - name: unbalance_linear
    type: unbalance
    speed_range: [9000.0, 11500.0]
    n_speeds: 26
    iso_grade: 1.0
    service_speed: 11000.0
    node: 11
    output_nodes: [5, 11]
  - name: qp_linear
    type: quasi_periodic
    model: linear
    speed_range: [9000.0, 11500.0]
    excitation_frequency: 445.0
    deltas: [0.0, 0.3]
    iso_grade: 1.0
    service_speed: 11000.0
    node: 11
    ds: 100.0
    outputs: [bearing.gfb1.x, bearing.gfb1.y]
  - name: qp_nonlinear
    type: quasi_periodic
    model: nonlinear
    speed_range: [2000.0, 2600.0]
    excitation_frequency: 339.0
    deltas: [0.0, 0.2]
    iso_grade: 1.0
    service_speed: 2500.0
    node: 11
    ds: 100.0
    outputs: [bearing.gfb1.x, bearing.gfb1.y]
