#!/usr/bin/env python3
"""The table of a study: mean rho_k per case with its standard error over the runs, and the
paired difference of rho_K from a reference case (the same run, so the same plant noise: the
difference of each run's pair, its mean and standard error).

    tools/study_table.py RESULTS.csv [--ref CASE] [--at 1,10,100]

Reads a results CSV of eilc run (header case,run,iteration,rho,rmse,rmse_est; '#' lines are
comments). Prints a Markdown table: case, runs, mean rho_k [%] at each k of --at (the last one
with +- its standard error), and, with --ref, rho_K - rho_K(ref) paired over the runs both have.
A case whose runs stop before K (a run that failed) is reported with the iterations it has.
Only the standard library is used.
"""
import argparse
import csv
import math
import sys


def read(path):
    runs = {}  # case -> run -> {k: rho}
    order = []
    with open(path, newline="") as fh:
        rows = (line for line in fh if not line.startswith("#"))
        for row in csv.DictReader(rows):
            case = row["case"]
            if case not in runs:
                runs[case] = {}
                order.append(case)
            runs[case].setdefault(int(row["run"]), {})[int(row["iteration"])] = float(row["rho"])
    return order, runs


def mean_se(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    var = sum((v - m) ** 2 for v in values) / (n - 1)
    return m, math.sqrt(var / n)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv")
    ap.add_argument("--ref", help="the case the paired differences are taken from")
    ap.add_argument("--at", default="1,10,100", help="iterations k to show (default 1,10,100)")
    args = ap.parse_args()
    try:
        ks = [int(k) for k in args.at.split(",")]
        order, runs = read(args.csv)
    except (OSError, ValueError, KeyError) as exc:
        print("study_table: %s: %s" % (args.csv, exc), file=sys.stderr)
        return 2
    if args.ref and args.ref not in runs:
        print("study_table: no case %r in %s" % (args.ref, args.csv), file=sys.stderr)
        return 2
    K = ks[-1]
    head = ["case", "runs"] + ["mean ρ%s [%%]" % k for k in ks]
    if args.ref:
        head.append("ρ%d − %s's, paired" % (K, args.ref))
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for case in order:
        cells = [case, str(len(runs[case]))]
        for k in ks:
            vals = [r[k] for r in runs[case].values() if k in r]
            if not vals:
                cells.append("–")
                continue
            m, se = mean_se(vals)
            cells.append("%.3f ± %.3f" % (m, se) if k == K else "%.2f" % m)
        if args.ref:
            if case == args.ref:
                cells.append("–")
            else:
                ref = runs[args.ref]
                d = [r[K] - ref[m][K] for m, r in runs[case].items() if K in r and m in ref
                     and K in ref[m]]
                if d:
                    m, se = mean_se(d)
                    cells.append("%+.3f ± %.3f" % (m, se))
                else:
                    cells.append("–")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
