# expect: cases_not_list.yaml:2:8: | cases: {mapping}: expected a list of cases | got a mapping
cases: {name: Test 1, Wu: 0.1}
