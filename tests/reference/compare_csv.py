#!/usr/bin/env python3
"""Compare two eilc result CSVs row by row.

    compare_csv.py A.csv B.csv [--rtol 1e-8] [--atol 0]

Both files must have the header `case,run,iteration,rho,rmse,rmse_est` and the same
(case, run, iteration) keys in the same order. Each number must satisfy
|a - b| <= max(rtol * max(|a|, |b|), atol). Prints the worst row and the maximum deviations.
Exit status: 0 within tolerance, 1 outside it (or keys differ), 2 malformed or unreadable file.
Standard library only.
"""

import argparse
import csv
import math
import sys

HEADER = ["case", "run", "iteration", "rho", "rmse", "rmse_est"]
VALUES = HEADER[3:]


class Malformed(Exception):
    pass


def read(path):
    try:
        with open(path, newline="") as fh:
            # comment lines (`# config-hash:`, `# incomplete:`) are not rows
            rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise Malformed("%s: cannot read: %s" % (path, exc))
    if not rows or rows[0] != HEADER:
        raise Malformed("%s: header is %r, expected %r"
                        % (path, ",".join(rows[0]) if rows else "", ",".join(HEADER)))
    out = []
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != len(HEADER):
            raise Malformed("%s:%d: %d fields, expected %d" % (path, lineno, len(row), len(HEADER)))
        try:
            key = (row[0], int(row[1]), int(row[2]))
            vals = [float(v) for v in row[3:]]
        except ValueError as exc:
            raise Malformed("%s:%d: %s" % (path, lineno, exc))
        out.append((lineno, key, vals))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description="Compare two eilc CSVs row by row.")
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rtol", type=float, default=1e-8, help="relative tolerance (1e-8)")
    ap.add_argument("--atol", type=float, default=0.0, help="absolute floor (0)")
    args = ap.parse_args(argv)

    try:
        a, b = read(args.a), read(args.b)
    except Malformed as exc:
        print("compare_csv: error: %s" % exc, file=sys.stderr)
        return 2

    if len(a) != len(b):
        print("compare_csv: %s has %d rows, %s has %d" % (args.a, len(a), args.b, len(b)))
        return 1
    if not a:
        print("compare_csv: no data rows")
        return 1

    worst = None             # (excess ratio, rel dev, abs dev, line, key, column, va, vb)
    max_rel = max_abs = 0.0
    failures = 0
    for (la, ka, va), (lb, kb, vb) in zip(a, b):
        if ka != kb:
            print("compare_csv: line %d: key %r in %s but %r in %s" % (la, ka, args.a, kb, args.b))
            return 1
        row_fail = False
        for col, x, y in zip(VALUES, va, vb):
            if math.isnan(x) or math.isnan(y):
                ok = math.isnan(x) and math.isnan(y)
                absdev = reldev = 0.0 if ok else math.inf
            else:
                absdev = abs(x - y)
                scale = max(abs(x), abs(y))
                reldev = absdev / scale if scale > 0 else 0.0
            allowed = max(args.rtol * max(abs(x), abs(y)), args.atol)
            excess = absdev / allowed if allowed > 0 else (0.0 if absdev == 0 else math.inf)
            if excess > 1.0:
                row_fail = True
            max_rel, max_abs = max(max_rel, reldev), max(max_abs, absdev)
            if worst is None or excess > worst[0]:
                worst = (excess, reldev, absdev, la, ka, col, x, y)
        failures += row_fail

    excess, reldev, absdev, line, key, col, x, y = worst
    print("compared %d rows: max relative deviation %.3g, max absolute deviation %.3g"
          % (len(a), max_rel, max_abs))
    print("worst: line %d case=%s run=%d iteration=%d %s: %.17g vs %.17g (rel %.3g, abs %.3g)"
          % (line, key[0], key[1], key[2], col, x, y, reldev, absdev))
    if failures:
        print("FAIL: %d rows outside rtol=%g atol=%g" % (failures, args.rtol, args.atol))
        return 1
    print("OK within rtol=%g atol=%g" % (args.rtol, args.atol))
    return 0


if __name__ == "__main__":
    sys.exit(main())
