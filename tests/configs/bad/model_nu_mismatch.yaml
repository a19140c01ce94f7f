# expect: model_nu_mismatch.yaml:10:7: | model.Bu: [[0.0, 1.0], [0.1, 0.0]]: has 2 columns; plant.Bu is 2 x 1, so the model's Bu must have nu = 1 column too (the model's nu, ny and nz are the plant's; only nx and nw may differ)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
model:
  Bu: [[0.0, 1.0], [0.1, 0.0]]
