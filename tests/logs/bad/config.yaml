# The configuration of the bad-log rule files (tests/logs/check_bad.sh): the mass-spring-damper
# of configs/ with N = 4 samples, Ts = 0.01 s; a log has the columns t, u, y1 and optionally r.
plant:
  type: lti
  A: [[1.0, 0.01], [-0.05, 0.995]]
  Bu: [[0.0], [0.04]]
  Br: [[0.0], [0.04]]
  Cy: [[1.0, 0.0]]
  Cz: [[1.0, 0.0]]
  process_noise_cov: [1.0e-8, 1.0e-6]
  measurement_noise_cov: [[1.0e-4]]
sampling: {Ts: 0.01, N: 4}
reference: {amplitude: 1.0, fir_length: 2, fir_passes: 1}
estimator:
  type: kf
  P0: [1.0e-4, 1.0e-4]
ilc: {iterations: 1}
cases:
  - {name: kf, Wu: 0.01, lambda: 0.1}
