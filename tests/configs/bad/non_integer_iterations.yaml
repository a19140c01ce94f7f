# expect: non_integer_iterations.yaml:2:19: | ilc.iterations: 10.0: expected an integer
ilc: {iterations: 10.0}
