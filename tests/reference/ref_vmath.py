"""The particle filter's exp, cosh and tanh (docs/definition.md §8.2), written from the definition
in Python floats (IEEE doubles, every operation rounded once, no fused multiply-add), for
ref_pf.py and for test_vmath, which compares them bit for bit with eilc's.

Run as a script: reads lines "fun x" (fun exp, cosh or tanh; x in C's or Python's hex float
form) from the file named by the first argument and writes "y" (Python's hex form) per line to
the second."""
import math
import sys
from fractions import Fraction

L = float.fromhex("0x1.71547652b82fep0")       # the double nearest 1/ln 2
S = float.fromhex("0x1.8p52")                  # 1.5 * 2^52
C1 = float.fromhex("0x1.62e42feep-1")          # ln 2, 33 significant bits
C2 = float.fromhex("0x1.a39ef35793c76p-33")    # ln 2 - C1
EXP_MAX, TANH_ARG_MAX, EXP_ZERO = 708.0, 44.0, -746.0
C = [1.0 / math.factorial(j) for j in range(14)]   # c_j = 1/j!, the double nearest it
TANH_POLY_MAX = 0.55


def _bernoulli(m):
    """B_0 .. B_m, exactly (B_1 = -1/2)."""
    b = [Fraction(1)]
    for n in range(1, m + 1):
        b.append(-sum(math.comb(n + 1, k) * b[k] for k in range(n)) / (n + 1))
    return b


_B = _bernoulli(38)
# T[n] = the double nearest the coefficient of x^(2n-1) of tanh's Taylor series,
# 2^2n (2^2n - 1) B_2n / (2n)!, n = 2 .. 19 (x^3 .. x^37)
T = {n: float(Fraction(4 ** n * (4 ** n - 1)) * _B[2 * n] / math.factorial(2 * n))
     for n in range(2, 20)}


def _reduce(a):
    """k = (a L + S) - S (an integer, ties to even), r = (a - k C1) - k C2, r2 = r r and
    P(r) = c2 + ... + c13 r^11 by Estrin's scheme."""
    k = (a * L + S) - S
    r = (a - k * C1) - k * C2
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    q = [C[j] + C[j + 1] * r for j in (2, 4, 6, 8, 10, 12)]
    s0, s1, s2 = q[0] + q[1] * r2, q[2] + q[3] * r2, q[4] + q[5] * r2
    return k, r, r2, (s0 + s1 * r4) + s2 * r8


def exp_core(a):
    """E(a) = (1 + (r + r2 P(r))) 2^k, |a| <= 708."""
    k, r, r2, p = _reduce(a)
    return (1.0 + (r + r2 * p)) * math.ldexp(1.0, int(k))


def expm1_core(b):
    """M(b) = s (r + r2 P(r)) + (s - 1), s = 2^k, 1.1 <= b <= 44."""
    k, r, r2, p = _reduce(b)
    s = math.ldexp(1.0, int(k))
    return s * (r + r2 * p) + (s - 1.0)


def _libm(f, x):
    """The C library's f (Python's math calls it), inf where Python raises on overflow."""
    try:
        return f(x)
    except OverflowError:
        return math.inf


def vexp(x):
    if x < EXP_ZERO:
        return 0.0
    if not abs(x) <= EXP_MAX:
        return _libm(math.exp, x)
    return exp_core(x)


def vcosh(x):
    a = abs(x)
    if not a <= EXP_MAX:
        return _libm(math.cosh, x)
    e = exp_core(a)
    return 0.5 * e + 0.5 / e


def vtanh(x):
    if math.isnan(x):
        return x
    a = abs(x)
    if a < TANH_POLY_MAX:
        s = a * a
        s2 = s * s
        s4 = s2 * s2
        s8 = s4 * s4
        s16 = s8 * s8
        p = [T[n] + T[n + 1] * s for n in range(2, 20, 2)]     # T3 + T5 s, ..., T35 + T37 s
        u = [p[0] + p[1] * s2, p[2] + p[3] * s2, p[4] + p[5] * s2, p[6] + p[7] * s2]
        v0, v1 = u[0] + u[1] * s4, u[2] + u[3] * s4
        R = (v0 + v1 * s8) + p[8] * s16
        y = a + a * (s * R)
    else:
        b = 2.0 * a if 2.0 * a < TANH_ARG_MAX else TANH_ARG_MAX
        t = expm1_core(b)
        y = 1.0 - 2.0 / (t + 2.0)
    return math.copysign(y, x)


FUNCS = {"exp": vexp, "cosh": vcosh, "tanh": vtanh}


def main(argv):
    with open(argv[1]) as src, open(argv[2], "w") as dst:
        for line in src:
            fun, x = line.split()
            dst.write(FUNCS[fun](float.fromhex(x)).hex() + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
