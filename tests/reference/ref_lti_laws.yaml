# The learning laws of docs/definition.md §13 on a coupled MIMO LTI plant (ref_lti_mimo.yaml's, with
# a feedthrough Dzu, so that T has its D blocks: nu = nz = ny = 2), time-varying Kalman filter,
# N = 150, 6 iterations. The ilc section is a pd law with 2 x 2 (not symmetric) kp and kd and a Q
# filter of 60 Hz, which the cases take unless they say otherwise:
#   pd_matrix          everything from ilc
#   pd_scalar          kp = 3 (3 I), kd = 0, `q_filter: {}` (no filter: replaces the section's)
#   pd_lead0           lead 0, kd = 0 (the Q filter from ilc)
#   gradient_lifted    a 2 x 2 beta, covariance weights (2 x 2 blocks scaled by ||Sigma_e(0)^-1||_2),
#                      T'W e by the dense T; the Q filter from ilc; kp, kd, lead ignored
#   gradient_riccati   the same by the adjoint recursion (solver: riccati): the same rows
#   gradient_identity  beta = 1.2, identity weights with a 2 x 2 We, a Q filter of 30 Hz
# Run as it is (the cases choose their solvers; `--set ilc.solver` is not a key of law pd).
# ref_lti_laws.csv was written by eilc_ref.py.
plant:
  type: lti
  A: [[0.9, 0.2, 0.05, 0.0],
      [-0.2, 0.9, 0.0, 0.05],
      [0.0, 0.05, 0.85, 0.25],
      [0.05, 0.0, -0.25, 0.85]]
  Bu: [[0.0, 0.0], [0.1, 0.02], [0.0, 0.0], [0.03, 0.1]]
  Cy: [[1.0, 0.0, 0.2, 0.0], [0.0, 0.1, 1.0, 0.0]]
  Cz: [[0.0, 1.0, 0.0, 0.3], [0.2, 0.0, 0.0, 1.0]]
  Dzu: [[0.02, 0.0], [0.005, 0.01]]
  x0: [0, 0, 0, 0]
sampling: {N: 150}
reference: {amplitude: [0.5, -0.3], fir_length: 10, fir_passes: 4}
estimator:
  type: kf
  Q: [[1.0e-3, 2.0e-4, 0, 0], [2.0e-4, 1.0e-3, 0, 0], [0, 0, 2.0e-3, 0], [0, 0, 0, 1.0e-3]]
  R: [[1.0e-2, 2.0e-3], [2.0e-3, 2.0e-2]]
  P0: [0.1, 0.05, 0.1, 0.02]
  x0: [0.1, -0.1, 0.05, 0.1]
ilc:
  iterations: 6
  law: pd
  kp: [[4.0, -2.0], [-1.5, 5.0]]
  kd: [[0.5, 0.2], [0.0, -0.3]]
  lead: 1
  q_filter: {cutoff: 60}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: pd_matrix}
  - {name: pd_scalar, kp: 3, kd: 0, q_filter: {}}
  - {name: pd_lead0, lead: 0, kd: 0}
  - {name: gradient_lifted, law: gradient, beta: [[0.35, 0.05], [-0.03, 0.3]], solver: lifted}
  - {name: gradient_riccati, law: gradient, beta: [[0.35, 0.05], [-0.03, 0.3]], solver: riccati}
  - {name: gradient_identity, law: gradient, beta: 1.2, weighting: identity, We: [[1.0, 0.3], [0.3, 0.5]], q_filter: {cutoff: 30}}
output: {csv: ref_lti_laws.csv}
