# expect: empty_cases.yaml:3:8: | cases: [list of 0]: must contain at least one case
ilc: {Wu: 0.1}
cases: []
