# The simulation study of Axelsson, Karlsson & Norrlöf (2013), Section 6 and Fig. 3:
# the flexible joint of docs/definition.md §1 with its default parameters, the five cases of
# Table 1, 100 Monte Carlo runs of 100 ILC iterations each.
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator:
  type: ekf
  Q: 1.0e-6
  R: [1.0e-4, 1.0e-4]
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc:
  iterations: 100
  weighting: covariance
  scale_weights: true
  solver: riccati       # same u_{k+1} as the lifted Cholesky solve (tested); O(N) per update
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: Test 3, Wu: 1, lambda: 1}
  - {name: Test 4, Wu: 0.1, lambda: 0.1}
  - {name: Test 5, Wu: 0.1, lambda: 10}
output:
  csv: results/paper.csv
