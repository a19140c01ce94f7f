"""The plotting scripts on the outputs of short eilc runs (ctest tool_plots):

- tools/plot_traces.py draws a PNG of a traces file (the joint, a MIMO LTI plant, a file of an
  eilc before the time_s column) and prints per iteration the RMS errors it drew, which equal
  the rmse and rmse_est eilc run writes for run 0 (computed apart: numpy over the traces here,
  eilc's sums in C) to 1e-12 relative; it refuses, with exit 2 and a message naming the file
  (and the line), a file that is not there, a results CSV, an empty file, a row with a field
  that is not a number, a negative variance, a cut file, an unknown case or iteration;
- tools/plot_rho.py labels each case with its Wu and lambda from the effective file beside the
  CSV (compared with the file read here by PyYAML), puts integer ticks on the iteration axis,
  says when there is no effective file, and refuses a malformed CSV.

usage: test_plots.py EILC_BINARY (tests/tools/run.sh picks the interpreter)
"""

import contextlib
import csv
import io
import os
import struct
import subprocess
import sys
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
TOOLS = os.path.join(SRC, "tools")
sys.path.insert(0, TOOLS)
import harness  # noqa: E402
import plot_rho  # noqa: E402
import plot_traces  # noqa: E402

EILC = None
TMP = None


def eilc(*args):
    subprocess.run([EILC, *args], check=True, cwd=TMP.name, stdout=subprocess.DEVNULL)


