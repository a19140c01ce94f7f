/* The norm-optimal update (ilc.h) and its Riccati equivalent (riccati.h):
 * - the Cholesky solve equals an independent solve of the explicitly formed normal equations;
 * - Theorems 1/4: sigma_max(H^-1 lambda) < 1 on the actual T and W of a joint trial, and the
 *   update map contracts by that factor;
 * - the Riccati recursion gives the same u_{k+1} as the lifted solve, to 1e-10 relative, on
 *   random time-varying systems (SISO and MIMO with feedthrough) and on the flexible joint
 *   (4- and 8-state loops). */
#include "testutil.h"

#include <lapacke.h>
#include <math.h>

#include "plants/joint/closedloop.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "math/linalg.h"
#include "ilc/riccati.h"
#include "fixture_joint.h"
#include "fixture_ltv.h"

static void test_potrf_manufactured_solution(void **state)
{
    (void)state;
    /* pick x, form b = A x with A SPD, solve, compare within ~100 eps * cond */
    const int n = 50;
    uint64_t s = 5;
    double *G = eilc_alloc(n * n), *A = eilc_alloc(n * n), *x = eilc_alloc(n), *b = eilc_alloc(n);
    for (int i = 0; i < n * n; i++)
        G[i] = tu_uniform(&s);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double a = i == j ? n : 0.0;
            for (int k = 0; k < n; k++)
                a += EILC_AT(G, n, k, i) * EILC_AT(G, n, k, j) / n;
            EILC_AT(A, n, i, j) = a;
        }
    for (int i = 0; i < n; i++)
        x[i] = tu_uniform(&s);
    for (int i = 0; i < n; i++) {
        b[i] = 0;
        for (int j = 0; j < n; j++)
            b[i] += EILC_AT(A, n, i, j) * x[j];
    }
    assert_int_equal(eilc_dpotrf('L', n, A, n, NULL), EILC_OK);
    assert_int_equal(eilc_dpotrs('L', n, 1, A, n, b, n), EILC_OK);
    assert_true(tu_rel_diff(b, x, n) < 1e-13);
    /* not positive definite: dpotrf's info > 0 maps to EILC_STATUS_NOT_PD with the pivot */
    for (int i = 0; i < n * n; i++)
        A[i] = 0;
    EILC_AT(A, n, 0, 0) = 1;
    int pivot = 0;
    assert_int_equal(eilc_dpotrf('L', n, A, n, &pivot), EILC_STATUS_NOT_PD);
    assert_int_equal(pivot, 2);
    eilc_free(G);
    eilc_free(A);
    eilc_free(x);
    eilc_free(b);
}

/* Random strictly lower triangular T and positive weights. */
static void random_problem(uint64_t *s, int N, double *T, double *w, double *u, double *e)
{
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++)
            EILC_AT(T, N, i, j) = i > j ? tu_uniform(s) * exp(-0.1 * (i - j)) : 0.0;
    for (int t = 0; t < N; t++) {
        w[t] = 1.0 + 50.0 * (0.5 + 0.5 * tu_uniform(s));
        u[t] = tu_uniform(s);
        e[t] = 0.1 * tu_uniform(s);
    }
}

/* Mt = (W^(1/2) T)' into ws->Mt */
static void load_mt(eilc_ilc_ws *ws, int N, const double *T, const double *w)
{
    for (int j = 0; j < N; j++)
        for (int t = 0; t < N; t++)
            EILC_AT(ws->Mt, N, j, t) = sqrt(w[t]) * EILC_AT(T, N, t, j);
}

