# Ablation: the ILC sees the true arm angle (estimator.type: oracle) — the best any estimator
# could do. T is linearised along the true trajectory; there is no covariance to weight with,
# so weighting is identity. Compare with configs/paper.yaml (EKF, covariance weights) and
# configs/ablation_weighting.yaml (EKF, identity weights).
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: oracle}
ilc: {iterations: 100, weighting: identity, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: Test 3, Wu: 1, lambda: 1}
  - {name: Test 4, Wu: 0.1, lambda: 0.1}
  - {name: Test 5, Wu: 0.1, lambda: 10}
output: {csv: results/ablation_oracle.csv}
