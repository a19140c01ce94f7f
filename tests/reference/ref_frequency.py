#!/usr/bin/env python3
"""The frequency view of the learning laws, evaluated independently with numpy, against a CSV.

    /usr/bin/python3 tests/reference/ref_frequency.py PROBLEM.json VIEW.csv [--rtol R]

PROBLEM.json holds the model and the cases the CSV was made from:
    {"Ts": s, "N": samples, "M": points, "A": [[..]..], "Bu": [..], "Cz": [..], "Dzu": d,
     "cases": [{"name", "law": norm_optimal|pd|gradient, "w", "Wu", "lambda", "kp", "kd",
                "lead", "beta", "cutoff" (0: no Q filter)}, ...]}
VIEW.csv is the view (header case,omega,G_mag,G_phase_deg,Q_mag,L_mag,conv,e_inf,delta_max).

Written from the definitions alone (not from the C code): G = Cz (z I - A)^-1 Bu + Dzu with
z = e^{j omega Ts} (numpy.linalg.solve on the complex system), the grid
omega_i = om0 (om1/om0)^(i/(M-1)), om0 = 2 pi/(N Ts), om1 = pi/Ts, and per law
  norm_optimal  Q = (w|G|^2 + lambda)/(w|G|^2 + Wu + lambda), L = w conj(G)/(w|G|^2 + lambda)
  pd            Q = 1, L = (kp + kd (1 - e^{-j omega Ts})) e^{j omega Ts d}
  gradient      Q = 1, L = beta w conj(G)
Q times (1-a)^2/|1 - a e^{-j omega Ts}|^2, a = exp(-2 pi f_c Ts), with a Q filter; then
conv = |Q(1 - LG)|, e_inf = |(1-Q)/(1 - Q + QLG)|, delta_max = (1 - conv)/|QLG|.
Every number must agree to rtol relative (the phase to rtol * 180 degrees, modulo 360).
Prints the largest deviation; exit 0 when within rtol, 1 when not, 2 for a bad input.
"""

import argparse
import csv
import json
import sys

import numpy as np

COLUMNS = ["case", "omega", "G_mag", "G_phase_deg", "Q_mag", "L_mag", "conv", "e_inf",
           "delta_max"]


def view(prob):
    Ts, N, M = float(prob["Ts"]), int(prob["N"]), int(prob["M"])
    A = np.array(prob["A"], dtype=float)
    Bu = np.array(prob["Bu"], dtype=float).reshape(-1)
    Cz = np.array(prob["Cz"], dtype=float).reshape(-1)
    Dzu = float(prob["Dzu"])
    n = A.shape[0]
    om0, om1 = 2 * np.pi / (N * Ts), np.pi / Ts
    omega = om0 * (om1 / om0) ** (np.arange(M) / (M - 1))
    rows = {}
    for cs in prob["cases"]:
        out = []
        for om in omega:
            z = np.exp(1j * om * Ts)
            G = Cz @ np.linalg.solve(z * np.eye(n) - A, Bu.astype(complex)) + Dzu
            w, G2 = cs["w"], abs(G) ** 2
            if cs["law"] == "norm_optimal":
                Q = (w * G2 + cs["lambda"]) / (w * G2 + cs["Wu"] + cs["lambda"])
                L = w * np.conj(G) / (w * G2 + cs["lambda"])
            elif cs["law"] == "pd":
                Q = 1.0
                L = (cs["kp"] + cs["kd"] * (1 - np.exp(-1j * om * Ts))) * np.exp(
                    1j * om * Ts * cs["lead"])
            elif cs["law"] == "gradient":
                Q = 1.0
                L = cs["beta"] * w * np.conj(G)
            else:
                raise ValueError("unknown law %r" % cs["law"])
            if cs["cutoff"] > 0:
                a = np.exp(-2 * np.pi * cs["cutoff"] * Ts)
                Q = Q * (1 - a) ** 2 / abs(1 - a * np.exp(-1j * om * Ts)) ** 2
            QLG = Q * L * G
            conv = abs(Q * (1 - L * G))
            out.append([om, abs(G), np.degrees(np.angle(G)), abs(Q), abs(L), conv,
                        abs((1 - Q) / (1 - Q + QLG)), (1 - conv) / abs(QLG)])
        rows[cs["name"]] = np.array(out)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("problem")
    ap.add_argument("csv")
    ap.add_argument("--rtol", type=float, default=1e-10)
    args = ap.parse_args()
    try:
        with open(args.problem) as fh:
            prob = json.load(fh)
        with open(args.csv, newline="") as fh:
            table = list(csv.reader(fh))
    except (OSError, ValueError) as exc:
        print("ref_frequency: cannot read: %s" % exc, file=sys.stderr)
        return 2
    if not table or table[0] != COLUMNS:
        print("ref_frequency: header %r, expected %r" % (table[0] if table else "", COLUMNS),
              file=sys.stderr)
        return 2
    ref = view(prob)
    M = int(prob["M"])
    got = {}
    for row in table[1:]:
        got.setdefault(row[0], []).append([float(x) for x in row[1:]])
    if set(got) != set(ref) or any(len(v) != M for v in got.values()):
        print("ref_frequency: cases %s with %s rows, expected %s with %d each"
              % (sorted(got), [len(v) for v in got.values()], sorted(ref), M), file=sys.stderr)
        return 2
    worst, where = 0.0, None
    for name, r in ref.items():
        g = np.array(got[name])
        for k, col in enumerate(COLUMNS[1:]):
            if col == "G_phase_deg":  # an angle: the difference modulo 360, relative to 180
                d = np.abs((g[:, k] - r[:, k] + 180.0) % 360.0 - 180.0) / 180.0
            else:
                d = np.abs(g[:, k] - r[:, k]) / np.maximum(np.abs(r[:, k]), 1e-300)
            i = int(np.argmax(d))
            if d[i] > worst:
                worst, where = d[i], (name, col, r[i, 0])
    if where is None:
        print("ref_frequency: all %d rows identical" % (M * len(ref)))
        return 0
    print("ref_frequency: %d rows, largest relative deviation %.3g (case %r, %s, omega = %.6g)"
          % (M * len(ref), worst, where[0], where[1], where[2]))
    return 0 if worst <= args.rtol else 1


if __name__ == "__main__":
    sys.exit(main())
