#!/usr/bin/env python3
"""Plot the frequency view of the learning laws (an eilc frequency CSV).

    /usr/bin/python3 tools/plot_frequency.py view.csv -o view.png [--title T]

Reads the CSV of the frequency view (header
`case,omega,G_mag,G_phase_deg,Q_mag,L_mag,conv,e_inf,delta_max`, one row per case and frequency)
and draws four panels against omega [rad/s] on a log axis, one colour per case:
  1. the magnitudes |G| (black: the model, drawn once when every case has the same), |Q| (solid)
     and |L| (dashed), on a log axis;
  2. conv = |Q (1 - L G)| on a log axis, against the line 1 (monotone convergence below it);
  3. e_inf, the asymptotic error relative to the reference, on a log axis (a case without a
     Q filter has e_inf = 0 wherever Q = 1: it is only named in the legend);
  4. delta_max, the multiplicative model error that keeps conv < 1, on a log axis against the
     line 1 (only its positive values can be drawn: it is <= 0 where conv >= 1).
Exit status: 0 on success, 2 for a missing or unreadable file, a wrong header or a bad row.
Uses only the standard library, numpy and matplotlib (Agg backend); tools/python.sh finds a
Python that has them (Debian's /usr/bin/python3 with python3-matplotlib).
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

HEADER = ["case", "omega", "G_mag", "G_phase_deg", "Q_mag", "L_mag", "conv", "e_inf",
          "delta_max"]


class InputError(Exception):
    pass


def read_csv(path):
    """Return {case: {column: array}} in the order the cases first appear."""
    try:
        with open(path, newline="") as fh:
            kept = [(n, line) for n, line in enumerate(fh, start=1) if not line.startswith("#")]
        rows = list(csv.reader(line for _, line in kept))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError("%s: cannot read: %s" % (path, exc))
    if not rows or rows[0] != HEADER:
        raise InputError("%s: header is %r, expected %r"
                         % (path, ",".join(rows[0]) if rows else "", ",".join(HEADER)))
    if len(rows) < 2:
        raise InputError("%s: no data rows" % path)
    cases = collections.OrderedDict()
    for (lineno, _), row in zip(kept[1:], rows[1:]):
        if len(row) != len(HEADER):
            raise InputError("%s:%d: %d fields, expected %d"
                             % (path, lineno, len(row), len(HEADER)))
        try:
            values = [float(x) for x in row[1:]]
        except ValueError as exc:
            raise InputError("%s:%d: %s" % (path, lineno, exc))
        if not all(np.isfinite(values)) or values[0] <= 0:
            raise InputError("%s:%d: a value is not finite or omega <= 0" % (path, lineno))
        cases.setdefault(row[0], []).append(values)
    out = collections.OrderedDict()
    for name, vals in cases.items():
        a = np.array(vals)
        a = a[np.argsort(a[:, 0], kind="stable")]
        out[name] = {col: a[:, k] for k, col in enumerate(HEADER[1:])}
    return out


def positive(y):
    """y with its non-positive entries masked (they cannot be drawn on a log axis)."""
    return np.ma.masked_where(~(y > 0), y)


def plot(cases, out, title=None):
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.0), sharex=True)
    (ax_mag, ax_conv), (ax_einf, ax_delta) = axes
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    first = next(iter(cases.values()))
    same_G = all(len(c["omega"]) == len(first["omega"]) and np.allclose(c["omega"], first["omega"])
                 and np.allclose(c["G_mag"], first["G_mag"]) for c in cases.values())
    if same_G:
        ax_mag.plot(first["omega"], positive(first["G_mag"]), color="k", lw=1.6, label="|G|")
    for i, (name, c) in enumerate(cases.items()):
        col = colours[i % len(colours)]
        if not same_G:
            ax_mag.plot(c["omega"], positive(c["G_mag"]), color=col, lw=1.6, alpha=0.5)
        ax_mag.plot(c["omega"], positive(c["Q_mag"]), color=col, lw=1.3, label="%s |Q|" % name)
        ax_mag.plot(c["omega"], positive(c["L_mag"]), color=col, lw=1.3, ls="--",
                    label="%s |L|" % name)
        ax_conv.plot(c["omega"], positive(c["conv"]), color=col, lw=1.5, label=name)
        if np.any(c["e_inf"] > 0):
            ax_einf.plot(c["omega"], positive(c["e_inf"]), color=col, lw=1.5, label=name)
        else:  # Q = 1: the error goes to 0 at every frequency, nothing to draw on a log axis
            ax_einf.plot([], [], color=col, lw=1.5, label="%s: 0 (Q = 1)" % name)
        ax_delta.plot(c["omega"], positive(c["delta_max"]), color=col, lw=1.5, label=name)
    for ax in (ax_conv, ax_delta):
        ax.axhline(1.0, color="r", lw=1.0, ls=":", label="1")
    for ax, ylabel in ((ax_mag, "magnitude"), (ax_conv, r"conv $= |Q(1 - LG)|$"),
                       (ax_einf, r"$e_\infty$ (relative to r)"),
                       (ax_delta, r"$\Delta_{max}$ (conv < 1 while $|\Delta| <$ it)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="major", alpha=0.4)
        ax.grid(True, which="minor", alpha=0.12)
    for ax in (ax_einf, ax_delta):
        ax.set_xlabel(r"$\omega$ [rad/s]")
    ax_mag.legend(fontsize="x-small", ncol=2)
    ax_conv.legend(fontsize="small")
    ax_einf.legend(fontsize="small")
    fig.suptitle(title if title is not None else "Frequency view of the learning laws")
    fig.tight_layout()
    parent = os.path.dirname(out)
    if parent:
        os.makedirs(parent, exist_ok=True)
    fig.savefig(out, dpi=150)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot the frequency view of the learning laws.")
    ap.add_argument("csv", help="frequency view CSV")
    ap.add_argument("-o", "--output", help="PNG to write (default: the CSV with .png)")
    ap.add_argument("--title", help="figure title")
    args = ap.parse_args(argv)
    out = args.output or os.path.splitext(args.csv)[0] + ".png"
    try:
        cases = read_csv(args.csv)
    except InputError as exc:
        print("plot_frequency: error: %s" % exc, file=sys.stderr)
        return 2
    try:
        plot(cases, out, args.title)
    except OSError as exc:
        print("plot_frequency: error: %s: %s" % (out, exc), file=sys.stderr)
        return 2
    print("plot_frequency: wrote %s (%d case%s)"
          % (out, len(cases), "" if len(cases) == 1 else "s"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
