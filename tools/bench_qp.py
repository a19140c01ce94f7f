#!/usr/bin/env python3
"""OSQP on the constrained ILC update's QP, against eilc's Riccati interior-point solver.

    bench_qp.py PROBLEM.txt EILC.csv

PROBLEM.txt is written by `eilc_bench_qp --dump FILE N` (tests/qp_problem_io.h: the joint with
u, du and z bounds together, and eilc's answer); EILC.csv is that command's output (eilc's best
time). The same QP is given to OSQP (from PyPI, tools/pyenv.sh) in its sparse form, the usual
one for optimal control: the states xi(0..N) and the input changes du(0..N-1) as variables, the
dynamics as equality rows, the outputs C xi + D du inside the bounds. OSQP's own timers
(setup + solve + polish, in C) are reported, best of 3, at three accuracies: its defaults
(eps 1e-3, no polishing), eps 1e-6 and eps 1e-9 with polishing, each with its distance to
eilc's answer. A benchmark, not a test."""
import csv
import sys

import numpy as np
import scipy.sparse as sp

import osqp

sys.path.insert(0, __file__.rsplit("/", 2)[0] + "/tests")
from qp_reference import read_problem  # noqa: E402


def sparse_qp(p):
    N, n, nu, nz = p["N"], p["n"], p["nu"], p["nz"]
    nxv = n * (N + 1)
    nv = nxv + nu * N
    X = lambda t: n * t  # noqa: E731
    V = lambda t: nxv + nu * t  # noqa: E731
    P = sp.lil_matrix((nv, nv))
    q = np.zeros(nv)
    for t in range(N):
        C, D, Ut = p["C"][t], p["D"][t], p["U"][t]
        W = Ut.T @ Ut
        CD = np.hstack([C, D])  # z(t) = [C D] [xi; du]
        H = CD.T @ W @ CD
        H[n:, n:] += p["Wu"] + p["lam"] * np.eye(nu)
        idx = list(range(X(t), X(t) + n)) + list(range(V(t), V(t) + nu))
        for a, ia in enumerate(idx):
            for b, ib in enumerate(idx):
                P[ia, ib] += H[a, b]
        g = -CD.T @ W @ p["e"][t * nz:(t + 1) * nz]
        g[n:] += p["Wu"] @ p["u"][t * nu:(t + 1) * nu]
        q[idx] += g
    rows, lo, hi = [], [], []
    A = sp.lil_matrix((n * (N + 1) + N * (2 * nu + nz), nv))
    r = 0
    for i in range(n):  # xi(0) = 0
        A[r, X(0) + i] = 1.0
        rows.append(r)
        lo.append(0.0)
        hi.append(0.0)
        r += 1
    for t in range(N):  # xi(t+1) - A xi(t) - B du(t) = 0
        for i in range(n):
            A[r, X(t + 1) + i] = 1.0
            for k in range(n):
                A[r, X(t) + k] = -p["A"][t][i, k]
            for k in range(nu):
                A[r, V(t) + k] = -p["B"][t][i, k]
            lo.append(0.0)
            hi.append(0.0)
            r += 1
    for t in range(N):
        for l in range(nu):
            if np.isfinite(p["u_min"][l]) or np.isfinite(p["u_max"][l]):
                A[r, V(t) + l] = 1.0
                lo.append(p["u_min"][l] - p["u"][t * nu + l])
                hi.append(p["u_max"][l] - p["u"][t * nu + l])
                r += 1
            if t > 0 and np.isfinite(p["du_max"][l]):
                A[r, V(t) + l] = 1.0
                A[r, V(t - 1) + l] = -1.0
                d = p["u"][t * nu + l] - p["u"][(t - 1) * nu + l]
                lo.append(-p["du_max"][l] * p["Ts"] - d)
                hi.append(p["du_max"][l] * p["Ts"] - d)
                r += 1
        for i in range(nz):
            if t > 0 and (np.isfinite(p["z_min"][i]) or np.isfinite(p["z_max"][i])):
                for k in range(n):
                    A[r, X(t) + k] = p["C"][t][i, k]
                for k in range(nu):
                    A[r, V(t) + k] = p["D"][t][i, k]
                lo.append(p["z_min"][i] - p["zhat"][t * nz + i])
                hi.append(p["z_max"][i] - p["zhat"][t * nz + i])
                r += 1
    A = sp.csc_matrix(A[:r])
    return sp.triu(sp.csc_matrix(P)).tocsc(), q, A, np.array(lo), np.array(hi), nxv


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: bench_qp.py PROBLEM.txt EILC.csv")
    p = read_problem(sys.argv[1])
    row = next(csv.DictReader(open(sys.argv[2])))
    t_eilc = float(row["riccati_s"])
    u_e = p["answers"]["riccati"]
    P, q, A, lo, hi, nxv = sparse_qp(p)
    print("N = %d: %d variables, %d rows (%d nonzeros in P, %d in A); eilc riccati %.3f ms "
          "(%s iterations, %s active bounds)"
          % (p["N"], P.shape[0], A.shape[0], P.nnz, A.nnz, 1e3 * t_eilc, row["iterations"],
             row["active"]))
    for label, kw in (("defaults (eps 1e-3)", dict()),
                      ("eps 1e-6, polished", dict(eps_abs=1e-6, eps_rel=1e-6, polishing=True,
                                                  max_iter=100000)),
                      ("eps 1e-9, polished", dict(eps_abs=1e-9, eps_rel=1e-9, polishing=True,
                                                  max_iter=100000))):
        best, res = np.inf, None
        for _ in range(3):
            m = osqp.OSQP()
            m.setup(P, q, A, lo, hi, verbose=False, **kw)
            r = m.solve()
            total = r.info.setup_time + r.info.solve_time + r.info.polish_time
            if total < best:
                best, res = total, r
        u_o = p["u"] + res.x[nxv:]
        d = np.max(np.abs(u_o - u_e)) / np.max(np.abs(u_e))
        print("OSQP %-20s %9.3f ms (setup %.3f, solve %.3f, polish %.3f; %d iterations, %s): "
              "%.1fx eilc's time; |u_osqp - u_eilc| / |u| = %.1e"
              % (label, 1e3 * best, 1e3 * res.info.setup_time, 1e3 * res.info.solve_time,
                 1e3 * res.info.polish_time, res.info.iter, res.info.status, best / t_eilc, d))


if __name__ == "__main__":
    main()
