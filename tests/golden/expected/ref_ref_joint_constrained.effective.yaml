# eilc 0.1.0 effective configuration
# source: tests/reference/ref_joint_constrained.yaml
# config-hash: @HASH@
plant:
  type: flexible_joint
  Jm: 0.005
  Ja: 0.042
  k1: 16.7
  k3: 15000
  d: 0.1
  fv: 0.006
  fc: 0.01
  mu_k: 0.5
  alpha: 100
  beta: 10
  arm_length: 1.53
  gear_ratio: 220
  process_noise_var: 0
  measurement_noise_var: [0, 0]
  x0: [0, 0, 0, 0]
model:
  Jm: 0.005
  Ja: 0.042
  k1: 16.7
  k3: 15000
  d: 0.1
  fv: 0.006
  fc: 0.01
  mu_k: 0.5
  alpha: 100
  beta: 10
  arm_length: 1.53
  gear_ratio: 220
controller:
  kp: 1
sampling:
  Ts: 0.001
  N: 300
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q: 1e-06
  R: [0.0001, 0.0001]
  P0: [0.0001, 0.0001, 0.0001, 0.0001]
  x0: [0.005, 0, -0.01, 0]
ilc:
  iterations: 5
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "u_bounds"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: 0
      u_max: 0.45
  - name: "rate"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      du_max: 10
  - name: "output"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      z_min: -0.01
      z_max: 0.2
  - name: "all"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: 0
      u_max: 0.47
      du_max: 11
      z_max: 0.21
output:
  csv: "@OUT@/ref_ref_joint_constrained.csv"
  trajectories: null
# csv-sha256: 0fd5db9678bc13862b19d7acdccdf59483ac6fe6ed6216bc0dd18923beba6413
# csv-bytes: 1674
# complete: 4 runs
