# expect: number_too_large.yaml:3:7: | plant.k3: 1e400: does not fit in a double
plant:
  k3: 1e400
