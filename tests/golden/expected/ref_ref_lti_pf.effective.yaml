# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_pf.yaml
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
  type: pf
  Q:
    - [0.001, 0]
    - [0, 0.001]
  R:
    - [0.01]
  P0:
    - [0.1, 0]
    - [0, 0.1]
  x0: [0.2, -0.1]
  particles: 100
  resampling: residual
  ess_threshold: 0.8
ilc:
  iterations: 5
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 1
  seed: 2
cases:
  - name: "a"
    Wu: 0.05
    lambda: 0.5
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "b"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/ref_ref_lti_pf.csv"
  trajectories: null
# csv-sha256: 916e7c34554d79900d80b2a1a5674e90e24bcf3fea599167c37da0412cddfbbd
# csv-bytes: 794
# complete: 2 runs
