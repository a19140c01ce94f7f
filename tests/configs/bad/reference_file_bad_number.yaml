# expect: reference_file_bad_number.yaml:4:9: | reference.file: reference_bad_number.csv: | reference_bad_number.csv:7: column 1: "abc": not a number
sampling: {N: 8}
reference:
  file: reference_bad_number.csv
