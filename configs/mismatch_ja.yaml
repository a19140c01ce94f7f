# Robustness to model error: the true arm inertia is 50 % larger than the model's (plant Ja =
# 0.063, model Ja = 0.042 kg m^2, the default). The EKF, the linearisation and the lifted T all
# use the model; the simulation uses the plant. The paper motivates Wu > 0 by such errors.
plant:
  type: flexible_joint
  Ja: 0.063
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
model: {Ja: 0.042}
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: ekf, Q: 1.0e-6, R: [1.0e-4, 1.0e-4], P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]}
ilc: {iterations: 100, weighting: covariance, scale_weights: true, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: Test 3, Wu: 1, lambda: 1}
  - {name: Test 4, Wu: 0.1, lambda: 0.1}
  - {name: Test 5, Wu: 0.1, lambda: 10}
output: {csv: results/mismatch_ja.csv}
