# Checks `reference: {file: ...}`: the reference of a two-output LTI plant (nz = 2) read from
# ref_lti_reffile_r.csv (path relative to this file's folder), 80 rows of 2 columns after a first
# line of column names. Plant: nx = nu = ny = nz = 2, coupled, time-varying Kalman filter,
# covariance weighting with scale_weights (2x2 blocks). Noise-free: any correct implementation
# reproduces ref_lti_reffile.csv.
plant:
  type: lti
  A: [[0.85, 0.1], [-0.05, 0.9]]
  Bu: [[0.2, 0.05], [0.0, 0.15]]
  Cy: [[1.0, 0.0], [0.0, 1.0]]
  Cz: [[1.0, 0.2], [0.0, 1.0]]
  x0: [0, 0]
sampling: {N: 80}
reference: {file: ref_lti_reffile_r.csv}
estimator:
  type: kf
  Q: [1.0e-3, 2.0e-3]
  R: [1.0e-2, 5.0e-3]
  P0: [0.05, 0.05]
  x0: [0.05, -0.05]
ilc: {iterations: 6, weighting: covariance, scale_weights: true}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: a, Wu: 0.01, lambda: 2}
output: {csv: ref_lti_reffile.csv}
