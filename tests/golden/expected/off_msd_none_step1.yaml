# eilc step: the report of one ILC update from a logged trial (docs/real-systems.md)
case: direct
solver: riccati
N: 200
delay: 0
estimator: none
rmse_est: 0.046914230377573793   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)
rmse_est_baseline: 0.33384584037454668
rho_est: 14.052662847301022   # 100 |r - z_hat|_k / |r - z_hat|_baseline [%]
sigma_max: 0.90909090909090917   # lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)
u_norm: 3.9650714004405034
du_norm: 0.78313464316581116   # |u_{k+1} - u_k|_2
nis: null   # the estimator gives no innovation
tau: null   # the log has no tau: the time update used the modelled plant input
