# expect: lti_dzu_rows_mismatch.yaml:8:8: | plant.Dzu: [[0], [0]]: has 2 rows; Cz is 1 x 2, so Dzu must have nz = 1 row
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  Dzu: [[0], [0]]
estimator: {R: 1.0e-2}
