#!/usr/bin/env python3
"""The constrained ILC update (src/ilc/qp.h) against two independent QP solvers from PyPI.

    qp_reference.py DIR      every DIR/*.txt written by tests/qp_dump.c (tests/qp_problem_io.h)

For each problem the lifted matrix T is rebuilt here by simulating the system's impulse
responses (numpy), the QP in du = u_{k+1} - u_k is formed from its definition,

    min 1/2 sum_t |e(t) - (T du)(t)|^2_W(t) + 1/2 |u_k + du|^2_Wu + 1/2 lambda |du|^2
    s.t. u_min <= u_k + du <= u_max (t = 0..N-1),
         |(u_k + du)(t) - (u_k + du)(t-1)| <= du_max Ts (t = 1..N-1),
         z_min <= z_hat + T du <= z_max (t = 1..N-1),

and solved by Clarabel (interior point, tolerances 1e-10) and OSQP (ADMM, tolerances 1e-9,
then polished: the equality-constrained QP on its active set, solved exactly). Checked, per
problem, for eilc's Riccati and lifted answers:
  - |u_eilc - u_osqp|_inf <= 1e-9 |u_osqp|_inf where OSQP's polishing succeeded, else 1e-6
    (an ADMM answer's accuracy at these tolerances; OSQP polishes only with active bounds);
  - |u_eilc - u_clarabel|_inf <= 1e-5 |u_clarabel|_inf (an interior point stops a slack ~mu/z
    inside its active bounds: on these problems Clarabel's u is 1e-11 .. 2e-6 from the polished
    answers);
  - J(u_eilc) <= J(u_clarabel) + 1e-9 |J| (eilc's answer is at least as good), and eilc's
    answer meets every bound to 1e-9 of the rows' scale (by this script's own products).
Prints one line per problem; exits 1 on any failure.
"""
import glob
import math
import os
import sys

import numpy as np
import scipy.sparse as sp

import clarabel
import osqp


def read_problem(path):
    tok = open(path).read().split()
    pos = 0

    def take(k):
        nonlocal pos
        out = np.array([float(x) for x in tok[pos:pos + k]])
        pos += k
        return out

    assert tok[0] == "eilc_qp" and tok[1] == "1", path
    pos = 2
    N, n, nu, nz, has_d = (int(x) for x in take(5))
    Ts, lam = take(2)
    p = dict(N=N, n=n, nu=nu, nz=nz, Ts=Ts, lam=lam)
    p["Wu"] = take(nu * nu).reshape((nu, nu), order="F")
    p["u_min"], p["u_max"], p["du_max"] = take(nu), take(nu), take(nu)
    p["z_min"], p["z_max"] = take(nz), take(nz)
    A, B, C, D, U, e, zh, u = [], [], [], [], [], [], [], []
    for _ in range(N):
        A.append(take(n * n).reshape((n, n), order="F"))
        B.append(take(n * nu).reshape((n, nu), order="F"))
        C.append(take(nz * n).reshape((nz, n), order="F"))
        D.append(take(nz * nu).reshape((nz, nu), order="F") if has_d else np.zeros((nz, nu)))
        U.append(take(nz * nz).reshape((nz, nz), order="F"))
        e.append(take(nz))
        zh.append(take(nz))
        u.append(take(nu))
    p.update(A=A, B=B, C=C, D=D, U=U, e=np.concatenate(e), zhat=np.concatenate(zh),
             u=np.concatenate(u))
    assert tok[pos] == "solutions"
    count = int(tok[pos + 1])
    pos += 2
    p["answers"] = {}
    for _ in range(count):
        name = tok[pos]
        pos += 1
        p["answers"][name] = take(N * nu)
    return p


def lifted_T(p):
    """T[t nz + i, j nu + l] = response of output i at t to a unit impulse in input l at j."""
    N, n, nu, nz = p["N"], p["n"], p["nu"], p["nz"]
    T = np.zeros((N * nz, N * nu))
    for j in range(N):
        X = None  # n x nu: the states of the nu impulses
        for t in range(j, N):
            if t == j:
                T[t * nz:(t + 1) * nz, j * nu:(j + 1) * nu] = p["D"][t]
                X = p["B"][t].copy()
            else:
                T[t * nz:(t + 1) * nz, j * nu:(j + 1) * nu] = p["C"][t] @ X
                X = p["A"][t] @ X
    return T


