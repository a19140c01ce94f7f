#!/usr/bin/env python3
"""Plot mean rho_k per case against ILC iteration k, like Fig. 3 of Axelsson et al. (2013).

    python3 tools/plot_rho.py results/paper.csv [more.csv ...] -o results/paper.png
                              [--title T] [--no-band] [--linear]

Reads eilc result CSVs (header `case,run,iteration,rho,rmse,rmse_est`). Draws one line per case,
in the order the cases first appear, with the mean of rho_k over the Monte Carlo runs on a log y
axis and integer ticks on the iteration axis. A shaded band shows the min-max range over the runs
(it is left out when a case has only one run, or with --no-band). Each line is labelled with its
case's Wu and lambda, read from the effective configuration beside the CSV (OUT.effective.yaml
for OUT.csv: the configuration that was run; without it, or with --no-params, the case name
alone). When several files are given and a case name appears in more than one of them, the lines
are labelled `file:case`.
Exit status: 0 on success, 2 for a missing or unreadable file, a wrong header or a bad row.
Uses only the standard library, numpy, matplotlib (Agg backend) and PyYAML (for the effective
file; without it the labels have no Wu and lambda).
"""

import argparse
import collections
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

HEADER = ["case", "run", "iteration", "rho", "rmse", "rmse_est"]


class InputError(Exception):
    pass


def read_csv(path):
    """Return {case: {iteration: [rho per run]}} and {case: set of runs}, cases in order."""
    try:
        with open(path, newline="") as fh:
            # comment lines (# config-hash, # incomplete: ...) are not rows; a case name that
            # begins with '#' is quoted, so its rows begin with '"'
            kept = [(n, line) for n, line in enumerate(fh, start=1) if not line.startswith("#")]
        rows = list(csv.reader(line for _, line in kept))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError("%s: cannot read: %s" % (path, exc))
    if not rows or rows[0] != HEADER:
        raise InputError("%s: header is %r, expected %r"
                         % (path, ",".join(rows[0]) if rows else "", ",".join(HEADER)))
    if len(rows) < 2:
        raise InputError("%s: no data rows" % path)
    rho = collections.OrderedDict()
    runs = {}
    for (lineno, _), row in zip(kept[1:], rows[1:]):
        if len(row) != len(HEADER):
            raise InputError("%s:%d: %d fields, expected %d" % (path, lineno, len(row), len(HEADER)))
        try:
            case, run, k, value = row[0], int(row[1]), int(row[2]), float(row[3])
        except ValueError as exc:
            raise InputError("%s:%d: %s" % (path, lineno, exc))
        rho.setdefault(case, collections.defaultdict(list))[k].append(value)
        runs.setdefault(case, set()).add(run)
    return rho, runs


def effective_path(csv_path):
    """OUT.effective.yaml for OUT.csv (eilc writes it beside the CSV)."""
    root = csv_path[:-4] if csv_path.endswith(".csv") else csv_path
    return root + ".effective.yaml"


def case_params(csv_path):
    """{case: (Wu, lambda)} from the effective configuration beside the CSV; None without it."""
    path = effective_path(csv_path)
    if not os.path.exists(path):
        return None
    try:
        import yaml
    except ImportError:
        return None
    try:
        with open(path) as fh:
            doc = yaml.safe_load(fh)
        return {str(c["name"]): (c.get("Wu"), c.get("lambda")) for c in doc.get("cases") or []
                if isinstance(c, dict) and "name" in c}
    except (OSError, UnicodeDecodeError, yaml.YAMLError, AttributeError, TypeError, KeyError):
        return None


def with_params(label, params):
    wu, lam = params
    if wu is None or lam is None:
        return label
    return r"%s ($W_u$ = %g, $\lambda$ = %g)" % (label, wu, lam)


