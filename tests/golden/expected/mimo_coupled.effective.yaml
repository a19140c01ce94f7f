# eilc 0.1.0 effective configuration
# source: configs/mimo_coupled.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [1, 0, 0.01, 0]
    - [0, 1, 0, 0.01]
    - [-0.06, 0.02, 0.995, 0]
    - [0.02, -0.06, 0, 0.995]
  Bu:
    - [0, 0]
    - [0, 0]
    - [0.04, 0]
    - [0, 0.04]
  Br:
    - [0, 0]
    - [0, 0]
    - [0.04, 0]
    - [0, 0.04]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
  process_noise_cov:
    - [1e-08, 0, 0, 0]
    - [0, 1e-08, 0, 0]
    - [0, 0, 1e-06, 0]
    - [0, 0, 0, 1e-06]
  measurement_noise_cov:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0, 0, 0, 0]
model:
  A:
    - [1, 0, 0.01, 0]
    - [0, 1, 0, 0.01]
    - [-0.06, 0.02, 0.995, 0]
    - [0.02, -0.06, 0, 0.995]
  Bu:
    - [0, 0]
    - [0, 0]
    - [0.04, 0]
    - [0, 0.04]
  Br:
    - [0, 0]
    - [0, 0]
    - [0.04, 0]
    - [0, 0.04]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
sampling:
  Ts: 0.01
  N: 600
reference:
  amplitude: [1, -0.5]
  fir_length: 50
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [1e-08, 0, 0, 0]
    - [0, 1e-08, 0, 0]
    - [0, 0, 1e-06, 0]
    - [0, 0, 0, 1e-06]
  R:
    - [0.0001, 0]
    - [0, 0.0001]
  P0:
    - [0.0001, 0, 0, 0]
    - [0, 0.0001, 0, 0]
    - [0, 0, 0.0001, 0]
    - [0, 0, 0, 0.0001]
  x0: [0, 0, 0, 0]
ilc:
  iterations: 5
  Wu: 0.01
  lambda: 0.1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 2
  seed: 1
cases:
  - name: "covariance"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "identity We"
    Wu: 0.01
    lambda: 0.1
    We:
      - [1, 0]
      - [0, 4]
    weighting: identity
    scale_weights: true
    solver: riccati
  - name: "matrix Wu"
    Wu:
      - [0.02, 0.01]
      - [0.01, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/mimo_coupled.csv"
  trajectories: null
# csv-sha256: 41446c6c0ffc016c184e7e8aea13d93f1f57c747a87ac094bf5a479ab5b4fb16
# csv-bytes: 2685
# complete: 6 runs
