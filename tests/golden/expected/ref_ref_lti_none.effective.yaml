# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_none.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [0.8, 0.3]
    - [-0.3, 0.8]
  Bu:
    - [0]
    - [0.2]
  Br:
    - [0.05]
    - [0]
  G:
    - [1, 0]
    - [0, 1]
  Cz:
    - [1, 0.5]
  Dzu:
    - [0.3]
  Dzr:
    - [0.1]
  process_noise_cov:
    - [0, 0]
    - [0, 0]
  measurement_noise_cov:
    - [0]
  x0: [0.05, 0]
model:
  A:
    - [0.8, 0.3]
    - [-0.3, 0.8]
  Bu:
    - [0]
    - [0.2]
  Br:
    - [0.05]
    - [0]
  G:
    - [1, 0]
    - [0, 1]
  Cz:
    - [1, 0.5]
  Dzu:
    - [0.3]
  Dzr:
    - [0.1]
sampling:
  Ts: 0.001
  N: 80
reference:
  amplitude: 1
  fir_length: 8
  fir_passes: 3
estimator:
  type: none
ilc:
  iterations: 6
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: identity
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "We1"
    Wu: 0.01
    lambda: 0.5
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
  - name: "We2"
    Wu: 0.01
    lambda: 0.5
    We: 2
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/ref_ref_lti_none.csv"
  trajectories: null
# csv-sha256: ecacf55f9f96d2eff63dc40b2d3ef58d264d447c5b5d5b5604028ab4db5bf86a
# csv-bytes: 965
# complete: 2 runs
