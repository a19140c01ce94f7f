# A short trial: only what differs from the defaults.
sampling: {N: 200}
reference: {fir_length: 20}
montecarlo: {runs: 2}
