/* How far the Riccati update can be trusted (issue 24):
 * - the Hager-Higham 1-norm estimator (math/normest.h) on explicit matrices, against the exact
 *   norm;
 * - the condition numbers of H = T'WT + Wu + lambda I and of H scaled to a unit diagonal that
 *   eilc_riccati_rcond estimates from O(N) products with H and solves with the recursion's
 *   factors, against exact ones computed here from the dense H and its inverse by LAPACK (LU,
 *   dgesv: not the Cholesky or the recursion under test), SISO and MIMO, well- and
 *   ill-conditioned.
 *
 * The norm estimator's known factor: every estimate is |A x|_1 / |x|_1 for some x, so it never
 * exceeds the norm (up to the rounding of the products: the solves of a matrix of condition
 * kappa are good to about kappa eps, 1e-3 here); Higham (1988) finds it within a factor of 3,
 * usually exact. No factor is guaranteed, so the tests take 10 for a norm and for a condition
 * number (the product of two estimates), as test_checks does for LAPACK's dpocon (the same
 * algorithm), and print how close each came. */
#include "testutil.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixture_ltv.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "math/normest.h"

/* ---- the estimator on explicit matrices ------------------------------------------------------ */

typedef struct {
    int n;
    const double *A; /* n x n, column-major */
    double *y;
} dense_op;

static eilc_status dense_apply(void *ctx, bool transpose, double *x)
{
    dense_op *d = ctx;
    for (int i = 0; i < d->n; i++) {
        double s = 0.0;
        for (int k = 0; k < d->n; k++)
            s += (transpose ? EILC_AT(d->A, d->n, k, i) : EILC_AT(d->A, d->n, i, k)) * x[k];
        d->y[i] = s;
    }
    memcpy(x, d->y, sizeof(double) * (size_t)d->n);
    return EILC_OK;
}

static double exact_norm1(int n, const double *A)
{
    double best = 0.0;
    for (int j = 0; j < n; j++) {
        double c = 0.0;
        for (int i = 0; i < n; i++)
            c += fabs(EILC_AT(A, n, i, j));
        best = fmax(best, c);
    }
    return best;
}

/* The estimate of |A|_1 for A, checked against the exact norm; returns exact / estimate. */
static double check_estimate(int n, const double *A)
{
    double *work = eilc_alloc(3 * (size_t)n), *y = eilc_alloc((size_t)n);
    dense_op d = {n, A, y};
    double est = -1;
    int products = 0;
    assert_int_equal(eilc_norm1_estimate(n, dense_apply, &d, work, &est, &products), EILC_OK);
    const double exact = exact_norm1(n, A);
    if (!(est <= exact * (1 + 1e-12) && est >= exact / 10))
        fail_msg("n = %d: estimate %.6g, exact %.6g", n, est, exact);
    assert_true(products >= (n == 1 ? 1 : 4) && products <= 11);
    eilc_free(work);
    eilc_free(y);
    return exact / est;
}

static void test_norm1_estimate(void **state)
{
    (void)state;
    uint64_t s = 5;
    /* n = 1: |a| exactly, from one product */
    double one = -3.5;
    assert_true(check_estimate(1, &one) == 1.0);
    /* random dense matrices, nonsymmetric (the transpose products matter) */
    double worst = 1.0;
    for (int n = 2; n <= 60; n += 7) {
        double *A = eilc_alloc((size_t)n * n);
        for (int i = 0; i < n * n; i++)
            A[i] = tu_uniform(&s);
        worst = fmax(worst, check_estimate(n, A));
        eilc_free(A);
    }
    /* one heavy column among small ones, in the middle: the climb must find it */
    const int n = 40;
    double *A = eilc_alloc((size_t)n * n);
    for (int i = 0; i < n * n; i++)
        A[i] = 1e-3 * tu_uniform(&s);
    for (int i = 0; i < n; i++)
        EILC_AT(A, n, i, 23) = i % 3 ? 1.0 : -2.0;
    assert_true(check_estimate(n, A) == 1.0);
    /* a matrix with a non-finite entry: the estimate says so */
    A[5] = NAN;
    double *work = eilc_alloc(3 * (size_t)n), *y = eilc_alloc((size_t)n), est = 0;
    dense_op d = {n, A, y};
    assert_int_equal(eilc_norm1_estimate(n, dense_apply, &d, work, &est, NULL), EILC_OK);
    assert_true(isinf(est));
    print_message("norm1 estimate: random matrices within a factor %.3f of the exact norm\n",
                  worst);
    eilc_free(A);
    eilc_free(work);
    eilc_free(y);
}

