# expect: model_unknown_key.yaml:10:3: | model.Jm: unknown key for plant.type lti; allowed keys: A, Bu, Br, G, Cy, Dyu, Dyr, Cz, Dzu, Dzr
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
model:
  Jm: 5.0e-3
