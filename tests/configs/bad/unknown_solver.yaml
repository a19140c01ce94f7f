# expect: unknown_solver.yaml:3:11: | ilc.solver: cholesky: unknown value; allowed values: lifted, riccati
ilc:
  solver: cholesky
