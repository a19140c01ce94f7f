# expect: runs_zero.yaml:2:20: | montecarlo.runs: 0: must be >= 1
montecarlo: {runs: 0}
