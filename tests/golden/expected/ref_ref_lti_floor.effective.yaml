# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_floor.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [0.9, 0.2, 0.05, 0]
    - [-0.2, 0.9, 0, 0.05]
    - [0, 0.05, 0.85, 0.25]
    - [0.05, 0, -0.25, 0.85]
  Bu:
    - [0, 0]
    - [0.1, 0.02]
    - [0, 0]
    - [0.03, 0.1]
  Br:
    - [0, 0]
    - [0, 0]
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0.2, 0]
    - [0, 0.1, 1, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [0, 1, 0, 0.3]
    - [0.2, 0, 0, 1]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
  process_noise_cov:
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
  measurement_noise_cov:
    - [0, 0]
    - [0, 0]
  x0: [0, 0, 0, 0]
model:
  A:
    - [0.9, 0.2, 0.05, 0]
    - [-0.2, 0.9, 0, 0.05]
    - [0, 0.05, 0.85, 0.25]
    - [0.05, 0, -0.25, 0.85]
  Bu:
    - [0, 0]
    - [0.1, 0.02]
    - [0, 0]
    - [0.03, 0.1]
  Br:
    - [0, 0]
    - [0, 0]
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0.2, 0]
    - [0, 0.1, 1, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [0, 1, 0, 0.3]
    - [0.2, 0, 0, 1]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
sampling:
  Ts: 0.001
  N: 100
reference:
  amplitude: [0.5, -0.3]
  fir_length: 10
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [0.001, 0.0002, 0, 0]
    - [0.0002, 0.001, 0, 0]
    - [0, 0, 0.002, 0]
    - [0, 0, 0, 0.001]
  R:
    - [0.01, 0.002]
    - [0.002, 0.02]
  P0:
    - [0.1, 0, 0, 0]
    - [0, 0.05, 0, 0]
    - [0, 0, 0.1, 0]
    - [0, 0, 0, 0.02]
  x0: [0.1, -0.1, 0.05, 0.1]
ilc:
  iterations: 6
  Wu:
    - [0.01, 0.004]
    - [0.004, 0.02]
  lambda: 0.1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
  weight_floor: 0.3
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "floor 0.3"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    weight_floor: 0.3
  - name: "floor 0.05 unscaled"
    Wu: 0.002
    lambda: 0.02
    We: 1
    weighting: covariance
    scale_weights: false
    solver: riccati
    weight_floor: 0.05
  - name: "no floor"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    weight_floor: 0
output:
  csv: "@OUT@/ref_ref_lti_floor.csv"
  trajectories: null
# csv-sha256: 717610bbd9dc0ea6cf1dc6cca10539eb3b70c91e2c351a82773735101446dcdd
# csv-bytes: 1611
# complete: 3 runs
