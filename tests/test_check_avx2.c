/* The update's optimality check on the joint's loop (eilc_ilc_check_optimality_kernel): the
 * AVX2 kernel (four impulse responses a register) and the portable pass (one at a time) must
 * return the same ratio, bit for bit, and the same worst sample *at. No tolerance: a lane whose
 * operations came in another order, a contraction to a fused multiply-add, a product added
 * that the pattern leaves out (the sign of a zero, Inf 0), or an impulse that receives
 * something before its sample changes the ratio in some of the random cases.
 *
 * The random systems have the joint's pattern (eilc_ltv_joint_pattern: A(t) with its four
 * zeros, B = (0, 0, 0, b), C = (c, 0, 0, 0)), A(t) stored densely, constant, or compactly (a
 * few entries varying, read through the loop over terms or through A_form, as the joint's
 * loop is), B and C varying or constant, 1 to 1000 samples, 1 to 9 check samples; entries of
 * every size (+-0, 1e-300, 1e150) and, in some cases, non-finite values in A(t), b, c, U, e
 * just before, at and just after the check's samples j (where an impulse starts: before it, the
 * portable pass ignores a(t); at it, the impulse's state is B(j) e_l), or anywhere. u_next is
 * the Riccati update's answer (eilc_riccati_update), or u plus a small, a large or no step,
 * so that the ratios are 0, small (a solution), of every size, and Inf. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "base/rng.h"
#include "ilc/ilc.h"
#include "ilc/riccati.h"
#include "math/avx2.h"
#include "math/linalg.h"

enum { NMAX = 1000, SMAX = 9 };

/* The same double: both NaN (C fixes no NaN's payload), or the same bits (+0 is not -0). */
static bool same_bits(double a, double b)
{
    uint64_t ba, bb;
    memcpy(&ba, &a, sizeof ba);
    memcpy(&bb, &b, sizeof bb);
    return ba == bb || (a != a && b != b);
}

/* Inf, -Inf or NaN */
static double nonfinite(eilc_rng *g)
{
    const double nf[3] = {INFINITY, -INFINITY, NAN};
    return nf[(int)(3.0 * eilc_rng_uniform(g)) % 3];
}

/* A number of a random size, scale N(0, 1) mostly; with the probabilities of `odds`, +0, -0,
 * a tiny or a huge one, or (when bad) a non-finite one */
static double random_entry(eilc_rng *g, double scale, bool bad)
{
    static const double odds[5] = {0.03, 0.03, 0.02, 0.02, 0.005};
    const double x = scale * eilc_rng_normal(g);
    double r = eilc_rng_uniform(g);
    int k = 0;
    while (k < 5 && r >= odds[k])
        r -= odds[k++];
    switch (k) {
    case 0:
        return 0.0;
    case 1:
        return -0.0;
    case 2:
        return 1e-300 * x;
    case 3:
        return 1e150 * x;
    case 4:
        return bad ? nonfinite(g) : x;
    default:
        return x;
    }
}

/* the entries of A(t) a compact system varies (none of them a zero of the pattern) */
static const eilc_ltv_term terms[] = {
    {.idx = 2, .var = 0, .sign = -1.0},
    {.idx = 6, .var = 0, .sign = 1.0},
    {.idx = 3, .var = 1, .sign = 1.0},
    {.idx = 15, .var = 2, .sign = 1.0},
};

/* terms written out */
static void form_A(const double *A0, const double *v, double *a)
{
    a[2] = A0[2] + -1.0 * v[0];
    a[6] = A0[6] + 1.0 * v[0];
    a[3] = A0[3] + 1.0 * v[1];
    a[15] = A0[15] + 1.0 * v[2];
}

/* The system's storage and the check's inputs */
typedef struct {
    double A[16 * NMAX], Av[3 * NMAX], B[4 * NMAX], C[4 * NMAX];
    double U[NMAX], e[NMAX], u[NMAX], un[NMAX];
} check_case;

/* Puts x at a random place of sample t's inputs (A(t), b, c, U, e): t's own A(t), B(t), C(t)
 * when they vary (a constant one would make every sample non-finite) */
