# Issue 11: the UKF on the flexible joint, deterministic (noise-free plant, an initial estimation
# error): covariance and identity weighting. ref_joint_ukf.csv was written by eilc_ref.py
# (ref_ukf.py). N = 300, 5 iterations.
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
sampling: {N: 300}
estimator:
  type: ukf
  x0: [0.005, 0.0, -0.01, 0.0]
  alpha: 0.8
  kappa: 1
ilc: {iterations: 5, solver: lifted}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: ref_joint_ukf.csv}
