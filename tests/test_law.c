/* The learning laws (ilc/law.h) and the Q filter (ilc/qfilter.h):
 * - norm_optimal is the update of ilc.c / riccati.c unchanged: bit for bit, both solvers, with
 *   the factor kept for a constant T and W;
 * - pd equals u + L e with the lifted L written out from its definition (1e-14 relative), for
 *   leads 0, 1, 3 and SISO and MIMO gains;
 * - gradient's T'W e, by the dense (U T)' and by the adjoint recursion, equals T'W e with T built
 *   from its blocks and W = U'U formed in the test (1e-12 relative), and the two paths agree;
 * - the Q filter equals its definition run on separate arrays (bit for bit), passes a constant
 *   unchanged, and a sinusoid away from the ends comes out scaled by its frequency response;
 * - every rule of eilc_law_check is an EILC_ERR_CONFIG; a non-finite u_{k+1} is
 *   EILC_STATUS_NONFINITE, also when a diverging law overflows after growing. */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/ilc.h"
#include "ilc/law.h"
#include "ilc/lifted.h"
#include "ilc/qfilter.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "fixture_ltv.h"

/* The dense lifted T (N nz x N nu, ld N nz) from its blocks: T(t, j) = C(t) A(t-1)..A(j+1) B(j)
 * for t > j, D(t) for t = j, 0 above (lifted.h's definition), by products written out here. */
static double *dense_T(const eilc_ltv *s)
{
    const long N = s->N;
    const int n = s->n, nu = s->nu, nz = s->nz;
    const size_t ld = (size_t)N * nz;
    double *T = calloc(ld * (size_t)N * nu, sizeof(double));
    double *X = malloc(sizeof(double) * n * nu), *Y = malloc(sizeof(double) * n * nu);
    for (long j = 0; j < N; j++) {
        const double *B = s->B + j * s->sB;
        memcpy(X, B, sizeof(double) * n * nu); /* X = A(t-1)..A(j+1) B(j) */
        eilc_ltv_buf Ab;
        eilc_ltv_A_begin(s, &Ab);
        for (long t = j; t < N; t++) {
            const double *C = s->C + t * s->sC, *A = eilc_ltv_A(s, (long)t, &Ab);
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++) {
                    double a = 0;
                    if (t == j)
                        a = s->D ? s->D[t * s->sD + l * nz + i] : 0.0;
                    else
                        for (int k = 0; k < n; k++)
                            a += C[k * nz + i] * X[l * n + k];
                    T[(size_t)(j * nu + l) * ld + (size_t)(t * nz + i)] = a;
                }
            if (t > j) { /* X <- A(t) X */
                for (int l = 0; l < nu; l++)
                    for (int i = 0; i < n; i++) {
                        double a = 0;
                        for (int k = 0; k < n; k++)
                            a += A[k * n + i] * X[l * n + k];
                        Y[l * n + i] = a;
                    }
                memcpy(X, Y, sizeof(double) * n * nu);
            }
        }
    }
    free(X);
    free(Y);
    return T;
}

/* A law's workspace for sys with both solvers. */
static void *make_ws(eilc_law_type t, const eilc_ltv *sys, bool constant)
{
    eilc_law_dims d = {.N = sys->N, .n = sys->n, .nu = sys->nu, .nz = sys->nz,
                       .has_d = sys->D != NULL, .lifted = true, .riccati = true,
                       .constant = constant};
    void *ws = NULL;
    assert_int_equal(eilc_law_ops_of(t)->create(&d, &ws), EILC_OK);
    return ws;
}

static void random_vec(uint64_t *s, double *x, size_t n, double scale)
{
    for (size_t i = 0; i < n; i++)
        x[i] = scale * tu_uniform(s);
}

/* ------------------------------------------------------------------------------------------ */

/* norm_optimal = eilc_ilc_update_lifted / eilc_riccati_update called as the worker calls them,
 * bit for bit; and with a Q filter, that u_{k+1} filtered. */
