# Checks model mismatch on an LTI plant: the `model:` section's A and Bu are what the Kalman
# filter and T assume; the simulated plant uses plant.A and plant.Bu (a faster, less damped
# oscillation and a 25 % larger input gain). The other matrices (Cy, Cz) are not in `model:`, so
# the model takes the plant's. Covariance weighting (scaled) and identity weighting.
# Noise-free plant: any correct implementation reproduces ref_lti_mismatch.csv.
plant:
  type: lti
  A: [[0.92, 0.25], [-0.25, 0.9]]
  Bu: [[0.0], [0.125]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  x0: [0, 0]
model:
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
sampling: {N: 100}
reference: {amplitude: 0.5, fir_length: 10, fir_passes: 4}
estimator:
  type: kf
  Q: [1.0e-3, 1.0e-3]
  R: [[1.0e-2]]
  P0: [0.1, 0.1]
  x0: [0.1, -0.05]
ilc: {iterations: 8, weighting: covariance}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: covariance, Wu: 0.01, lambda: 0.1}
  - {name: identity, Wu: 0.01, lambda: 0.1, weighting: identity}
output: {csv: ref_lti_mismatch.csv}