static void spoil(eilc_rng *g, check_case *cc, const eilc_ltv *sys, long t, double x)
{
    const int where = (int)(5.0 * eilc_rng_uniform(g)) % 5;
    if (where == 0 && sys->Av)
        cc->Av[3 * t + (int)(3.0 * eilc_rng_uniform(g)) % 3] = x;
    else if (where == 0 && sys->sA) {
        int i, j;
        do {
            i = (int)(4.0 * eilc_rng_uniform(g)) % 4;
            j = (int)(4.0 * eilc_rng_uniform(g)) % 4;
        } while (EILC_JOINT_A_ZERO(i, j));
        cc->A[16 * t + 4 * j + i] = x;
    } else if (where == 1 && sys->sB)
        cc->B[4 * t + 3] = x;
    else if (where == 2 && sys->sC)
        cc->C[4 * t] = x;
    else if (where == 3)
        cc->U[t] = x;
    else
        cc->e[t] = x;
}

/* A(t) of the pattern (its zeros now and then -0): the first two rows near the Euler step's
 * (1, Ts) when not wild, the last two random */
static void random_A(eilc_rng *g, bool wild, bool bad, double *A)
{
    for (int k = 0; k < 16; k++) {
        const int i = k % 4, j = k / 4;
        if (EILC_JOINT_A_ZERO(i, j)) {
            A[k] = eilc_rng_uniform(g) < 0.2 ? -0.0 : 0.0;
            continue;
        }
        const double v = wild ? random_entry(g, 0.5, bad) : 0.5 * eilc_rng_normal(g);
        A[k] = wild || i >= 2 ? v : i == j ? 1.0 : 1e-3 * v;
    }
}

/* A random case of the joint's pattern over N samples (samples check samples). kind 0: all
 * O(1); 1: entries of every size; 2: and non-finite ones near the check's samples; 3: and
 * anywhere. */
static void random_case(eilc_rng *g, long N, int samples, int kind, check_case *cc,
                        eilc_ltv *sys)
{
    const bool wild = kind >= 1, bad = kind == 3;
    const int store = (int)(4.0 * eilc_rng_uniform(g)) % 4; /* dense, constant, compact x 2 */
    const bool cB = eilc_rng_uniform(g) < 0.3, cC = eilc_rng_uniform(g) < 0.3;
    const long NA = store == 1 || store >= 2 ? 1 : N;
    for (long t = 0; t < N; t++) {
        random_A(g, wild, bad, cc->A + 16 * t);
        for (int k = 0; k < 3; k++)
            cc->Av[3 * t + k] = wild ? random_entry(g, 0.3, bad) : 0.3 * eilc_rng_normal(g);
        for (int i = 0; i < 4; i++) /* the pattern's zeros, now and then -0 */
            cc->B[4 * t + i] = cc->C[4 * t + i] = eilc_rng_uniform(g) < 0.2 ? -0.0 : 0.0;
        cc->B[4 * t + 3] = wild ? random_entry(g, 1.0, bad) : eilc_rng_normal(g);
        cc->C[4 * t] = wild ? random_entry(g, 1.0, bad) : eilc_rng_normal(g);
        cc->U[t] = wild ? random_entry(g, 3.0, bad) : exp(2.3 * eilc_rng_uniform(g));
        cc->e[t] = wild ? random_entry(g, 1e-2, bad) : 1e-2 * eilc_rng_normal(g);
        cc->u[t] = wild ? random_entry(g, 1e-2, bad) : 1e-2 * eilc_rng_normal(g);
    }
    /* u_next: u, or u plus a small or a large step */
    const double r = eilc_rng_uniform(g), step = r < 0.2 ? 0.0 : r < 0.6 ? 1e-9 : 1e-2;
    for (long t = 0; t < N; t++)
        cc->un[t] = cc->u[t] + step * eilc_rng_normal(g);
    *sys = (eilc_ltv){.N = N, .n = 4, .nu = 1, .nz = 1, .A = cc->A, .sA = NA > 1 ? 16 : 0,
                      .B = cc->B, .sB = cB ? 0 : 4, .C = cc->C, .sC = cC ? 0 : 4};
    if (store >= 2) {
        sys->Av = cc->Av;
        sys->nAv = 3;
        sys->nterms = (int)(sizeof terms / sizeof terms[0]);
        sys->terms = terms;
        sys->A_form = store == 3 ? form_A : NULL;
    }
    /* non-finite inputs just before, at or after the check's samples j (computed here as
     * eilc_ilc_check_optimality_kernel documents them: sample s at ((s + 1/2) N / samples)) */
    if (kind == 2)
        for (int s = 0; s < samples; s++) {
            const long j = (long)(((double)s + 0.5) * (double)N / (double)samples);
            const long t = j + (long)(3.0 * eilc_rng_uniform(g)) % 3 - 1;
            if (t >= 0 && t < N && eilc_rng_uniform(g) < 0.5)
                spoil(g, cc, sys, t, nonfinite(g));
        }
}

