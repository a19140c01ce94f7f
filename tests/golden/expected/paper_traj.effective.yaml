# eilc 0.1.0 effective configuration
# source: configs/paper.yaml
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
  N: 200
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
  iterations: 2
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
  - name: "Test 1"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 2"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 3"
    Wu: 1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 4"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 5"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/paper_traj.csv"
  trajectories: "@OUT@/paper_traj.traj.csv"
# csv-sha256: 1c30d3fb74e7a46a7b3a8ccc591711a01a87f6d4227435dd2c9ebf9c5759f691
# csv-bytes: 1041
# complete: 5 runs
