#!/usr/bin/env python3
"""Paired differences of rho_k between two runs on the same seeds, with standard errors.

    python3 tools/compare.py A.csv B.csv [--k 1,10,last] [--pair CASE_A=CASE_B ...] [--csv]

Two eilc runs on the same montecarlo.seed draw the same noise in run m (docs/definition.md,
randomness), so their rho_k differ in run m only by what the configurations change. The
difference is measured per run, d_m = rho_k^B(m) - rho_k^A(m), and reported as its mean over
the runs both files hold complete with the standard error of that mean,
se = sd(d) / sqrt(n) (sd with n - 1): the method of the estimator study
(tools/estimators_study.py), for any two files. The noise common to both cancels in d_m, so se
is far smaller than the unpaired standard error sqrt(var_A/n + var_B/n), also printed.

Cases are paired by name (every case the two files share), or as --pair A_CASE=B_CASE gives
(repeatable; A and B may be one file, two of its cases then). The seeds are checked when both
effective files are beside the CSVs (OUT.effective.yaml): different seeds are refused, since
their differences are not paired. Printed as a Markdown table, or with --csv as CSV with every
number in %.17g (columns case_a,case_b,k,runs,mean_a,mean_b,diff,se,se_unpaired).
Exit status: 0, or 2 for an unreadable file, no case to pair, a case missing, different seeds, or
an iteration beyond a file's last. Standard library only (the reader of tools/summary.py).
"""

import argparse
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from summary import InputError, iterations, last_iteration, mean_se, parse_k, read_results  # noqa: E402,E501


def stated_seed(csv_path):
    """montecarlo.seed of the effective file beside the CSV, or None without one."""
    root = csv_path[:-4] if csv_path.endswith(".csv") else csv_path
    try:
        with open(root + ".effective.yaml") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError):
        return None
    m = re.search(r"^montecarlo:\n(?:  .*\n)*?  seed: (\S+)$", text, re.M)
    return m.group(1) if m else None


def pairs_of(a, b, pair_args, path_a, path_b):
    if pair_args:
        out = []
        for p in pair_args:
            if "=" not in p:
                raise InputError("--pair %r: expected CASE_A=CASE_B" % p)
            ca, cb = p.split("=", 1)
            for case, rho, path in ((ca, a, path_a), (cb, b, path_b)):
                if case not in rho:
                    raise InputError("%s: no case %r; the cases: %s"
                                     % (path, case, ", ".join(repr(c) for c in rho)))
            out.append((ca, cb))
        return out
    out = [(c, c) for c in a if c in b]
    if not out:
        raise InputError("%s and %s have no case of the same name; pair them with --pair "
                         "A_CASE=B_CASE" % (path_a, path_b))
    return out


def compare(ra, rb, k):
    """(runs, mean_a, mean_b, mean d, se of d, unpaired se) over the runs complete in both."""
    runs = sorted(m for m in ra if m in rb and k in ra[m] and k in rb[m])
    if not runs:
        return None
    va = [ra[m][k] for m in runs]
    vb = [rb[m][k] for m in runs]
    mu_d, se_d = mean_se([y - x for x, y in zip(va, vb)])
    mu_a, se_a = mean_se(va)
    mu_b, se_b = mean_se(vb)
    return len(runs), mu_a, mu_b, mu_d, se_d, math.sqrt(se_a ** 2 + se_b ** 2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", metavar="A.csv")
    ap.add_argument("b", metavar="B.csv")
    ap.add_argument("--k", help="iterations, numbers or 'last' (default 1,10,last)")
    ap.add_argument("--pair", action="append", default=[], metavar="CASE_A=CASE_B",
                    help="compare case CASE_A of A with CASE_B of B (repeatable)")
    ap.add_argument("--csv", action="store_true", help="CSV with %%.17g numbers")
    o = ap.parse_args(argv)
    try:
        tokens = parse_k(o.k if o.k is not None else "1,10,last")
        a, b = read_results(o.a), read_results(o.b)
        sa, sb = stated_seed(o.a), stated_seed(o.b)
        if sa is not None and sb is not None and sa != sb:
            raise InputError("%s has montecarlo.seed %s and %s has %s: run m does not have the "
                             "same noise in both, so the differences are not paired; run both "
                             "with the same --seed" % (o.a, sa, o.b, sb))
        K = min(last_iteration(a), last_iteration(b))
        ks = iterations(tokens, K, o.a if last_iteration(a) == K else o.b, o.k is not None)
        pairs = pairs_of(a, b, o.pair, o.a, o.b)
    except InputError as e:
        print("compare.py: %s" % e, file=sys.stderr)
        return 2
    if sa is None or sb is None:
        print("compare.py: note: no effective file beside %s: its seed is not checked"
              % (o.a if sa is None else o.b), file=sys.stderr)
    ks = [k for k in dict.fromkeys(ks) if k is not None]
    if o.csv:
        print("case_a,case_b,k,runs,mean_a,mean_b,diff,se,se_unpaired")
    else:
        print("| case A | case B | k | runs | mean ρ A [%] | mean ρ B [%] | B − A (paired) | "
              "t | unpaired se |")
        print("|---|---|---|---|---|---|---|---|---|")
    for ca, cb in pairs:
        n_a, n_b = len(a[ca]), len(b[cb])
        for k in ks:
            r = compare(a[ca], b[cb], k)
            if r is None:
                print("compare.py: %s / %s: no run complete at k = %d in both" % (ca, cb, k),
                      file=sys.stderr)
                continue
            n, mu_a, mu_b, d, se, se_u = r
            if k == ks[-1] and n < max(n_a, n_b):
                print("compare.py: %s / %s: %d runs in both (of %d and %d)" % (ca, cb, n, n_a, n_b),
                      file=sys.stderr)
            if o.csv:
                name = [x if not re.search(r'[",\n]', x) else '"%s"' % x.replace('"', '""')
                        for x in (ca, cb)]
                print("%s,%s,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g"
                      % (name[0], name[1], k, n, mu_a, mu_b, d, se, se_u))
            else:
                t = d / se if se > 0 else float("nan")
                print("| %s | %s | %d | %d | %.3f | %.3f | %+.4f ± %.4f | %.1f | %.4f |"
                      % (ca, cb, k, n, mu_a, mu_b, d, se, t, se_u))
    return 0


if __name__ == "__main__":
    sys.exit(main())
