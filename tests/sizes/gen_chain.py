#!/usr/bin/env python3
"""Write a configuration of the chain plugin (tests/plugins/chain.c: nx = ny = nz = nu = 32,
ntau = nw = 16) under PD control of every mass, for tests/sizes/sizes.sh (issue 24).

usage: gen_chain.py LIBRARY N OUT.yaml
"""
import sys

import numpy as np
import yaml

from gen_lti import common_sections


def main():
    lib, N, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    K, nx = 16, 32
    rows = lambda M: [[float(v) for v in r] for r in M]
    Kp = np.hstack([20.0 * np.eye(K), 4.0 * np.eye(K)])     # tau_i = 20 e_qi + 4 e_vi
    cfg = {
        "plant": {"type": "plugin", "library": lib, "process_noise_cov": [1.0e-6] * K,
                  "measurement_noise_cov": [1.0e-6] * nx},
        "controller": {"Cy": rows(np.eye(nx)), "Kp": rows(Kp)},
        "sampling": {"Ts": 1.0e-2, "N": N},
        "reference": {"amplitude": [0.2] * K + [0.0] * K, "fir_length": max(1, N // 4),
                      "fir_passes": 2},
        "estimator": {"type": "ekf", "P0": [1.0e-4] * nx},
        **common_sections(),
    }
    with open(out, "w", encoding="utf-8") as f:
        yaml.safe_dump(cfg, f, default_flow_style=None, width=100000)


if __name__ == "__main__":
    main()
