# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_reffile.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [0.85, 0.1]
    - [-0.05, 0.9]
  Bu:
    - [0.2, 0.05]
    - [0, 0.15]
  Br:
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0]
    - [0, 1]
  Cy:
    - [1, 0]
    - [0, 1]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [1, 0.2]
    - [0, 1]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
  process_noise_cov:
    - [0, 0]
    - [0, 0]
  measurement_noise_cov:
    - [0, 0]
    - [0, 0]
  x0: [0, 0]
model:
  A:
    - [0.85, 0.1]
    - [-0.05, 0.9]
  Bu:
    - [0.2, 0.05]
    - [0, 0.15]
  Br:
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0]
    - [0, 1]
  Cy:
    - [1, 0]
    - [0, 1]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [1, 0.2]
    - [0, 1]
  Dzu:
    - [0, 0]
    - [0, 0]
  Dzr:
    - [0, 0]
    - [0, 0]
sampling:
  Ts: 0.001
  N: 80
reference:
  file: "@SRC@/tests/reference/ref_lti_reffile_r.csv"
estimator:
  type: kf
  Q:
    - [0.001, 0]
    - [0, 0.002]
  R:
    - [0.01, 0]
    - [0, 0.005]
  P0:
    - [0.05, 0]
    - [0, 0.05]
  x0: [0.05, -0.05]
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
  - name: "a"
    Wu: 0.01
    lambda: 2
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/ref_ref_lti_reffile.csv"
  trajectories: null
# csv-sha256: fd6addf1a2f5cf1d6c1866fdc25c1d086a146e72ddf37a7c3c6632d236544b4b
# csv-bytes: 486
# complete: 1 runs
