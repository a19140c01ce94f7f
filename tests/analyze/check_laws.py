#!/usr/bin/env python3
"""eilc analyze on the learning laws against an independent numpy computation.

    check_laws.py EILC_BINARY CONFIG.yaml REF_FREQUENCY.py NONLINEAR.yaml

For a SISO LTI plant without noise, x0 = 0 and identity weights We (tests/analyze/laws.yaml),
written from the definitions (docs/definition.md, the laws and the analyze table) without the C
code: the reference r (a step of `amplitude` filtered fir_passes times by a causal moving average
of fir_length samples), T (z(t) = sum_{j<t} Cz A^(t-1-j) Bu u(j)), e_0 = r, W = We I, and per case
the lifted iteration u_{k+1} = M u_k + b:
  norm_optimal  u+ = H^-1 [(lambda I + T'WT) u + T'W e],  H = T'WT + Wu I + lambda I
  pd            u+(t) = u(t) + kp e(t+d) + kd (e(t+d) - e(t+d-1)),  e = 0 outside 0..N-1
  gradient      u+ = u + beta T'W e
each followed by the Q filter (forward y(0) = x(0), y(t) = a y(t-1) + (1-a) x(t), then backward
over y from y(N-1), a = exp(-2 pi f_c Ts)) when one is set; M x = law(x, -T x), b = law(0, e_0).
The bare norm-optimal law: sigma_max = lambda / lambda_min(H) (Theorem 4), u_inf =
(T'WT + Wu I)^-1 T'W e_0; the others: without a Q filter M restricted to the inputs that reach
z(t) for t >= 1, sigma_max = the largest singular value of M, u_inf from (I - M) u_inf = b when
sigma_max < 1; rho_inf = 100 |e_0 - T u_inf| / |e_0| over t = 1..N-1.
eilc prints sigma_max with 6 decimals and rho_inf with 7 digits: they must agree to 1e-6
(relative, with the print's rounding; rho_inf in % to 1e-6 of max(rho_inf, 1 %)); a law with
sigma_max >= 1 must show no fixed point. Then the
frequency view (--frequency) against REF_FREQUENCY.py (1e-10); the view of a nonlinear plant
(NONLINEAR.yaml) refused with exit 2, its CSV not written. Exit 0 when all agree.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import yaml


def reference(amp, L, passes, N):
    r = np.full(N, float(amp))
    for _ in range(passes):
        c = np.concatenate([[0.0], np.cumsum(r)])
        r = np.array([(c[t + 1] - c[max(0, t + 1 - L)]) / L for t in range(N)])
    return r


def qfilter(x, cutoff, Ts):
    a = np.exp(-2 * np.pi * cutoff * Ts)
    y = np.empty_like(x)
    y[0] = x[0]
    for t in range(1, len(x)):
        y[t] = a * y[t - 1] + (1 - a) * x[t]
    z = np.empty_like(y)
    z[-1] = y[-1]
    for t in range(len(x) - 2, -1, -1):
        z[t] = a * z[t + 1] + (1 - a) * y[t]
    return z


def law(case, T, W, u, e, Ts):
    N = len(u)
    kind = case.get("law", "norm_optimal")
    if kind == "norm_optimal":
        TWT = T.T @ W @ T
        H = TWT + (case["Wu"] + case["lambda"]) * np.eye(N)
        out = np.linalg.solve(H, (case["lambda"] * np.eye(N) + TWT) @ u + T.T @ W @ e)
    elif kind == "pd":
        d, kp, kd = case.get("lead", 1), case.get("kp", 0.0), case.get("kd", 0.0)
        ext = lambda s: e[s] if 0 <= s < N else 0.0
        out = np.array([u[t] + kp * ext(t + d) + kd * (ext(t + d) - ext(t + d - 1))
                        for t in range(N)])
    else:
        out = u + case["beta"] * (T.T @ W @ e)
    if "q_filter" in case:
        out = qfilter(out, case["q_filter"]["cutoff"], Ts)
    return out


def expected(case, T, W, e0, Ts):
    N = T.shape[0]
    bare = case.get("law", "norm_optimal") == "norm_optimal" and "q_filter" not in case
    if bare:
        G = T.T @ W @ T + case["Wu"] * np.eye(N)
        lmin = np.linalg.eigvalsh(G)[0]
        sigma = case["lambda"] / (lmin + case["lambda"])
        uinf = np.linalg.solve(G, T.T @ W @ e0)
    else:
        M = np.column_stack([law(case, T, W, np.eye(N)[:, j], -T[:, j], Ts) for j in range(N)])
        b = law(case, T, W, np.zeros(N), e0, Ts)
        keep = np.arange(N) if "q_filter" in case else np.flatnonzero(np.any(T[1:] != 0, axis=0))
        Mr, br = M[np.ix_(keep, keep)], b[keep]
        sigma = np.linalg.svd(Mr, compute_uv=False)[0]
        if sigma >= 1:
            return sigma, None
        uinf = np.zeros(N)
        uinf[keep] = np.linalg.solve(np.eye(len(keep)) - Mr, br)
    einf = e0 - T @ uinf
    return sigma, 100 * np.linalg.norm(einf[1:]) / np.linalg.norm(e0[1:])


def main():
    eilc, config, ref_frequency, nonlinear = sys.argv[1:5]
    cfg = yaml.safe_load(open(config))
    p, s, ref = cfg["plant"], cfg["sampling"], cfg["reference"]
    A, B, C = (np.array(p[k], dtype=float) for k in ("A", "Bu", "Cz"))
    N, Ts = int(s["N"]), float(s["Ts"])
    T = np.zeros((N, N))
    for j in range(N):
        x = B[:, 0].copy()
        for t in range(j + 1, N):
            T[t, j] = (C @ x)[0]
            x = A @ x
    W = float(cfg["ilc"]["We"]) * np.eye(N)
    e0 = reference(ref["amplitude"], ref["fir_length"], ref["fir_passes"], N)
    with tempfile.TemporaryDirectory() as tmp:
        view = os.path.join(tmp, "view.csv")
        run = subprocess.run([eilc, "analyze", config, "--frequency", view],
                             capture_output=True, text=True)
        if run.returncode != 0:
            print("eilc analyze failed:\n" + run.stdout + run.stderr)
            return 1
        rows = {}
        table = run.stdout.split("Frequency view")[0]
        names = [c["name"] for c in cfg["cases"]]
        for line in table.splitlines():
            f = line.split()
            if f and f[0] in names:  # name [*] sigma_max lmin rho_inf ...
                rows[f[0]] = [f[0]] + f[2 if f[1] == "*" else 1:]
        bad = 0
        for case in cfg["cases"]:
            case = {**{k: v for k, v in cfg["ilc"].items() if k != "iterations"}, **case}
            sigma, rho = expected(case, T, W, e0, Ts)
            got = rows.get(case["name"])
            if got is None:
                print("%s: no row in eilc analyze's table" % case["name"])
                bad += 1
                continue
            gs = float(got[1])
            ok = abs(gs - sigma) <= 1e-6 * max(1.0, sigma)
            if rho is None:
                ok = ok and got[3] == "-"
                gr = "-"
            else:
                gr = float(got[3])
                ok = ok and abs(gr - rho) <= 1e-6 * max(rho, 1.0)  # [%]: 1e-6 of 1 % at least
            print("%-6s sigma_max %.9f (eilc %s), rho_inf %s (eilc %s): %s"
                  % (case["name"], sigma, got[1], "-" if rho is None else "%.9g" % rho, got[3],
                     "ok" if ok else "DIFFERENT"))
            bad += not ok
        prob = {"Ts": Ts, "N": N, "M": 200, "A": A.tolist(), "Bu": B[:, 0].tolist(),
                "Cz": C[0].tolist(), "Dzu": 0.0, "cases": []}
        for case in cfg["cases"]:
            case = {**{k: v for k, v in cfg["ilc"].items() if k != "iterations"}, **case}
            prob["cases"].append({
                "name": case["name"], "law": case.get("law", "norm_optimal"),
                "w": float(cfg["ilc"]["We"]), "Wu": case.get("Wu", 0.1),
                "lambda": case.get("lambda", 1.0), "kp": case.get("kp", 0.0),
                "kd": case.get("kd", 0.0), "lead": case.get("lead", 1),
                "beta": case.get("beta", 0.0),
                "cutoff": case["q_filter"]["cutoff"] if "q_filter" in case else 0.0})
        pj = os.path.join(tmp, "problem.json")
        json.dump(prob, open(pj, "w"))
        fr = subprocess.run([sys.executable, ref_frequency, pj, view, "--rtol", "1e-10"],
                            capture_output=True, text=True)
        print(fr.stdout.strip() + fr.stderr.strip())
        bad += fr.returncode != 0
        nl = os.path.join(tmp, "nonlinear.csv")
        run = subprocess.run([eilc, "analyze", nonlinear, "--frequency", nl, "--set",
                              "sampling.N=200"], capture_output=True, text=True)
        refused = run.returncode == 2 and not os.path.exists(nl) and \
            "needs a linear time-invariant plant" in run.stderr
        print("a nonlinear plant's view: exit %d, %s" % (run.returncode,
              "refused" if refused else "NOT REFUSED: " + run.stderr))
        bad += not refused
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
