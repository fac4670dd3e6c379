# Quickstart: the toolkit's main job on a small case. The thesis rotor (an aluminium
# shaft with two steel disks, geometry of cases/thesis_rotor_linear.yaml) on two gas foil
# bearings (Table 4.1.1 bearing, compliance 1, loss factor 0.1, each carrying its static
# reaction 12.3 N), parametrically excited (stiffness and damping of both bearings
# modulated by 1 + delta sin(Omega_ex t), linear approach, thesis 2.3):
#  - modes:    damped modes and shapes at three speeds;
#  - campbell: damped natural frequencies vs speed (each line one mode, followed by its
#              shape), critical speeds and the threshold speed of the unexcited rotor;
#  - run_up:   the periodic orbit continued in rotor speed over 8000-14000 rad/s with its
#              Floquet multipliers; it loses stability at a Neimark-Sacker point near
#              10.8e3 rad/s (out/quickstart_run_up_branches.png, .._multipliers.png).
# Runs in about 16 s on 2 cores (the first run also compiles the models' C code):
#   gfb run cases/quickstart.yaml --out out/
name: quickstart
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
    mesh: {n_theta: 24, n_z: 8}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
  - name: gfb2
    node: 23
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 24, n_z: 8}
    model: {couette: central, subambient_forces: discard, clamp_width: 1.0e-3, axial_shape: 1.0}
analyses:
  - {name: modes, type: modal, speeds: [0.0, 5000.0, 10000.0], modes: 4}      # rad/s
  - {name: campbell, type: campbell, speed_range: [200.0, 14000.0], n_speeds: 36, modes: 6}
  - name: run_up
    type: continuation
    model: linear
    speed_range: [8000.0, 14000.0]    # rad/s
    excitation_frequencies: [450.0]   # Omega_ex, rad/s
    deltas: [0.2]                     # modulation depth delta
    outputs: [bearing.gfb1.x]         # journal displacement in bearing gfb1 (m)
