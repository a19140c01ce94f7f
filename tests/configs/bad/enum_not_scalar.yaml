# expect: enum_not_scalar.yaml:2:15: | ilc.solver: [list of 2]: expected one of lifted, riccati, got a list
ilc: {solver: [lifted, riccati]}
