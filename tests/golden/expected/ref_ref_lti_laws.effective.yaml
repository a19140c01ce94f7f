# eilc 0.1.0 effective configuration
# source: tests/reference/ref_lti_laws.yaml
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
  Ts: 0.001
  N: 150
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
  law: pd
  kp:
    - [4, -2]
    - [-1.5, 5]
  kd:
    - [0.5, 0.2]
    - [0, -0.3]
  lead: 1
  q_filter:
    cutoff: 60
montecarlo:
  runs: 1
  seed: 1
cases:
  - name: "pd_matrix"
    law: pd
    kp:
      - [4, -2]
      - [-1.5, 5]
    kd:
      - [0.5, 0.2]
      - [0, -0.3]
    lead: 1
    q_filter:
      cutoff: 60
  - name: "pd_scalar"
    law: pd
    kp: 3
    kd: 0
    lead: 1
    q_filter: {}
  - name: "pd_lead0"
    law: pd
    kp:
      - [4, -2]
      - [-1.5, 5]
    kd: 0
    lead: 0
    q_filter:
      cutoff: 60
  - name: "gradient_lifted"
    We: 1
    weighting: covariance
    scale_weights: true
    solver: lifted
    law: gradient
    beta:
      - [0.35, 0.05]
      - [-0.03, 0.3]
    q_filter:
      cutoff: 60
  - name: "gradient_riccati"
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    law: gradient
    beta:
      - [0.35, 0.05]
      - [-0.03, 0.3]
    q_filter:
      cutoff: 60
  - name: "gradient_identity"
    We:
      - [1, 0.3]
      - [0.3, 0.5]
    weighting: identity
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 1.2
    q_filter:
      cutoff: 30
output:
  csv: "@OUT@/ref_ref_lti_laws.csv"
  trajectories: null
# csv-sha256: 6d5ff16cb76addb2e2f5cf9615ec32081b186d3754abcffa6ecf0f5539c39eed
# csv-bytes: 3166
# complete: 6 runs
