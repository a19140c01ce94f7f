#!/usr/bin/env python3
"""Write an LTI configuration of the given sizes for tests/sizes/sizes.sh (issue 24).

usage: gen_lti.py NX NU NZ N OUT.yaml

A stable coupled system built deterministically (numpy's generator keyed by the sizes): A is
0.85 I plus a random coupling scaled to spectral radius 0.95; every state is driven (Bu has a
one in row i, column i mod nu, plus a random coupling); z reads every state (Cz, row j, column
j mod nx), y = x (ny = nx) with measurement noise. Four cases: covariance and identity weights
(We = 2), each by both solvers, scalar Wu.
"""
import sys

import numpy as np
import yaml


def common_sections():
    """The ilc section, one run, and the four cases: covariance and identity weights (We = 2),
    each by both solvers, scalar Wu."""
    return {
        "ilc": {"iterations": 2, "Wu": 0.1, "lambda": 1.0, "We": 2.0, "scale_weights": True},
        "montecarlo": {"runs": 1, "seed": 7},
        "cases": [
            {"name": "cov_lifted", "weighting": "covariance", "solver": "lifted"},
            {"name": "cov_riccati", "weighting": "covariance", "solver": "riccati"},
            {"name": "id_lifted", "weighting": "identity", "solver": "lifted"},
            {"name": "id_riccati", "weighting": "identity", "solver": "riccati"},
        ],
    }


def main():
    nx, nu, nz, N = (int(a) for a in sys.argv[1:5])
    out = sys.argv[5]
    rng = np.random.default_rng([nx, nu, nz, N])
    C = rng.standard_normal((nx, nx)) / np.sqrt(nx)
    A = 0.85 * np.eye(nx) + 0.1 * C
    rho = max(abs(np.linalg.eigvals(A)))
    if rho > 0.95:
        A *= 0.95 / rho
    Bu = 0.05 * rng.standard_normal((nx, nu))
    for i in range(nx):
        Bu[i, i % nu] += 1.0
    Cz = 0.05 * rng.standard_normal((nz, nx))
    for j in range(nz):
        Cz[j, j % nx] += 1.0
    rows = lambda M: [[float(v) for v in r] for r in M]
    cfg = {
        "plant": {
            "type": "lti",
            "A": rows(A), "Bu": rows(Bu), "Cy": rows(np.eye(nx)), "Cz": rows(Cz),
            "process_noise_cov": [1.0e-6] * nx, "measurement_noise_cov": [1.0e-4] * nx,
        },
        "sampling": {"Ts": 0.01, "N": N},
        "reference": {"amplitude": 1.0, "fir_length": max(1, N // 4), "fir_passes": 2},
        "estimator": {"type": "kf", "P0": [1.0e-2] * nx},
        **common_sections(),
    }
    with open(out, "w", encoding="utf-8") as f:
        yaml.safe_dump(cfg, f, default_flow_style=None, width=100000)


if __name__ == "__main__":
    main()
