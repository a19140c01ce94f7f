#!/usr/bin/env python3
"""A "machine" for eilc step (issue 12): one trial of a flexible joint, written from the model
equations of docs/definition.md alone (none of eilc's C code), with what a real robot has and the
model has not:

  - continuous-time dynamics integrated by RK4 with SUBSTEPS sub-steps per sample (eilc's model
    is explicit Euler at Ts), the torque held over the sample (zero-order hold);
  - parameters a little off the model's (PARAMS below: Jm +4 %, Ja +5 %, k1 -3 %, k3 -3 %,
    d +10 %, fv +17 %, fc +20 % against docs/definition.md's defaults);
  - a quantised motor encoder of 2^20 counts per motor revolution (6.0e-6 rad per count; the
    motor angle the controller and the log see is floor(qm / q) q), no other encoder noise;
  - a tool accelerometer, (arm_length / gear_ratio) qa'', with white noise of sd 0.01 m/s^2;
  - a torque disturbance of sd 1e-3 Nm per sample;
  - optionally an input delay: the commanded u is applied DELAY samples late.

The P controller tau = kp (r + u - qm_measured) runs at Ts on the encoder reading, as
docs/definition.md §1 says. The reference r is docs/definition.md's (§1.6): a step of 0.25 rad
filtered four times by a moving average of 100 samples. Writes the log eilc step reads
(t,u,qm,acc,r) and a truth file (t,z,e: the arm angle qa and the true error r - qa, motor side).

usage: machine.py [--input U.csv] [--delay D] [--seed S] [--iteration K] TRIAL.csv TRUTH.csv
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

TS = 1.0e-3
N = 1000
SUBSTEPS = 10
COUNTS_PER_REV = 2 ** 20
ACC_SD = 0.01
TORQUE_SD = 1.0e-3

# the machine's parameters (docs/definition.md's defaults in the comments)
PARAMS = dict(
    Jm=5.2e-3,   # 5.0e-3 kg m^2
    Ja=0.0441,   # 0.042 kg m^2
    k1=16.2,     # 16.7 Nm/rad
    k3=1.455e4,  # 1.5e4 Nm/rad^3
    d=0.11,      # 0.1 Nm s/rad
    fv=7.0e-3,   # 6.0e-3 Nm s/rad
    fc=0.012,    # 0.01 Nm
    mu_k=0.5, alpha=100.0, beta=10.0,
    arm_length=1.53, gear_ratio=220.0, kp=1.0)


def reference(amplitude=0.25, length=100, passes=4, n=N):
    """definition §1.6: MA_length applied `passes` times to a step, causal, zero initial state."""
    r = np.full(n, amplitude)
    for _ in range(passes):
        c = np.concatenate(([0.0], np.cumsum(r)))
        idx = np.arange(n)
        r = (c[idx + 1] - c[np.maximum(idx + 1 - length, 0)]) / length
    return r


def derivative(x, tau, p):
    """docs/definition.md §1: x = (qa, qm, qa', qm')."""
    qa, qm, va, vm = x
    dl, dv = qm - qa, vm - va
    spring = p["k1"] * dl + p["k3"] * dl ** 3
    damp = p["d"] * dv
    fric = p["fv"] * vm + p["fc"] * (p["mu_k"] + (1 - p["mu_k"]) / math.cosh(p["beta"] * vm)) \
        * math.tanh(p["alpha"] * vm)
    return np.array([va, vm, (spring + damp) / p["Ja"], (tau - spring - damp - fric) / p["Jm"]])


def rk4(x, tau, h, p):
    k1 = derivative(x, tau, p)
    k2 = derivative(x + 0.5 * h * k1, tau, p)
    k3 = derivative(x + 0.5 * h * k2, tau, p)
    k4 = derivative(x + h * k3, tau, p)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def read_input(path):
    """t,u of eilc step's U_NEXT.csv (column order free)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    col = rows[0].index("u")
    u = np.array([float(row[col]) for row in rows[1:]])
    if len(u) != N:
        sys.exit(f"machine.py: {path}: {len(u)} samples, expected {N}")
    return u


def write_atomic(path, header, columns):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        f.write(",".join(header) + "\n")
        for row in zip(*columns):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--input")
    ap.add_argument("--delay", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--iteration", type=int, default=0)
    ap.add_argument("trial")
    ap.add_argument("truth")
    a = ap.parse_args()
    p = PARAMS
    rng = np.random.default_rng([a.seed, a.iteration])
    u_cmd = read_input(a.input) if a.input else np.zeros(N)
    u = np.concatenate((np.zeros(a.delay), u_cmd[:N - a.delay])) if a.delay else u_cmd
    r = reference()
    q = 2 * math.pi / COUNTS_PER_REV
    x = np.zeros(4)
    t = np.arange(N) * TS
    qm_log, acc_log, qa_true = np.empty(N), np.empty(N), np.empty(N)
    for k in range(N):
        qm_meas = math.floor(x[1] / q) * q
        qa_dd = derivative(x, 0.0, p)[2]  # qa'' does not depend on the torque
        acc_log[k] = p["arm_length"] / p["gear_ratio"] * qa_dd + ACC_SD * rng.standard_normal()
        qm_log[k] = qm_meas
        qa_true[k] = x[0]
        tau = p["kp"] * (r[k] + u[k] - qm_meas) + TORQUE_SD * rng.standard_normal()
        for _ in range(SUBSTEPS):
            x = rk4(x, tau, TS / SUBSTEPS, p)
    write_atomic(a.trial, ["t", "u", "qm", "acc", "r"], [t, u_cmd, qm_log, acc_log, r])
    write_atomic(a.truth, ["t", "z", "e"], [t, qa_true, r - qa_true])


if __name__ == "__main__":
    main()
