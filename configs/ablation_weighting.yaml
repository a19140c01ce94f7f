# Ablation of the paper's weighting choices on the default experiment (configs/paper.yaml,
# Test 1: Wu = 0.1, lambda = 1): the covariance weights W = Sigma_e^-1 scaled by their value at
# t = 0 (the paper's choice), the same weights unscaled (of the order 1e4 to 1e6, so Wu and
# lambda count for little next to them), and identity weights (plain norm-optimal ILC on the
# EKF's estimate, Section 2.1).
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
ilc: {iterations: 100, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: covariance scaled, Wu: 0.1, lambda: 1, weighting: covariance, scale_weights: true}
  - {name: covariance unscaled, Wu: 0.1, lambda: 1, weighting: covariance, scale_weights: false}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: results/ablation_weighting.csv}
