/* The Riccati update's two ways for the joint's loop (riccati.h, ws->avx2): the AVX2 kernels
 * (backward and forward pass, two pairs a register, A(t) formed in registers) and the portable
 * passes (a pair at a time) must give the same bits, and eilc_riccati_ws_alloc must choose the
 * AVX2 one exactly when the processor has it. Two workspaces, one with each, run
 * eilc_riccati_update on the same random systems of the joint's pattern
 * (eilc_ltv_joint_pattern: A(t) with its four zeros, B = (0, 0, 0, b), C = (c, 0, 0, 0)), with
 * entries of every size (+-0, 1e-300, 1e150 and more) and some not finite, weighted or not,
 * A(t) dense or compact (eilc_ltv.Av: through A_form or the loop over the terms); the status,
 * the message, u_next, the gains L, l, the Cholesky factors G, the guard's estimate (from
 * max|u_pert - u_next|, max|u_next| and lane 1's breakdown) and the perturbed gains'
 * differences dL, dE must be the same double for double: the same bits, or both NaN (C fixes
 * no NaN's payload). No tolerance: a lane whose operations came in another order, a
 * contraction to a fused multiply-add or a product added that the pattern leaves out (the sign
 * of a zero, Inf 0) changes some entry in a few thousand random cases (swapping the first two
 * subtractions of du(t) = -l - L xi in the forward kernel fails at case 25). test_kernels
 * compares the chosen kernel with a plain transcription of the recursion. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "base/rng.h"
#include "ilc/ilc.h"
#include "ilc/riccati.h"
#include "math/avx2.h"
#include "math/linalg.h"

enum { NMAX = 80 };

/* Both NaN (any payload), or the same bits (so +0 and -0 differ). */
static bool same_bits(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

static void expect_same(const char *what, long c, const double *avx, const double *portable,
                        long n)
{
    for (long i = 0; i < n; i++)
        if (!same_bits(avx[i], portable[i]))
            fail_msg("case %ld: %s[%ld]: AVX2 %a, portable %a", c, what, i, avx[i], portable[i]);
}

/* A number of a random size: mostly O(1) of either sign, sometimes +-0, tiny, huge or, when
 * bad, not finite */
static double random_entry(eilc_rng *g, double scale, bool bad)
{
    const double r = eilc_rng_uniform(g), x = scale * eilc_rng_normal(g);
    if (r < 0.03)
        return 0.0;
    if (r < 0.06)
        return -0.0;
    if (r < 0.08)
        return x * 1e-300;
    if (r < 0.10)
        return x * 1e150;
    if (bad && r < 0.11) {
        const double nf[3] = {INFINITY, -INFINITY, NAN};
        return nf[(int)(3.0 * eilc_rng_uniform(g)) % 3];
    }
    return x;
}

/* The system's storage: A(t) (dense, 16 a sample; or compact: A0, the numbers v(t) and the
 * entries that vary), B(t), C(t) */
typedef struct {
    double A[16 * NMAX], B[4 * NMAX], C[4 * NMAX];
    double U[NMAX], e[NMAX], u[NMAX];
    double v[4 * NMAX];
    eilc_ltv_term terms[8];
} joint_case;

/* the terms of the compact case being run, for compact_form */
static const eilc_ltv *form_sys;

/* an A_form of the system's own: the loop over its terms written out (lifted.h) */
static void compact_form(const double *A0, const double *v, double *a)
{
    for (int k = 0; k < form_sys->nterms; k++) {
        const eilc_ltv_term *e = &form_sys->terms[k];
        a[e->idx] = A0[e->idx] + e->sign * v[e->var];
    }
}

/* Make sys compact half the time: A0 = A(0), 0 to 8 of the 12 entries the pattern keeps vary
 * (one entry may be named twice: the last term counts) with nAv = 0 to 4 numbers a sample
 * (4: the kernels' general way through eilc_ltv_A), signs +-1, now and then another; v(t) like
 * the other entries; through A_form or the loop. */
static void random_compact(eilc_rng *g, bool wild, bool bad, joint_case *jc, eilc_ltv *sys)
{
    if (eilc_rng_uniform(g) < 0.5)
        return;
    const int nAv = (int)(5.0 * eilc_rng_uniform(g)) % 5;
    const int nterms = nAv == 0 ? 0 : (int)(9.0 * eilc_rng_uniform(g)) % 9;
    static const int kept[12] = {0, 2, 3, 5, 6, 7, 8, 10, 11, 13, 14, 15};
    for (int k = 0; k < nterms; k++) {
        const double r = eilc_rng_uniform(g);
        jc->terms[k] = (eilc_ltv_term){
            .idx = kept[(int)(12.0 * eilc_rng_uniform(g)) % 12],
            .var = (int)(nAv * eilc_rng_uniform(g)) % nAv,
            .sign = r < 0.45 ? 1.0 : r < 0.9 ? -1.0 : eilc_rng_normal(g)};
    }
    for (long i = 0; i < nAv * sys->N; i++)
        jc->v[i] = wild ? random_entry(g, 0.5, bad) : 0.5 * eilc_rng_normal(g);
    sys->sA = 0;
    sys->Av = jc->v;
    sys->nAv = nAv;
    sys->nterms = nterms;
    sys->terms = jc->terms;
    sys->A_form = eilc_rng_uniform(g) < 0.5 ? compact_form : NULL;
    form_sys = sys;
}

/* A random system of the joint's pattern over N samples: the first two rows of A(t) near the
 * Euler step's (1, Ts), its last two random; b, c, U(t), e, u random. kind 0: all O(1); kind 1:
 * entries of every size; kind 2: and some not finite. */
static void random_case(eilc_rng *g, long N, int kind, joint_case *jc, eilc_ltv *sys)
{
    const bool wild = kind >= 1, bad = kind == 2;
    for (long t = 0; t < N; t++) {
        double *A = jc->A + 16 * t;
        for (int j = 0; j < 4; j++)
            for (int i = 0; i < 4; i++) {
                double v = wild ? random_entry(g, 0.5, bad) : 0.5 * eilc_rng_normal(g);
                if (i < 2 && !wild)
                    v = i == j ? 1.0 : 1e-3 * v;
                EILC_AT(A, 4, i, j) = EILC_JOINT_A_ZERO(i, j) ? 0.0 : v;
            }
        for (int i = 0; i < 4; i++) {
            jc->B[4 * t + i] = 0.0;
            jc->C[4 * t + i] = 0.0;
        }
        jc->B[4 * t + 3] = wild ? random_entry(g, 1.0, bad) : eilc_rng_normal(g);
        jc->C[4 * t] = wild ? random_entry(g, 1.0, bad) : eilc_rng_normal(g);
        jc->U[t] = wild ? random_entry(g, 3.0, false) : exp(2.3 * eilc_rng_uniform(g));
        jc->e[t] = wild ? random_entry(g, 1e-2, bad) : 1e-2 * eilc_rng_normal(g);
        jc->u[t] = wild ? random_entry(g, 1e-2, false) : 1e-2 * eilc_rng_normal(g);
    }
    *sys = (eilc_ltv){.N = N, .n = 4, .nu = 1, .nz = 1, .A = jc->A, .sA = 16, .B = jc->B,
                      .sB = 4, .C = jc->C, .sC = 4};
    random_compact(g, wild, bad, jc, sys);
}

/* The two workspaces, a with the kernel eilc_riccati_ws_alloc chose, b with the portable one. */
typedef struct {
    eilc_riccati_ws a, b;
    long forward_nonfinite; /* updates refused for a u_next not finite */
} two_ws;

static int setup(void **state)
{
    static two_ws w;
    assert_int_equal(eilc_riccati_ws_alloc(&w.a, NMAX, 4, 1, 1), EILC_OK);
    assert_int_equal(eilc_riccati_ws_alloc(&w.b, NMAX, 4, 1, 1), EILC_OK);
    w.b.avx2 = false;
    *state = &w;
    return 0;
}

static int teardown(void **state)
{
    two_ws *w = *state;
    eilc_riccati_ws_free(&w->a);
    eilc_riccati_ws_free(&w->b);
    return 0;
}

/* what the update leaves in a workspace, cleared alike in both before it */
static void clear_outputs(eilc_riccati_ws *ws)
{
    memset(ws->L, 0, sizeof(double) * 4 * NMAX);
    memset(ws->l, 0, sizeof(double) * NMAX);
    memset(ws->G, 0, sizeof(double) * NMAX);
    memset(ws->dL, 0, sizeof(float) * 5 * NMAX);
    memset(ws->dE, 0, sizeof(int16_t) * 2 * NMAX);
    ws->error_estimate = 0.0;
}

/* the update in both workspaces: the same status, message and outputs; the status */
static eilc_status update_both(two_ws *w, const eilc_ltv *sys, const joint_case *jc, double Wu,
                               double lambda, long c)
{
    const double *U = c % 5 == 0 ? NULL : jc->U; /* now and then no weights (U = I) */
    const long N = sys->N;
    double ua[NMAX], ub[NMAX];
    memset(ua, 0, sizeof ua);
    memset(ub, 0, sizeof ub);
    clear_outputs(&w->a);
    clear_outputs(&w->b);
    eilc_error ea = EILC_ERROR_INIT, eb = EILC_ERROR_INIT;
    const eilc_status sa = eilc_riccati_update(&w->a, sys, U, jc->e, jc->u, &Wu, lambda, ua,
                                               &ea);
    const eilc_status sb = eilc_riccati_update(&w->b, sys, U, jc->e, jc->u, &Wu, lambda, ub,
                                               &eb);
    if (sa != sb)
        fail_msg("case %ld: status AVX2 %d, portable %d", c, (int)sa, (int)sb);
    assert_string_equal(ea.msg ? ea.msg : "", eb.msg ? eb.msg : "");
    if (sa == EILC_STATUS_NONFINITE && ea.msg && strstr(ea.msg, "non-finite u("))
        w->forward_nonfinite++; /* the forward pass's own refusal */
    expect_same("u_next", c, ua, ub, N);
    expect_same("L", c, w->a.L, w->b.L, 4 * N);
    expect_same("l", c, w->a.l, w->b.l, N);
    expect_same("G", c, w->a.G, w->b.G, N);
    expect_same("error estimate", c, &w->a.error_estimate, &w->b.error_estimate, 1);
    for (long i = 0; i < 5 * N; i++)
        if (!same_bits((double)w->a.dL[i], (double)w->b.dL[i]))
            fail_msg("case %ld: dL[%ld]: AVX2 %a, portable %a", c, i, (double)w->a.dL[i],
                     (double)w->b.dL[i]);
    assert_memory_equal(w->a.dE, w->b.dE, sizeof(int16_t) * 2 * (size_t)N);
    eilc_error_free(&ea);
    eilc_error_free(&eb);
    return sa;
}

static void test_dispatch(void **state)
{
    const two_ws *w = *state;
#if EILC_HAVE_AVX2
    const bool has = __builtin_cpu_supports("avx2");
#else
    const bool has = false;
#endif
    assert_int_equal(w->a.avx2, has);
    assert_false(w->b.avx2);
}

/* 30000 random systems of the joint's pattern, 1 to 80 samples, of the three kinds (O(1), every
 * size, some not finite), Wu and lambda from 1e-6 to 1e2 (now and then 0 or negative: g not
 * positive): every output the same in both kernels, and every outcome met. */
static void test_kernels_same_bits(void **state)
{
    two_ws *w = *state;
    if (!w->a.avx2)
        skip();
    eilc_rng g;
    eilc_rng_stream(&g, 2025, 7, 0);
    static joint_case jc;
    long ok = 0, refused = 0, nonfinite = 0, notpd = 0, accurate = 0, broke = 0, compact = 0;
    w->forward_nonfinite = 0;
    for (long c = 0; c < 30000; c++) {
        const long N = 1 + (long)(NMAX * eilc_rng_uniform(&g)) % NMAX;
        const int kind = (int)(3.0 * eilc_rng_uniform(&g)) % 3;
        eilc_ltv sys;
        random_case(&g, N, kind, &jc, &sys);
        if (!eilc_ltv_joint_pattern(&sys))
            fail_msg("case %ld: not the joint's pattern", c);
        const double r = eilc_rng_uniform(&g);
        const double Wu = r < 0.02 ? 0.0 : pow(10.0, -6.0 + 8.0 * eilc_rng_uniform(&g));
        const double lambda = r < 0.04 ? -Wu : pow(10.0, -6.0 + 8.0 * eilc_rng_uniform(&g));
        const eilc_status st = update_both(w, &sys, &jc, Wu, lambda, c);
        compact += sys.Av != NULL;
        broke += st == EILC_STATUS_ILL_CONDITIONED && isinf(w->a.error_estimate);
        ok += st == EILC_OK;
        accurate += st == EILC_OK && w->a.error_estimate > 0.0;
        refused += st == EILC_STATUS_ILL_CONDITIONED;
        nonfinite += st == EILC_STATUS_NONFINITE;
        notpd += st == EILC_STATUS_NOT_PD;
    }
    print_message("OK: %ld (estimate > 0: %ld), refused: %ld (lane 1 broke down: %ld), not "
                  "finite: %ld (u_next: %ld), not PD: %ld; compact A(t): %ld\n",
                  ok, accurate, refused, broke, nonfinite, w->forward_nonfinite, notpd, compact);
    /* each outcome was met, often (fixed seed) */
    assert_true(accurate > 5000 && refused > 100 && nonfinite > 500 && notpd > 200);
    assert_true(broke > 50 && w->forward_nonfinite > 50 && compact > 10000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_dispatch, setup, teardown),
        cmocka_unit_test_setup_teardown(test_kernels_same_bits, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
