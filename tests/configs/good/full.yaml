# Every key set, none to its default (tests/test_config.c checks each value).
plant:
  type: flexible_joint
  Jm: 4.0e-3
  Ja: 0.05
  k1: 20
  k3: 1.0e4
  d: 0.2
  fv: 0.007
  fc: 0.02
  mu_k: 0.25
  alpha: 50
  beta: 5
  arm_length: 1.25
  gear_ratio: 100
  process_noise_var: 2.0e-6
  measurement_noise_var: [2.0e-4, 3.0e-4]
  x0: [0.1, 0.2, -0.3, 0.4]
controller:
  kp: 2.5
sampling:
  Ts: 5.0e-4
  N: 2000
reference:
  amplitude: -0.5
  fir_length: 50
  fir_passes: 0
estimator:
  type: ekf
  Q: 3.0e-6
  R: [4.0e-4, 5.0e-4]
  P0: [1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3]
  x0:
    - -0.1
    - -0.2
    - 0.3
    - -0.4
ilc:
  iterations: 7
  Wu: 0.5
  lambda: 2
  weighting: identity
  scale_weights: no
  solver: riccati
montecarlo:
  runs: 3
  seed: 9223372036854775807
cases:
  - name: "Inherits everything"
  - name: 'Own values'
    Wu: 0
    lambda: 0.25
    weighting: covariance
    scale_weights: YES
    solver: lifted
  - {lambda: +3}
output:
  csv: out/full.csv
  trajectories: out/full-traj.csv
