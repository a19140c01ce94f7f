# expect: reference_file_wrong_columns.yaml:11:9: | reference.file: reference_wrong_columns.csv: | reference_wrong_columns.csv:2: has 2 columns; expected nz = 1 (one number per component of z)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
sampling: {N: 3}
reference:
  file: reference_wrong_columns.csv
