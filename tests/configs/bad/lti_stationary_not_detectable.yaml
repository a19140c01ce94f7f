# expect: lti_stationary_not_detectable.yaml:11:9: | estimator.type: stationary_kf: the model has no stationary Kalman filter | not detectable
# The unstable mode 1.5 is not seen by Cy = [0 1]: the filter DARE has no stabilising solution.
plant:
  type: lti
  A: [[1.5, 0], [0, 0.5]]
  Bu: [[1], [1]]
  Cy: [[0, 1]]
  Cz: [[1, 1]]
sampling: {N: 200}
estimator:
  type: stationary_kf
  Q: [1, 1]
  R: [[1]]