/* ---- the condition of H through the recursion ------------------------------------------------ */

/* Exact kappa_1(H) and kappa_1(D H D), D = diag(H)^-1/2, of the dense H of the update. */
static void exact_condition(const eilc_ltv *sys, const double *U, const double *Wu,
                            double lambda, double *kappa, double *kappa_scaled)
{
    const int N = (int)sys->N, nu = sys->nu, nz = sys->nz, m = N * nu, r = N * nz;
    double *Mt = eilc_alloc((size_t)m * r), *work = eilc_alloc(eilc_lifted_work_size(sys));
    double *H = eilc_alloc((size_t)m * m), *Hi = eilc_alloc((size_t)m * m);
    double *LU = eilc_alloc((size_t)m * m);
    lapack_int *ipiv = malloc(sizeof(lapack_int) * (size_t)m);
    eilc_lifted_build_transposed(sys, U, Mt, (size_t)m, work);
    /* H = Mt Mt' + blockdiag(Wu) + lambda I, written out */
    for (int j = 0; j < m; j++)
        for (int i = 0; i < m; i++) {
            double a = 0.0;
            for (int k = 0; k < r; k++)
                a += EILC_AT(Mt, m, i, k) * EILC_AT(Mt, m, j, k);
            if (i / nu == j / nu)
                a += EILC_AT(Wu, nu, i % nu, j % nu);
            if (i == j)
                a += lambda;
            EILC_AT(H, m, i, j) = a;
            EILC_AT(Hi, m, i, j) = i == j;
        }
    memcpy(LU, H, sizeof(double) * (size_t)m * m);
    assert_int_equal(LAPACKE_dgesv(LAPACK_COL_MAJOR, m, m, LU, m, ipiv, Hi, m), 0);
    *kappa = exact_norm1(m, H) * exact_norm1(m, Hi);
    for (int j = 0; j < m; j++)
        for (int i = 0; i < m; i++) {
            const double dd = sqrt(EILC_AT(H, m, i, i) * EILC_AT(H, m, j, j));
            EILC_AT(LU, m, i, j) = EILC_AT(H, m, i, j) / dd; /* D H D */
            EILC_AT(Hi, m, i, j) *= dd;                      /* (D H D)^-1 = D^-1 H^-1 D^-1 */
        }
    *kappa_scaled = exact_norm1(m, LU) * exact_norm1(m, Hi);
    free(ipiv);
    double *bufs[] = {Mt, work, H, Hi, LU};
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        eilc_free(bufs[i]);
}

/* Solve the update on sys, estimate both condition numbers, compare with the exact ones;
 * check that kappa1(H) lies in [kappa_min, kappa_max] (the problem is what its name says). */
static void check_condition(const char *what, const eilc_ltv *sys, const double *U,
                            const double *Wu, double lambda, double kappa_min, double kappa_max)
{
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    double *e = eilc_alloc((size_t)N * nz), *u = eilc_alloc((size_t)N * nu);
    double *un = eilc_alloc((size_t)N * nu);
    uint64_t s = 77;
    for (long i = 0; i < N * nz; i++)
        e[i] = tu_uniform(&s);
    for (long i = 0; i < N * nu; i++)
        u[i] = 0.1 * tu_uniform(&s);
    eilc_riccati_ws ws;
    assert_int_equal(eilc_riccati_ws_alloc(&ws, N, sys->n, nu, nz), EILC_OK);
    assert_int_equal(eilc_riccati_update(&ws, sys, U, e, u, Wu, lambda, un, NULL), EILC_OK);
    double kappa, kappa_s, rc, rc_s;
    int passes, passes_s;
    exact_condition(sys, U, Wu, lambda, &kappa, &kappa_s);
    assert_int_equal(eilc_riccati_rcond(&ws, sys, U, Wu, lambda, false, &rc, &passes), EILC_OK);
    assert_int_equal(eilc_riccati_rcond(&ws, sys, U, Wu, lambda, true, &rc_s, &passes_s), EILC_OK);
    const double est = 1.0 / rc, est_s = 1.0 / rc_s;
    print_message("%-32s kappa1(H) %.4g (estimate %.4g), kappa1(DHD) %.4g (estimate %.4g); "
                  "%d + %d passes\n",
                  what, kappa, est, kappa_s, est_s, passes, passes_s);
    if (!(est <= kappa * 1.01 && est >= kappa / 10))
        fail_msg("%s: kappa1(H) estimate %.6g, exact %.6g", what, est, kappa);
    if (!(est_s <= kappa_s * 1.01 && est_s >= kappa_s / 10))
        fail_msg("%s: kappa1(DHD) estimate %.6g, exact %.6g", what, est_s, kappa_s);
    assert_true(passes <= 22 && passes_s <= 23);
    if (!(kappa >= kappa_min && kappa <= kappa_max))
        fail_msg("%s: kappa1(H) = %.3g, not in [%.3g, %.3g]", what, kappa, kappa_min, kappa_max);
    eilc_riccati_ws_free(&ws);
    eilc_free(e);
    eilc_free(u);
    eilc_free(un);
}

