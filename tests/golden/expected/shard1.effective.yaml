# eilc 0.1.0 effective configuration
# source: configs/mass_spring_damper.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [1, 0.01]
    - [-0.05, 0.995]
  Bu:
    - [0]
    - [0.04]
  Br:
    - [0]
    - [0.04]
  G:
    - [1, 0]
    - [0, 1]
  Cy:
    - [1, 0]
  Dyu:
    - [0]
  Dyr:
    - [0]
  Cz:
    - [1, 0]
  Dzu:
    - [0]
  Dzr:
    - [0]
  process_noise_cov:
    - [1e-08, 0]
    - [0, 1e-06]
  measurement_noise_cov:
    - [0.0001]
  x0: [0, 0]
model:
  A:
    - [1, 0.01]
    - [-0.05, 0.995]
  Bu:
    - [0]
    - [0.04]
  Br:
    - [0]
    - [0.04]
  G:
    - [1, 0]
    - [0, 1]
  Cy:
    - [1, 0]
  Dyu:
    - [0]
  Dyr:
    - [0]
  Cz:
    - [1, 0]
  Dzu:
    - [0]
  Dzr:
    - [0]
sampling:
  Ts: 0.01
  N: 600
reference:
  amplitude: 1
  fir_length: 50
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [1e-08, 0]
    - [0, 1e-06]
  R:
    - [0.0001]
  P0:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0, 0]
ilc:
  iterations: 3
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 3
  seed: 1
cases:
  - name: "kf"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "kf identity"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/shard1.csv"
  trajectories: null
# @OUT@/shard1.csv holds runs 2..2 of this configuration (--runs 2:3)
# csv-sha256: 86ade2ae44e65194d2504075b3c126e31c4037fccc95a0a836a512d75bca6910
# csv-bytes: 587
# complete: 2 runs
