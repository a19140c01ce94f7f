# expect: we_nonpositive.yaml:3:7: | ilc.We: 0: must be > 0
ilc:
  We: 0
