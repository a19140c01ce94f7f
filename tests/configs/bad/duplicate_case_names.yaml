# expect: duplicate_case_names.yaml:5:12: | cases[2].name: Test 1: duplicate case name (cases[0] at line 3 has the same name)
cases:
  - {name: Test 1, Wu: 0.1}
  - {name: Test 2, Wu: 0.2}
  - {name: Test 1, Wu: 0.3}
