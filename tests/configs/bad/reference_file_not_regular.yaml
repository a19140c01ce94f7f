# expect: reference_file_not_regular.yaml:3:9: | reference.file: /dev/zero: /dev/zero: is a character device, not a regular file
reference:
  file: /dev/zero
