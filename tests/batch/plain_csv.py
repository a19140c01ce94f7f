#!/usr/bin/env python3
"""ctest "plain_csv" (issue 22): OUT.csv is a plain CSV that pandas.read_csv and a plain CSV
reader (what R's read.csv or a spreadsheet does) take as it is: a header and one row per case,
run and iteration, nothing else; its effective file records its SHA-256 and size (checked with
hashlib, not eilc) and whether it is complete. Also for an incomplete file (a case whose runs
fail): the rows of the completed runs only, and the effective file names the missing ones.

usage: plain_csv.py EILC SOURCE_DIR
"""
import csv
import hashlib
import os
import subprocess
import sys
import tempfile

import pandas as pd

eilc, src = sys.argv[1], sys.argv[2]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
    else:
        print("ok:", what)


def effective_lines(eff):
    with open(eff, encoding="utf-8") as f:
        return [line.rstrip("\n") for line in f if line.startswith("# ")]


def check_pair(path, eff):
    data = open(path, "rb").read()
    lines = effective_lines(eff)
    check("# csv-sha256: " + hashlib.sha256(data).hexdigest() in lines,
          f"{os.path.basename(eff)} records the sha256 of {os.path.basename(path)}")
    check(f"# csv-bytes: {len(data)}" in lines,
          f"{os.path.basename(eff)} records the size of {os.path.basename(path)}")
    return lines


def plain_rows(path):
    """What a plain CSV reader sees (R's read.csv, a spreadsheet): every row, no comments."""
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


COLUMNS = ["case", "run", "iteration", "rho", "rmse", "rmse_est"]
names = ["kf", 'kf, "identity"']
with tempfile.TemporaryDirectory() as d:
    # a complete file: 2 cases x 3 runs x 3 iterations (K = 2)
    out = os.path.join(d, "out.csv")
    subprocess.run([eilc, "run", os.path.join(src, "configs/mass_spring_damper.yaml"),
                    "--runs", "3", "--set", "ilc.iterations=2", "--set", "sampling.N=100",
                    "--set", "cases=[{name: kf, Wu: 0.01, lambda: 0.1}, "
                             "{name: 'kf, \"identity\"', weighting: identity}]",
                    "-q", "-o", out], check=True)
    df = pd.read_csv(out)
    check(list(df.columns) == COLUMNS, f"pandas.read_csv: the columns {list(df.columns)}")
    check(df.shape == (2 * 3 * 3, 6), f"pandas.read_csv: {df.shape[0]} rows, expected 18")
    check(not df.isna().any().any(), "pandas.read_csv: no missing value (no bogus row)")
    check(sorted(df["case"].unique()) == sorted(names),
          f"pandas.read_csv: the cases {sorted(df['case'].unique())}")
    check(str(df["run"].dtype) == "int64" and str(df["iteration"].dtype) == "int64",
          "pandas.read_csv: run and iteration are integers")
    check(all(str(df[c].dtype) == "float64" for c in ("rho", "rmse", "rmse_est")),
          "pandas.read_csv: rho, rmse, rmse_est are numbers")
    check(sorted(df["run"].unique()) == [0, 1, 2] and sorted(df["iteration"].unique()) == [0, 1, 2],
          "pandas.read_csv: runs 0..2, iterations 0..2")
    check((df[df["iteration"] == 0]["rho"] == 100.0).all(), "rho = 100 at iteration 0")
    rows = plain_rows(out)
    check(rows[0] == COLUMNS and len(rows) == 1 + 18 and all(len(r) == 6 for r in rows),
          "a plain CSV reader: the header and 18 rows of 6 fields")
    check(not any(r[0].startswith("#") for r in rows), "no line is a comment")
    lines = check_pair(out, os.path.join(d, "out.effective.yaml"))
    check("# complete: 6 runs" in lines, "the effective file says: complete, 6 runs")

    # an incomplete file: the aggressive case fails at its first run (explicit Euler unstable),
    # which stops the batch after gentle run 0 (one job: the runs in order)
    bad = os.path.join(d, "bad.csv")
    r = subprocess.run([eilc, "run", os.path.join(src, "tests/reference/joint_deterministic.yaml"),
                        "--set", "plant.k3=4e5", "--set", "sampling.N=300",
                        "--set", "ilc.iterations=3", "--runs", "2", "--jobs", "1", "-q",
                        "--set", "cases=[{name: gentle, Wu: 1, lambda: 100}, "
                                 "{name: aggressive, Wu: 0.001, lambda: 0.001}]",
                        "-o", bad], capture_output=True, text=True)
    check(r.returncode == 1, f"the failing run exits 1 (got {r.returncode})")
    df = pd.read_csv(bad)
    check(list(df.columns) == COLUMNS, "pandas.read_csv of the incomplete file: the columns")
    check(set(df["case"]) == {"gentle"} and list(df["run"].unique()) == [0] and len(df) == 4,
          f"pandas.read_csv of the incomplete file: the 4 rows of gentle run 0 ({len(df)} rows)")
    check(not df.isna().any().any(), "pandas.read_csv of the incomplete file: no missing value")
    rows = plain_rows(bad)
    check(len(rows) == 1 + 4 and all(len(x) == 6 for x in rows),
          "a plain CSV reader of the incomplete file: the header and 4 rows of 6 fields")
    lines = check_pair(bad, os.path.join(d, "bad.effective.yaml"))
    check("# incomplete: 3 of 4 runs missing: case gentle run 1; case aggressive runs 0-1;" in lines,
          "the effective file names the missing runs")

if failures:
    print(f"plain_csv: {len(failures)} failed")
    sys.exit(1)
print("plain_csv: all passed")
