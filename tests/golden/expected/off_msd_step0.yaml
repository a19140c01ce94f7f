# eilc step: the report of one ILC update from a logged trial (docs/real-systems.md)
case: kf
solver: riccati
N: 200
delay: 0
estimator: kf
rmse_est: 0.33259857741055132   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)
rho_est: null   # no --baseline
sigma_max: 0.90909090909090917   # lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)
u_norm: 0
du_norm: 5.0075474350595419   # |u_{k+1} - u_k|_2
nis:
  dof: 1
  mean: 1.0520369416812256
  mean_interval_99: [0.7612049584368924, 1.2763207772576144]
  bounds_95: [0.00098206911717525725, 5.0238861873148828]
  fraction_outside: 0.044999999999999998
  fraction_outside_max: 0.089696195570136666
  consistent: true
  direction: none
  fraction_above: 0.02
  fraction_below: 0.025000000000000001
  channel_bounds_95: [0.00098206911717525725, 5.0238861873148828]
  channel_mean_interval_99: [0.7612049584368924, 1.2763207772576144]
  channels:
    - name: y1
      mean: 1.0520369416812254
      fraction_outside: 0.044999999999999998
      fraction_above: 0.02
      fraction_below: 0.025000000000000001
      consistent: true
      direction: none
tau: null   # the log has no tau: the time update used the modelled plant input
