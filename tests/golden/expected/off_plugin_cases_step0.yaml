# eilc step: the report of one ILC update from a logged trial (docs/real-systems.md)
case: rts
solver: riccati
N: 200
delay: 0
estimator: ekf
rmse_est: 0.048062755032967745   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)
rho_est: null   # no --baseline
sigma_max: 0.90909090909090906   # lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)
u_norm: 0
du_norm: 0.127609440107149   # |u_{k+1} - u_k|_2
nis:
  dof: 2
  mean: 2.1101190837226551
  mean_interval_99: [1.6545137517182524, 2.3830321337023253]
  bounds_95: [0.050635615968579739, 7.3777589082278663]
  fraction_outside: 0.059999999999999998
  fraction_outside_max: 0.089696195570136666
  consistent: true
  direction: none
  fraction_above: 0.025000000000000001
  fraction_below: 0.035000000000000003
  channel_bounds_95: [0.00098206911717525725, 5.0238861873148828]
  channel_mean_interval_99: [0.7612049584368924, 1.2763207772576144]
  channels:
    - name: qm
      mean: 1.0893524848123262
      fraction_outside: 0.065000000000000002
      fraction_above: 0.035000000000000003
      fraction_below: 0.029999999999999999
      consistent: true
      direction: none
    - name: tool_acc
      mean: 1.0199561775652655
      fraction_outside: 0.055
      fraction_above: 0.035000000000000003
      fraction_below: 0.02
      consistent: true
      direction: none
tau: null   # the log has no tau: the time update used the modelled plant input
