"""tools/summary.py and tools/compare.py against hand computations (ctest tool_tables):

- compare.py on two small files written here: the paired difference of rho_k per run, its mean
  and its standard error sd/sqrt(n), and the unpaired standard error, against the numbers worked
  out by hand below (to 1e-12); a file against itself (0 and 0); --pair within one file; the
  runs held by one file only left out; different seeds refused; a case missing, an iteration
  beyond the last and a malformed file refused (exit 2);
- compare.py on two real runs on the same seeds (paper.yaml with Wu of case 'Test 1' raised):
  the paired se is smaller than the unpaired one, and the mean difference is the difference of
  the means;
- summary.py: the means and the standard error by hand; on a run of 5 iterations the default
  shows K = 5 and says there is no rho_10 instead of "runs 0"; --k 100 on it is refused with the
  last iteration named.

usage: test_tables.py EILC_BINARY (tests/tools/run.sh picks the interpreter)
"""

import csv
import io
import math
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
TOOLS = os.path.join(SRC, "tools")
import harness  # noqa: E402

EILC = None
TMP = None

HEADER = "case,run,iteration,rho,rmse,rmse_est\n"


def at(name):
    return os.path.join(TMP.name, name)


def write_results(name, rows, seed=None):
    """rows: (case, run, k, rho); rmse columns are not read by the scripts."""
    with open(at(name), "w") as fh:
        fh.write(HEADER)
        for case, m, k, rho in rows:
            fh.write("%s,%d,%d,%r,0,0\n" % (case, m, k, rho))
        fh.write("# config-hash: 0000000000000000\n")
    if seed is not None:
        with open(at(name[:-4] + ".effective.yaml"), "w") as fh:
            fh.write("# config-hash: 0000000000000000\nmontecarlo:\n  runs: 4\n  seed: %d\n"
                     % seed)
    return at(name)


