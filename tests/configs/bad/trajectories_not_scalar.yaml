# expect: trajectories_not_scalar.yaml:2:24: | output.trajectories: {mapping}: expected a file path (a string), got a mapping
output: {trajectories: {path: a.csv}}
