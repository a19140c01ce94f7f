# eilc 0.1.0 effective configuration
# source: configs/constrained.yaml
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
  - name: "unconstrained"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "u80 optimum"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.379
      u_max: 0.379
  - name: "u80 clip"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.379
      u_max: 0.379
      method: clip
  - name: "u60 optimum"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.284
      u_max: 0.284
  - name: "u60 clip"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.284
      u_max: 0.284
      method: clip
  - name: "rate optimum"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      du_max: 8
  - name: "rate clip"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      du_max: 8
      method: clip
  - name: "u60+rate optimum"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.284
      u_max: 0.284
      du_max: 8
  - name: "u60+rate clip"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -0.284
      u_max: 0.284
      du_max: 8
      method: clip
output:
  csv: "@OUT@/constrained.csv"
  trajectories: null
# csv-sha256: 6b74d495876f5bd24b3162440a06cb1fe16ab03ff789ce46b4e052b29b2b5f82
# csv-bytes: 8109
# complete: 18 runs
