# plant.type lti, two inputs and two outputs: matrices as lists of rows, covariances as a
# diagonal and as a full matrix, a model that differs from the plant, matrix weights per case.
plant:
  type: lti
  A:
    - [0.9, 0.1]
    - [-0.1, 0.8]
  Bu:
    - [0.1, 0.0]
    - [0.02, 0.1]
  G: [[1, 0], [0, 1]]
  Cy: [[1, 0], [0, 1]]
  Cz: [[1, 0], [0, 1]]
  process_noise_cov: [1.0e-6, 1.0e-6]
  measurement_noise_cov: [[1.0e-4, 2.0e-5], [2.0e-5, 1.0e-4]]
  x0: [0, 0]
model:
  A:
    - [0.92, 0.1]
    - [-0.1, 0.8]
sampling: {N: 200}
reference: {amplitude: [0.5, -0.25], fir_length: 20, fir_passes: 2}
estimator:
  type: kf
  P0: [1.0e-2, 1.0e-2]
ilc:
  iterations: 5
  Wu: [[0.1, 0.01], [0.01, 0.1]]
  We: [1, 2]
montecarlo: {runs: 2}
cases:
  - {name: covariance}
  - {name: identity, weighting: identity, We: [[1, 0.5], [0.5, 1]], Wu: 0.05, lambda: 0.5}
  - {name: singular Wu, Wu: [[1, 0], [0, 0]], lambda: 1}
