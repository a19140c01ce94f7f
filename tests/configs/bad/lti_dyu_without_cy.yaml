# expect: lti_dyu_without_cy.yaml:6:8: | plant.Dyu: [[0.5]]: Dyu without Cy: Cy is omitted (no y, ny = 0); give Cy (ny = rows of Cy) or leave Dyu out
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Dyu: [[0.5]]
  Cz: [[0.0, 1.0]]
estimator: {type: none}
ilc: {weighting: identity}
