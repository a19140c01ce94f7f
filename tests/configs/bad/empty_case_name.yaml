# expect: empty_case_name.yaml:2:16: | cases[0].name: "": must not be empty
cases: [{name: "", Wu: 1}]
