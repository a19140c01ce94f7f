# eilc 0.1.0 effective configuration
# source: configs/laws_lti.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [1, 0, 0.001, 0]
    - [0, 1, 0, 0.001]
    - [-0.397619047619, 0.397619047619, 0.997619047619, 0.002380952381]
    - [3.34, -3.54, 0.02, 0.7788]
  Bu:
    - [0]
    - [0]
    - [0]
    - [0.2]
  Br:
    - [0]
    - [0]
    - [0]
    - [0.2]
  G:
    - [0]
    - [0]
    - [0]
    - [0.2]
  Cy:
    - [0, 1, 0, 0]
    - [-2.76525974026, 2.76525974026, -0.016558441558, 0.016558441558]
  Dyu:
    - [0]
    - [0]
  Dyr:
    - [0]
    - [0]
  Cz:
    - [1, 0, 0, 0]
  Dzu:
    - [0]
  Dzr:
    - [0]
  process_noise_cov:
    - [1e-06]
  measurement_noise_cov:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0, 0, 0, 0]
model:
  A:
    - [1, 0, 0.001, 0]
    - [0, 1, 0, 0.001]
    - [-0.397619047619, 0.397619047619, 0.997619047619, 0.002380952381]
    - [3.34, -3.54, 0.02, 0.7788]
  Bu:
    - [0]
    - [0]
    - [0]
    - [0.2]
  Br:
    - [0]
    - [0]
    - [0]
    - [0.2]
  G:
    - [0]
    - [0]
    - [0]
    - [0.2]
  Cy:
    - [0, 1, 0, 0]
    - [-2.76525974026, 2.76525974026, -0.016558441558, 0.016558441558]
  Dyu:
    - [0]
    - [0]
  Dyr:
    - [0]
    - [0]
  Cz:
    - [1, 0, 0, 0]
  Dzu:
    - [0]
  Dzr:
    - [0]
sampling:
  Ts: 0.001
  N: 1000
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [1e-06]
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
    beta: 0.00771
  - name: "gradient identity"
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 5.1
output:
  csv: "@OUT@/laws_lti.csv"
  trajectories: null
# csv-sha256: dbe973d833ee77e047b73458f1614a21d14ac632dcee4f011f02fe73fe89be2c
# csv-bytes: 5344
# complete: 12 runs
