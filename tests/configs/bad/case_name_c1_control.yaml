# expect: case_name_c1_control.yaml:3:16: | cases[0].name: "Test\x851": must not contain control characters
# U+0085 (NEL) is a line break to YAML 1.1 and a C1 control: not in a name.
cases: [{name: "Test\x851"}]
