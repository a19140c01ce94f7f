# eilc 0.1.0 effective configuration
# source: tests/reference/ref_joint_pf.yaml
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
  N: 200
reference:
  amplitude: 0.25
  fir_length: 100
  fir_passes: 4
estimator:
  type: pf
  Q: 1e-06
  R: [0.0001, 0.0001]
  P0: [0.0001, 0.0001, 0.0001, 0.0001]
  x0: [0.005, 0, -0.01, 0]
  particles: 64
  resampling: systematic
  ess_threshold: 0.5
ilc:
  iterations: 4
  Wu: 0.1
  lambda: 1
  We: 1
  weighting: covariance
  scale_weights: true
  solver: lifted
montecarlo:
  runs: 1
  seed: 3
cases:
  - name: "Test 1"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: covariance
    scale_weights: true
    solver: lifted
  - name: "identity"
    Wu: 0.1
    lambda: 1
    We: 1
    weighting: identity
    scale_weights: true
    solver: lifted
output:
  csv: "@OUT@/ref_ref_joint_pf.csv"
  trajectories: null
# csv-sha256: 87a4202494ddea154255f290d73a09daa4174c2263ce32c9f549c5b61f13b0f2
# csv-bytes: 743
# complete: 2 runs
