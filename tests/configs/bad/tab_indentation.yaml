# expect: tab_indentation.yaml:3:1: | YAML syntax error | found character that cannot start any token
plant:
	Jm: 5.0e-3
