"""A vectorised numpy bootstrap particle filter on the 2-state, 2-input, 2-output model of
tools/eilc_bench_pf.c (LowLevelParticleFilters.jl's benchmark), the same steps: Gaussian log
weights, log-sum-exp, ESS, systematic resampling below Np/2, weighted mean and covariance,
propagation with N(0, I) noise. Prints model,particles,T,particle_steps_per_s (best of 5)."""
import sys
import time

import numpy as np

A = np.array([[0.55869565217391, 0.14673913043478], [0.15652173913043, 0.89130434782609]])
B = np.array([[0.3, -1.2], [0.8, 0.5]])
C = np.array([[1.1, -0.4], [0.2, 0.9]])


def pf(np_, y, u, rng):
    X = rng.standard_normal((np_, 2)) * np.sqrt(2.0)
    logw = np.zeros(np_)
    for t in range(len(y)):
        e = y[t] - X @ C.T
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
        X = X @ A.T + u[t] @ B.T + rng.standard_normal((np_, 2))
    return mean, cov


def main():
    rng = np.random.default_rng(1)
    print("model,particles,T,particle_steps_per_s")
    for np_ in (10, 100, 1000):
        for T in (20, 200):
            y = rng.standard_normal((T, 2))
            u = rng.standard_normal((T, 2))
            best = 0.0
            for _ in range(5):
                n, t0 = 0, time.perf_counter()
                while True:
                    pf(np_, y, u, rng)
                    n += 1
                    t1 = time.perf_counter()
                    if t1 - t0 > 0.05:
                        break
                best = max(best, n * T * np_ / (t1 - t0))
            print("lgss,%d,%d,%.4g" % (np_, T, best))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
