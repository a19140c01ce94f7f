# expect: quoted_integer.yaml:2:20: | montecarlo.runs: "100": expected an integer, got a quoted string
montecarlo: {runs: "100"}