static void test_norm_optimal_is_the_existing_update(void **state)
{
    (void)state;
    const struct { long N; int n, nu, nz, d; } shapes[] = {{60, 3, 1, 1, 0}, {40, 4, 2, 2, 1},
                                                          {30, 3, 2, 3, 1}};
    for (size_t c = 0; c < sizeof shapes / sizeof shapes[0]; c++) {
        uint64_t s = 17 + c;
        eilc_ltv sys;
        double *store = fixture_random_ltv(&s, shapes[c].N, shapes[c].n, shapes[c].nu,
                                           shapes[c].nz, shapes[c].d, 0.3, &sys);
        const long N = sys.N;
        const int nu = sys.nu, nz = sys.nz;
        double *U = fixture_random_weights(&s, N, nz, 2.0, 0.3);
        double *e = eilc_alloc(N * nz), *u = eilc_alloc(N * nu);
        double *ref = eilc_alloc(N * nu), *got = eilc_alloc(N * nu), *we = eilc_alloc(N * nz);
        random_vec(&s, e, N * nz, 0.5);
        random_vec(&s, u, N * nu, 1.0);
        eilc_law_settings ls;
        double ls_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
        eilc_law_defaults(&ls, nu, ls_Wu);
        ls.norm_optimal.lambda = 0.7;
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++)
                EILC_AT(ls_Wu, nu, i, j) = i == j ? 0.2 : 0.05;
        assert_int_equal(eilc_law_check(&ls, nu, nz, NULL), EILC_OK);

        for (int constant = 0; constant <= 1; constant++) {
            void *ws = make_ws(EILC_LAW_NORM_OPTIMAL, &sys, constant);
            eilc_law_problem p = {.sys = &sys, .U = U, .e = e, .u = u, .Ts = 0.01, .tag = 3,
                                  .constant = constant};
            /* lifted, directly */
            eilc_ilc_ws iw;
            assert_int_equal(eilc_ilc_ws_alloc(&iw, N * nu, N * nz,
                                               eilc_lifted_is_triangular(&sys) && !constant),
                             EILC_OK);
            double *work = eilc_alloc(eilc_lifted_work_size(&sys));
            eilc_lifted_build_transposed(&sys, U, iw.Mt, (size_t)(N * nu), work);
            for (long t = 0; t < N; t++)
                eilc_small_upper_mul(nz, 1, U + t * nz * nz, e + t * nz, we + t * nz);
            assert_int_equal(eilc_ilc_update_lifted(&iw, we, u, nu, ls.norm_optimal.Wu,
                                                    ls.norm_optimal.lambda, ref, NULL),
                             EILC_OK);
            ls.solver = EILC_SOLVER_LIFTED;
            /* twice: the second update (constant: the factor kept) gives the same bits */
            for (int rep = 0; rep < 2; rep++) {
                assert_int_equal(eilc_law_update(ws, &ls, &p, got, NULL), EILC_OK);
                assert_memory_equal(got, ref, sizeof(double) * N * nu);
            }
            /* riccati, directly */
            eilc_riccati_ws rw;
            assert_int_equal(eilc_riccati_ws_alloc(&rw, N, sys.n, nu, nz), EILC_OK);
            assert_int_equal(eilc_riccati_update(&rw, &sys, U, e, u, ls.norm_optimal.Wu,
                                                 ls.norm_optimal.lambda, ref, NULL),
                             EILC_OK);
            ls.solver = EILC_SOLVER_RICCATI;
            assert_int_equal(eilc_law_update(ws, &ls, &p, got, NULL), EILC_OK);
            assert_memory_equal(got, ref, sizeof(double) * N * nu);
            /* with a Q filter: the same u_{k+1}, filtered */
            ls.q_filter.enabled = true;
            ls.q_filter.cutoff = 7.0;
            eilc_qfilter_apply(eilc_qfilter_pole(7.0, 0.01), N, nu, ref);
            assert_int_equal(eilc_law_update(ws, &ls, &p, got, NULL), EILC_OK);
            assert_memory_equal(got, ref, sizeof(double) * N * nu);
            ls.q_filter.enabled = false;
            eilc_riccati_ws_free(&rw);
            eilc_ilc_ws_free(&iw);
            eilc_free(work);
            eilc_law_ops_of(EILC_LAW_NORM_OPTIMAL)->destroy(ws);
        }
        eilc_free(store);
        eilc_free(U);
        eilc_free(e);
        eilc_free(u);
        eilc_free(ref);
        eilc_free(got);
        eilc_free(we);
    }
}