static void test_lifted_update_equals_normal_equations(void **state)
{
    (void)state;
    const int N = 80;
    uint64_t s = 11;
    double *T = eilc_alloc(N * N), *w = eilc_alloc(N), *u = eilc_alloc(N);
    double *e = eilc_alloc(N), *we = eilc_alloc(N), *un = eilc_alloc(N);
    double *H = eilc_alloc(N * N), *rhs = eilc_alloc(N);
    random_problem(&s, N, T, w, u, e);
    const double Wu = 0.1, lambda = 0.7;
    for (int i = 0; i < N; i++)
        we[i] = sqrt(w[i]) * e[i];

    /* normal equations written out: H = T'WT + (Wu + lambda) I, rhs = (lambda I + T'WT) u + T'W e
     */
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double a = 0;
            for (int t = 0; t < N; t++)
                a += EILC_AT(T, N, t, i) * w[t] * EILC_AT(T, N, t, j);
            EILC_AT(H, N, i, j) = a;
        }
    for (int i = 0; i < N; i++) {
        double a = lambda * u[i];
        for (int j = 0; j < N; j++)
            a += EILC_AT(H, N, i, j) * u[j];
        for (int t = 0; t < N; t++)
            a += EILC_AT(T, N, t, i) * w[t] * e[t];
        rhs[i] = a;
        EILC_AT(H, N, i, i) += Wu + lambda;
    }

    /* both paths: H formed in place by dlauum (triangular) and by dsyrk */
    for (int tri = 0; tri <= 1; tri++) {
        eilc_ilc_ws ws;
        assert_int_equal(eilc_ilc_ws_alloc(&ws, N, N, tri), EILC_OK);
        load_mt(&ws, N, T, w);
        assert_int_equal(eilc_ilc_update_lifted(&ws, we, u, 1, &Wu, lambda, un, NULL), EILC_OK);
        /* residual of the Cholesky solution in the explicit equations */
        double rmax = 0, bmax = 0;
        for (int i = 0; i < N; i++) {
            double r = -rhs[i];
            for (int j = 0; j < N; j++)
                r += EILC_AT(H, N, i, j) * un[j];
            rmax = fmax(rmax, fabs(r));
            bmax = fmax(bmax, fabs(rhs[i]));
        }
        if (!(rmax < 1e-12 * bmax))
            fail_msg("triangular = %d: residual %.3g of %.3g", tri, rmax, bmax);

        /* Wu + lambda = 0 with a singular T'WT (the last column of T is zero): not PD */
        load_mt(&ws, N, T, w);
        double zero = 0.0;
        eilc_error err = EILC_ERROR_INIT;
        eilc_error_clear(&err);
        assert_int_equal(eilc_ilc_update_lifted(&ws, we, u, 1, &zero, 0.0, un, &err),
                         EILC_STATUS_NOT_PD);
        assert_non_null(strstr(eilc_error_text(&err), "not positive definite"));
        eilc_ilc_ws_free(&ws);
        eilc_error_free(&err);
    }
    /* and an independent solver (LU with pivoting) on the same equations */
    eilc_ilc_ws ws;
    assert_int_equal(eilc_ilc_ws_alloc(&ws, N, N, true), EILC_OK);
    load_mt(&ws, N, T, w);
    assert_int_equal(eilc_ilc_update_lifted(&ws, we, u, 1, &Wu, lambda, un, NULL), EILC_OK);
    eilc_ilc_ws_free(&ws);
    lapack_int *ipiv = malloc(sizeof(lapack_int) * N);
    assert_int_equal(LAPACKE_dgesv(LAPACK_COL_MAJOR, N, 1, H, N, ipiv, rhs, N), 0);
    assert_true(tu_rel_diff(un, rhs, N) < 1e-12);
    free(ipiv);
    eilc_free(T);
    eilc_free(w);
    eilc_free(u);
    eilc_free(e);
    eilc_free(we);
    eilc_free(un);
    eilc_free(H);
    eilc_free(rhs);
}

/* Theorem 4 on the actual T and W of a noisy joint trial: sigma_max(lambda H^-1) < 1. Since the
 * last three columns of T are zero (u(t) reaches z_hat three samples later), lambda_min(H) =
 * Wu + lambda exactly and the bound is lambda / (Wu + lambda). */
