# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_constrained.yaml
# config-hash: @HASH@
plant:
  type: lti
  A:
    - [0.9, 0.2, 0.05, 0]
    - [-0.2, 0.9, 0, 0.05]
    - [0, 0.05, 0.85, 0.25]
    - [0.05, 0, -0.25, 0.85]
  Bu:
    - [0, 0]
    - [0.1, 0.02]
    - [0, 0]
    - [0.03, 0.1]
  Br:
    - [0, 0]
    - [0, 0]
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0.2, 0]
    - [0, 0.1, 1, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [0, 1, 0, 0.3]
    - [0.2, 0, 0, 1]
  Dzu:
    - [0.02, 0]
    - [0.005, 0.01]
  Dzr:
    - [0, 0]
    - [0, 0]
  process_noise_cov:
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
  measurement_noise_cov:
    - [0, 0]
    - [0, 0]
  x0: [0, 0, 0, 0]
model:
  A:
    - [0.9, 0.2, 0.05, 0]
    - [-0.2, 0.9, 0, 0.05]
    - [0, 0.05, 0.85, 0.25]
    - [0.05, 0, -0.25, 0.85]
  Bu:
    - [0, 0]
    - [0.1, 0.02]
    - [0, 0]
    - [0.03, 0.1]
  Br:
    - [0, 0]
    - [0, 0]
    - [0, 0]
    - [0, 0]
  G:
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  Cy:
    - [1, 0, 0.2, 0]
    - [0, 0.1, 1, 0]
  Dyu:
    - [0, 0]
    - [0, 0]
  Dyr:
    - [0, 0]
    - [0, 0]
  Cz:
    - [0, 1, 0, 0.3]
    - [0.2, 0, 0, 1]
  Dzu:
    - [0.02, 0]
    - [0.005, 0.01]
  Dzr:
    - [0, 0]
    - [0, 0]
sampling:
  Ts: 0.01
  N: 120
reference:
  amplitude: [0.5, -0.3]
  fir_length: 10
  fir_passes: 4
estimator:
  type: kf
  Q:
    - [0.001, 0.0002, 0, 0]
    - [0.0002, 0.001, 0, 0]
    - [0, 0, 0.002, 0]
    - [0, 0, 0, 0.001]
  R:
    - [0.01, 0.002]
    - [0.002, 0.02]
  P0:
    - [0.1, 0, 0, 0]
    - [0, 0.05, 0, 0]
    - [0, 0, 0.1, 0]
    - [0, 0, 0, 0.02]
  x0: [0.1, -0.1, 0.05, 0.1]
ilc:
  iterations: 6
  Wu:
    - [0.01, 0.004]
    - [0.004, 0.02]
  lambda: 0.1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "u_bounds"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -2.5
      u_max: [2.5, 1]
  - name: "rate"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      du_max: [90, 80]
  - name: "output"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      z_min: [-0.1, -0.35]
      z_max: [0.502, 0.095]
  - name: "all"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    constraints:
      u_min: -2.8
      u_max: [2.8, 1]
      du_max: 150
      z_min: [-0.12, -0.35]
      z_max: 0.505
  - name: "all_q"
    Wu:
      - [0.01, 0.004]
      - [0.004, 0.02]
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    q_filter:
      cutoff: 8
    constraints:
      u_min: -2.8
      u_max: [2.8, 1]
      du_max: 150
      z_min: [-0.12, -0.35]
      z_max: 0.505
output:
  csv: "@OUT@/ref_ref_lti_constrained.csv"
  trajectories: null
# csv-sha256: 427b008446e7c80c28b7cf429de01ab5ed96e81492db6a1d12993c2586e6cb27
# csv-bytes: 2403
# complete: 5 runs
