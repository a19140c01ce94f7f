# Checks estimator.type: stationary_kf on a second-order SISO LTI plant: the constant gain
# K = P Cy'(Cy P Cy' + R)^-1 from the filter DARE (prediction covariance P), the constant
# filtered covariance P(t|t) in the Joseph form and Sigma_e = Cz P(t|t) Cz'. The estimator starts
# with an error (x0), so e_bar differs from the true error through K. Case "scaled": W(t) = 1
# (constant Sigma_e, scale_weights on); case "unscaled": W(t) = 1/Sigma_e, so the DARE's value
# enters the update. Noise-free plant: any correct implementation reproduces ref_lti_stationary.csv.
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  x0: [0, 0]
sampling: {N: 120}
reference: {amplitude: 0.5, fir_length: 10, fir_passes: 4}
estimator:
  type: stationary_kf
  Q: [[2.0e-3, 5.0e-4], [5.0e-4, 1.0e-3]]
  R: [[1.0e-2]]
  x0: [0.2, -0.1]
ilc: {iterations: 6, weighting: covariance, scale_weights: true}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: scaled, Wu: 0.005, lambda: 0.1}
  - {name: unscaled, Wu: 5.0, lambda: 20, scale_weights: false}
output: {csv: ref_lti_stationary.csv}