static void test_dispatch(void **state)
{
    (void)state;
#if EILC_HAVE_AVX2
    const bool has = __builtin_cpu_supports("avx2");
#else
    const bool has = false;
#endif
    assert_int_equal(eilc_ilc_check_avx2(), has);
}

/* 40000 random cases (a tenth of them with 200 to 1000 samples), both kernels, and the entry
 * point (which takes the AVX2 one): the same ratio bits and the same *at; each outcome (0, a
 * ratio below the refusal threshold, above it, Inf) met often. */
static void test_kernels_same_bits(void **state)
{
    (void)state;
    if (!eilc_ilc_check_avx2())
        skip();
    eilc_rng g;
    eilc_rng_stream(&g, 2025, 11, 0);
    static check_case cc;
    eilc_riccati_ws rws;
    assert_int_equal(eilc_riccati_ws_alloc(&rws, NMAX, 4, 1, 1), EILC_OK);
    double *work = NULL;
    size_t have = 0;
    long zero = 0, small = 0, large = 0, inf = 0;
    for (long c = 0; c < 40000; c++) {
        const long N = c % 10 == 0 ? 200 + (long)(801.0 * eilc_rng_uniform(&g)) % 801
                                   : 1 + (long)(60.0 * eilc_rng_uniform(&g)) % 60;
        const int samples = c % 3 == 0 ? 1 + (int)(SMAX * eilc_rng_uniform(&g)) % SMAX : 4;
        const int kind = (int)(4.0 * eilc_rng_uniform(&g)) % 4;
        eilc_ltv sys;
        random_case(&g, N, samples, kind, &cc, &sys);
        if (!eilc_ltv_joint_pattern(&sys))
            fail_msg("case %ld: not the joint's pattern", c);
        const size_t need = eilc_ilc_check_work_size(&sys);
        if (need > have) {
            eilc_free(work);
            work = eilc_alloc(need);
            have = need;
        }
        const double r = eilc_rng_uniform(&g);
        const double Wu = r < 0.1 ? 0.0 : pow(10.0, -6.0 + 8.0 * eilc_rng_uniform(&g));
        const double lambda = r > 0.9 ? 0.0 : pow(10.0, -6.0 + 8.0 * eilc_rng_uniform(&g));
        const double *U = c % 5 == 0 ? NULL : cc.U; /* now and then no weights (U = I) */
        if (eilc_rng_uniform(&g) < 0.3) /* a solution, the solver's (where it gives one) */
            (void)eilc_riccati_update(&rws, &sys, U, cc.e, cc.u, &Wu, lambda, cc.un, NULL);
        else if (eilc_rng_uniform(&g) < 0.05) /* no error, no step: g = 0 */
            for (long t = 0; t < N; t++)
                cc.e[t] = cc.u[t] = cc.un[t] = 0.0;
        long at_a = -1, at_p = -2, at_d = -3;
        const double ra = eilc_ilc_check_optimality_kernel(&sys, U, cc.e, cc.u, cc.un, &Wu,
                                                           lambda, samples, &at_a, work, true);
        const double rp = eilc_ilc_check_optimality_kernel(&sys, U, cc.e, cc.u, cc.un, &Wu,
                                                           lambda, samples, &at_p, work, false);
        const double rd = eilc_ilc_check_optimality(&sys, U, cc.e, cc.u, cc.un, &Wu, lambda,
                                                    samples, &at_d, work);
        if (!same_bits(ra, rp) || at_a != at_p)
            fail_msg("case %ld (N %ld, %d samples, kind %d): AVX2 %a at %ld, portable %a at %ld",
                     c, N, samples, kind, ra, at_a, rp, at_p);
        if (!same_bits(rd, ra) || at_d != at_a)
            fail_msg("case %ld: entry point %a at %ld, AVX2 %a at %ld", c, rd, at_d, ra, at_a);
        zero += rp == 0.0;
        small += rp > 0.0 && rp <= EILC_OPTIMALITY_RATIO_MAX;
        large += rp > EILC_OPTIMALITY_RATIO_MAX && isfinite(rp);
        inf += isinf(rp);
    }
    eilc_free(work);
    eilc_riccati_ws_free(&rws);
    print_message("ratio 0: %ld, in (0, 1e6]: %ld, above: %ld, Inf: %ld\n", zero, small, large,
                  inf);
    /* each outcome was met, often (fixed seed) */
    assert_true(zero > 1000 && small > 1000 && large > 1000 && inf > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dispatch),
        cmocka_unit_test(test_kernels_same_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
