# expect: inf_value.yaml:2:16: | plant.alpha: -Inf: not a finite number
plant: {alpha: -Inf}
