# The flexible joint as a plugin (examples/plugins/flexible_joint.c, the controller of
# configs/plugins/flexible_joint.yaml) with cases of their own estimators (cases[].estimator):
# `eilc step --case NAME` on a plugin plant runs the case's estimator, as `eilc run` does
# (loop.sh). The library is relative to this folder for a build in build/; ctest gives its
# absolute path with --set plant.library=...
plant:
  type: plugin
  library: ../../build/examples/plugins/libflexible_joint.so
  process_noise_cov: 1.0e-6
  measurement_noise_cov: [1.0e-4, 1.0e-4]
controller: {Cy: [[1, 0]], Kp: 1.0, injection: reference}
sampling: {Ts: 1.0e-3, N: 400}
estimator:
  type: ekf
  Q: 1.0e-6
  R: [1.0e-4, 1.0e-4]
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc: {iterations: 3}
montecarlo: {runs: 2, seed: 4}
cases:
  - {name: ekf, Wu: 0.1, lambda: 1}
  - {name: ukf, Wu: 0.1, lambda: 1, estimator: {type: ukf, kappa: 1}}
  - {name: pf, Wu: 0.1, lambda: 1, estimator: {type: pf, particles: 150}}
  - {name: rts, Wu: 0.1, lambda: 1, estimator: {type: ekf, smoother: rts}}
