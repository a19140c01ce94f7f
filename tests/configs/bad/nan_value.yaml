# expect: nan_value.yaml:3:7: | plant.k1: .nan: not a finite number
plant:
  k1: .nan
