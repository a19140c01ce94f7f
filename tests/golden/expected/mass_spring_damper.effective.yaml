# eilc 0.1.0 effective configuration
# source: configs/mass_spring_damper.yaml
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
    - [1e-08, 0]
    - [0, 1e-06]
  measurement_noise_cov:
    - [0.0001]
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
  N: 600
reference:
  amplitude: 1
  fir_length: 50
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [1e-08, 0]
    - [0, 1e-06]
  R:
    - [0.0001]
  P0:
    - [0.0001, 0]
    - [0, 0.0001]
  x0: [0, 0]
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
  - name: "kf"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "kf identity"
    Wu: 0.01
    lambda: 0.1
    We: 1
    weighting: identity
    scale_weights: true
    solver: riccati
output:
  csv: "@OUT@/mass_spring_damper.csv"
  trajectories: null
# csv-sha256: 1492c2d11b1a5aa08ae794b6f4d594b806142ee4838863a1a92320ce54d4746d
# csv-bytes: 1718
# complete: 4 runs
