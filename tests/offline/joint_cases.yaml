# tests/offline/joint.yaml with cases of their own estimators (cases[].estimator): `eilc step
# --case NAME` runs the case's estimator on the log, as `eilc run` does (loop.sh).
plant:
  type: flexible_joint
sampling: {Ts: 1.0e-3, N: 400}
estimator:
  type: ekf
ilc: {iterations: 3}
montecarlo: {runs: 2, seed: 4}
cases:
  - {name: ekf, Wu: 0.1, lambda: 1}
  - {name: ukf, Wu: 0.1, lambda: 1, estimator: {type: ukf, kappa: 1}}
  - {name: pf, Wu: 0.1, lambda: 1, estimator: {type: pf, particles: 150}}
  - {name: rts, Wu: 0.1, lambda: 1, estimator: {type: ekf, smoother: rts}}
