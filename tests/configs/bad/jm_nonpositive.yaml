# expect: jm_nonpositive.yaml:2:13: | plant.Jm: 0: must be > 0
plant: {Jm: 0}