/* A constant problem under two tags: the factor of one case is not used for the other. */
static void test_norm_optimal_tags(void **state)
{
    (void)state;
    uint64_t s = 5;
    eilc_ltv sys;
    double *store = fixture_random_ltv(&s, 50, 2, 1, 1, 0, 0.4, &sys);
    double e[50], u[50], a[50], b[50], c[50];
    random_vec(&s, e, 50, 1.0);
    random_vec(&s, u, 50, 1.0);
    void *ws = make_ws(EILC_LAW_NORM_OPTIMAL, &sys, true);
    eilc_law_settings s1, s2;
    double s1_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX], s2_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
    eilc_law_defaults(&s1, 1, s1_Wu);
    eilc_law_defaults(&s2, 1, s2_Wu);
    s2.norm_optimal.lambda = 5.0;
    eilc_law_problem p = {.sys = &sys, .e = e, .u = u, .Ts = 1, .tag = 0, .constant = true};
    assert_int_equal(eilc_law_update(ws, &s1, &p, a, NULL), EILC_OK);
    p.tag = 1;
    assert_int_equal(eilc_law_update(ws, &s2, &p, b, NULL), EILC_OK);
    p.tag = 0;
    assert_int_equal(eilc_law_update(ws, &s1, &p, c, NULL), EILC_OK);
    assert_memory_equal(a, c, sizeof a);
    assert_true(tu_rel_diff(a, b, 50) > 1e-3); /* lambda 1 and 5 differ */
    /* b by a fresh workspace (of the same shape: H by dsyrk, Mt apart) */
    void *ws2 = make_ws(EILC_LAW_NORM_OPTIMAL, &sys, true);
    p.tag = 1;
    p.constant = false;
    assert_int_equal(eilc_law_update(ws2, &s2, &p, c, NULL), EILC_OK);
    assert_memory_equal(b, c, sizeof b);
    eilc_law_ops_of(EILC_LAW_NORM_OPTIMAL)->destroy(ws);
    eilc_law_ops_of(EILC_LAW_NORM_OPTIMAL)->destroy(ws2);
    eilc_free(store);
}

/* ------------------------------------------------------------------------------------------ */

/* pd against u + L e, with the lifted L (N nu x N nz) written out from the definition:
 * block (t, t+d) = kp + kd, block (t, t+d-1) = -kd, where those columns exist. */
