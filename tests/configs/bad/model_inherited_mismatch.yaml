# expect: model_inherited_mismatch.yaml:10:6: | model.Cz: [[0.0, 1.0]]: inherited from plant.Cz, which has 2 columns; model.A is 3 x 3, so the model's Cz must have nx = 3 columns: give model.Cz
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
model:
  A: [[0.9, 0.2, 0], [-0.2, 0.9, 0], [0, 0, 0.5]]
  Bu: [[0.0], [0.1], [0]]
  Cy: [[1.0, 0.0, 0]]
