#!/usr/bin/env python3
"""ctest "offline_report_yaml": the report of `eilc step` is YAML that reads back to what step
wrote, for every case name the configuration accepts, through PyYAML (a reader of its own, YAML
1.1 with its resolver: `null`, `yes`, `on` and numbers resolve to other types there).

For each name below a configuration with that one case is written (the name as a JSON string,
which YAML reads as the same string), a trial simulated, `eilc step --report` run; the report
must load with yaml.safe_load, its `case` must be the name (a str, the same characters), every
number a float or an int equal to the float of its text, finite; `nis` a mapping with a bool
`consistent`. Names the configuration refuses (exit 2) are not names a report can hold; the
list's names of printable characters must all be accepted.

usage: report_yaml.py EILC_BINARY CONFIG.yaml
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import yaml

NAMES = [
    "kf", "Test 1", "*x", "&x", "!x", "a: b", "a:b", "[x", "]x", "{x", "}x", "x]", "null", "Null",
    "NULL", "~", "yes", "Yes", "no", "on", "Off", "true", "False", "y", "N", "1", "-1", "1e3",
    "0x10", "0o7", "1_000", "12:30", "2001-12-14", ".inf", "-.inf", ".nan", "inf", "NaN", "-x",
    "- x", "? x", "?x", ": x", "a #b", "#x", "x #", "x#", "'q'", '"q"', "a,b", " lead", "trail ",
    "  ", "%tag", "@x", "`x", "|x", ">x", "<<", "=", "a\\b", "é ü 日本", "\ufeffx", "x\u00a0",
    "emoji \U0001F600", "a\tb",
]


def run(args, cwd):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True)


def numbers_of(text):
    """The scalars of `key: value` lines whose value is a number, as the report's text has them."""
    out = {}
    for line in text.splitlines():
        if ":" not in line or line.lstrip().startswith("#"):
            continue
        key, _, rest = line.partition(":")
        value = rest.split("#")[0].strip()
        try:
            out[key.strip()] = float(value)
        except ValueError:
            pass
    return out


def main():
    eilc, config = sys.argv[1], sys.argv[2]
    base = open(config, encoding="utf-8").read()
    failures = []
    accepted = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i, name in enumerate(NAMES):
            text = base.replace("- {name: kf,", "- {name: %s," % json.dumps(name, ensure_ascii=False), 1)
            assert text != base, "the configuration has no case 'kf' to rename"
            cfg = os.path.join(tmp, "c%d.yaml" % i)
            with open(cfg, "w", encoding="utf-8") as f:
                f.write(text)
            sim = run([eilc, "simulate", cfg, "--set", "sampling.N=50", "-o", "t.csv"], tmp)
            if sim.returncode == 2:
                if name.isprintable() and name.strip():
                    failures.append("%r: refused by the configuration: %s" % (name, sim.stderr))
                continue
            if sim.returncode != 0:
                failures.append("%r: simulate exit %d: %s" % (name, sim.returncode, sim.stderr))
                continue
            report = os.path.join(tmp, "r%d.yaml" % i)
            st = run([eilc, "step", cfg, "--set", "sampling.N=50", "--trial", "t.csv",
                      "--baseline", "t.csv", "-o", "u.csv", "--report", report], tmp)
            if st.returncode != 0:
                failures.append("%r: step exit %d: %s" % (name, st.returncode, st.stderr))
                continue
            accepted += 1
            raw = open(report, encoding="utf-8").read()
            try:
                doc = yaml.safe_load(raw)
            except yaml.YAMLError as e:
                failures.append("%r: not valid YAML: %s\n%s" % (name, e, raw))
                continue
            if doc.get("case") != name or not isinstance(doc.get("case"), str):
                failures.append("%r: the case reads back as %r" % (name, doc.get("case")))
            for key in ("rmse_est", "rmse_est_baseline", "rho_est", "sigma_max", "u_norm",
                        "du_norm"):
                v = doc.get(key)
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    failures.append("%r: %s reads as %r" % (name, key, v))
            nis = doc.get("nis")
            if not isinstance(nis, dict) or not isinstance(nis.get("consistent"), bool):
                failures.append("%r: nis reads as %r" % (name, nis))
            text_numbers = numbers_of(raw)
            for key, v in text_numbers.items():
                got = doc.get(key, (nis or {}).get(key))
                if got is not None and not isinstance(got, bool) and float(got) != v:
                    failures.append("%r: %s is %r in the text, %r read" % (name, key, v, got))
            if doc.get("rho_est") != 100:
                failures.append("%r: rho_est of the trial against itself: %r" % (name,
                                                                                  doc.get("rho_est")))
    for f in failures:
        print("FAIL:", f)
    print("report_yaml: %d names written and read back by PyYAML, %d failures" %
          (accepted, len(failures)))
    return 1 if failures or accepted < 40 else 0


if __name__ == "__main__":
    sys.exit(main())
