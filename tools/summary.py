#!/usr/bin/env python3
"""Print mean rho_k per case, with the standard error over the Monte Carlo runs.

    python3 tools/summary.py results/a.csv [more.csv ...] [--k 1,10,last]

For each file and case: the runs complete at the iterations shown, the file's last iteration K,
and mean rho at the chosen iterations (the last one with its standard error over the runs), as
a Markdown table. `last` is each file's last iteration K (ilc.iterations of its run); the
default 1,10,last leaves out what a file does not reach (rho_10 of a run of 5 iterations shows
as "–", said on stderr). An iteration asked for by number that a file does not reach is an
error that names the file's last iteration (exit 2). Runs that miss one of the iterations shown
(a batch stopped by a fault) are left out and counted on stderr. Standard library only.

Also the reader of tools/compare.py (read_results).
"""

import argparse
import collections
import csv
import math
import sys

COLUMNS = ("case", "run", "iteration", "rho")


class InputError(Exception):
    pass


def read_results(path):
    """{case: {run: {k: rho}}}, cases in the order of the file (comment lines skipped)."""
    rho = collections.OrderedDict()
    try:
        with open(path, newline="") as fh:
            kept = [(n, line) for n, line in enumerate(fh, start=1) if not line.startswith("#")]
        reader = csv.DictReader(line for _, line in kept)
        if reader.fieldnames is None or any(c not in reader.fieldnames for c in COLUMNS):
            raise InputError("%s: the header is %r, expected eilc's "
                             "'case,run,iteration,rho,rmse,rmse_est'"
                             % (path, ",".join(reader.fieldnames or [])))
        for (lineno, _), r in zip(kept[1:], reader):
            try:
                rho.setdefault(r["case"], collections.defaultdict(dict))[int(r["run"])][
                    int(r["iteration"])] = float(r["rho"])
            except (TypeError, ValueError) as e:
                raise InputError("%s:%d: %s" % (path, lineno, e))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError("%s: cannot read: %s" % (path, e))
    if not rho:
        raise InputError("%s: no rows" % path)
    return rho


def last_iteration(rho):
    return max(k for runs in rho.values() for it in runs.values() for k in it)


def mean_se(v):
    mu = sum(v) / len(v)
    if len(v) < 2:
        return mu, float("nan")
    return mu, math.sqrt(sum((x - mu) ** 2 for x in v) / (len(v) - 1) / len(v))


def parse_k(text):
    try:
        return [t if t == "last" else int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise InputError("--k %r: expected iterations (integers or 'last') separated by commas"
                         % text)


def iterations(tokens, K, path, explicit):
    """The iterations of the tokens for a file whose last iteration is K (None: not reached)."""
    beyond = [t for t in tokens if t != "last" and t > K]
    if beyond and explicit:
        raise InputError("%s: the last iteration is k = %d, not %s: its run had ilc.iterations "
                         "= %d; give --k with iterations up to %d, or 'last'"
                         % (path, K, ", ".join(str(t) for t in beyond), K, K))
    return [K if t == "last" else (t if t <= K else None) for t in tokens]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--k", help="iterations to show, numbers or 'last' (default 1,10,last)")
    a = ap.parse_args(argv)
    try:
        tokens = parse_k(a.k if a.k is not None else "1,10,last")
        files = [(path, read_results(path)) for path in a.csv]
        tables = []
        for path, rho in files:
            K = last_iteration(rho)
            tables.append((path, rho, K, iterations(tokens, K, path, a.k is not None)))
    except InputError as e:
        print("summary.py: %s" % e, file=sys.stderr)
        return 2
    heads = ["mean ρ%s [%%]" % ("_K" if t == "last" else t) for t in tokens]
    print("| file | case | runs | K | " + " | ".join(heads) + " |")
    print("|---|---|---|---|" + "---|" * len(tokens))
    for path, rho, K, ks in tables:
        if None in ks:
            print("summary.py: %s: the last iteration is k = %d: no rho at k = %s"
                  % (path, K, ", ".join(str(t) for t, k in zip(tokens, ks) if k is None)),
                  file=sys.stderr)
        shown = [k for k in ks if k is not None]
        for case, runs in rho.items():
            done = [it for it in runs.values() if all(k in it for k in shown)]
            if len(done) < len(runs):
                print("summary.py: %s: case %s: %d of %d runs miss an iteration shown (left out)"
                      % (path, case, len(runs) - len(done), len(runs)), file=sys.stderr)
            cells = []
            last = max(i for i, k in enumerate(ks) if k is not None)
            for i, k in enumerate(ks):
                if k is None or not done:
                    cells.append("–")
                    continue
                mu, se = mean_se([it[k] for it in done])
                cells.append("%.3f ± %.3f" % (mu, se) if i == last and len(done) > 1
                             else "%.2f" % mu)
            print("| %s | %s | %d | %d | %s |" % (path, case, len(done), K, " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
