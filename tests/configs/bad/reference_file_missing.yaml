# expect: reference_file_missing.yaml:3:9: | reference.file: no_such_reference.csv: cannot open | no_such_reference.csv: No such file or directory
reference:
  file: no_such_reference.csv
