# The RTS smoother against the filter (docs/estimators.md, Smoothing): the paper's joint, EKF,
# Tests 1 and 2 of Table 1 with the covariance weights of Section 6 (Sigma_e(t)^-1 divided by its
# value at t = 0) and with identity weights (We = 1). Run as written for the filter and with
# --set estimator.smoother=rts for the smoother: the same seed gives both the same plant noise
# (common random numbers, docs/definition.md §5).
#   eilc run configs/smoother.yaml -o results/smoother_filter.csv
#   eilc run configs/smoother.yaml --set estimator.smoother=rts -o results/smoother_rts.csv
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator:
  type: ekf
  Q: 1.0e-6
  R: [1.0e-4, 1.0e-4]
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc: {iterations: 100, scale_weights: true, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1 covariance, Wu: 0.1, lambda: 1, weighting: covariance}
  - {name: Test 2 covariance, Wu: 0.01, lambda: 1, weighting: covariance}
  - {name: Test 1 identity, Wu: 0.1, lambda: 1, weighting: identity}
  - {name: Test 2 identity, Wu: 0.01, lambda: 1, weighting: identity}
output: {csv: results/smoother.csv}
