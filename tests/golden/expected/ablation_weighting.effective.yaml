# eilc 0.1.0 effective configuration
# source: configs/ablation_weighting.yaml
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
  process_noise_var: 1e-06
  measurement_noise_var: [0.0001, 0.0001]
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
  N: 1000
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q: 1e-06
  R: [0.0001, 0.0001]
  P0: [0.0001, 0.0001, 0.0001, 0.0001]
  x0: [0, 0, 0, 0]
ilc:
  iterations: 5
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 2
  seed: 1
cases:
  - name: "covariance scaled"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "identity"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
  - name: "identity We 64"
    Wu: 0.1
    lambda: 1
    We: 64
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/ablation_weighting.csv"
  trajectories: null
# csv-sha256: c713fc6f9439684dc034edbfe9d3e4d6b097210224727d945e5dd1aaf4d2bda8
# csv-bytes: 2795
# complete: 6 runs
