# expect: wrong_type_list_for_scalar.yaml:2:13: | plant.Jm: [list of 2]: expected a number, got a list
plant: {Jm: [1, 2]}