def script(name, *args):
    p = subprocess.run([sys.executable, os.path.join(TOOLS, name), *args], cwd=TMP.name,
                       capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def at(name):
    return os.path.join(TMP.name, name)


def png_size(path):
    with open(path, "rb") as fh:
        head = fh.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path
    return struct.unpack(">II", head[16:24])


def run0_rmse(path):
    """{(case, k): (rmse, rmse_est)} of run 0 from eilc's results CSV."""
    with open(path, newline="") as fh:
        rows = csv.DictReader(line for line in fh if not line.startswith("#"))
        return {(r["case"], int(r["iteration"])): (float(r["rmse"]), float(r["rmse_est"]))
                for r in rows if r["run"] == "0"}


def printed_rmse(stdout):
    out = {}
    for line in stdout.splitlines():
        if line.startswith("k = "):
            k, rest = line[4:].split(": ", 1)
            a, b = rest.split(", ")
            out[int(k)] = (float(a.split()[1]), float(b.split()[1]))
    return out


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


class PlotTraces(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        eilc("run", os.path.join(SRC, "configs/paper.yaml"), "--runs", "2", "--set",
             "sampling.N=300", "--set", "ilc.iterations=5", "--jobs", "1", "-q", "--set",
             "output.trajectories=joint.traces.csv", "-o", "joint.csv")
        eilc("run", os.path.join(SRC, "configs/mimo_coupled.yaml"), "--runs", "1", "--set",
             "sampling.N=100", "--set", "ilc.iterations=3", "-q", "--set",
             "output.trajectories=mimo.traces.csv", "-o", "mimo.csv")

    def check_rmse(self, stdout, results, case, n):
        got, want = printed_rmse(stdout), run0_rmse(at(results))
        self.assertEqual(sorted(got), list(range(n)))
        worst = max(max(rel(got[k][0], want[(case, k)][0]), rel(got[k][1], want[(case, k)][1]))
                    for k in got)
        print("%s, %s: the script's RMS errors against eilc's rmse, rmse_est: worst %.2g "
              "relative over %d iterations" % (results, case, worst, n))
        self.assertLess(worst, 1e-12)

    def test_joint(self):
        rc, out, err = script("plot_traces.py", "joint.traces.csv", "-o", "j.png", "--case",
                              "Test 2", "--iterations", "0,1,5")
        self.assertEqual(rc, 0, err)
        w, h = png_size(at("j.png"))
        self.assertGreater(w, 600)
        self.assertGreater(h, 4 * 200)  # four panels: z, e, u, the error per iteration
        self.assertIn("iterations 0,1,5 of 6", out)
        self.check_rmse(out, "joint.csv", "Test 2", 6)

    def test_default_case_and_iterations(self):
        rc, out, err = script("plot_traces.py", "joint.traces.csv")
        self.assertEqual(rc, 0, err)
        self.assertTrue(os.path.exists(at("joint.traces.png")))
        self.assertIn("case 'Test 1', the first of 5", err)
        self.assertIn("iterations 0,1,5 of 6", out)
        self.check_rmse(out, "joint.csv", "Test 1", 6)

    def test_mimo(self):
        rc, out, err = script("plot_traces.py", "mimo.traces.csv", "-o", "m.png", "--case",
                              "identity We")
        self.assertEqual(rc, 0, err)
        w, h = png_size(at("m.png"))
        self.assertGreater(h, 7 * 200)  # 2 outputs, 2 errors, 2 inputs, the error per iteration
        self.check_rmse(out, "mimo.csv", "identity We", 4)

    def test_file_without_time_s(self):
        with open(at("joint.traces.csv"), newline="") as fh, \
                open(at("old.csv"), "w", newline="") as out:
            w = csv.writer(out, lineterminator="\n")
            for row in csv.reader(fh):
                w.writerow(row[:3] + row[4:])
        rc, out, err = script("plot_traces.py", "old.csv", "-o", "old.png")
        self.assertEqual(rc, 0, err)
        self.assertIn("no time_s column", err)
        self.check_rmse(out, "joint.csv", "Test 1", 6)

    def refused(self, args, *words):
        """plot_traces's main in this process (a refusal happens before any figure)."""
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = plot_traces.main([at(args[0])] + args[1:] + ["-o", at("refused.png")])
        err = err.getvalue()
        self.assertEqual(rc, 2, "exit %d for %r: %s" % (rc, args, err))
        self.assertFalse(os.path.exists(at("refused.png")))
        for wd in words:
            self.assertIn(wd, err)

    def bad_copy(self, name, edit):
        with open(at("joint.traces.csv")) as fh:
            lines = fh.read().splitlines(True)
        with open(at(name), "w") as fh:
            fh.writelines(edit(lines))
        return name

    def test_malformed(self):
        self.refused(["nope.csv"], "nope.csv: cannot read")
        self.refused(["joint.csv"], "joint.csv: the header begins")
        self.refused([self.bad_copy("empty.csv", lambda ls: [])], "empty.csv: empty file")
        self.refused([self.bad_copy("header.csv", lambda ls: ls[:1])], "header.csv: no data rows")
        self.refused([self.bad_copy("nan.csv", lambda ls: ls[:5] + [ls[5].rsplit(",", 1)[0]
                                                                   + ",zz\n"] + ls[6:])],
                     "nan.csv:6:")
        self.refused([self.bad_copy("inf.csv", lambda ls: ls[:5] + [ls[5].rsplit(",", 1)[0]
                                                                   + ",inf\n"] + ls[6:])],
                     "inf.csv:6: a value that is not finite")
        self.refused([self.bad_copy("short.csv", lambda ls: ls[:7] + [ls[7].rsplit(",", 1)[0]
                                                                     + "\n"] + ls[8:])],
                     "short.csv:8: 8 fields, expected 9")
        self.refused([self.bad_copy("negvar.csv", lambda ls: ls[:3] + [ls[3].rsplit(",", 1)[0]
                                                                      + ",-1e-9\n"] + ls[4:])],
                     "a negative variance in var_z")
        # cut in the middle of case Test 1's last iteration
        self.refused([self.bad_copy("cut.csv", lambda ls: ls[:1 + 5 * 300 + 150])],
                     "iteration 5: 150 samples", "cut or mixed")
        self.refused(["joint.traces.csv", "--case", "Test 9"], "no case 'Test 9'", "'Test 5'")
        self.refused(["joint.traces.csv", "--iterations", "0,9"], "iterations 0..5; not 9")
        self.refused(["joint.traces.csv", "--iterations", "a,b"], "--iterations 'a,b'")


class PlotRho(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        eilc("run", os.path.join(SRC, "configs/paper.yaml"), "--runs", "2", "--set",
             "sampling.N=300", "--set", "ilc.iterations=7", "--set", "cases[1].Wu=0.025",
             "-q", "-o", "rho.csv")

    def test_legend_and_ticks(self):
        with open(at("rho.effective.yaml")) as fh:
            cases = yaml.safe_load(fh)["cases"]
        series = plot_rho.collect([at("rho.csv")])
        self.assertEqual(len(series), len(cases))
        for s, c in zip(series, cases):
            self.assertEqual(s["label"], r"%s ($W_u$ = %g, $\lambda$ = %g)"
                             % (c["name"], c["Wu"], c["lambda"]))
        self.assertIn("0.025", series[1]["label"])
        labels, ticks = plot_rho.plot(series, at("rho.png"))
        self.assertTrue(ticks and all(t == int(t) for t in ticks), ticks)
        self.assertEqual(labels[:len(cases)], [s["label"] for s in series])
        png_size(at("rho.png"))
        rc, out, err = script("plot_rho.py", "rho.csv", "-o", "cli.png")
        self.assertEqual(rc, 0, err)
        png_size(at("cli.png"))

    def test_without_effective_file(self):
        with open(at("rho.csv")) as fh, open(at("alone.csv"), "w") as out:
            out.write(fh.read())
        rc, out, err = script("plot_rho.py", "alone.csv", "-o", "alone.png")
        self.assertEqual(rc, 0, err)
        self.assertIn("no readable", err)
        self.assertEqual([s["label"] for s in plot_rho.collect([at("alone.csv")])],
                         ["Test 1", "Test 2", "Test 3", "Test 4", "Test 5"])
        self.assertEqual([s["label"] for s in plot_rho.collect([at("rho.csv")], params=False)],
                         ["Test 1", "Test 2", "Test 3", "Test 4", "Test 5"])

    def test_malformed(self):
        with open(at("bad.csv"), "w") as fh:
            fh.write("case,run,iteration,rho,rmse,rmse_est\nTest 1,0,x,100,1,1\n")
        rc, out, err = script("plot_rho.py", "bad.csv", "-o", "bad.png")
        self.assertEqual(rc, 2)
        self.assertIn("bad.csv:2:", err)
        rc, out, err = script("plot_rho.py", "joint_missing.csv")
        self.assertEqual(rc, 2)


if __name__ == "__main__":
    harness.main("eilc-test-plots-")
