# expect: non_scalar_key.yaml:2:9: | plant: [list of 1]: a key must be a scalar, got a list
plant: {[Jm]: 1}
