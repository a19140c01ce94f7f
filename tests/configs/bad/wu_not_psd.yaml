# expect: wu_not_psd.yaml:10:7: | ilc.Wu: [[1, 2], [2, 1]]: not positive semidefinite: its smallest eigenvalue is -1
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0, 1.0], [0.1, 0.0]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
ilc:
  Wu: [[1, 2], [2, 1]]