def collect(paths, params=True, notes=None):
    """Series (label, k, mean, min, max, number of runs), in order of first appearance. params:
    Wu and lambda in the label, from each CSV's effective file (notes: a list that gets a line
    for each CSV without one)."""
    data = [(p, *read_csv(p)) for p in paths]
    seen = collections.Counter(case for _, rho, _ in data for case in rho)
    stems = collections.Counter(os.path.splitext(os.path.basename(p))[0] for p in paths)
    series = []
    for path, rho, runs in data:
        stem = os.path.splitext(os.path.basename(path))[0]
        tag = stem if stems[stem] == 1 else path
        known = case_params(path) if params else {}
        if known is None and notes is not None:
            notes.append("no readable %s beside %s: the legend names the cases without Wu and "
                         "lambda" % (effective_path(path), path))
        for case, by_k in rho.items():
            label = case if seen[case] == 1 else "%s:%s" % (tag, case)
            if known and case in known:
                label = with_params(label, known[case])
            ks = np.array(sorted(by_k))
            vals = [np.asarray(by_k[k]) for k in ks]
            series.append({
                "label": label,
                "k": ks,
                "mean": np.array([v.mean() for v in vals]),
                "min": np.array([v.min() for v in vals]),
                "max": np.array([v.max() for v in vals]),
                "runs": len(runs[case]),
            })
    return series


def plot(series, out, title=None, band=True, log=True):
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    nruns = {s["runs"] for s in series}
    common_n = nruns.pop() if len(nruns) == 1 else None
    drew_band = False
    for s in series:
        label = s["label"] if common_n is not None else "%s (%d runs)" % (s["label"], s["runs"])
        (line,) = ax.plot(s["k"], s["mean"], lw=1.6, label=label)
        if band and s["runs"] > 1:
            ax.fill_between(s["k"], s["min"], s["max"], color=line.get_color(), alpha=0.18,
                            lw=0)
            drew_band = True
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("ILC iteration k")
    ax.set_ylabel(r"$\rho_k$ [%]")
    kmax = max(int(s["k"].max()) for s in series)
    ax.set_xlim(0, max(kmax, 1))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, which="major", alpha=0.4)
    if log:
        ax.grid(True, which="minor", alpha=0.15)

    if common_n is not None:
        what = "mean over %d run%s" % (common_n, "" if common_n == 1 else "s")
    else:
        what = "mean over N runs"
    ax.set_title(title if title is not None else r"Relative error reduction $\rho_k$, " + what)
    handles, labels = ax.get_legend_handles_labels()
    if drew_band:
        handles.append(Patch(color="0.5", alpha=0.3, lw=0))
        labels.append("min–max over runs")
    ax.legend(handles, labels, title=what if title is not None else None, fontsize="small")
    fig.tight_layout()
    parent = os.path.dirname(out)
    if parent:
        os.makedirs(parent, exist_ok=True)
    fig.savefig(out, dpi=150)
    ticks = [t for t in ax.get_xticks() if 0 <= t <= max(kmax, 1)]
    plt.close(fig)
    return labels, ticks


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot mean rho_k per case against ILC iteration.")
    ap.add_argument("csv", nargs="+", help="eilc result CSV file(s)")
    ap.add_argument("-o", "--output", help="PNG to write (default: first CSV with .png)")
    ap.add_argument("--title", help="figure title")
    ap.add_argument("--no-band", action="store_true", help="do not shade the min-max band")
    ap.add_argument("--linear", action="store_true", help="linear instead of log y axis")
    ap.add_argument("--no-params", action="store_true",
                    help="label the lines by case name alone (no Wu and lambda)")
    args = ap.parse_args(argv)
    out = args.output or os.path.splitext(args.csv[0])[0] + ".png"
    notes = []
    try:
        series = collect(args.csv, params=not args.no_params, notes=notes)
    except InputError as exc:
        print("plot_rho: error: %s" % exc, file=sys.stderr)
        return 2
    for n in notes:
        print("plot_rho: note: %s" % n, file=sys.stderr)
    try:
        plot(series, out, args.title, band=not args.no_band, log=not args.linear)
    except OSError as exc:
        print("plot_rho: error: %s: %s" % (out, exc), file=sys.stderr)
        return 2
    print("plot_rho: wrote %s (%d case%s)" % (out, len(series), "" if len(series) == 1 else "s"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
