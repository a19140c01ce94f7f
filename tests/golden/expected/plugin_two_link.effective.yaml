# eilc 0.1.0 effective configuration
# source: configs/plugins/two_link.yaml
# config-hash: @HASH@
plant:
  type: plugin
  library: "@BUILD@/examples/plugins/libtwo_link_flexible.so"
  params:
    Jm: 0.005
    k1: 16.7
    k3: 15000
    d: 0.1
    fv: 0.006
    fc: 0.01
    mu_k: 0.5
    alpha: 100
    beta: 10
    r1: 5
    r2: 5
    m1: 2
    m2: 2
    l1: 0.5
    l2: 0.5
    g: 9.81
  process_noise_cov:
    - [1e-06, 0]
    - [0, 1e-06]
  measurement_noise_cov:
    - [1e-08, 0, 0, 0]
    - [0, 1e-08, 0, 0]
    - [0, 0, 0.0001, 0]
    - [0, 0, 0, 0.0001]
  x0: [0, 0, 0, 0, 0, 0, 0, 0]
model:
  params:
    Jm: 0.005
    k1: 16.7
    k3: 15000
    d: 0.1
    fv: 0.006
    fc: 0.01
    mu_k: 0.5
    alpha: 100
    beta: 10
    r1: 5
    r2: 5
    m1: 2
    m2: 2
    l1: 0.5
    l2: 0.5
    g: 9.81
controller:
  Cy:
    - [0.2, 0, 0, 0]
    - [0, 0.2, 0, 0]
  Kp:
    - [20, 0]
    - [0, 20]
  Ki:
    - [0, 0]
    - [0, 0]
  Kd:
    - [1, 0]
    - [0, 1]
  injection: reference
sampling:
  Ts: 0.001
  N: 1000
reference:
  amplitude: [0.3, 0.2]
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q:
    - [1e-06, 0]
    - [0, 1e-06]
  R:
    - [1e-08, 0, 0, 0]
    - [0, 1e-08, 0, 0]
    - [0, 0, 0.0001, 0]
    - [0, 0, 0, 0.0001]
  P0:
    - [0.0001, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0.0001, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0.0001, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0.0001, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0.0001, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0.0001, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0.0001, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0.0001]
  x0: [0, 0, 0, 0, 0, 0, 0, 0]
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
  - name: "Wu 0.1 lambda 1"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Wu 0.01 lambda 1"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Wu 0.1 lambda 10"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/plugin_two_link.csv"
  trajectories: null
# csv-sha256: df44799c745393392ec59ac3763e505ab727fba7871e717730b79050d28d732c
# csv-bytes: 2935
# complete: 6 runs
