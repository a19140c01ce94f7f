# expect: reference_file_long_line.yaml:4:9: | reference.file: reference_long_line.csv: | reference_long_line.csv:3: longer than 4096 bytes (a line end missing?); a row holds nz = 1 number
sampling: {N: 8}
reference:
  file: reference_long_line.csv
