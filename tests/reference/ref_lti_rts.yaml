# An LTI plant with the time-varying Kalman filter and the RTS smoother (estimator.smoother:
# rts): z_hat = Cz x_hat(t|N-1), Sigma_e = Cz P(t|N-1) Cz'. The plant of lti_siso_kf.yaml;
# ref_lti_rts.csv is written by eilc_ref.py (ref_rts.py).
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
  type: kf
  smoother: rts
  Q: [1.0e-3, 1.0e-3]
  R: [[1.0e-2]]
  P0: [0.1, 0.1]
  x0: [0.2, -0.1]
ilc: {iterations: 6, weighting: covariance}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: scaled, Wu: 0.05, lambda: 0.5}
  - {name: unscaled, Wu: 0.05, lambda: 0.5, scale_weights: false}
  - {name: identity, Wu: 0.05, lambda: 0.5, weighting: identity}
output: {csv: ref_lti_rts.csv}
