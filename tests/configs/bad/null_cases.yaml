# expect: null_cases.yaml:2:7: | cases: null: expected a list of cases | got null
cases:
