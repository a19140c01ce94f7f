/* exp, cosh and tanh over arrays by one exactly defined sequence of double operations
 * (vmath.h; docs/definition.md §8.2): Cody–Waite reduction by ln 2 and the Taylor polynomial of
 * degree 13 on |r| <= ln 2 / 2 (its remainder r¹⁴/14! is below 0.05 units in the last place),
 * evaluated by Estrin's scheme (a chain of 4 dependent multiply-adds instead of Horner's 11: the
 * kernels are bound by that latency), and the AVX2 kernels that do the same per lane. */
#include "math/vmath.h"

#include "math/avx2.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#if EILC_HAVE_AVX2
#include <immintrin.h>
#endif

/* L = 1/ln 2 (nearest double); S = 1.5·2⁵²: (v + S) − S rounds v to an integer (|v| < 2⁵¹),
 * and the low bits of v + S are that integer; C1 + C2 = ln 2, C1 = 0x1.62e42feep-1 has 33
 * significant bits so that k·C1 is exact for |k| < 2²⁰. */
#define VM_L 0x1.71547652b82fep0
#define VM_S 0x1.8p52
#define VM_C1 0x1.62e42feep-1
#define VM_C2 0x1.a39ef35793c76p-33
/* the normal range of E (|k| <= 1021: 2^k and E·2^k are normal), tanh's saturation (t + 2
 * rounds to t beyond: 1 − 2/(t + 2) is 1) and exp's underflow to +0 */
#define VM_EXP_MAX 708.0
#define VM_TANH_ARG_MAX 44.0
#define VM_EXP_ZERO (-746.0)

/* c_j = 1/j!, each the double nearest it (j! is exact in a double up to 13!) */
#define VM_C2P (1.0 / 2.0)
#define VM_C3P (1.0 / 6.0)
#define VM_C4P (1.0 / 24.0)
#define VM_C5P (1.0 / 120.0)
#define VM_C6P (1.0 / 720.0)
#define VM_C7P (1.0 / 5040.0)
#define VM_C8P (1.0 / 40320.0)
#define VM_C9P (1.0 / 362880.0)
#define VM_C10P (1.0 / 3628800.0)
#define VM_C11P (1.0 / 39916800.0)
#define VM_C12P (1.0 / 479001600.0)
#define VM_C13P (1.0 / 6227020800.0)

/* P(r) = c2 + c3 r + ... + c13 r^11 by Estrin's scheme (pairs, then powers r², r⁴, r⁸: a
 * short chain of dependent operations, so that the lanes' latencies overlap), so that
 * exp(r) = 1 + r + r² P(r); r2 = r·r given; one body for the scalar and the vector type T */
#define VM_EXP_P(T, r, r2, P)                                                                      \
    do {                                                                                           \
        const T r4_ = (r2) * (r2), r8_ = r4_ * r4_;                                                \
        const T q0_ = VM_C2P + VM_C3P * (r), q1_ = VM_C4P + VM_C5P * (r);                          \
        const T q2_ = VM_C6P + VM_C7P * (r), q3_ = VM_C8P + VM_C9P * (r);                          \
        const T q4_ = VM_C10P + VM_C11P * (r), q5_ = VM_C12P + VM_C13P * (r);                      \
        const T s0_ = q0_ + q1_ * (r2), s1_ = q2_ + q3_ * (r2), s2_ = q4_ + q5_ * (r2);            \
        P = (s0_ + s1_ * r4_) + s2_ * r8_;                                                         \
    } while (0)

/* The reduction of a (definition §8.2), for the scalar and the vector type T: declares v
 * (a·L + S, whose low bits are k), r = (a − k·C1) − k·C2, r2 = r·r and P = P(r). */
