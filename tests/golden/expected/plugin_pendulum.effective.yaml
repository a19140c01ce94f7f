# eilc 0.1.0 effective configuration
# source: configs/plugins/pendulum.yaml
# config-hash: @HASH@
plant:
  type: plugin
  library: "@BUILD@/examples/plugins/libpendulum.so"
  params:
    m: 1
    l: 0.5
    b: 0.05
    g: 9.81
  process_noise_cov:
    - [1e-06]
  measurement_noise_cov:
    - [1e-06]
  x0: [0, 0]
model:
  params:
    m: 1
    l: 0.5
    b: 0.05
    g: 9.81
controller:
  Cy:
    - [1]
  Kp:
    - [5]
  Ki:
    - [0]
  Kd:
    - [0.5]
  injection: reference
sampling:
  Ts: 0.001
  N: 1000
reference:
  amplitude: 0.5
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q:
    - [1e-06]
  R:
    - [1e-06]
  P0:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0, 0]
ilc:
  iterations: 5
  Wu: 0.01
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 2
  seed: 1
cases:
  - name: "default"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/plugin_pendulum.csv"
  trajectories: null
# csv-sha256: e847c44e04862a2b5c2ef8cea63230e389b4c34c1fbdb2df5b7e1451d0490db1
# csv-bytes: 887
# complete: 2 runs