static void test_theorem4_contraction_on_joint(void **state)
{
    (void)state;
    const long N = 250;
    fixture_joint f;
    fixture_init(&f, N, 1, 0.0);
    assert_int_equal(fixture_trial(&f, NULL, 0), EILC_OK);
    double *store = eilc_alloc(eilc_closedloop4_size(N));
    eilc_ltv sys;
    eilc_closedloop4(&f.model, 1.0, N, f.tr.xhat, 0, store, &sys);
    double *work = eilc_alloc(eilc_lifted_work_size(&sys));
    double *wsqrt = eilc_alloc(N), *Mt = eilc_alloc(N * N), *H = eilc_alloc(N * N);
    double *ev = eilc_alloc(N);
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, N, f.tr.Sigma, wsqrt),
                     EILC_OK);
    assert_close(wsqrt[0], 1.0, 1e-15);
    eilc_lifted_build_transposed(&sys, wsqrt, Mt, N, work);
    const double cases[][2] = {{0.1, 1}, {0.01, 1}, {1, 1}, {0.1, 0.1}, {0.1, 10}};
    for (size_t c = 0; c < 5; c++) {
        double Wu = cases[c][0], lambda = cases[c][1];
        for (long i = 0; i < N; i++)
            for (long j = 0; j < N; j++) {
                double a = 0;
                for (long t = 0; t < N; t++)
                    a += EILC_AT(Mt, N, i, t) * EILC_AT(Mt, N, j, t);
                EILC_AT(H, N, i, j) = a + (i == j ? Wu + lambda : 0.0);
            }
        assert_int_equal(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', N, H, N, ev), 0);
        double sigma = lambda / ev[0]; /* eigenvalues ascending */
        assert_true(sigma < 1.0);
        assert_close(sigma, lambda / (Wu + lambda), 1e-10);
    }

    /* the iterative system (27): with e_k = r - z_hat(u_k) and z_hat = T u_k + const, the update
     * is affine in u_k with linear part Q (I - L T) = lambda H^-1 (10): two inputs, with their
     * own errors, approach each other by at least sigma_max */
    const double Wu = 0.1, lambda = 1.0;
    double *we = eilc_alloc(N), *ua = eilc_alloc(N), *ub = eilc_alloc(N), *na = eilc_alloc(N),
           *nb = eilc_alloc(N);
    uint64_t s = 3;
    for (long t = 0; t < N; t++) {
        we[t] = wsqrt[t] * (f.r[t] - f.tr.xhat[4 * t]);
        ua[t] = tu_uniform(&s);
        ub[t] = tu_uniform(&s);
    }
    eilc_ilc_ws ws; /* the dsyrk path keeps Mt, so it serves both updates */
    eilc_ilc_ws_alloc(&ws, N, N, false);
    memcpy(ws.Mt, Mt, sizeof(double) * N * N);
    /* W^(1/2) e_b = W^(1/2) e_a - M (u_b - u_a), M = Mt' */
    for (long t = 0; t < N; t++) {
        double a = 0;
        for (long j = 0; j < N; j++)
            a += EILC_AT(Mt, N, j, t) * (ub[j] - ua[j]);
        na[t] = we[t] - a;
    }
    for (long t = 0; t < N; t++)
        we[t] = na[t];
    assert_int_equal(eilc_ilc_update_lifted(&ws, we, ub, 1, &Wu, lambda, nb, NULL), EILC_OK);
    for (long t = 0; t < N; t++)
        we[t] = wsqrt[t] * (f.r[t] - f.tr.xhat[4 * t]);
    assert_int_equal(eilc_ilc_update_lifted(&ws, we, ua, 1, &Wu, lambda, na, NULL), EILC_OK);
    double d0 = 0, d1 = 0;
    for (long t = 0; t < N; t++) {
        d0 += (ua[t] - ub[t]) * (ua[t] - ub[t]);
        d1 += (na[t] - nb[t]) * (na[t] - nb[t]);
    }
    assert_true(sqrt(d1) <= lambda / (Wu + lambda) * sqrt(d0) * (1 + 1e-12));
    eilc_ilc_ws_free(&ws);
    eilc_free(we);
    eilc_free(ua);
    eilc_free(ub);
    eilc_free(na);
    eilc_free(nb);
    eilc_free(store);
    eilc_free(wsqrt);
    eilc_free(Mt);
    eilc_free(H);
    eilc_free(ev);
    eilc_free(work);
    fixture_free(&f);
}

/* Compare the two solvers on one system (the lifted one on every H path the shape allows).
 * U: per-sample upper-triangular weight factors. Returns the largest relative difference. */
