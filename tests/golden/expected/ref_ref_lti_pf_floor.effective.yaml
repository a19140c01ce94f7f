# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_pf_floor.yaml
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
    - [0, 0]
    - [0, 0]
  measurement_noise_cov:
    - [0]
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
  N: 400
reference:
  amplitude: 1
  fir_length: 50
  fir_passes: 4
estimator:
  type: pf
  Q:
    - [0, 0]
    - [0, 0]
  R:
    - [0.0001]
  P0:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0.01, 0]
  particles: 10
  resampling: systematic
  ess_threshold: 0.5
ilc:
  iterations: 3
  Wu: 0.01
  lambda: 0.1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
  weight_floor: 0.0001
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "floor 1e-4"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    weight_floor: 0.0001
  - name: "floor 1e-3"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    weight_floor: 0.001
output:
  csv: "@OUT@/ref_ref_lti_pf_floor.csv"
  trajectories: null
# csv-sha256: 2a7bb2a87de5f7db0ee1cdd28f7c80f13cadadb4596d61ccf51346c541c991d0
# csv-bytes: 628
# complete: 2 runs
