# expect: duplicate_default_case_name.yaml:4:12: | cases[1].name: case1: duplicate case name (cases[0] at line 3 has the same name)
cases:
  - {Wu: 1}
  - {name: case1}
