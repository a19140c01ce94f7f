# Issue 11: the cases of the paper's Table 1 (configs/paper.yaml), each with the EKF, the unscented
# Kalman filter, a particle filter of 1000 particles and the EKF with the RTS smoother as the
# case's own estimator, all on the same plant noise (common random numbers: an estimator's own
# randomness has its own stream). 20 cases x 100 runs x 101 trials; the pf cases dominate the cost
# (one run of the five pf cases takes about 41 s on one core here; the 100 runs took 56 min with
# --jobs 2). tools/estimators_study.sh runs it and prints the tables of docs/estimators.md.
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
  solver: riccati
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1 ekf, Wu: 0.1, lambda: 1}
  - {name: Test 1 ukf, Wu: 0.1, lambda: 1, estimator: {type: ukf}}
  - {name: Test 1 pf, Wu: 0.1, lambda: 1, estimator: {type: pf, particles: 1000}}
  - {name: Test 1 ekf+rts, Wu: 0.1, lambda: 1, estimator: {type: ekf, smoother: rts}}
  - {name: Test 2 ekf, Wu: 0.01, lambda: 1}
  - {name: Test 2 ukf, Wu: 0.01, lambda: 1, estimator: {type: ukf}}
  - {name: Test 2 pf, Wu: 0.01, lambda: 1, estimator: {type: pf, particles: 1000}}
  - {name: Test 2 ekf+rts, Wu: 0.01, lambda: 1, estimator: {type: ekf, smoother: rts}}
  - {name: Test 3 ekf, Wu: 1, lambda: 1}
  - {name: Test 3 ukf, Wu: 1, lambda: 1, estimator: {type: ukf}}
  - {name: Test 3 pf, Wu: 1, lambda: 1, estimator: {type: pf, particles: 1000}}
  - {name: Test 3 ekf+rts, Wu: 1, lambda: 1, estimator: {type: ekf, smoother: rts}}
  - {name: Test 4 ekf, Wu: 0.1, lambda: 0.1}
  - {name: Test 4 ukf, Wu: 0.1, lambda: 0.1, estimator: {type: ukf}}
  - {name: Test 4 pf, Wu: 0.1, lambda: 0.1, estimator: {type: pf, particles: 1000}}
  - {name: Test 4 ekf+rts, Wu: 0.1, lambda: 0.1, estimator: {type: ekf, smoother: rts}}
  - {name: Test 5 ekf, Wu: 0.1, lambda: 10}
  - {name: Test 5 ukf, Wu: 0.1, lambda: 10, estimator: {type: ukf}}
  - {name: Test 5 pf, Wu: 0.1, lambda: 10, estimator: {type: pf, particles: 1000}}
  - {name: Test 5 ekf+rts, Wu: 0.1, lambda: 10, estimator: {type: ekf, smoother: rts}}
output:
  csv: results/estimators.csv
