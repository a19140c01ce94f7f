# expect: reference_file_with_amplitude.yaml:4:14: | reference.amplitude: 0.5: not allowed together with reference.file (the file gives r itself; amplitude, fir_length and fir_passes describe the built-in filtered step)
sampling: {N: 8}
reference:
  amplitude: 0.5
  file: reference_eight_rows.csv
