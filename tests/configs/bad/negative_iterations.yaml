# expect: negative_iterations.yaml:2:19: | ilc.iterations: -1: must be >= 0
ilc: {iterations: -1}
