# Checks a coupled MIMO LTI plant (nx = 4, nu = nz = ny = 2) with the time-varying Kalman filter:
# nz x nz weight blocks W(t) = Sigma_e(t)^-1 / ||Sigma_e(0)^-1||_2 (covariance weighting with
# scale_weights; Sigma_e(0) is not diagonal and its eigenvalues differ, so the 2-norm scaling
# matters), a full 2x2 Wu, a per-component reference amplitude, and (case "identity") identity
# weighting with a full 2x2 error weight We. rmse sums the squares over both components of z.
# Noise-free plant: any correct implementation reproduces ref_lti_mimo.csv.
plant:
  type: lti
  A: [[0.9, 0.2, 0.05, 0.0],
      [-0.2, 0.9, 0.0, 0.05],
      [0.0, 0.05, 0.85, 0.25],
      [0.05, 0.0, -0.25, 0.85]]
  Bu: [[0.0, 0.0], [0.1, 0.02], [0.0, 0.0], [0.03, 0.1]]
  Cy: [[1.0, 0.0, 0.2, 0.0], [0.0, 0.1, 1.0, 0.0]]
  Cz: [[0.0, 1.0, 0.0, 0.3], [0.2, 0.0, 0.0, 1.0]]
  x0: [0, 0, 0, 0]
sampling: {N: 100}
reference: {amplitude: [0.5, -0.3], fir_length: 10, fir_passes: 4}
estimator:
  type: kf
  Q: [[1.0e-3, 2.0e-4, 0, 0], [2.0e-4, 1.0e-3, 0, 0], [0, 0, 2.0e-3, 0], [0, 0, 0, 1.0e-3]]
  R: [[1.0e-2, 2.0e-3], [2.0e-3, 2.0e-2]]
  P0: [0.1, 0.05, 0.1, 0.02]
  x0: [0.1, -0.1, 0.05, 0.1]
ilc: {iterations: 6, weighting: covariance, scale_weights: true, lambda: 0.1}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: covariance, Wu: [[0.01, 0.004], [0.004, 0.02]]}
  - {name: identity, weighting: identity, We: [[1.0, 0.3], [0.3, 0.5]], Wu: 0.002, lambda: 0.02}
output: {csv: ref_lti_mimo.csv}