def build_qp(p, T):
    N, nu, nz = p["N"], p["nu"], p["nz"]
    Wblk = np.zeros((N * nz, N * nz))
    for t in range(N):
        Ut = p["U"][t]
        Wblk[t * nz:(t + 1) * nz, t * nz:(t + 1) * nz] = Ut.T @ Ut
    Wu = np.kron(np.eye(N), p["Wu"])
    P = T.T @ Wblk @ T + Wu + p["lam"] * np.eye(N * nu)
    P = 0.5 * (P + P.T)
    q = -T.T @ Wblk @ p["e"] + Wu @ p["u"]
    rows, lo, hi = [], [], []
    # input rows
    for t in range(N):
        for l in range(nu):
            r = np.zeros(N * nu)
            r[t * nu + l] = 1.0
            rows.append(r)
            lo.append(p["u_min"][l] - p["u"][t * nu + l])
            hi.append(p["u_max"][l] - p["u"][t * nu + l])
    # rate rows
    for t in range(1, N):
        for l in range(nu):
            if not math.isfinite(p["du_max"][l]):
                continue
            r = np.zeros(N * nu)
            r[t * nu + l], r[(t - 1) * nu + l] = 1.0, -1.0
            d = p["u"][t * nu + l] - p["u"][(t - 1) * nu + l]
            rows.append(r)
            lo.append(-p["du_max"][l] * p["Ts"] - d)
            hi.append(p["du_max"][l] * p["Ts"] - d)
    # output rows
    for t in range(1, N):
        for i in range(nz):
            rows.append(T[t * nz + i])
            lo.append(p["z_min"][i] - p["zhat"][t * nz + i])
            hi.append(p["z_max"][i] - p["zhat"][t * nz + i])
    G = np.array(rows)
    lo, hi = np.array(lo), np.array(hi)
    keep = np.isfinite(lo) | np.isfinite(hi)
    return P, q, G[keep], lo[keep], hi[keep], Wblk


def objective(p, T, Wblk, du):
    r = p["e"] - T @ du
    un = p["u"] + du
    Wu = np.kron(np.eye(p["N"]), p["Wu"])
    return 0.5 * r @ Wblk @ r + 0.5 * un @ Wu @ un + 0.5 * p["lam"] * du @ du


def solve_clarabel(P, q, G, lo, hi):
    up, dn = np.isfinite(hi), np.isfinite(lo)
    A = np.vstack([G[up], -G[dn]])
    b = np.concatenate([hi[up], -lo[dn]])
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-10
    s.tol_ktratio = 1e-8
    s.max_iter = 200
    solver = clarabel.DefaultSolver(sp.csc_matrix(np.triu(P)), q, sp.csc_matrix(A), b,
                                    [clarabel.NonnegativeConeT(A.shape[0])], s)
    sol = solver.solve()
    if str(sol.status) != "Solved":
        raise RuntimeError("Clarabel: %s" % sol.status)
    return np.array(sol.x)


def solve_osqp(P, q, G, lo, hi):
    m = osqp.OSQP()
    m.setup(sp.csc_matrix(np.triu(P)), q, sp.csc_matrix(G), np.where(np.isfinite(lo), lo, -np.inf),
            np.where(np.isfinite(hi), hi, np.inf), verbose=False, eps_abs=1e-9, eps_rel=1e-9,
            max_iter=200000, polishing=True, polish_refine_iter=10)
    r = m.solve()
    if r.info.status not in ("solved", "solved inaccurate"):
        raise RuntimeError("OSQP: %s" % r.info.status)
    # status_polish: 1 polished, 0 not needed (no active bound), -1 failed
    return np.array(r.x), r.info.status_polish == 1


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: qp_reference.py DIR")
    files = sorted(glob.glob(os.path.join(sys.argv[1], "*.txt")))
    if not files:
        sys.exit("qp_reference.py: no problems in %s" % sys.argv[1])
    fails = 0
    for path in files:
        name = os.path.basename(path)[:-4]
        p = read_problem(path)
        T = lifted_T(p)
        P, q, G, lo, hi, Wblk = build_qp(p, T)
        x_c = solve_clarabel(P, q, G, lo, hi)
        x_o, polished = solve_osqp(P, q, G, lo, hi)
        u_c, u_o = p["u"] + x_c, p["u"] + x_o
        J_c = objective(p, T, Wblk, x_c)
        for solver, u_e in p["answers"].items():
            du = u_e - p["u"]
            J_e = objective(p, T, Wblk, du)
            g = G @ du
            viol = np.max(np.maximum(np.maximum(lo - g, g - hi), 0.0), initial=0.0)
            scale = max(np.max(np.abs(np.where(np.isfinite(lo), lo, 0.0)), initial=0.0),
                        np.max(np.abs(np.where(np.isfinite(hi), hi, 0.0)), initial=0.0),
                        np.max(np.abs(g), initial=0.0), 1e-300)
            d_c = np.max(np.abs(u_e - u_c)) / np.max(np.abs(u_c))
            d_o = np.max(np.abs(u_e - u_o)) / np.max(np.abs(u_o))
            ok = (d_c <= 1e-5 and d_o <= (1e-9 if polished else 1e-6)
                  and J_e <= J_c + 1e-9 * abs(J_c) and viol <= 1e-9 * scale)
            fails += not ok
            print("%-14s %-7s vs clarabel %.2e, vs osqp %.2e%s, J - J_clarabel %+.2e (J %.6e), "
                  "bound violation %.1e of %.2g, %d rows: %s"
                  % (name, solver, d_c, d_o, "" if polished else " (not polished)", J_e - J_c,
                     J_c, viol, scale, G.shape[0], "ok" if ok else "FAIL"), flush=True)
    print("%d passed, %d failed" % (2 * len(files) - fails, fails))
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
