# expect: multiple_errors.yaml:3:7: plant.Jm: -1: must be > 0 | multiple_errors.yaml:5:6: sampling.N: 1.5: expected an integer | multiple_errors.yaml:7:3: ilc.lamda: unknown key | multiple_errors.yaml:8:11: ilc.solver: cholesky: unknown value | multiple_errors.yaml:11:9: montecarlo.runs: 0: must be >= 1
plant:
  Jm: -1
sampling:
  N: 1.5
ilc:
  lamda: 1
  solver: cholesky
montecarlo:
  seed: 1
  runs: 0
