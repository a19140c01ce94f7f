# expect: model_q_required.yaml:10:3: | estimator.Q: required: the model's nw = 1 differs from the plant's nw = 2, so Q cannot default to plant.process_noise_cov
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
model:
  G: [[1], [0]]
