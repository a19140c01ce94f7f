#!/usr/bin/env python3
"""Plot what the ILC learns: the traces of run 0 (eilc run with output.trajectories).

    /usr/bin/python3 tools/plot_traces.py TRACES.csv -o FIG.png [--case C] [--iterations 0,1,5]
                                          [--title T]

Reads a traces file (header `case,iteration,t,time_s,` then the plant's columns: nz references r,
nu inputs u, nz true outputs z, nz estimates z_hat, nz variances var, and for a particle filter
`ess_mean,resamplings`; a file of an eilc before issue 22 has no `time_s`, and is drawn against
the sample index). For one case (--case; default the first) it draws, one panel each, against
the time in seconds:
  - per output i: the reference r_i, and for each chosen iteration k the true z_i and the
    estimate z_hat_i with its band z_hat_i +- 2 sigma, sigma = sqrt(var_i) (the estimator's
    variance: the weight of covariance weighting is its inverse);
  - per output i: the true error e_i = r_i - z_i of the chosen iterations;
  - per input j: the ILC input u_j of every iteration, a colour ramp from k = 0 to the last;
  - the error per iteration: the RMS over t = 1..N-1 of the true error ||r - z|| and of the
    error the ILC sees ||r - z_hat|| against k (log axis, integer ticks), the numbers eilc run
    writes as rmse and rmse_est for run 0.
--iterations picks the iterations of the first two kinds of panel (default 0, 1 and the last).
It prints, per iteration, the two RMS errors it drew.
Exit status: 0 on success, 2 for a missing or unreadable file, a wrong header, a bad row, a case
or iteration the file does not hold, or an iteration with missing samples.
Uses only the standard library, numpy and matplotlib (Agg backend); tools/python.sh finds a
Python that has them.
"""

import argparse
import collections
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

PF_COLUMNS = ["ess_mean", "resamplings"]


class InputError(Exception):
    pass


def split_columns(path, header):
    """The signal columns after case,iteration,t[,time_s]: {r, u, z, z_hat, var: [names]}."""
    if header[:3] != ["case", "iteration", "t"]:
        raise InputError("%s: the header begins %r, expected 'case,iteration,t,time_s,...' "
                         "(an eilc traces file, output.trajectories)" % (path, ",".join(header[:4])))
    has_time = len(header) > 3 and header[3] == "time_s"
    cols = header[4:] if has_time else header[3:]
    if cols[-2:] == PF_COLUMNS:
        cols = cols[:-2]
    nz = sum(1 for c in cols if c.startswith("z_hat"))
    nu = len(cols) - 4 * nz
    groups = collections.OrderedDict()
    start = 0
    for name, n, prefix in (("r", nz, "r"), ("u", nu, "u"), ("z", nz, "z"),
                            ("z_hat", nz, "z_hat"), ("var", nz, "var")):
        groups[name] = cols[start:start + n]
        start += n
    ok = nz >= 1 and nu >= 1 and all(
        c.startswith(p) and (p != "z" or not c.startswith("z_hat"))
        for name, p in (("r", "r"), ("u", "u"), ("z", "z"), ("z_hat", "z_hat"), ("var", "var"))
        for c in groups[name])
    if not ok:
        raise InputError("%s: the columns %r are not nz references, nu inputs, nz outputs, nz "
                         "estimates z_hat and nz variances var" % (path, ",".join(cols)))
    return has_time, groups


