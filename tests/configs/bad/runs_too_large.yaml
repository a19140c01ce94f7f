# expect: runs_too_large.yaml:2:20: | montecarlo.runs: 1000000001: too large; must be <= 1000000000
montecarlo: {runs: 1000000001}
