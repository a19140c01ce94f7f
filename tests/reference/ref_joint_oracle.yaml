# Checks estimator.type: oracle on the flexible joint: no EKF, the ILC sees the true arm angle,
# e_bar(t) = r(t) - qa(t) (so rmse_est = rmse), and T is the 4-state loop of plant and P controller
# linearised along the true trajectory x(t) (model parameters) with output qa. Identity weighting
# (the only one allowed): W = 1 (Test 1) and W = We = 30 (case "We 30").
# Noise-free plant: any correct implementation reproduces ref_joint_oracle.csv.
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
sampling: {N: 300}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: oracle}
ilc: {iterations: 6, weighting: identity, solver: lifted}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: We 30, Wu: 0.1, lambda: 1, We: 30}
output: {csv: ref_joint_oracle.csv}