def read_traces(path, case=None):
    """The case's traces: (case, cases in the file, has_time, groups, {k: {column: array}})."""
    try:
        with open(path, newline="") as fh:
            reader = csv.reader(line for line in fh if not line.startswith("#"))
            try:
                header = next(reader)
            except StopIteration:
                raise InputError("%s: empty file" % path)
            has_time, groups = split_columns(path, header)
            names = ["t"] + (["time_s"] if has_time else []) + [c for g in groups.values() for c in g]
            cases = []
            rows = collections.OrderedDict()  # k -> list of rows
            for lineno, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    raise InputError("%s:%d: %d fields, expected %d"
                                     % (path, lineno, len(row), len(header)))
                if not cases or cases[-1] != row[0]:
                    if row[0] in cases:
                        raise InputError("%s:%d: the rows of case %r are not together"
                                         % (path, lineno, row[0]))
                    cases.append(row[0])
                if row[0] != (case if case is not None else cases[0]):
                    continue
                try:  # t, [time_s], the signals: the header's order (the pf's columns after)
                    k = int(row[1])
                    vals = [int(row[2])] + [float(x) for x in row[3:2 + len(names)]]
                except ValueError as exc:
                    raise InputError("%s:%d: %s" % (path, lineno, exc))
                if not all(math.isfinite(v) for v in vals):
                    raise InputError("%s:%d: a value that is not finite" % (path, lineno))
                rows.setdefault(k, []).append(vals)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError("%s: cannot read: %s" % (path, exc))
    if not cases:
        raise InputError("%s: no data rows" % path)
    chosen = case if case is not None else cases[0]
    if chosen not in cases:
        raise InputError("%s: no case %r; the cases: %s"
                         % (path, chosen, ", ".join(repr(c) for c in cases)))
    trials = collections.OrderedDict()
    n = None
    for k, rs in rows.items():
        a = np.array(rs, dtype=float)
        if n is None:
            n = len(a)
        if len(a) != n or not np.array_equal(a[:, 0], np.arange(n)):
            raise InputError("%s: case %r, iteration %d: %d samples, t not 0..%d (iteration 0 has "
                             "%d): the file is cut or mixed" % (path, chosen, k, len(a), n - 1, n))
        trials[k] = {c: a[:, i] for i, c in enumerate(names)}
    for k, tr in trials.items():
        for c in groups["var"]:
            if np.any(tr[c] < 0):
                raise InputError("%s: case %r, iteration %d: a negative variance in %s"
                                 % (path, chosen, k, c))
    return chosen, cases, has_time, groups, trials


def rms_errors(groups, tr):
    """RMS over t = 1..N-1 of ||r - z|| and ||r - z_hat|| (eilc's rmse and rmse_est)."""
    e = sum((tr[r][1:] - tr[z][1:]) ** 2 for r, z in zip(groups["r"], groups["z"]))
    ee = sum((tr[r][1:] - tr[z][1:]) ** 2 for r, z in zip(groups["r"], groups["z_hat"]))
    return math.sqrt(float(np.mean(e))), math.sqrt(float(np.mean(ee)))


def parse_iterations(text, available, path, case):
    ks = sorted(available)
    if text is None:
        return sorted({ks[0], ks[min(1, len(ks) - 1)], ks[-1]})
    try:
        want = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError("--iterations %r: expected integers separated by commas, e.g. 0,1,5"
                         % text)
    missing = [k for k in want if k not in available]
    if missing or not want:
        raise InputError("%s: case %r has iterations %d..%d; not %s"
                         % (path, case, ks[0], ks[-1], ",".join(str(k) for k in missing) or "none"))
    return sorted(set(want))


