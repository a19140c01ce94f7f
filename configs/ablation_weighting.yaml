# Ablation of the paper's weighting choices on the default experiment (configs/paper.yaml,
# Test 1: Wu = 0.1, lambda = 1): the covariance weights W = Sigma_e^-1 scaled by their value at
# t = 0 (the paper's choice) against identity weights (plain norm-optimal ILC on the EKF's
# estimate, Section 2.1), with We = 1 and with We = 64, the mean over the trial of the scaled
# covariance weights (they grow from 1 at t = 0 to about 100): the same total weight, spread
# evenly instead of by the estimator's confidence.
# Unscaled weights (--set 'cases[0].scale_weights=false') are of the order 1e4 to 1e6, so Wu and
# lambda count for almost nothing next to them: the first update is a nearly full inverse step,
# and in some runs the joint leaves the region where explicit Euler is stable in iteration 1
# (eilc stops with exit status 1, naming case, run, iteration, t and the deflection).
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
ilc: {iterations: 100, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: covariance scaled, Wu: 0.1, lambda: 1, weighting: covariance, scale_weights: true}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
  - {name: identity We 64, Wu: 0.1, lambda: 1, weighting: identity, We: 64}
output: {csv: results/ablation_weighting.csv}
