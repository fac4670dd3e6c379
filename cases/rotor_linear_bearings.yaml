# A two-disk steel rotor on linear bearings: modal, Campbell and unbalance response.
# Runs in a few seconds:  gfb run cases/rotor_linear_bearings.yaml --out out/
name: rotor_linear_bearings
rotor:
  materials:
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7810.0}
  shaft:                      # from the left end; each section split into `elements`
    - {length: 0.5, outer_diameter: 0.05, inner_diameter: 0.0, elements: 5, material: steel}
    - {length: 0.5, outer_diameter: 0.05, inner_diameter: 0.0, elements: 5, material: steel}
  disks:                      # nodes 0..10; node 5 is mid-span
    - {node: 3, mass: 20.0, polar_inertia: 0.20, diametral_inertia: 0.11}
    - {node: 7, outer_diameter: 0.25, inner_diameter: 0.05, width: 0.04, material: steel}
  rayleigh: {alpha: 0.0, beta: 0.0}
  gravity: 9.81
bearings:
  - {name: left,  node: 0,  type: linear, stiffness: [[1.0e7, 0.0], [0.0, 1.2e7]],
     damping: [[1.0e3, 0.0], [0.0, 1.0e3]]}
  - {name: right, node: 10, type: linear, stiffness: [[1.0e7, 0.0], [0.0, 1.2e7]],
     damping: [[1.0e3, 0.0], [0.0, 1.0e3]]}
analyses:
  - {name: modes, type: modal, speeds: [0.0, 500.0, 1000.0], modes: 6}
  - {name: campbell, type: campbell, speed_range: [0.0, 2000.0], n_speeds: 41, modes: 6}
  - name: unbalance
    type: unbalance
    speed_range: [10.0, 2000.0]
    n_speeds: 200
    iso_grade: 2.5            # ISO 1940 G 2.5 (mm/s)
    service_speed: 1000.0     # rad/s
    node: 7
    output_nodes: [0, 3, 7, 10]