static void check_pd(long N, int nu, int nz, long d, const eilc_law_gain *kp,
                     const eilc_law_gain *kd, uint64_t seed)
{
    uint64_t s = seed;
    eilc_ltv sys = {.N = N, .n = 1, .nu = nu, .nz = nz}; /* pd reads only the sizes */
    double *e = eilc_alloc(N * nz), *u = eilc_alloc(N * nu), *got = eilc_alloc(N * nu);
    double *ref = eilc_alloc(N * nu);
    random_vec(&s, e, N * nz, 1.0);
    random_vec(&s, u, N * nu, 1.0);
    const size_t ldL = (size_t)N * nu;
    double *L = calloc(ldL * (size_t)N * nz, sizeof(double));
    for (long t = 0; t < N; t++)
        for (int i = 0; i < nu; i++)
            for (int k = 0; k < nz; k++) {
                double p = eilc_law_gain_at(kp, i, k), q = eilc_law_gain_at(kd, i, k);
                if (t + d < N)
                    L[(size_t)((t + d) * nz + k) * ldL + (size_t)(t * nu + i)] += p + q;
                if (t + d - 1 >= 0 && t + d - 1 < N)
                    L[(size_t)((t + d - 1) * nz + k) * ldL + (size_t)(t * nu + i)] -= q;
            }
    for (size_t r = 0; r < ldL; r++) {
        double a = u[r];
        for (size_t c = 0; c < (size_t)N * nz; c++)
            a += L[c * ldL + r] * e[c];
        ref[r] = a;
    }
    eilc_law_settings ls;
    double ls_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
    eilc_law_defaults(&ls, nu, ls_Wu);
    ls.type = EILC_LAW_PD;
    ls.pd.kp = *kp;
    ls.pd.kd = *kd;
    ls.pd.lead = d;
    assert_int_equal(eilc_law_check(&ls, nu, nz, NULL), EILC_OK);
    void *ws = make_ws(EILC_LAW_PD, &sys, false);
    eilc_law_problem p = {.sys = &sys, .e = e, .u = u, .Ts = 0.001};
    assert_int_equal(eilc_law_update(ws, &ls, &p, got, NULL), EILC_OK);
    double rel = tu_rel_diff(got, ref, ldL);
    if (!(rel < 1e-14))
        fail_msg("pd N %ld nu %d nz %d d %ld: relative difference %.3g", N, nu, nz, d, rel);
    eilc_law_ops_of(EILC_LAW_PD)->destroy(ws);
    free(L);
    eilc_free(e);
    eilc_free(u);
    eilc_free(got);
    eilc_free(ref);
}

static void test_pd_equals_lifted_definition(void **state)
{
    (void)state;
    eilc_law_gain kp = eilc_law_gain_scalar(0.8), kd = eilc_law_gain_scalar(-0.3);
    for (long d = 0; d <= 3; d++)
        check_pd(40, 1, 1, d, &kp, &kd, 100 + (uint64_t)d);
    check_pd(30, 2, 2, 1, &kp, &kd, 7); /* a scalar gain on nu = nz = 2 */
    eilc_law_gain mp = {.rows = 2, .cols = 3}, md = {.rows = 2, .cols = 3};
    uint64_t s = 9;
    for (int i = 0; i < 6; i++) {
        mp.M[i] = tu_uniform(&s);
        md.M[i] = tu_uniform(&s);
    }
    check_pd(25, 2, 3, 2, &mp, &md, 8);
    check_pd(25, 2, 3, 0, &mp, &md, 9);
    /* the lead longer than the trial: u_{k+1} = u_k */
    check_pd(5, 1, 1, 7, &kp, &kd, 10);
}

/* ------------------------------------------------------------------------------------------ */

