# expect: case_name_control_character.yaml:2:16: | cases[0].name: "Test\x091": must not contain control characters
cases: [{name: "Test\t1"}]
