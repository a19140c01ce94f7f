# The constrained update of docs/definition.md §14 on a coupled MIMO LTI plant (ref_lti_mimo.yaml's
# with the feedthrough Dzu of ref_lti_laws.yaml: nu = nz = ny = 2), time-varying Kalman filter,
# covariance weights, a 2 x 2 Wu, lambda = 0.1, N = 120, Ts = 0.01 s, 6 iterations. Bounds given as
# a number (every component) and as lists of nu or nz; unconstrained, u1 peaks at 3.2, u2 at -3.3,
# their rates at 2.2 and 2.1 per sample, z1 overshoots 0.5 and dips to -0.17. Cases:
#   u_bounds   u_min = -2.5 (both), u_max = [2.5, 1.0]: active from iteration 1 on
#   rate       du_max = [90, 80] per second (0.9, 0.8 per sample): active in every iteration
#   output     z_min = [-0.1, -0.35], z_max = [0.502, 0.095]: active in every iteration; z_hat(0)
#              is 0.101 in component 2 and the unconstrained update predicts 0.0976 there: the
#              output rows start at t = 1 (with t = 0 bounded too, rho would differ by 4e-3)
#   all        all three kinds (u, du and z active in some iterations)
#   all_q      the same followed by a Q filter of 8 Hz (it keeps the input and rate bounds)
# ref_lti_constrained.csv was written by eilc_ref.py with Clarabel (tolerances 1e-12).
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
sampling: {N: 120, Ts: 0.01}
reference: {amplitude: [0.5, -0.3], fir_length: 10, fir_passes: 4}
estimator:
  type: kf
  Q: [[1.0e-3, 2.0e-4, 0, 0], [2.0e-4, 1.0e-3, 0, 0], [0, 0, 2.0e-3, 0], [0, 0, 0, 1.0e-3]]
  R: [[1.0e-2, 2.0e-3], [2.0e-3, 2.0e-2]]
  P0: [0.1, 0.05, 0.1, 0.02]
  x0: [0.1, -0.1, 0.05, 0.1]
ilc: {iterations: 6, weighting: covariance, scale_weights: true, lambda: 0.1, Wu: [[0.01, 0.004], [0.004, 0.02]]}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: u_bounds, constraints: {u_min: -2.5, u_max: [2.5, 1.0]}}
  - {name: rate, constraints: {du_max: [90, 80]}}
  - {name: output, constraints: {z_min: [-0.1, -0.35], z_max: [0.502, 0.095]}}
  - {name: all, constraints: {u_min: -2.8, u_max: [2.8, 1.0], du_max: 150, z_min: [-0.12, -0.35], z_max: 0.505}}
  - {name: all_q, q_filter: {cutoff: 8}, constraints: {u_min: -2.8, u_max: [2.8, 1.0], du_max: 150, z_min: [-0.12, -0.35], z_max: 0.505}}
output: {csv: ref_lti_constrained.csv}
