# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_stationary.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [0.9, 0.2]
    - [-0.2, 0.9]
  Bu:
    - [0]
    - [0.1]
  Br:
    - [0]
    - [0]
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
    - [0, 1]
  Dzu:
    - [0]
  Dzr:
    - [0]
  process_noise_cov:
    - [0, 0]
    - [0, 0]
  measurement_noise_cov:
    - [0]
  x0: [0, 0]
model:
  A:
    - [0.9, 0.2]
    - [-0.2, 0.9]
  Bu:
    - [0]
    - [0.1]
  Br:
    - [0]
    - [0]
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
    - [0, 1]
  Dzu:
    - [0]
  Dzr:
    - [0]
sampling:
  Ts: 0.001
  N: 120
reference:
  amplitude: 0.5
  fir_length: 10
  fir_passes: 4
estimator:
  type: stationary_kf
  Q:
    - [0.002, 0.0005]
    - [0.0005, 0.001]
  R:
    - [0.01]
  P0:
    - [1, 0]
    - [0, 1]
  x0: [0.2, -0.1]
ilc:
  iterations: 6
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
  - name: "scaled"
    Wu: 0.005
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "unscaled"
    Wu: 5
    lambda: 20
    We: 1
    weighting: covariance
    scale_weights: false
    solver: riccati
output:
  csv: "@OUT@/ref_ref_lti_stationary.csv"
  trajectories: null
# csv-sha256: ec8ad99e0b25ba60ea6177e711785f320f8239eaea085916eba6d29824c668e0
# csv-bytes: 996
# complete: 2 runs