static double compare_solvers(const eilc_ltv *sys, const double *U, const double *e,
                              const double *u, const double *Wu, double lambda)
{
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    size_t rows = (size_t)N * nz, cols = (size_t)N * nu;
    double *we = eilc_alloc(rows), *ul = eilc_alloc(cols), *ur = eilc_alloc(cols);
    double *work = eilc_alloc(eilc_lifted_work_size(sys));
    for (long t = 0; t < N; t++)
        for (int i = 0; i < nz; i++) {
            double a = 0;
            for (int k = i; k < nz; k++)
                a += (U ? EILC_AT(U + t * nz * nz, nz, i, k) : (i == k)) * e[t * nz + k];
            we[t * nz + i] = a;
        }
    eilc_riccati_ws rws;
    assert_int_equal(eilc_riccati_ws_alloc(&rws, N, sys->n, nu, nz), EILC_OK);
    assert_int_equal(eilc_riccati_update(&rws, sys, U, e, u, Wu, lambda, ur, NULL), EILC_OK);
    double rel = 0;
    for (int tri = 0; tri <= (eilc_lifted_is_triangular(sys) ? 1 : 0); tri++) {
        eilc_ilc_ws ws;
        assert_int_equal(eilc_ilc_ws_alloc(&ws, (long)cols, (long)rows, tri), EILC_OK);
        eilc_lifted_build_transposed(sys, U, ws.Mt, cols, work);
        assert_int_equal(eilc_ilc_update_lifted(&ws, we, u, nu, Wu, lambda, ul, NULL), EILC_OK);
        rel = fmax(rel, tu_rel_diff(ur, ul, cols));
        eilc_ilc_ws_free(&ws);
    }
    eilc_riccati_ws_free(&rws);
    eilc_free(we);
    eilc_free(ul);
    eilc_free(ur);
    eilc_free(work);
    return rel;
}

static void check_random_system(long N, int n, int nu, int nz, int with_d, uint64_t seed)
{
    uint64_t s = seed;
    eilc_ltv sys;
    double *p = fixture_random_ltv(&s, N, n, nu, nz, with_d, 1.2 / n, &sys);
    double *U = fixture_random_weights(&s, N, nz, 2.0, 0.5), *e = eilc_alloc((size_t)N * nz),
           *u = eilc_alloc((size_t)N * nu), Wu[16] = {0};
    for (long i = 0; i < N * nz; i++)
        e[i] = tu_uniform(&s);
    for (long i = 0; i < N * nu; i++)
        u[i] = tu_uniform(&s);
    /* Wu = 0.05 I + a small SPD perturbation */
    for (int j = 0; j < nu; j++)
        for (int i = 0; i < nu; i++)
            EILC_AT(Wu, nu, i, j) = (i == j ? 0.05 : 0.0) + 0.01 / (1.0 + i + j);
    const double lambdas[] = {0.3, 0.0, 5.0};
    for (int c = 0; c < 3; c++) {
        double rel = compare_solvers(&sys, U, e, u, Wu, lambdas[c]);
        if (!(rel < 1e-10))
            fail_msg("N=%ld n=%d nu=%d nz=%d D=%d lambda=%g: riccati vs lifted %.3g", N, n, nu, nz,
                     with_d, lambdas[c], rel);
    }
    eilc_free(p);
    eilc_free(U);
    eilc_free(e);
    eilc_free(u);
}

static void test_riccati_equals_lifted_random_systems(void **state)
{
    (void)state;
    check_random_system(120, 4, 1, 1, 0, 21);
    check_random_system(60, 3, 2, 2, 1, 22);
    check_random_system(50, 6, 1, 2, 1, 23);
    check_random_system(40, 2, 3, 1, 0, 24);
}

