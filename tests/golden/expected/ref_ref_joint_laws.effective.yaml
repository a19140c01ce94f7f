# eilc 0.1.0 effective configuration
# source: tests/reference/ref_joint_laws.yaml
# config-hash: @HASH@
plant:
  type: flexible_joint
  Jm: 0.005
  Ja: 0.042
  k1: 16.7
  k3: 15000
  d: 0.1
  fv: 0.006
  fc: 0.01
  mu_k: 0.5
  alpha: 100
  beta: 10
  arm_length: 1.53
  gear_ratio: 220
  process_noise_var: 0
  measurement_noise_var: [0, 0]
  x0: [0, 0, 0, 0]
model:
  Jm: 0.005
  Ja: 0.042
  k1: 16.7
  k3: 15000
  d: 0.1
  fv: 0.006
  fc: 0.01
  mu_k: 0.5
  alpha: 100
  beta: 10
  arm_length: 1.53
  gear_ratio: 220
controller:
  kp: 1
sampling:
  Ts: 0.001
  N: 300
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q: 1e-06
  R: [0.0001, 0.0001]
  P0: [0.0001, 0.0001, 0.0001, 0.0001]
  x0: [0.005, 0, -0.01, 0]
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
  seed: 1
cases:
  - name: "gradient"
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 0.2
  - name: "gradient_identity_q"
    We: 2
    weighting: identity
    scale_weights: true
    solver: riccati
    law: gradient
    beta: 5
    q_filter:
      cutoff: 40
  - name: "pd"
    law: pd
    kp: 0.6
    kd: 2
    lead: 3
  - name: "pd_q"
    law: pd
    kp: 0.6
    kd: 2
    lead: 3
    q_filter:
      cutoff: 25
  - name: "pd_d0"
    law: pd
    kp: 0.3
    kd: 1
    lead: 0
  - name: "norm_optimal_q"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    q_filter:
      cutoff: 25
output:
  csv: "@OUT@/ref_ref_joint_laws.csv"
  trajectories: null
# csv-sha256: 5fe920e51580d81a4f2a76aa8af3ccbb9ad04abd621e9dff2c6b8484bb2d93c0
# csv-bytes: 2591
# complete: 6 runs
