# eilc step: the report of one ILC update from a logged trial (docs/real-systems.md)
case: kf
solver: riccati
N: 200
delay: 0
estimator: kf
rmse_est: 0.0099942853901176746   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)
rmse_est_baseline: 0.33259857741055132
rho_est: 3.0049092416234178   # 100 |r - z_hat|_k / |r - z_hat|_baseline [%]
sigma_max: 0.90909090909090917   # lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)
u_norm: 5.0075474350595419
du_norm: 0.54304157550336429   # |u_{k+1} - u_k|_2
nis:
  dof: 1
  mean: 0.96679157534993232
  mean_interval_99: [0.7612049584368924, 1.2763207772576144]
  bounds_95: [0.00098206911717525725, 5.0238861873148828]
  fraction_outside: 0.050000000000000003
  fraction_outside_max: 0.089696195570136666
  consistent: true
  direction: none
  fraction_above: 0.040000000000000001
  fraction_below: 0.01
  channel_bounds_95: [0.00098206911717525725, 5.0238861873148828]
  channel_mean_interval_99: [0.7612049584368924, 1.2763207772576144]
  channels:
    - name: y1
      mean: 0.96679157534993265
      fraction_outside: 0.050000000000000003
      fraction_above: 0.040000000000000001
      fraction_below: 0.01
      consistent: true
      direction: none
tau: null   # the log has no tau: the time update used the modelled plant input
