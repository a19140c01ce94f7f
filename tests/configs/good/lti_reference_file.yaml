# plant.type lti with z measured directly (estimator.type none, the plain norm-optimal ILC) and
# the reference read from lti_reference.csv (next to this file; a first line of column names).
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cz: [[0.0, 1.0]]
  measurement_noise_cov: 1.0e-6
sampling: {N: 50}
reference: {file: lti_reference.csv}
estimator: {type: none}
ilc: {iterations: 3, weighting: identity, We: 2}
montecarlo: {runs: 1}
