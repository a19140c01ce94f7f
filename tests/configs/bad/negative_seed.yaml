# expect: negative_seed.yaml:2:20: | montecarlo.seed: -1: must be >= 0
montecarlo: {seed: -1}
