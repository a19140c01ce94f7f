"""The bootstrap particle filter of issue 11 and eilc's noise streams, written from their
definitions (the particle filter's algorithm, now docs/definition.md §8, and the stream
description of src/base/rng.h and docs/definition.md §5: xoshiro256** seeded by splitmix64 from
a hash of (seed, run, iteration, tag), uniforms (k + 0.5) / 2^53, Box-Muller normals in pairs
for the plant; the particle filter's normals by the ziggurat of docs/definition.md §8.1), for
eilc_ref.py.

The PF is vectorised over particles where the rounding does not depend on the order (elementwise
arithmetic); sums over particles are taken in the order of the particles (np.cumsum); the weights' exp is
docs/definition.md §8.2's (ref_vmath.py), and log, sqrt, sin, cos, erfc and the ziggurat's exp are
Python's math (the C library's), so that the draws and the resampling decisions are those of any
implementation of the same algorithm."""
import math

import numpy as np

from ref_vmath import vexp

M64 = (1 << 64) - 1


def _splitmix(state):
    state = (state + 0x9E3779B97F4A7C15) & M64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return state, z ^ (z >> 31)


def _rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & M64


class EilcRng:
    """The stream of (seed, run, iteration[, tag]): xoshiro256** from splitmix64."""

    def __init__(self, seed, run, iteration, tag=0):
        _, key = _splitmix(seed & M64)
        _, key = _splitmix((key ^ run) & M64)
        _, key = _splitmix((key ^ iteration) & M64)
        if tag:
            _, key = _splitmix((key ^ tag) & M64)
        self.s = []
        for _ in range(4):
            key, z = _splitmix(key)
            self.s.append(z)
        self.spare = None

    def next(self):
        s = self.s
        result = (_rotl((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
        return result

    def uniform(self):
        return ((self.next() >> 11) + 0.5) * (1.0 / 9007199254740992.0)

    def normal(self):
        if self.spare is not None:
            v, self.spare = self.spare, None
            return v
        u1, u2 = self.uniform(), self.uniform()
        rad = math.sqrt(-2.0 * math.log(u1))
        ang = 6.283185307179586476925286766559 * u2
        self.spare = rad * math.sin(ang)
        return rad * math.cos(ang)


class Ziggurat:
    """The particle filter's normals (docs/definition.md §8.1): the 256-layer ziggurat with its
    tables computed as the definition says, one 64-bit draw per normal on the fast path."""

    R = 3.6541528853610088

    @staticmethod
    def f(x):
        return math.exp(-0.5 * x * x)

    def __init__(self):
        r, f = self.R, self.f
        v = r * f(r) + 1.2533141373155003 * math.erfc(r / 1.4142135623730951)
        x = [v / f(r), r]
        for i in range(1, 255):
            x.append(math.sqrt(-2.0 * math.log(v / x[i] + f(x[i]))))
        x.append(0.0)
        self.x = x
        self.fx = [f(t) for t in x[:256]] + [1.0]
        self.xs = [t * (1.0 / 9007199254740992.0) for t in x[:256]]

    def normal(self, g):
        x, fx = self.x, self.fx
        while True:
            b = g.next()
            i = b & 0xFF
            c = float(b >> 11) * self.xs[i]
            if c < x[i + 1]:
                break
            if i == 0:  # the tail beyond r
                while True:
                    e1 = -math.log(g.uniform()) / x[1]
                    e2 = -math.log(g.uniform())
                    if e2 + e2 > e1 * e1:
                        break
                c = x[1] + e1
                break
            u = g.uniform()  # the wedge of layer i
            if fx[i] + u * (fx[i + 1] - fx[i]) < self.f(c):
                break
        return -c if b & 0x100 else c


def psd_factor(A):
    """L L' = A for a symmetric PSD A: Cholesky, columns with a pivot <= n eps max A_ii zeroed."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    tol = n * 2.220446049250313e-16 * max(0.0, float(np.max(np.diag(A))))
    L = np.zeros((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > tol:
            continue
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            v = A[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / L[j, j]
    return L


def _seqsum(v):
    return float(np.cumsum(v)[-1]) if len(v) else 0.0


def resample(scheme, w, g):
    """Ancestor indices (ascending) of the normalised weights w, draws from g (definition §8)."""
    n = len(w)
    if scheme == "residual":
        counts = np.floor(n * w).astype(np.int64)
        work = n * w - np.floor(n * w)
        R = n - int(counts.sum())
        if R > 0:
            for i in _match(work, R, _seqsum(work), g, "multinomial"):
                counts[i] += 1
        return np.repeat(np.arange(n), counts)
    return _match(w, n, 1.0, g, scheme)


def _match(w, m, total, g, scheme):
    n = len(w)
    positive = np.nonzero(w > 0.0)[0]
    last = int(positive[-1]) if len(positive) and positive[-1] > 0 else 0
    if scheme == "multinomial":
        E = [-math.log(g.uniform()) for _ in range(m + 1)]
        Sm = _seqsum(np.array(E))
        pos = np.cumsum(np.array(E[:m])) / Sm
    elif scheme == "systematic":
        u = g.uniform()
        pos = (np.arange(m) + u) * (1.0 / m)
    else:
        pos = (np.arange(m) + np.array([g.uniform() for _ in range(m)])) * (1.0 / m)
    pos = pos * total
    idx = np.empty(m, dtype=np.int64)
    i, c = 0, w[0]
    for k in range(m):
        p = pos[k]
        while p >= c and i < last:
            i += 1
            c += w[i]
        idx[k] = i
    return idx


class PF:
    def __init__(self, f, h, G, Q, R, x0, P0, particles=1000, resampling="systematic",
                 ess_threshold=0.5):
        self.f, self.h = f, h
        self.np = int(particles)
        self.scheme, self.threshold = resampling, float(ess_threshold) * self.np
        self.x0 = np.array(x0, dtype=float)
        self.L0, self.Lr = psd_factor(P0), psd_factor(R)
        self.GLq = np.atleast_2d(G) @ psd_factor(Q)
        self.nx, self.ny, self.nw = len(self.x0), self.Lr.shape[0], self.GLq.shape[1]
        self.zig = Ziggurat()

    def reset(self, g):
        self.g = g
        n = np.array([[self.zig.normal(g) for _ in range(self.nx)] for _ in range(self.np)])
        self.X = _lower_mul(self.L0, n, np.tile(self.x0, (self.np, 1)))
        self.logw = np.zeros(self.np)
        self.ess_sum, self.steps, self.resamplings = 0.0, 0, 0

    def update(self, y, inp):
        L, ny = self.Lr, self.ny
        lw = np.empty(self.np)
        for i in range(self.np):
            yi = np.array(self.h(self.X[i], inp), dtype=float)
            q = 0.0
            a = np.empty(ny)
            for r in range(ny):
                v = y[r] - yi[r]
                for k in range(r):
                    v -= L[r, k] * a[k]
                v /= L[r, r]
                a[r] = v
                q += v * v
            x = self.logw[i] - 0.5 * q
            lw[i] = x if math.isfinite(x) else -math.inf
        m = float(np.max(lw))
        if not m > -math.inf:
            raise RuntimeError("every particle's weight is zero or not finite")
        w = np.array([vexp(v - m) for v in lw])
        s = _seqsum(w)
        lsum, inv = m + math.log(s), 1.0 / s
        w = w * inv
        self.logw = lw - lsum
        ess = 1.0 / _seqsum(w * w)
        self.ess_sum += ess
        self.steps += 1
        if ess < self.threshold:
            self.X = self.X[resample(self.scheme, w, self.g)]
            w = np.full(self.np, 1.0 / self.np)
            self.logw = np.zeros(self.np)
            self.resamplings += 1
        mean = np.array([_seqsum(w * self.X[:, j]) for j in range(self.nx)])
        P = np.empty((self.nx, self.nx))
        for a_ in range(self.nx):
            for b in range(a_, self.nx):
                P[a_, b] = P[b, a_] = _seqsum(w * (self.X[:, a_] - mean[a_]) *
                                              (self.X[:, b] - mean[b]))
        return mean, P

    def predict(self, inp):
        Xn = np.array([self.f(self.X[i], inp) for i in range(self.np)], dtype=float)
        n = np.array([[self.zig.normal(self.g) for _ in range(self.nw)] for _ in range(self.np)])
        self.X = _lower_mul(self.GLq, n, Xn)


def _lower_mul(L, n, base):
    """Rows base_i + L n_i, the terms added to base in the order of the columns of L."""
    out = np.array(base, dtype=float)
    for j in range(L.shape[0]):
        for k in range(L.shape[1]):
            out[:, j] = out[:, j] + L[j, k] * n[:, k]
    return out
