# expect: case_name_line_separator.yaml:3:16: | cases[0].name: "Test\u20281": must not contain control characters
# U+2028 (line separator) is a line break: not in a name.
cases: [{name: "Test\u20281"}]
