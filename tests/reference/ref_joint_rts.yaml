# The flexible joint with the extended RTS smoother (estimator.smoother: rts): noise-free plant,
# an EKF that starts with an estimation error; the ILC sees x_hat(t|N-1), P11(t|N-1) and T is
# linearised along x_hat(t|N-1). ref_joint_rts.csv is written by eilc_ref.py (ref_rts.py).
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
sampling: {N: 300}
estimator:
  smoother: rts
  x0: [0.005, 0.0, -0.01, 0.0]
ilc: {iterations: 6}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: ref_joint_rts.csv}