def plot(path, out, case, has_time, groups, trials, ks, title):
    nz, nu = len(groups["r"]), len(groups["u"])
    allk = sorted(trials)
    first = trials[allk[0]]
    x = first["time_s"] if has_time else first["t"]
    xlabel = "time [s]" if has_time else "sample t (a traces file without time_s)"
    rows = 2 * nz + nu + 1
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 2.3 * rows), squeeze=False)
    axes = axes[:, 0]
    colours = plt.get_cmap("tab10")
    for i in range(nz):
        ax = axes[i]
        ax.plot(x, first[groups["r"][i]], color="black", ls="--", lw=1.2, label="r")
        for n, k in enumerate(ks):
            tr, c = trials[k], colours(n % 10)
            zh, sd = tr[groups["z_hat"][i]], np.sqrt(tr[groups["var"][i]])
            ax.plot(x, tr[groups["z"][i]], color=c, lw=1.2, label="z, k = %d" % k)
            ax.plot(x, zh, color=c, lw=0.8, ls=":", label=r"$\hat z$, k = %d" % k)
            ax.fill_between(x, zh - 2 * sd, zh + 2 * sd, color=c, alpha=0.15, lw=0)
        ax.set_ylabel(groups["z"][i])
        ax.set_title(r"%s: r, z and $\hat z \pm 2\sigma$ (%s)" % (groups["z"][i], case),
                     fontsize="medium")
        ax.legend(fontsize="x-small", ncol=2)
    for i in range(nz):
        ax = axes[nz + i]
        for n, k in enumerate(ks):
            tr = trials[k]
            ax.plot(x, tr[groups["r"][i]] - tr[groups["z"][i]], color=colours(n % 10), lw=1.0,
                    label="k = %d" % k)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel("e = r - z")
        ax.set_title("the true error of %s" % groups["z"][i], fontsize="medium")
        ax.legend(fontsize="x-small", ncol=3)
    ramp = plt.get_cmap("viridis")
    norm = matplotlib.colors.Normalize(vmin=allk[0], vmax=max(allk[-1], allk[0] + 1))
    for j in range(nu):
        ax = axes[2 * nz + j]
        for k in allk:
            ax.plot(x, trials[k][groups["u"][j]], color=ramp(norm(k)), lw=0.9)
        ax.set_ylabel(groups["u"][j])
        ax.set_title("the ILC input %s of every iteration" % groups["u"][j], fontsize="medium")
        bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=ramp), ax=ax, pad=0.01)
        bar.set_label("iteration k")
        bar.locator = MaxNLocator(integer=True)
        bar.update_ticks()
    for a in axes[:-1]:
        a.set_xlabel(xlabel)
        a.grid(True, alpha=0.3)
    ax = axes[-1]
    errs = [rms_errors(groups, trials[k]) for k in allk]
    ax.plot(allk, [e[0] for e in errs], "o-", ms=3, label=r"true: RMS $\|r - z\|$")
    ax.plot(allk, [e[1] for e in errs], "s--", ms=3, label=r"seen: RMS $\|r - \hat z\|$")
    if all(e[0] > 0 and e[1] > 0 for e in errs):
        ax.set_yscale("log")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("ILC iteration k")
    ax.set_ylabel("RMS error, t = 1..N-1")
    ax.set_title("the error per iteration", fontsize="medium")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title if title is not None else "%s, case %s" % (os.path.basename(path), case))
    fig.tight_layout()
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return errs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("traces", help="an eilc traces file (output.trajectories)")
    ap.add_argument("-o", "--output", help="PNG to write (default: TRACES with .png)")
    ap.add_argument("--case", help="the case to draw (default: the file's first)")
    ap.add_argument("--iterations", help="the iterations whose z, z_hat and e are drawn, e.g. "
                    "0,1,5 (default: 0, 1 and the last)")
    ap.add_argument("--title", help="figure title")
    a = ap.parse_args(argv)
    out = a.output or os.path.splitext(a.traces)[0] + ".png"
    try:
        case, cases, has_time, groups, trials = read_traces(a.traces, a.case)
        ks = parse_iterations(a.iterations, trials, a.traces, case)
    except InputError as exc:
        print("plot_traces: error: %s" % exc, file=sys.stderr)
        return 2
    if a.case is None and len(cases) > 1:
        print("plot_traces: case %r, the first of %d (--case picks another: %s)"
              % (case, len(cases), ", ".join(repr(c) for c in cases)), file=sys.stderr)
    if not has_time:
        print("plot_traces: note: %s has no time_s column (written before issue 22): drawn "
              "against the sample index" % a.traces, file=sys.stderr)
    try:
        errs = plot(a.traces, out, case, has_time, groups, trials, ks, a.title)
    except OSError as exc:
        print("plot_traces: error: %s: %s" % (out, exc), file=sys.stderr)
        return 2
    for k, (e, ee) in zip(sorted(trials), errs):
        print("k = %d: rmse %.17g, rmse_est %.17g" % (k, e, ee))
    print("plot_traces: wrote %s (case %r, iterations %s of %d)"
          % (out, case, ",".join(str(k) for k in ks), len(trials)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
