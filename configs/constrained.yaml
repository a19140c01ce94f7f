# Constrained ILC on the paper's joint (docs/constraints.md): Table 1's Test 1 (Wu = 0.1,
# lambda = 1, covariance weights) with the input bounded at 80 % and 60 % of the peak |u| of the
# unconstrained update, with a rate limit, and with both; each bound met by the constrained
# optimum (method: optimum, the interior-point method) and by clipping the unconstrained update
# (method: clip), all cases on the same plant noise. The unconstrained u_100 of run 0 peaks at
# |u| = 0.474 rad (0.4738 up, -0.4580 down) and at a rate of 32.7 rad/s (eilc run with
# output.trajectories, then the largest |u| and |u(t) - u(t-1)| / Ts of iteration 100):
# 80 % is 0.379, 60 % is 0.284, the rate limit 8 rad/s a quarter of its peak.
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: ekf}
ilc: {iterations: 100, Wu: 0.1, lambda: 1.0, weighting: covariance, scale_weights: true,
      solver: riccati}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: unconstrained}
  - {name: u80 optimum, constraints: {u_min: -0.379, u_max: 0.379}}
  - {name: u80 clip, constraints: {u_min: -0.379, u_max: 0.379, method: clip}}
  - {name: u60 optimum, constraints: {u_min: -0.284, u_max: 0.284}}
  - {name: u60 clip, constraints: {u_min: -0.284, u_max: 0.284, method: clip}}
  - {name: rate optimum, constraints: {du_max: 8}}
  - {name: rate clip, constraints: {du_max: 8, method: clip}}
  - {name: u60+rate optimum, constraints: {u_min: -0.284, u_max: 0.284, du_max: 8}}
  - {name: u60+rate clip, constraints: {u_min: -0.284, u_max: 0.284, du_max: 8, method: clip}}
output: {csv: results/constrained.csv}