#define VM_REDUCE(T, a, v, r, r2, P)                                                               \
    const T v = (a) * VM_L + VM_S, k_##v = v - VM_S;                                               \
    const T r = ((a) - k_##v * VM_C1) - k_##v * VM_C2, r2 = r * r;                                 \
    T P;                                                                                           \
    VM_EXP_P(T, r, r2, P)

/* tanh's Taylor coefficients: T_j, the coefficient of x^j, is the double nearest
 * 2^2n (2^2n - 1) B_2n / (2n)! for j = 2n - 1 (B the Bernoulli numbers), j = 3 ... 37: on
 * |x| < 0.55 the series' remainder is below 0.05 ulp */
#define VM_TANH_POLY_MAX 0.55
#define VM_T3 (-0x1.5555555555555p-2)
#define VM_T5 0x1.1111111111111p-3
#define VM_T7 (-0x1.ba1ba1ba1ba1cp-5)
#define VM_T9 0x1.664f4882c10fap-6
#define VM_T11 (-0x1.226e355e6c23dp-7)
#define VM_T13 0x1.d6d3d0e157de0p-9
#define VM_T15 (-0x1.7da36452b75e3p-10)
#define VM_T17 0x1.3558248036744p-11
#define VM_T19 (-0x1.f57d7734d1664p-13)
#define VM_T21 0x1.967e18afcafadp-14
#define VM_T23 (-0x1.497d8eea25259p-15)
#define VM_T25 0x1.0b132d39a6050p-16
#define VM_T27 (-0x1.b0f72d3ee24e9p-18)
#define VM_T29 0x1.5ef2da474e5b7p-19
#define VM_T31 (-0x1.1c77df95c1c0dp-20)
#define VM_T33 0x1.cd299de4ae6bbp-22
#define VM_T35 (-0x1.75cde6563fed9p-23)
#define VM_T37 0x1.2efe8db3aff1fp-24

/* R(s) = T3 + T5 s + ... + T37 s^17 by Estrin's scheme (pairs, then s², s⁴, s⁸, s¹⁶; s = x²),
 * so that tanh x = x + x (s R(s)); one body for the scalar and the vector type T */
#define VM_TANH_R(T, s, R)                                                                         \
    do {                                                                                           \
        const T s2_ = (s) * (s), s4_ = s2_ * s2_, s8_ = s4_ * s4_, s16_ = s8_ * s8_;               \
        const T p0_ = VM_T3 + VM_T5 * (s), p1_ = VM_T7 + VM_T9 * (s);                              \
        const T p2_ = VM_T11 + VM_T13 * (s), p3_ = VM_T15 + VM_T17 * (s);                          \
        const T p4_ = VM_T19 + VM_T21 * (s), p5_ = VM_T23 + VM_T25 * (s);                          \
        const T p6_ = VM_T27 + VM_T29 * (s), p7_ = VM_T31 + VM_T33 * (s);                          \
        const T p8_ = VM_T35 + VM_T37 * (s);                                                       \
        const T u0_ = p0_ + p1_ * s2_, u1_ = p2_ + p3_ * s2_;                                      \
        const T u2_ = p4_ + p5_ * s2_, u3_ = p6_ + p7_ * s2_;                                      \
        const T v0_ = u0_ + u1_ * s4_, v1_ = u2_ + u3_ * s4_;                                      \
        R = (v0_ + v1_ * s8_) + p8_ * s16_;                                                        \
    } while (0)

/* ---- the portable definition ---- */

/* 2^k from v = a·L + S (k = v − S): the exponent field k + 1023 (|k| <= 1023) */
static inline double pow2_of(double v)
{
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    b = (b + 1023u) << 52;
    double s;
    memcpy(&s, &b, sizeof s);
    return s;
}

/* E(a) = exp(a), |a| <= 708 */
static inline double exp_core(double a)
{
    VM_REDUCE(double, a, v, r, r2, P);
    return (1.0 + (r + r2 * P)) * pow2_of(v);
}

/* M(b) = exp(b) − 1, 1.1 <= b <= 44 */
static inline double expm1_core(double b)
{
    VM_REDUCE(double, b, v, r, r2, P);
    const double s = pow2_of(v);
    return s * (r + r2 * P) + (s - 1.0);
}

static double exp1(double x)
{
    if (x < VM_EXP_ZERO)
        return 0.0;
    if (!(fabs(x) <= VM_EXP_MAX))
        return exp(x);
    return exp_core(x);
}

static double cosh1(double x)
{
    const double a = fabs(x);
    if (!(a <= VM_EXP_MAX))
        return cosh(x);
    const double e = exp_core(a);
    return 0.5 * e + 0.5 / e;
}

static double tanh1(double x)
{
    if (isnan(x))
        return x;
    const double a = fabs(x);
    double y;
    if (a < VM_TANH_POLY_MAX) {
        const double sq = a * a;
        double R;
        VM_TANH_R(double, sq, R);
        y = a + a * (sq * R);
    } else {
        const double b = 2.0 * a < VM_TANH_ARG_MAX ? 2.0 * a : VM_TANH_ARG_MAX;
        const double t = expm1_core(b);
        y = 1.0 - 2.0 / (t + 2.0);
    }
    return copysign(y, x);
}

void eilc_vmath_portable(eilc_vfun fun, const double *x, double *y, size_t n)
{
    switch (fun) {
    case EILC_VEXP:
        for (size_t i = 0; i < n; i++)
            y[i] = exp1(x[i]);
        break;
    case EILC_VCOSH:
        for (size_t i = 0; i < n; i++)
            y[i] = cosh1(x[i]);
        break;
    case EILC_VTANH:
        for (size_t i = 0; i < n; i++)
            y[i] = tanh1(x[i]);
        break;
    }
}

/* ---- the AVX2 kernels: each lane the portable operations, in their order ---- */
#if EILC_HAVE_AVX2

/* four unsigned 64-bit lanes: the exponent field's arithmetic wraps as pow2_of's does */
typedef unsigned long long vm_bits __attribute__((vector_size(32)));

EILC_AVX2_INLINE eilc_quad quad_pow2_of(eilc_quad v)
{
    const vm_bits bias = {1023u, 1023u, 1023u, 1023u};
    return (eilc_quad)(((vm_bits)v + bias) << 52);
}

EILC_AVX2_INLINE eilc_quad quad_exp_core(eilc_quad a)
{
    VM_REDUCE(eilc_quad, a, v, r, r2, P);
    return (1.0 + (r + r2 * P)) * quad_pow2_of(v);
}

EILC_AVX2_INLINE eilc_quad quad_expm1_core(eilc_quad b)
{
    VM_REDUCE(eilc_quad, b, v, r, r2, P);
    const eilc_quad s = quad_pow2_of(v);
    return s * (r + r2 * P) + (s - 1.0);
}

/* whether some lane of m is true: its sign bits, one instruction (vmovmskpd) */
EILC_AVX2_INLINE bool quad_any(eilc_quad_mask m)
{
    return _mm256_movemask_pd((__m256d)m) != 0;
}

/* exp (even = false) or cosh (even = true) of four lanes by the core (lanes beyond its range
 * hold anything: the kernel replaces them) */
EILC_AVX2_INLINE eilc_quad quad_exp_family(eilc_quad xv, const bool even)
{
    const eilc_quad half = eilc_quad_splat(0.5);
    const eilc_quad e = quad_exp_core(even ? eilc_quad_abs(xv) : xv);
    return even ? half * e + half / e : e;
}

/* tanh of four lanes (NaN kept) */
EILC_AVX2_INLINE eilc_quad quad_tanh(eilc_quad xv)
{
    const long long sign = (long long)0x8000000000000000ULL;
    const eilc_quad_mask sgn = {sign, sign, sign, sign};
    const eilc_quad one = eilc_quad_splat(1.0), two = eilc_quad_splat(2.0);
    const eilc_quad cap = eilc_quad_splat(VM_TANH_ARG_MAX);
    const eilc_quad a = eilc_quad_abs(xv), a2 = two * a;
    const eilc_quad t = quad_expm1_core(eilc_quad_select(a2 < cap, a2, cap));
    eilc_quad m = one - two / (t + two);
    const eilc_quad_mask small = a < VM_TANH_POLY_MAX;
    if (quad_any(small)) { /* the series, where some lane needs it */
        const eilc_quad sq = a * a;
        eilc_quad R;
        VM_TANH_R(eilc_quad, sq, R);
        m = eilc_quad_select(small, a + a * (sq * R), m);
    }
    /* copysign: the magnitude's bits with x's sign bit */
    const eilc_quad r = (eilc_quad)(((eilc_quad_mask)m & ~sgn) | ((eilc_quad_mask)xv & sgn));
    return eilc_quad_select(xv != xv, xv, r);
}

/* y = fun(x) eight at a time (two independent quads, so that their latencies overlap), then
 * four, then one by one; exp's and cosh's lanes beyond the core's range (and NaN) take the
 * portable scalar, which calls the C library as the portable loop does. With `summed`, also
 * ((0 + y_0) + y_1) + ... in the same pass (its chain of additions runs beside the next values'
 * arithmetic instead of after it). */
EILC_AVX2_INLINE double kernel(eilc_vfun fun, const double *x, double *y, size_t n,
                               const bool summed)
{
    const bool even = fun == EILC_VCOSH;
    const eilc_quad lim = eilc_quad_splat(VM_EXP_MAX);
    double sum = 0.0;
    size_t i = 0;
    for (; i + 4 <= n;) {
        const size_t nq = i + 8 <= n ? 2 : 1;
        eilc_quad xv[2], r[2];
        for (size_t h = 0; h < nq; h++)
            xv[h] = eilc_quad_load(x + i + 4 * h);
        for (size_t h = 0; h < nq; h++)
            r[h] = fun == EILC_VTANH ? quad_tanh(xv[h]) : quad_exp_family(xv[h], even);
        for (size_t h = 0; h < nq; h++, i += 4) {
            if (fun != EILC_VTANH) {
                const eilc_quad_mask in = eilc_quad_abs(xv[h]) <= lim;
                if (quad_any(~in))
                    for (int l = 0; l < 4; l++)
                        if (!in[l])
                            r[h][l] = even ? cosh1(xv[h][l]) : exp1(xv[h][l]);
            }
            eilc_quad_store(y + i, r[h]);
            if (summed)
                sum = (((sum + r[h][0]) + r[h][1]) + r[h][2]) + r[h][3];
        }
    }
    for (; i < n; i++) {
        y[i] = fun == EILC_VTANH ? tanh1(x[i]) : even ? cosh1(x[i]) : exp1(x[i]);
        if (summed)
            sum += y[i];
    }
    return sum;
}

EILC_AVX2 double exp_avx2(const double *x, double *y, size_t n, bool summed)
{
    return summed ? kernel(EILC_VEXP, x, y, n, true) : kernel(EILC_VEXP, x, y, n, false);
}

EILC_AVX2 double cosh_avx2(const double *x, double *y, size_t n, bool summed)
{
    return summed ? kernel(EILC_VCOSH, x, y, n, true) : kernel(EILC_VCOSH, x, y, n, false);
}

EILC_AVX2 double tanh_avx2(const double *x, double *y, size_t n, bool summed)
{
    return summed ? kernel(EILC_VTANH, x, y, n, true) : kernel(EILC_VTANH, x, y, n, false);
}

/* the AVX2 kernel, or false where there is none; *sum (if asked) the values' sum */
static bool avx2_run(eilc_vfun fun, const double *x, double *y, size_t n, double *sum)
{
    if (!eilc_avx2_available())
        return false;
    double s = 0.0;
    switch (fun) {
    case EILC_VEXP:
        s = exp_avx2(x, y, n, sum != NULL);
        break;
    case EILC_VCOSH:
        s = cosh_avx2(x, y, n, sum != NULL);
        break;
    case EILC_VTANH:
        s = tanh_avx2(x, y, n, sum != NULL);
        break;
    }
    if (sum)
        *sum = s;
    return true;
}

#else

static bool avx2_run(eilc_vfun fun, const double *x, double *y, size_t n, double *sum)
{
    (void)fun;
    (void)x;
    (void)y;
    (void)n;
    (void)sum;
    return false;
}

#endif

bool eilc_vmath_avx2(eilc_vfun fun, const double *x, double *y, size_t n)
{
    return avx2_run(fun, x, y, n, NULL);
}

void eilc_vmath(eilc_vfun fun, const double *x, double *y, size_t n)
{
    if (!avx2_run(fun, x, y, n, NULL))
        eilc_vmath_portable(fun, x, y, n);
}

double eilc_vmath_sum(eilc_vfun fun, const double *x, double *y, size_t n)
{
    double sum = 0.0;
    if (avx2_run(fun, x, y, n, &sum))
        return sum;
    eilc_vmath_portable(fun, x, y, n);
    for (size_t i = 0; i < n; i++)
        sum += y[i];
    return sum;
}

double eilc_vmath_sum_portable(eilc_vfun fun, const double *x, double *y, size_t n)
{
    eilc_vmath_portable(fun, x, y, n);
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        sum += y[i];
    return sum;
}
