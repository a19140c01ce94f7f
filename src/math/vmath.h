/**
 * @file vmath.h
 * @brief exp, cosh and tanh over arrays, for the particle filter (docs/definition.md §8.2).
 *
 * The particle filter evaluates one exp per particle (its weight) and, on the joint, one cosh
 * and one tanh (the friction of each particle's motor velocity) at every sample: with the C
 * library's functions, one call per value, they were more than half of its time. These give
 * the same functions to within 1.05 (exp), 1.5 (cosh) and 1.5 (tanh) units in the last place
 * (test_vmath measures them against long double) by one exactly defined sequence of IEEE double operations, so that an independent
 * implementation reproduces them bit for bit, on every x86-64 processor (the C library's own
 * results depend on the processor it picks its code for):
 *
 * - E(a), |a| <= 708: k = (a·L + S) − S with L the double nearest 1/ln 2 and S = 1.5·2⁵² (a·L
 *   rounded to an integer, ties to even); r = (a − k·C1) − k·C2 (C1 + C2 = ln 2, C1 with 33
 *   significant bits, so k·C1 is exact); r2 = r·r; P(r) = c2 + c3·r + … + c13·r¹¹ with
 *   c_j = 1/j! (the double nearest it) by Estrin's scheme; E = (1 + (r + r2·P))·2^k.
 * - expm1 M(b), 1.1 <= b <= 44: k, r, r2, P as above; s = 2^k; M = s·(r + r2·P) + (s − 1).
 * - tanh on |x| < 0.55: its Taylor series to x³⁷, x + x·(s·R(s)), s = x·x, R by Estrin's
 *   scheme.
 * The exact order of every operation is docs/definition.md §8.2's.
 *
 * The portable loops and the AVX2 kernels (math/avx2.h; chosen at run time) give the same bits.
 * Arguments outside these ranges take the C library's function (x > 708 or NaN for exp, ...):
 * rare in a filter, and exactly what the C library returns.
 */
#ifndef EILC_VMATH_H
#define EILC_VMATH_H

#include <stdbool.h>
#include <stddef.h>

/** The three functions. */
typedef enum {
    EILC_VEXP,  ///< y = exp(x): 0 below −746, E(x) for |x| <= 708, else the C library's exp
    EILC_VCOSH, ///< y = cosh(x) = 0.5·E(|x|) + 0.5/E(|x|) for |x| <= 708, else the C library's
    EILC_VTANH, ///< y = ±(|x| + |x|·(s·R(s))) for |x| < 0.55, else ±(1 − 2/(t + 2)) with
                ///< t = M(min(2|x|, 44)); ± the sign of x (±0 kept); NaN gives NaN
} eilc_vfun;

/** y[i] = fun(x[i]) for i < n; y may be x (in place). Chooses the AVX2 kernel where the
 *  processor has it (the same bits either way). */
void eilc_vmath(eilc_vfun fun, const double *x, double *y, size_t n);

/** eilc_vmath, and the sum ((0 + y[0]) + y[1]) + ... + y[n−1] in index order, in the same pass
 *  (the particle filter's Σ w_i). */
double eilc_vmath_sum(eilc_vfun fun, const double *x, double *y, size_t n);

/** The same by the portable loop, then the sum (the tests' reference). */
double eilc_vmath_sum_portable(eilc_vfun fun, const double *x, double *y, size_t n);

/** The portable loop alone (the definition; the tests' reference for the kernel). */
void eilc_vmath_portable(eilc_vfun fun, const double *x, double *y, size_t n);

/** The AVX2 kernel alone: false (and y untouched) when this build or processor has none. */
bool eilc_vmath_avx2(eilc_vfun fun, const double *x, double *y, size_t n);

#endif
