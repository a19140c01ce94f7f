# expect: merge_key.yaml:4:5: | cases[1].<<: merge keys (<<) are not supported
cases:
  - &base {name: a, Wu: 1}
  - <<: *base
    name: b
