# Strings the effective configuration can only write back escaped (tools/fuzz.sh and
# test_reliability check that it reloads to the same text): a BOM and non-ASCII letters in a case
# name; a NEL, a C1 control, a line separator, a quote and a backslash in the paths.
sampling: {N: 200}
ilc: {iterations: 1}
montecarlo: {runs: 1}
cases: [{name: "\u00e9t\u00e9 \uFEFF\U0001F600 \"q\" \\b"}]
output: {csv: "results/a\x85b\x80.csv", trajectories: "results/t\u2028r\\\"s.csv"}