/* gradient: u + beta T'W e against T and W written out, both solvers, SISO and MIMO with D. */
static void test_gradient_equals_dense(void **state)
{
    (void)state;
    const struct { long N; int n, nu, nz, d; } shapes[] = {{70, 3, 1, 1, 0}, {40, 4, 2, 3, 1},
                                                          {35, 2, 3, 2, 1}};
    for (size_t c = 0; c < sizeof shapes / sizeof shapes[0]; c++) {
        uint64_t s = 41 + c;
        eilc_ltv sys;
        double *store = fixture_random_ltv(&s, shapes[c].N, shapes[c].n, shapes[c].nu,
                                           shapes[c].nz, shapes[c].d, 0.35, &sys);
        const long N = sys.N;
        const int nu = sys.nu, nz = sys.nz;
        const size_t Nu = (size_t)N * nu, Nz = (size_t)N * nz;
        double *U = fixture_random_weights(&s, N, nz, 1.5, 0.4);
        double *e = eilc_alloc(Nz), *u = eilc_alloc(Nu), *ref = eilc_alloc(Nu);
        double *gl = eilc_alloc(Nu), *gr = eilc_alloc(Nu), *We = eilc_alloc(Nz);
        random_vec(&s, e, Nz, 1.0);
        random_vec(&s, u, Nu, 1.0);
        double *T = dense_T(&sys);
        /* W e with W(t) = U(t)'U(t) formed as a matrix */
        for (long t = 0; t < N; t++) {
            const double *Ut = U + t * nz * nz;
            for (int i = 0; i < nz; i++) {
                double a = 0;
                for (int j = 0; j < nz; j++) {
                    double w = 0;
                    for (int k = 0; k < nz; k++)
                        w += EILC_AT(Ut, nz, k, i) * EILC_AT(Ut, nz, k, j);
                    a += w * e[t * nz + j];
                }
                We[t * nz + i] = a;
            }
        }
        eilc_law_settings ls;
        double ls_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
        eilc_law_defaults(&ls, nu, ls_Wu);
        ls.type = EILC_LAW_GRADIENT;
        if (nu == 1) {
            ls.gradient.beta = eilc_law_gain_scalar(0.3);
        } else {
            ls.gradient.beta.rows = ls.gradient.beta.cols = nu;
            for (int i = 0; i < nu * nu; i++)
                ls.gradient.beta.M[i] = 0.1 * tu_uniform(&s) + (i % (nu + 1) == 0 ? 0.4 : 0.0);
        }
        assert_int_equal(eilc_law_check(&ls, nu, nz, NULL), EILC_OK);
        /* ref = u + beta (T'W e)(t) per sample */
        for (long j = 0; j < N; j++)
            for (int l = 0; l < nu; l++) {
                double a = u[j * nu + l];
                for (int m = 0; m < nu; m++) {
                    double g = 0;
                    for (size_t r = 0; r < Nz; r++)
                        g += T[(size_t)(j * nu + m) * Nz + r] * We[r];
                    a += eilc_law_gain_at(&ls.gradient.beta, l, m) * g;
                }
                ref[j * nu + l] = a;
            }
        for (int constant = 0; constant <= 1; constant++) {
            void *ws = make_ws(EILC_LAW_GRADIENT, &sys, constant);
            eilc_law_problem p = {.sys = &sys, .U = U, .e = e, .u = u, .Ts = 1, .tag = 0,
                                  .constant = constant};
            ls.solver = EILC_SOLVER_LIFTED;
            assert_int_equal(eilc_law_update(ws, &ls, &p, gl, NULL), EILC_OK);
            assert_int_equal(eilc_law_update(ws, &ls, &p, gl, NULL), EILC_OK); /* Mt kept */
            ls.solver = EILC_SOLVER_RICCATI;
            assert_int_equal(eilc_law_update(ws, &ls, &p, gr, NULL), EILC_OK);
            double dl = tu_rel_diff(gl, ref, Nu), dr = tu_rel_diff(gr, ref, Nu);
            double dd = tu_rel_diff(gl, gr, Nu);
            if (!(dl < 1e-12 && dr < 1e-12 && dd < 1e-12))
                fail_msg("shape %zu: dense %.3g, adjoint %.3g, between %.3g", c, dl, dr, dd);
            eilc_law_ops_of(EILC_LAW_GRADIENT)->destroy(ws);
        }
        /* identity weights (U NULL): u + beta T'e */
        void *ws = make_ws(EILC_LAW_GRADIENT, &sys, false);
        eilc_law_problem p = {.sys = &sys, .e = e, .u = u, .Ts = 1};
        ls.solver = EILC_SOLVER_LIFTED;
        assert_int_equal(eilc_law_update(ws, &ls, &p, gl, NULL), EILC_OK);
        ls.solver = EILC_SOLVER_RICCATI;
        assert_int_equal(eilc_law_update(ws, &ls, &p, gr, NULL), EILC_OK);
        for (long j = 0; j < N; j++)
            for (int l = 0; l < nu; l++) {
                double a = u[j * nu + l];
                for (int m = 0; m < nu; m++) {
                    double g = 0;
                    for (size_t r = 0; r < Nz; r++)
                        g += T[(size_t)(j * nu + m) * Nz + r] * e[r];
                    a += eilc_law_gain_at(&ls.gradient.beta, l, m) * g;
                }
                ref[j * nu + l] = a;
            }
        assert_true(tu_rel_diff(gl, ref, Nu) < 1e-12);
        assert_true(tu_rel_diff(gr, ref, Nu) < 1e-12);
        eilc_law_ops_of(EILC_LAW_GRADIENT)->destroy(ws);
        free(T);
        eilc_free(store);
        eilc_free(U);
        eilc_free(e);
        eilc_free(u);
        eilc_free(ref);
        eilc_free(gl);
        eilc_free(gr);
        eilc_free(We);
    }
}