static void test_riccati_equals_lifted_on_joint(void **state)
{
    (void)state;
    const long N = 600;
    fixture_joint f;
    fixture_init(&f, N, 1, 0.003);
    assert_int_equal(fixture_trial(&f, NULL, 1), EILC_OK);
    double *s4 = eilc_alloc(eilc_closedloop4_size(N)), *s8 = eilc_alloc(eilc_closedloop8_size(N));
    double *wsqrt = eilc_alloc(N), *e = eilc_alloc(N), *u = eilc_alloc(N);
    eilc_ltv sys4, sys8;
    eilc_closedloop4(&f.model, 1.0, N, f.tr.xhat, 0, s4, &sys4);
    eilc_closedloop8(&f.model, 1.0, N, f.tr.xhat, f.tr.K, s8, &sys8);
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, N, f.tr.Sigma, wsqrt),
                     EILC_OK);
    uint64_t s = 8;
    for (long t = 0; t < N; t++) {
        e[t] = f.r[t] - f.tr.xhat[4 * t];
        u[t] = 0.01 * tu_uniform(&s);
    }
    const double cases[][2] = {{0.1, 1}, {0.01, 1}, {1, 1}, {0.1, 0.1}, {0.1, 10}};
    for (int c = 0; c < 5; c++) {
        double r4 = compare_solvers(&sys4, wsqrt, e, u, &cases[c][0], cases[c][1]);
        double r8 = compare_solvers(&sys8, wsqrt, e, u, &cases[c][0], cases[c][1]);
        if (!(r4 < 1e-10) || !(r8 < 1e-10))
            fail_msg("Wu=%g lambda=%g: riccati vs lifted %.3g (4-state), %.3g (8-state)",
                     cases[c][0], cases[c][1], r4, r8);
    }
    eilc_free(s4);
    eilc_free(s8);
    eilc_free(wsqrt);
    eilc_free(e);
    eilc_free(u);
    fixture_free(&f);
}

static void test_weights(void **state)
{
    (void)state;
    double var[4] = {4e-5, 1e-5, 4e-7, 1e-6}, w[4];
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, 4, var, w), EILC_OK);
    assert_close(w[0] * w[0], 1.0, 1e-15);
    assert_close(w[1] * w[1], 4.0, 1e-14);
    assert_close(w[2] * w[2], 100.0, 1e-13);
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, false, 4, var, w), EILC_OK);
    assert_close(w[2] * w[2] / 2.5e6, 1.0, 1e-14);
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_IDENTITY, true, 4, var, w), EILC_OK);
    assert_true(w[3] == 1.0);
    var[2] = 0.0;
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, 4, var, w),
                     EILC_STATUS_NOT_PD);
}

/* ilc.weight_floor (docs/definition.md §3.4) against closed forms: nz = 1, var(t) >= phi var(0);
 * nz = 2, the eigenvalues of a rotated Sigma_e(t) raised to phi lambda_max(Sigma_e(0)); a floor
 * of 0 is the unfloored path to the bit; the span of the weights; Wu + lambda I's test. */
