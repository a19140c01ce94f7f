# expect: case_name_not_scalar.yaml:2:16: | cases[0].name: [list of 1]: expected a case name (a string), got a list
cases: [{name: [a]}]
