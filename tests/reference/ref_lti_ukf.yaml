# Issue 11: the UKF on the second-order LTI plant of lti_siso_kf.yaml (where it is the Kalman
# filter: the rows equal lti_siso_kf.csv to rounding). ref_lti_ukf.csv was written by eilc_ref.py.
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  x0: [0, 0]
sampling: {N: 100}
reference: {amplitude: 0.5, fir_length: 10, fir_passes: 4}
estimator:
  type: ukf
  Q: [1.0e-3, 1.0e-3]
  R: [[1.0e-2]]
  P0: [0.1, 0.1]
  x0: [0.2, -0.1]
ilc: {iterations: 6, weighting: covariance}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: a, Wu: 0.05, lambda: 0.5}
output: {csv: ref_lti_ukf.csv}