static void test_riccati_condition_well_conditioned(void **state)
{
    (void)state;
    uint64_t s = 41;
    const double Wu[4] = {0.05, 0.01, 0.01, 0.05};
    /* SISO, 4 states (the unrolled path), and MIMO with a feedthrough */
    struct {
        long N;
        int n, nu, nz, d;
    } shapes[] = {{80, 4, 1, 1, 0}, {50, 3, 2, 2, 1}, {40, 2, 2, 1, 0}};
    for (size_t c = 0; c < sizeof shapes / sizeof shapes[0]; c++) {
        eilc_ltv sys;
        double *p = fixture_random_ltv(&s, shapes[c].N, shapes[c].n, shapes[c].nu, shapes[c].nz,
                                       shapes[c].d, 1.2 / shapes[c].n, &sys);
        double *U = fixture_random_weights(&s, shapes[c].N, shapes[c].nz, 2.0, 0.5);
        char what[64];
        snprintf(what, sizeof what, "random n=%d nu=%d nz=%d D=%d:", shapes[c].n, shapes[c].nu,
                 shapes[c].nz, shapes[c].d);
        check_condition(what, &sys, U, Wu, 0.3, 1.0, 1e6);
        eilc_free(p);
        eilc_free(U);
    }
}

static void test_riccati_condition_graded(void **state)
{
    (void)state;
    /* xi+ = 0.5 xi + du, dz = xi, W(t) = 2^t: H spans 12 decades, but its scaled form is mild */
    const long N = 40;
    double m[3] = {0.5, 1.0, 1.0};
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1, .A = m, .B = m + 1, .C = m + 2};
    double U[40];
    for (long t = 0; t < N; t++)
        U[t] = pow(2.0, 0.5 * (double)t);
    const double Wu = 0.1;
    check_condition("graded weights SISO:", &sys, U, &Wu, 1.0, 1e10, 1e14);
}

static void test_riccati_condition_ill_conditioned(void **state)
{
    (void)state;
    /* SISO with a zero at 2: dz(t) = du(t) - 2 du(t-1) (xi+ = du, dz = -2 xi + du), so T = I - 2S
     * and T^-1 = sum (2S)^k: H = T'T + 1e-13 I has a condition of about 4^N in every scaling,
     * 6e12 for N = 20 */
    const long N = 20;
    double m[4] = {0.0, 1.0, -2.0, 1.0};
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1, .A = m, .B = m + 1, .C = m + 2, .D = m + 3};
    const double Wu = 0.0;
    check_condition("non-minimum-phase SISO:", &sys, NULL, &Wu, 1e-13, 1e11, 1e14);
    /* MIMO: two inputs through the same column of B into one output: H's direction e1 - e2
     * is held only by Wu + lambda = 1e-11, kappa1(H) = 3e11 */
    uint64_t s = 43;
    eilc_ltv mimo;
    double *p = fixture_random_ltv(&s, 30, 3, 2, 1, 0, 0.4, &mimo);
    double *B = (double *)mimo.B;
    for (long t = 0; t < mimo.N; t++)
        for (int i = 0; i < 3; i++)
            EILC_AT(B + t * 6, 3, i, 1) = EILC_AT(B + t * 6, 3, i, 0);
    const double Wu2[4] = {1e-11, 0.0, 0.0, 1e-11};
    check_condition("MIMO, inputs with one effect:", &mimo, NULL, Wu2, 0.0, 1e10, 1e14);
    eilc_free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_norm1_estimate),
        cmocka_unit_test(test_riccati_condition_well_conditioned),
        cmocka_unit_test(test_riccati_condition_graded),
        cmocka_unit_test(test_riccati_condition_ill_conditioned),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
