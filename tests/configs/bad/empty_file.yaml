# expect: empty_file.yaml:1:1: | empty configuration