/* ------------------------------------------------------------------------------------------ */

/* The Q filter: its definition on separate arrays, a constant, a sinusoid. */
static void test_qfilter_definition_and_response(void **state)
{
    (void)state;
    const long N = 300;
    const int nu = 3;
    const double Ts = 0.002, fc = 12.0, a = exp(-2.0 * 3.14159265358979323846 * fc * Ts);
    assert_true(eilc_qfilter_pole(fc, Ts) == a);
    uint64_t s = 77;
    double *x = eilc_alloc(N * nu), *y = eilc_alloc(N), *q = eilc_alloc(N);
    double *got = eilc_alloc(N * nu);
    random_vec(&s, x, N * nu, 1.0);
    memcpy(got, x, sizeof(double) * N * nu);
    eilc_qfilter_apply(a, N, nu, got);
    for (int c = 0; c < nu; c++) {
        y[0] = x[c];
        for (long t = 1; t < N; t++)
            y[t] = a * y[t - 1] + (1 - a) * x[t * nu + c];
        q[N - 1] = y[N - 1];
        for (long t = N - 2; t >= 0; t--)
            q[t] = a * q[t + 1] + (1 - a) * y[t];
        for (long t = 0; t < N; t++)
            if (got[t * nu + c] != q[t])
                fail_msg("component %d, t %ld: %.17g, definition %.17g", c, t, got[t * nu + c],
                         q[t]);
    }
    /* a constant passes unchanged (each pass starts at its input's value) */
    for (long t = 0; t < N; t++)
        got[t] = -2.5;
    eilc_qfilter_apply(a, N, 1, got);
    for (long t = 0; t < N; t++)
        assert_close(got[t], -2.5, 1e-15);
    /* a sinusoid: away from the ends, scaled by (1-a)^2 / |1 - a e^{-jwTs}|^2, no phase shift.
     * The start-up transients decay like a^t: after 2000 samples a^t < 1e-130 (a = 0.860). */
    const long Ns = 6000, edge = 2000;
    double *sn = eilc_alloc(Ns);
    const double omegas[] = {2.0, 30.0, 75.4, 300.0, 1200.0};
    for (size_t i = 0; i < sizeof omegas / sizeof omegas[0]; i++) {
        const double w = omegas[i], phi = 0.3;
        const double Q = eilc_qfilter_response(a, w, Ts);
        for (long t = 0; t < Ns; t++)
            sn[t] = sin(w * Ts * (double)t + phi);
        eilc_qfilter_apply(a, Ns, 1, sn);
        double worst = 0;
        for (long t = edge; t < Ns - edge; t++)
            worst = fmax(worst, fabs(sn[t] - Q * sin(w * Ts * (double)t + phi)));
        if (!(worst < 1e-12))
            fail_msg("omega %g: |filtered - Q sin| up to %.3g (Q = %.6g)", w, worst, Q);
        /* the response at the cutoff frequency's neighbourhood: Q(2 pi f_c) ~ 1/2 for small
         * f_c Ts (each pass -3 dB) */
    }
    assert_close(eilc_qfilter_response(a, 2.0 * 3.14159265358979323846 * fc, Ts), 0.5, 0.02);
    assert_close(eilc_qfilter_response(a, 0.0, Ts), 1.0, 1e-15);
    eilc_free(sn);
    eilc_free(x);
    eilc_free(y);
    eilc_free(q);
    eilc_free(got);
}

/* ------------------------------------------------------------------------------------------ */

static int count_lines(const eilc_error *err)
{
    const char *t = eilc_error_text(err);
    int n = *t ? 1 : 0;
    for (; *t; t++)
        n += *t == '\n';
    return n;
}

