# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_rts.yaml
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
  N: 100
reference:
  amplitude: 0.5
  fir_length: 10
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [0.001, 0]
    - [0, 0.001]
  R:
    - [0.01]
  P0:
    - [0.1, 0]
    - [0, 0.1]
  x0: [0.2, -0.1]
  smoother: rts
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
    Wu: 0.05
    lambda: 0.5
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "unscaled"
    Wu: 0.05
    lambda: 0.5
    We: 1
    weighting: covariance
    scale_weights: false
    solver: riccati
  - name: "identity"
    Wu: 0.05
    lambda: 0.5
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/ref_ref_lti_rts.csv"
  trajectories: null
# csv-sha256: 0851fd2b39ec42de175d58e17c7ca4e8043489a2133d620d26cb4c0d038c0f4f
# csv-bytes: 1511
# complete: 3 runs
