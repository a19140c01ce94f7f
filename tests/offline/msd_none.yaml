# The mass-spring-damper with z measured directly (estimator none: the plain norm-optimal ILC
# on the measurement), for loop.sh.
plant:
  type: lti
  A: [[1.0, 0.01], [-0.05, 0.995]]
  Bu: [[0.0], [0.04]]
  Br: [[0.0], [0.04]]
  Cz: [[1.0, 0.0]]
  process_noise_cov: [1.0e-8, 1.0e-6]
  measurement_noise_cov: [[1.0e-4]]
sampling: {Ts: 0.01, N: 600}
reference: {amplitude: 1.0, fir_length: 50, fir_passes: 4}
estimator:
  type: none
ilc: {iterations: 3, weighting: identity}
montecarlo: {runs: 2, seed: 1}
cases:
  - {name: direct, Wu: 0.01, lambda: 0.1}
