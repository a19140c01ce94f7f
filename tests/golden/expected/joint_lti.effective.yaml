# eilc 0.1.0 effective configuration
# source: configs/joint_lti.yaml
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
  csv: "@OUT@/joint_lti.csv"
  trajectories: null
# csv-sha256: 987f5c973f5489010c939a764cc043b18b3d7fc64402918f7bcbbb1b958fcf00
# csv-bytes: 4225
# complete: 10 runs
