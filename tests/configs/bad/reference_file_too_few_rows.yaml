# expect: reference_file_too_few_rows.yaml:4:9: | reference.file: reference_too_few_rows.csv: | reference_too_few_rows.csv: has 4 rows of samples (after a first line of column names); sampling.N = 5, so the file must have exactly 5 rows (one per sample)
sampling: {N: 5}
reference:
  file: reference_too_few_rows.csv
