# configs/mass_spring_damper.yaml with one case (loop.sh): the Kalman filter on a linear plant,
# ny = 1.
plant:
  type: lti
  A: [[1.0, 0.01], [-0.05, 0.995]]
  Bu: [[0.0], [0.04]]
  Br: [[0.0], [0.04]]
  Cy: [[1.0, 0.0]]
  Cz: [[1.0, 0.0]]
  process_noise_cov: [1.0e-8, 1.0e-6]
  measurement_noise_cov: [[1.0e-4]]
sampling: {Ts: 0.01, N: 600}
reference: {amplitude: 1.0, fir_length: 50, fir_passes: 4}
estimator:
  type: kf
  P0: [1.0e-4, 1.0e-4]
ilc: {iterations: 3, weighting: covariance, scale_weights: true}
montecarlo: {runs: 2, seed: 1}
cases:
  - {name: kf, Wu: 0.01, lambda: 0.1}
