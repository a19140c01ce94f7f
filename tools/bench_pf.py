"""A vectorised numpy bootstrap particle filter on the models of tools/eilc_bench_pf.c: the
2-state, 2-input, 2-output linear-Gaussian one (LowLevelParticleFilters.jl's benchmark, "lgss")
and the flexible joint's 4-state model ("joint": docs/definition.md §1 defaults, Q = 1e-6,
R = 1e-4 I, P0 = 1e-4 I, tau = 0.05 sin(0.02 t)), the same steps: Gaussian log weights,
log-sum-exp, ESS, systematic resampling below Np/2, weighted mean and covariance, propagation
with normal noise. Prints model,particles,T,particle_steps_per_s (best of 5)."""
import sys
import time

import numpy as np

A = np.array([[0.55869565217391, 0.14673913043478], [0.15652173913043, 0.89130434782609]])
B = np.array([[0.3, -1.2], [0.8, 0.5]])
C = np.array([[1.1, -0.4], [0.2, 0.9]])


def measurement_update(X, logw, e, rng):
    """Gaussian log weights of the whitened residuals e, log-sum-exp, ESS, systematic resampling
    below Np/2, the weighted mean and covariance."""
    np_ = len(logw)
    logw = logw - 0.5 * np.einsum("ij,ij->i", e, e)
    m = logw.max()
    w = np.exp(logw - m)
    s = w.sum()
    w /= s
    logw -= m + np.log(s)
    ess = 1.0 / np.dot(w, w)
    if ess < 0.5 * np_:
        pos = (np.arange(np_) + rng.random()) / np_
        idx = np.minimum(np.searchsorted(np.cumsum(w), pos, side="right"), np_ - 1)
        X = X[idx]
        w = np.full(np_, 1.0 / np_)
        logw = np.zeros(np_)
    mean = w @ X
    d = X - mean
    cov = (d * w[:, None]).T @ d
    return X, logw, mean, cov


def pf(np_, y, u, rng):
    X = rng.standard_normal((np_, 2)) * np.sqrt(2.0)
    logw = np.zeros(np_)
    for t in range(len(y)):
        e = y[t] - X @ C.T
        X, logw, mean, cov = measurement_update(X, logw, e, rng)
        X = X @ A.T + u[t] @ B.T + rng.standard_normal((np_, 2))
    return mean, cov


# the flexible joint (docs/definition.md §1 defaults), explicit Euler with Ts = 1 ms
JP = dict(Jm=5.0e-3, Ja=0.042, k1=16.7, k3=1.5e4, d=0.1, fv=6.0e-3, fc=0.01, mu_k=0.5,
          alpha=100.0, beta=10.0, arm_length=1.53, gear_ratio=220.0)
TS = 1e-3


def joint_f(X, tau):
    p = JP
    qa, qm, va, vm = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
    delta, ddelta = qm - qa, vm - va
    coupling = p["k1"] * delta + p["k3"] * delta ** 3 + p["d"] * ddelta
    friction = p["fv"] * vm + p["fc"] * (p["mu_k"] + (1 - p["mu_k"]) / np.cosh(p["beta"] * vm)) \
        * np.tanh(p["alpha"] * vm)
    return np.column_stack((qa + TS * va, qm + TS * vm, va + TS * coupling / p["Ja"],
                            vm + TS * (tau - coupling - friction) / p["Jm"]))


def joint_h(X):
    p = JP
    delta, ddelta = X[:, 1] - X[:, 0], X[:, 3] - X[:, 2]
    coupling = p["k1"] * delta + p["k3"] * delta ** 3 + p["d"] * ddelta
    return np.column_stack((X[:, 1], p["arm_length"] / p["gear_ratio"] * coupling / p["Ja"]))


def pf_joint(np_, y, tau, rng):
    X = rng.standard_normal((np_, 4)) * 1e-2
    logw = np.zeros(np_)
    gq = TS / JP["Jm"] * 1e-3  # G sqrt(Q), Q = 1e-6
    for t in range(len(y)):
        e = (y[t] - joint_h(X)) / 1e-2  # R = 1e-4 I
        X, logw, mean, cov = measurement_update(X, logw, e, rng)
        X = joint_f(X, tau[t])
        X[:, 3] += gq * rng.standard_normal(np_)
    return mean, cov


def best_rate(run, np_, T):
    best = 0.0
    for _ in range(5):
        n, t0 = 0, time.perf_counter()
        while True:
            run()
            n += 1
            t1 = time.perf_counter()
            if t1 - t0 > 0.05:
                break
        best = max(best, n * T * np_ / (t1 - t0))
    return best


def main():
    rng = np.random.default_rng(1)
    # the joint's measurements along a simulated trajectory (noise 1e-2 on each)
    TMAX = 200
    tau = 0.05 * np.sin(0.02 * np.arange(TMAX))
    x, yj = np.zeros((1, 4)), np.empty((TMAX, 2))
    for t in range(TMAX):
        yj[t] = joint_h(x)[0] + 1e-2 * rng.standard_normal(2)
        x = joint_f(x, tau[t])
    print("model,particles,T,particle_steps_per_s")
    for np_ in (10, 100, 1000):
        for T in (20, 200):
            y = rng.standard_normal((T, 2))
            u = rng.standard_normal((T, 2))
            print("lgss,%d,%d,%.4g" % (np_, T, best_rate(lambda: pf(np_, y, u, rng), np_, T)))
            print("joint,%d,%d,%.4g" % (np_, T, best_rate(lambda: pf_joint(np_, yj[:T], tau[:T],
                                                                             rng), np_, T)))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
