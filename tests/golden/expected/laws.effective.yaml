# eilc 0.1.0 effective configuration
# source: configs/laws.yaml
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
  - name: "norm_optimal"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "norm_optimal identity"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
  - name: "pd"
    law: pd
    kp: 0.5
    kd: 0
    lead: 250
  - name: "pd + Q"
    law: pd
    kp: 1
    kd: 0
    lead: 250
    q_filter:
      cutoff: 5
  - name: "gradient"
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 0.005
  - name: "gradient identity"
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 0.378
output:
  csv: "@OUT@/laws.csv"
  trajectories: null
# csv-sha256: e9744d65355cefbd22c00a4b8f79e6943789b9afb07e629a6788e7f190b5f054
# csv-bytes: 5364
# complete: 12 runs