/* Every rule of eilc_law_check, one message each. */
static void test_law_check_rules(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    eilc_law_settings s;

    double s_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];

    eilc_law_defaults(&s, 2, s_Wu);
    assert_int_equal(eilc_law_check(&s, 2, 2, &err), EILC_OK);
    assert_string_equal(eilc_law_name(s.type), "norm_optimal");
    s.norm_optimal.lambda = -1;
    assert_int_equal(eilc_law_check(&s, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "lambda = -1"));
    eilc_error_clear(&err);
    s.norm_optimal.lambda = 0; /* with Wu = 0.1 I: PD */
    assert_int_equal(eilc_law_check(&s, 2, 2, &err), EILC_OK);
    memset(s_Wu, 0, sizeof s_Wu);
    assert_int_equal(eilc_law_check(&s, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "not positive definite"));
    eilc_error_clear(&err);

    eilc_law_defaults(&s, 2, s_Wu);
    s.type = EILC_LAW_PD;
    assert_int_equal(eilc_law_check(&s, 2, 3, &err), EILC_ERR_CONFIG); /* scalar kp, kd */
    assert_int_equal(count_lines(&err), 2);
    assert_non_null(strstr(eilc_error_text(&err), "pd.kp: a scalar gain needs nu = nz"));
    eilc_error_clear(&err);
    s.pd.kp = (eilc_law_gain){.rows = 3, .cols = 2};
    s.pd.kd = (eilc_law_gain){.rows = 2, .cols = 3};
    s.pd.kd.M[4] = NAN;
    s.pd.lead = -1;
    s.q_filter.enabled = true;
    s.q_filter.cutoff = 0;
    assert_int_equal(eilc_law_check(&s, 2, 3, &err), EILC_ERR_CONFIG);
    assert_int_equal(count_lines(&err), 4);
    assert_non_null(strstr(eilc_error_text(&err), "pd.kp is 3 x 2"));
    assert_non_null(strstr(eilc_error_text(&err), "pd.kd[0][2] = nan"));
    assert_non_null(strstr(eilc_error_text(&err), "pd.lead = -1"));
    assert_non_null(strstr(eilc_error_text(&err), "q_filter.cutoff = 0"));
    eilc_error_clear(&err);
    s.q_filter.cutoff = INFINITY;
    s.pd.kp = (eilc_law_gain){.rows = 2, .cols = 3};
    s.pd.kd = (eilc_law_gain){.rows = 2, .cols = 3};
    s.pd.lead = 0;
    assert_int_equal(eilc_law_check(&s, 2, 3, &err), EILC_ERR_CONFIG);
    assert_int_equal(count_lines(&err), 1);
    eilc_error_clear(&err);
    s.q_filter.cutoff = 5;
    assert_int_equal(eilc_law_check(&s, 2, 3, &err), EILC_OK);

    eilc_law_defaults(&s, 1, s_Wu);
    s.type = EILC_LAW_GRADIENT;
    assert_int_equal(eilc_law_check(&s, 1, 2, &err), EILC_OK); /* beta is nu x nu */
    s.gradient.beta = (eilc_law_gain){.rows = 1, .cols = 2};
    assert_int_equal(eilc_law_check(&s, 1, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "gradient.beta is 1 x 2"));
    eilc_error_clear(&err);
    s.gradient.beta = eilc_law_gain_scalar(INFINITY);
    assert_int_equal(eilc_law_check(&s, 1, 2, &err), EILC_ERR_CONFIG);
    eilc_error_clear(&err);
    s.type = (eilc_law_type)EILC_LAW_COUNT;
    assert_int_equal(eilc_law_check(&s, 1, 1, &err), EILC_ERR_CONFIG);
    assert_string_equal(eilc_law_name(s.type), "unknown");
    assert_null(eilc_law_ops_of(s.type));
    assert_int_equal(eilc_law_update(NULL, &s, NULL, NULL, &err), EILC_ERR_BUG);
    eilc_error_free(&err);
}