static void test_weight_floor(void **state)
{
    (void)state;
    /* nz = 1: floor 1e-2 of var(0) = 4e-5 is 4e-7; zero and negative variances floored too */
    const double var[5] = {4e-5, 1e-5, 0.0, -1e-12, 1e-9};
    double U[5], ref[5];
    long bad = -1;
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, true, 1e-2, 5, 1, var,
                                             NULL, U, &bad),
                     EILC_OK);
    const double want[5] = {1.0, 2.0, 10.0, 10.0, 10.0}; /* sqrt(var(0) / max(var, 4e-7)) */
    for (int t = 0; t < 5; t++)
        assert_close(U[t], want[t], 1e-15);
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, false, 1e-2, 5, 1, var,
                                             NULL, U, &bad),
                     EILC_OK);
    assert_close(U[2] * U[2], 1.0 / 4e-7, 1e-15);
    /* a floor of 0: the weights without one, bit for bit */
    const double pos[4] = {4e-5, 1e-5, 4e-7, 1e-6};
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, true, 0.0, 4, 1, pos, NULL,
                                             U, &bad),
                     EILC_OK);
    assert_int_equal(eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, 4, pos, ref), EILC_OK);
    assert_memory_equal(U, ref, sizeof(double) * 4);

    /* nz = 2: Sigma(0) = diag(2, 1) (lambda_max 2; floor 0.1: 0.2), Sigma(1) = Q diag(1e-6, 0.5)
     * Q' with Q a rotation by 30 degrees -> Q diag(0.2, 0.5) Q', W(1) = Q diag(5, 2) Q';
     * Sigma(2) = 0 -> 0.2 I, W(2) = 5 I; scaled by lambda_min(floored Sigma(0)) = 1 */
    const double c = sqrt(3.0) / 2.0, s = 0.5;
    double Sig[3 * 4] = {2.0, 0.0, 0.0, 1.0};
    const double l1[2] = {1e-6, 0.5}, w1[2] = {5.0, 2.0};
    const double Q[4] = {c, s, -s, c}; /* column-major */
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++)
            Sig[4 + j * 2 + i] = Q[i] * l1[0] * Q[j] + Q[2 + i] * l1[1] * Q[2 + j];
    double U2[3 * 4];
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, true, 0.1, 3, 2, Sig, NULL,
                                             U2, &bad),
                     EILC_OK);
    for (int t = 0; t < 3; t++)
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 2; i++) {
                double w = 0.0; /* (U'U)(i, j) */
                for (int k = 0; k < 2; k++)
                    w += U2[4 * t + i * 2 + k] * U2[4 * t + j * 2 + k];
                double expect;
                if (t == 0)
                    expect = i == j ? (i == 0 ? 0.5 : 1.0) : 0.0;
                else if (t == 1)
                    expect = Q[i] * w1[0] * Q[j] + Q[2 + i] * w1[1] * Q[2 + j];
                else
                    expect = i == j ? 5.0 : 0.0;
                assert_true(fabs(w - expect) <= 1e-14 * 5.0);
            }
    /* a Sigma_e(t) that is not finite is refused, with its t */
    double Sbad[2 * 4] = {2.0, 0.0, 0.0, 1.0, NAN, 0.0, 0.0, 1.0};
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, true, 0.1, 2, 2, Sbad,
                                             NULL, U2, &bad),
                     EILC_STATUS_NOT_PD);
    assert_int_equal(bad, 1);

    /* the span: var of pos falls to 4e-7 at t = 2 from 4e-5 (the largest): 2 decades; with a
     * floor of 0.1 the smallest is 4e-6 */
    eilc_weight_span span;
    assert_int_equal(eilc_ilc_weight_span(4, 1, pos, 0.0, &span), EILC_OK);
    assert_int_equal(span.t_min, 2);
    assert_true(span.min == 4e-7 && span.at0 == 4e-5 && span.max == 4e-5);
    assert_close(span.decades, 2.0, 1e-15);
    assert_int_equal(eilc_ilc_weight_span(4, 1, pos, 0.1, &span), EILC_OK);
    assert_close(span.min, 4e-6, 1e-15);
    assert_close(span.decades, 1.0, 1e-15);
    /* nz = 2: the smallest eigenvalue 1e-6 at t = 1, the largest 2 at t = 0 */
    assert_int_equal(eilc_ilc_weight_span(2, 2, Sig, 0.0, &span), EILC_OK);
    assert_int_equal(span.t_min, 1);
    assert_close(span.min, 1e-6, 1e-9);
    assert_close(span.at0, 1.0, 1e-15);
    assert_close(span.decades, log10(2e6), 1e-9);

    /* Wu + lambda I positive definite or not */
    double work[4];
    const double Wu0[4] = {0.0, 0.0, 0.0, 0.0}, Wu1[4] = {0.01, 0.0, 0.0, 0.01};
    assert_false(eilc_ilc_input_weight_pd(2, Wu0, 0.0, work));
    assert_true(eilc_ilc_input_weight_pd(2, Wu0, 0.1, work));
    assert_true(eilc_ilc_input_weight_pd(2, Wu1, 0.0, work));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weight_floor),
        cmocka_unit_test(test_potrf_manufactured_solution),
        cmocka_unit_test(test_lifted_update_equals_normal_equations),
        cmocka_unit_test(test_theorem4_contraction_on_joint),
        cmocka_unit_test(test_riccati_equals_lifted_random_systems),
        cmocka_unit_test(test_riccati_equals_lifted_on_joint),
        cmocka_unit_test(test_weights),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
