# expect: estimator_key_with_none.yaml:10:6: | estimator.R: 1.0e-2: not used with estimator.type none (z is measured directly, with the noise plant.measurement_noise_cov); leave it out
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator:
  type: none
  R: 1.0e-2
ilc: {weighting: identity}
