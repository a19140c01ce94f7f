# eilc 0.1.0 effective configuration
# source: configs/estimators.yaml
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
  process_noise_var: 1e-06
  measurement_noise_var: [0.0001, 0.0001]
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
  N: 1000
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: ekf
  Q: 1e-06
  R: [0.0001, 0.0001]
  P0: [0.0001, 0.0001, 0.0001, 0.0001]
  x0: [0, 0, 0, 0]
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
  - name: "Test 1 ekf"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 1 ukf"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ukf
      alpha: 1
      beta: 2
      kappa: 0
  - name: "Test 1 pf"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: pf
      particles: 1000
      resampling: systematic
      ess_threshold: 0.5
  - name: "Test 1 ekf+rts"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ekf
      smoother: rts
  - name: "Test 2 ekf"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 2 ukf"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ukf
      alpha: 1
      beta: 2
      kappa: 0
  - name: "Test 2 pf"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: pf
      particles: 1000
      resampling: systematic
      ess_threshold: 0.5
  - name: "Test 2 ekf+rts"
    Wu: 0.01
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ekf
      smoother: rts
  - name: "Test 3 ekf"
    Wu: 1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 3 ukf"
    Wu: 1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ukf
      alpha: 1
      beta: 2
      kappa: 0
  - name: "Test 3 pf"
    Wu: 1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: pf
      particles: 1000
      resampling: systematic
      ess_threshold: 0.5
  - name: "Test 3 ekf+rts"
    Wu: 1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ekf
      smoother: rts
  - name: "Test 4 ekf"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 4 ukf"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ukf
      alpha: 1
      beta: 2
      kappa: 0
  - name: "Test 4 pf"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: pf
      particles: 1000
      resampling: systematic
      ess_threshold: 0.5
  - name: "Test 4 ekf+rts"
    Wu: 0.1
    lambda: 0.1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ekf
      smoother: rts
  - name: "Test 5 ekf"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
  - name: "Test 5 ukf"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ukf
      alpha: 1
      beta: 2
      kappa: 0
  - name: "Test 5 pf"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: pf
      particles: 1000
      resampling: systematic
      ess_threshold: 0.5
  - name: "Test 5 ekf+rts"
    Wu: 0.1
    lambda: 10
    We: 1
    weighting: covariance
    scale_weights: true
    solver: riccati
    estimator:
      type: ekf
      smoother: rts
output:
  csv: "@OUT@/estimators.csv"
  trajectories: null
# csv-sha256: 12ee2e2b62a796e86da590908dff32d6165adab9f7d403e4f1affd6a960384e6
# csv-bytes: 17829
# complete: 40 runs
