# Issue 24: ilc.weight_floor (docs/definition.md §3.4) on the plant of ref_lti_mimo.yaml (nz = 2,
# kf from P0 = diag(0.1, 0.05, 0.1, 0.02)): Sigma_e(t) falls from its value at t = 0 to the
# filter's stationary level, below the floors 0.3 and 0.05 of lambda_max(Sigma_e(0)), so the
# floor is active, scaled and unscaled; a case without a floor for comparison. ref_lti_floor.csv was written by eilc_ref.py.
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
ilc: {iterations: 6, weighting: covariance, scale_weights: true, lambda: 0.1, weight_floor: 0.3,
      Wu: [[0.01, 0.004], [0.004, 0.02]]}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: floor 0.3}
  - {name: floor 0.05 unscaled, weight_floor: 0.05, scale_weights: false, Wu: 0.002, lambda: 0.02}
  - {name: no floor, weight_floor: 0}
output: {csv: ref_lti_floor.csv}
