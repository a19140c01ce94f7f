# expect: nan_integer.yaml:2:15: | sampling.N: NaN: not a finite number; expected an integer
sampling: {N: NaN}
