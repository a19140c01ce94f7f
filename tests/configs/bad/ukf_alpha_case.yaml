# expect: ukf_alpha_case.yaml:7:45: | cases[0].estimator.alpha: 1e+200: | is 10^400.0 times n
# a case's own UKF with a spread beyond what double precision can use
plant: {type: flexible_joint}
estimator: {type: ekf}
ilc: {iterations: 1}
cases:
  - {name: u, estimator: {type: ukf, alpha: 1e+200}}