/* A non-finite u_{k+1} is a status: an overflow of u + kp e, and a NaN the filter spreads. */
static void test_nonfinite_is_a_status(void **state)
{
    (void)state;
    const long N = 20;
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1};
    double e[20], u[20], un[20];
    for (long t = 0; t < N; t++) {
        e[t] = 1.0;
        u[t] = 0.0;
    }
    e[12] = 1e308;
    eilc_law_settings s;
    double s_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
    eilc_law_defaults(&s, 1, s_Wu);
    s.type = EILC_LAW_PD;
    s.pd.kp = eilc_law_gain_scalar(10.0);
    eilc_law_problem p = {.sys = &sys, .e = e, .u = u, .Ts = 0.01};
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_law_update(NULL, &s, &p, un, &err), EILC_STATUS_NONFINITE);
    assert_non_null(strstr(eilc_error_text(&err), "pd law produced a non-finite u_{k+1} (inf at "
                                                  "t = 11, input 1)"));
    eilc_error_clear(&err);
    e[12] = NAN;
    s.q_filter.enabled = true;
    s.q_filter.cutoff = 3;
    assert_int_equal(eilc_law_update(NULL, &s, &p, un, &err), EILC_STATUS_NONFINITE);
    assert_non_null(strstr(eilc_error_text(&err), "(nan at t = 0, input 1)"));
    eilc_error_free(&err);
}

/* A diverging pd law (P-type with kp CB = 2.5: the lifted I - L T is lower triangular with the
 * eigenvalue 1 - 2.5 = -1.5) on e_k = r - T u_k: |u_k| grows, every iterate finite, until
 * u_{k+1} overflows, which the update reports as EILC_STATUS_NONFINITE. */
static void test_divergence_ends_in_a_status(void **state)
{
    (void)state;
    const long N = 50;
    const double A = 0.8, B = 1.0, C = 0.5; /* CB = 0.5 */
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1, .A = &A, .B = &B, .C = &C};
    double r[50], e[50], u[50], un[50], z[50], work[2];
    for (long t = 0; t < N; t++) {
        r[t] = sin(0.1 * (double)t);
        u[t] = 0.0;
    }
    eilc_law_settings s;
    double s_Wu[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
    eilc_law_defaults(&s, 1, s_Wu);
    s.type = EILC_LAW_PD;
    s.pd.kp = eilc_law_gain_scalar(5.0);
    eilc_law_problem p = {.sys = &sys, .e = e, .u = u, .Ts = 0.01};
    eilc_error err = EILC_ERROR_INIT;
    double last = 0;
    long k;
    eilc_status st = EILC_OK;
    for (k = 0; k < 5000; k++) {
        eilc_ltv_simulate(&sys, u, z, work);
        for (long t = 0; t < N; t++)
            e[t] = r[t] - z[t];
        st = eilc_law_update(NULL, &s, &p, un, &err);
        if (st != EILC_OK)
            break;
        double norm = 0;
        for (long t = 0; t < N; t++) {
            assert_true(isfinite(un[t]));
            norm = fmax(norm, fabs(un[t]));
        }
        if (k > 60) /* past the transient, the sup norm grows every iteration */
            assert_true(norm > last);
        last = norm;
        memcpy(u, un, sizeof u);
    }
    assert_int_equal(st, EILC_STATUS_NONFINITE);
    assert_true(k > 100 && k < 5000);
    assert_non_null(strstr(eilc_error_text(&err), "the learning diverged"));
    eilc_error_free(&err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_norm_optimal_is_the_existing_update),
        cmocka_unit_test(test_norm_optimal_tags),
        cmocka_unit_test(test_pd_equals_lifted_definition),
        cmocka_unit_test(test_gradient_equals_dense),
        cmocka_unit_test(test_qfilter_definition_and_response),
        cmocka_unit_test(test_law_check_rules),
        cmocka_unit_test(test_nonfinite_is_a_status),
        cmocka_unit_test(test_divergence_ends_in_a_status),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
