# expect: ukf_alpha_tiny.yaml:5:31: | estimator.alpha: 1e-160: | spread n + lambda = alpha^2 (n + kappa) is 10^-320.0 times n | within 1e-10 and 1e+10 times n
# a sigma-point spread that underflows: the UKF's weights would overflow at run time
plant: {type: flexible_joint}
ilc: {iterations: 1}
estimator: {type: ukf, alpha: 1e-160}
