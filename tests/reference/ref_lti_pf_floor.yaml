# Issue 24: a particle filter whose covariance collapses, with ilc.weight_floor (docs/definition.md
# §3.4): the mass-spring-damper of configs/mass_spring_damper.yaml, noise-free, a PF of 10
# particles whose model has no process noise (Q = 0). Once resampled the particles stay together
# and var_z falls by tens of decades; without the floor the update fails (eilc names t and the
# span, tests/weights/collapse.sh), with weight_floor 1e-4 (nz = 1: var(t) >= 1e-4 var(0)) it
# runs. ref_lti_pf_floor.csv was written by eilc_ref.py (ref_pf.py, eilc's streams ported).
plant:
  type: lti
  A: [[1.0, 0.01], [-0.05, 0.995]]
  Bu: [[0.0], [0.04]]
  Br: [[0.0], [0.04]]
  Cy: [[1.0, 0.0]]
  Cz: [[1.0, 0.0]]
sampling: {Ts: 0.01, N: 400}
reference: {amplitude: 1.0, fir_length: 50, fir_passes: 4}
estimator:
  type: pf
  particles: 10
  Q: [0.0, 0.0]
  R: [[1.0e-4]]
  P0: [1.0e-4, 1.0e-4]
  x0: [0.01, 0.0]
ilc: {iterations: 3, weighting: covariance, scale_weights: true, Wu: 0.01, lambda: 0.1,
      weight_floor: 1.0e-4}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: floor 1e-4}
  - {name: floor 1e-3, weight_floor: 1.0e-3, Wu: 0.1}
output: {csv: ref_lti_pf_floor.csv}
