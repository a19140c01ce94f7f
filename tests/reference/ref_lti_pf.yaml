# Issue 11: the particle filter on the LTI plant of lti_siso_kf.yaml, residual resampling below
# ESS 0.8 Np, 100 particles, seed 2; deterministic plant. ref_lti_pf.csv was written by
# eilc_ref.py (ref_pf.py, eilc's streams ported).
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
  type: pf
  Q: [1.0e-3, 1.0e-3]
  R: [[1.0e-2]]
  P0: [0.1, 0.1]
  x0: [0.2, -0.1]
  particles: 100
  resampling: residual
  ess_threshold: 0.8
ilc: {iterations: 5, weighting: covariance}
montecarlo: {runs: 1, seed: 2}
cases:
  - {name: a, Wu: 0.05, lambda: 0.5}
  - {name: b, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: ref_lti_pf.csv}
