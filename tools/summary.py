#!/usr/bin/env python3
"""Print mean rho_k per case, with the standard error over the Monte Carlo runs.

    python3 tools/summary.py results/a.csv [more.csv ...] [--k 1,10,100]

For each file and case: the number of complete runs and mean rho at the chosen iterations (the
last one with its standard error), as a Markdown table. Incomplete runs (a batch stopped by a
fault) are left out and counted. Standard library only.
"""

import argparse
import collections
import csv
import math
import sys


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--k", default="1,10,100", help="iterations to show (default 1,10,100)")
    a = ap.parse_args(argv)
    ks = [int(x) for x in a.k.split(",")]
    print("| file | case | runs | " + " | ".join("mean ρ%d [%%]" % k for k in ks) + " |")
    print("|---|---|---|" + "---|" * len(ks))
    for path in a.csv:
        rho = collections.OrderedDict()
        try:
            with open(path, newline="") as fh:
                for r in csv.DictReader(row for row in fh if not row.startswith("#")):
                    rho.setdefault(r["case"], collections.defaultdict(dict))[int(r["run"])][
                        int(r["iteration"])] = float(r["rho"])
        except (OSError, KeyError, ValueError) as e:
            print("summary.py: %s: %s" % (path, e), file=sys.stderr)
            return 2
        for case, runs in rho.items():
            done = [it for it in runs.values() if all(k in it for k in ks)]
            if not done:
                print("| %s | %s | 0 | %s |" % (path, case, " | ".join("–" for _ in ks)))
                continue
            cells = []
            for i, k in enumerate(ks):
                v = [it[k] for it in done]
                mu = sum(v) / len(v)
                if i == len(ks) - 1 and len(v) > 1:
                    se = math.sqrt(sum((x - mu) ** 2 for x in v) / (len(v) - 1) / len(v))
                    cells.append("%.3f ± %.3f" % (mu, se))
                else:
                    cells.append("%.2f" % mu)
            print("| %s | %s | %d | %s |" % (path, case, len(done), " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
