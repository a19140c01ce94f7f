# Checks estimator.type: motor_only on the flexible joint: no accelerometer and no EKF, the ILC
# treats the measured motor angle as the arm angle: e_bar(t) = r(t) - y1(t), and T is the 4-state
# loop of plant and P controller linearised along the true trajectory x(t) with output qm. rmse is
# still the true error r - qa, so rmse_est != rmse. Identity weighting (the only one allowed):
# W = 1 (Test 1) and W = We = 30 (case "We 30"). Same configuration as ref_joint_oracle.yaml
# otherwise. Noise-free plant: any correct implementation reproduces ref_joint_motor_only.csv.
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
sampling: {N: 300}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: motor_only}
ilc: {iterations: 6, weighting: identity, solver: lifted}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: We 30, Wu: 0.1, lambda: 1, We: 30}
output: {csv: ref_joint_motor_only.csv}
