#!/usr/bin/env python3
"""The estimator study of configs/estimators.yaml: tables and the figure of rho_k per estimator.

    python3 tools/estimators_study.py results/estimators.csv [--traces T.csv ...] [-o FIG.png]

The cases of configs/estimators.yaml are named "Test N EST" (EST: ekf, ukf, pf, ekf+rts), all on
the same plant noise. Printed as Markdown:
  - per Test and estimator: mean rho_1, rho_10 and rho_100 with the standard error of the mean
    over the runs, and the paired difference of rho_100 from the ekf's (same run, same noise)
    with its standard error;
  - with --traces (eilc's trajectories files, e.g. of several seeds): per Test and estimator the
    RMS estimation error of the arm angle, sqrt(mean over t = 1..N-1 of (z_hat - z)^2), averaged
    over the files and iterations they hold.
The figure: one panel per Test, mean rho_k against k on a log axis, a line per estimator.
"""

import argparse
import collections
import csv
import math
import re
import sys

ESTIMATORS = ("ekf", "ekf+rts", "ukf", "pf")


def split(case):
    m = re.match(r"^(.*\S)\s+(\S+)$", case)
    return (m.group(1), m.group(2)) if m else (case, "")


def mean_se(v):
    mu = sum(v) / len(v)
    if len(v) < 2:
        return mu, float("nan")
    return mu, math.sqrt(sum((x - mu) ** 2 for x in v) / (len(v) - 1) / len(v))


def read_rho(path):
    rho = collections.OrderedDict()  # case -> run -> iteration -> rho
    with open(path, newline="") as fh:
        for r in csv.DictReader(row for row in fh if not row.startswith("#")):
            rho.setdefault(r["case"], collections.defaultdict(dict))[int(r["run"])][
                int(r["iteration"])] = float(r["rho"])
    return rho


def read_traces(paths):
    err = collections.defaultdict(list)  # case -> RMS per (file, iteration)
    for path in paths:
        acc = collections.defaultdict(lambda: [0.0, 0])
        with open(path, newline="") as fh:
            for r in csv.DictReader(row for row in fh if not row.startswith("#")):
                if int(r["t"]) == 0:
                    continue
                a = acc[(r["case"], int(r["iteration"]))]
                a[0] += (float(r["z_hat"]) - float(r["z"])) ** 2
                a[1] += 1
        for (case, _k), (s, n) in acc.items():
            err[case].append(math.sqrt(s / n))
    return err


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--traces", nargs="*", default=[])
    ap.add_argument("-o", "--output", help="PNG of rho_k per estimator")
    a = ap.parse_args(argv)
    try:
        rho = read_rho(a.csv)
        est_err = read_traces(a.traces) if a.traces else {}
    except (OSError, KeyError, ValueError) as e:
        print("estimators_study.py: %s" % e, file=sys.stderr)
        return 2
    tests = list(collections.OrderedDict((split(c)[0], 1) for c in rho))
    K = max(max(it) for runs in rho.values() for it in runs.values())
    print("| case | estimator | runs | mean ρ₁ [%%] | mean ρ₁₀ [%%] | mean ρ%d [%%] | ρ%d − ekf's (paired) |"
          % (K, K) + (" RMS q̂a − qa [mrad] |" if est_err else ""))
    print("|---|---|---|---|---|---|---|" + ("---|" if est_err else ""))
    for test in tests:
        base = rho.get(test + " ekf", {})
        for est in ESTIMATORS:
            case = "%s %s" % (test, est)
            if case not in rho:
                continue
            runs = {m: it for m, it in rho[case].items() if K in it}
            cells = [mean_se([it[k] for it in runs.values()])[0] for k in (1, 10)]
            mu, se = mean_se([it[K] for it in runs.values()])
            d = [runs[m][K] - base[m][K] for m in runs if m in base and K in base[m]]
            dcell = "–" if est == "ekf" or not d else "%+.3f ± %.3f" % mean_se(d)
            line = "| %s | %s | %d | %.2f | %.2f | %.3f ± %.3f | %s |" % (
                test, est, len(runs), cells[0], cells[1], mu, se, dcell)
            if est_err:
                v = est_err.get(case)
                line += " %.4f |" % (1e3 * sum(v) / len(v)) if v else " – |"
            print(line)
    if a.output:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, len(tests), figsize=(3.2 * len(tests), 3.4), sharey=True)
        axes = axes if len(tests) > 1 else [axes]
        for ax, test in zip(axes, tests):
            for est in ESTIMATORS:
                case = "%s %s" % (test, est)
                if case not in rho:
                    continue
                runs = [it for it in rho[case].values() if K in it]
                ks = list(range(K + 1))
                ax.plot(ks, [sum(it[k] for it in runs) / len(runs) for k in ks], label=est)
            ax.set_yscale("log")
            ax.set_title(test)
            ax.set_xlabel("iteration k")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].set_ylabel("mean ρ_k [%]")
        axes[0].legend()
        fig.tight_layout()
        fig.savefig(a.output, dpi=110)
        print("wrote %s" % a.output, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
