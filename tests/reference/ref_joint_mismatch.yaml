# Checks model mismatch on the flexible joint: the true arm inertia is 1.5 times the model's
# (plant Ja = 0.042 default, model.Ja = 0.028). The EKF (f, F, h, H) and the linearisation behind
# T use the model's Ja; the simulated plant and the explicit-Euler check use the plant's.
# Noise-free plant (process_noise_var 0, measurement_noise_var [0, 0]); the EKF keeps its default
# Q and R. Covariance weighting (case Test 1) and identity weighting.
# Any correct implementation reproduces ref_joint_mismatch.csv.
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
model:
  Ja: 0.028
sampling: {N: 300}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: ekf}
ilc: {iterations: 5, solver: lifted}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: ref_joint_mismatch.csv}