def tool(name, *args):
    p = subprocess.run([sys.executable, os.path.join(TOOLS, name), *args], cwd=TMP.name,
                       capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def compare_csv(*args):
    rc, out, err = tool("compare.py", *args, "--csv")
    assert rc == 0, (rc, out, err)
    return list(csv.DictReader(io.StringIO(out))), err


# Two cases x 4 runs x iterations 0..2. rho_2 of case 'x': A = 10, 12, 11, 13 and
# B = 11, 14, 14, 19, so d = 1, 2, 3, 6: mean 3, sum of squares about it 4 + 1 + 0 + 9 = 14,
# sd^2 = 14 / 3, se = sqrt(14 / 3 / 4) = sqrt(7 / 6). Unpaired (means 11.5 and 14.5): var A =
# (1.5^2 + 0.5^2 + 0.5^2 + 1.5^2) / 3 = 5 / 3, var B = (3.5^2 + 0.5^2 + 0.5^2 + 4.5^2) / 3 = 11,
# se_u = sqrt(5/3 / 4 + 11 / 4) = sqrt(38 / 12). Case 'y': B = A + 0.5 in every run: d = 0.5,
# se = 0. rho_1: A = 50 in every run, B = 40, 50, 60, 70: d = -10, 0, 10, 20: mean 5,
# sd^2 = (225 + 25 + 25 + 225) / 3 = 500 / 3, se = sqrt(500 / 12).
RHO2_A = [10.0, 12.0, 11.0, 13.0]
RHO2_B = [11.0, 14.0, 14.0, 19.0]
RHO1_B = [40.0, 50.0, 60.0, 70.0]


def rows_a():
    out = []
    for case, shift in (("x", 0.0), ("y", 100.0)):
        for m in range(4):
            out += [(case, m, 0, 100.0), (case, m, 1, 50.0), (case, m, 2, RHO2_A[m] + shift)]
    return out


def rows_b():
    out = []
    for m in range(4):
        out += [("x", m, 0, 100.0), ("x", m, 1, RHO1_B[m]), ("x", m, 2, RHO2_B[m])]
        out += [("y", m, 0, 100.0), ("y", m, 1, 50.0), ("y", m, 2, RHO2_A[m] + 100.5)]
    return out


class Compare(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.a = write_results("a.csv", rows_a(), seed=7)
        cls.b = write_results("b.csv", rows_b(), seed=7)

    def close(self, got, want):
        self.assertLessEqual(abs(float(got) - want), 1e-12 * max(1.0, abs(want)),
                             "%s, expected %.17g" % (got, want))

    def test_hand_computation(self):
        rows, err = compare_csv(self.a, self.b, "--k", "1,2")
        self.assertEqual([(r["case_a"], r["k"]) for r in rows],
                         [("x", "1"), ("x", "2"), ("y", "1"), ("y", "2")])
        x1, x2, y1, y2 = rows
        self.assertEqual(x2["runs"], "4")
        self.close(x2["mean_a"], 11.5)
        self.close(x2["mean_b"], 14.5)
        self.close(x2["diff"], 3.0)
        self.close(x2["se"], math.sqrt(7.0 / 6.0))
        self.close(x2["se_unpaired"], math.sqrt(38.0 / 12.0))
        self.close(x1["diff"], 5.0)
        self.close(x1["se"], math.sqrt(500.0 / 12.0))
        self.close(y2["diff"], 0.5)
        self.close(y2["se"], 0.0)
        self.close(y1["diff"], 0.0)
        # the Markdown table: the same numbers, rounded
        rc, out, err = tool("compare.py", self.a, self.b, "--k", "2")
        self.assertEqual(rc, 0, err)
        self.assertIn("| x | x | 2 | 4 | 11.500 | 14.500 | +3.0000 ± 1.0801 | 2.8 | 1.7795 |", out)

    def test_itself_and_pairs(self):
        rows, _ = compare_csv(self.a, self.a)
        self.assertTrue(rows)
        for r in rows:
            self.close(r["diff"], 0.0)
            self.close(r["se"], 0.0)
        # the default iterations: 1 and the last (10 is beyond it)
        self.assertEqual(sorted({r["k"] for r in rows}), ["1", "2"])
        # two cases of one file: y - x at k = 2 is 100 in every run
        rows, _ = compare_csv(self.a, self.a, "--pair", "x=y", "--k", "2")
        self.assertEqual(len(rows), 1)
        self.close(rows[0]["diff"], 100.0)
        self.close(rows[0]["se"], 0.0)

    def test_runs_of_one_file_left_out(self):
        c = write_results("c.csv", [r for r in rows_b() if r[1] != 3], seed=7)
        rows, err = compare_csv(self.a, c, "--k", "2", "--pair", "x=x")
        self.assertEqual(rows[0]["runs"], "3")
        self.close(rows[0]["diff"], 2.0)  # d = 1, 2, 3
        self.close(rows[0]["se"], math.sqrt(1.0 / 3.0))  # sd^2 = 1
        self.assertIn("3 runs in both (of 4 and 3)", err)

    def refused(self, *args):
        rc, out, err = tool("compare.py", *args)
        self.assertEqual(rc, 2, (out, err))
        return err

    def test_refusals(self):
        other = write_results("seed8.csv", rows_b(), seed=8)
        self.assertIn("montecarlo.seed 7 and", self.refused(self.a, other))
        self.assertIn("no case 'z'", self.refused(self.a, self.b, "--pair", "x=z"))
        self.assertIn("the last iteration is k = 2, not 5", self.refused(self.a, self.b, "--k", "5"))
        with open(at("bad.csv"), "w") as fh:
            fh.write(HEADER + "x,0,one,100,0,0\n")
        self.assertIn("bad.csv:2:", self.refused(self.a, at("bad.csv")))
        self.assertIn("cannot read", self.refused(self.a, at("missing.csv")))
        renamed = write_results("renamed.csv", [("w" + r[0], *r[1:]) for r in rows_b()])
        self.assertIn("no case of the same name", self.refused(self.a, renamed))


class RealRuns(unittest.TestCase):
    def test_paired_beats_unpaired(self):
        paper = os.path.join(SRC, "configs/paper.yaml")
        base = ["run", paper, "--runs", "6", "--seed", "3", "--set", "sampling.N=300", "--set",
                "ilc.iterations=4", "--set", "cases=[{name: T, Wu: 0.1, lambda: 1}]", "-q"]
        subprocess.run([EILC, *base, "-o", at("wu1.csv")], check=True)
        subprocess.run([EILC, *base, "--set", "cases[0].Wu=0.2", "-o", at("wu2.csv")], check=True)
        rows, err = compare_csv(at("wu1.csv"), at("wu2.csv"), "--k", "4")
        r = rows[0]
        self.assertEqual(r["runs"], "6")
        self.close_rel(float(r["diff"]), float(r["mean_b"]) - float(r["mean_a"]))
        print("real runs, k = 4: B - A = %s +- %s (paired), unpaired se %s"
              % (r["diff"], r["se"], r["se_unpaired"]))
        self.assertLess(float(r["se"]), float(r["se_unpaired"]))

    def close_rel(self, a, b):
        self.assertLessEqual(abs(a - b), 1e-12 * max(1.0, abs(b)))


class Summary(unittest.TestCase):
    def test_hand_computation(self):
        a = write_results("s.csv", rows_a())
        rc, out, err = tool("summary.py", a, "--k", "1,2")
        self.assertEqual(rc, 0, err)
        # x: rho_2 = 10, 12, 11, 13: mean 11.5, se = sqrt(5/3 / 4) = 0.6455
        self.assertIn("| %s | x | 4 | 2 | 50.00 | 11.500 ± 0.645 |" % a, out)
        self.assertIn("| %s | y | 4 | 2 | 50.00 | 111.500 ± 0.645 |" % a, out)

    def test_last_iteration_is_not_100(self):
        subprocess.run([EILC, "run", os.path.join(SRC, "configs/paper.yaml"), "--runs", "2",
                        "--set", "sampling.N=300", "--set", "ilc.iterations=5", "-q", "-o",
                        at("k5.csv")], check=True)
        rc, out, err = tool("summary.py", at("k5.csv"))
        self.assertEqual(rc, 0, err)
        self.assertIn("mean ρ1 [%] | mean ρ10 [%] | mean ρ_K [%] |", out)
        self.assertIn("| Test 1 | 2 | 5 | ", out)
        self.assertNotIn("| 0 |", out)
        self.assertIn("the last iteration is k = 5: no rho at k = 10", err)
        rc, out, err = tool("summary.py", at("k5.csv"), "--k", "1,10,100")
        self.assertEqual(rc, 2)
        self.assertIn("the last iteration is k = 5, not 10, 100", err)


if __name__ == "__main__":
    harness.main("eilc-test-tables-")
