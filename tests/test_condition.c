/* How far the Riccati update can be trusted (issue 24):
 * - the Hager-Higham 1-norm estimator (math/normest.h) on explicit matrices, against the exact
 *   norm;
 * - the condition numbers of H = T'WT + Wu + lambda I and of H scaled to a unit diagonal that
 *   eilc_riccati_rcond estimates from O(N) products with H and solves with the recursion's
 *   factors, against exact ones computed here from the dense H and its inverse by LAPACK (LU,
 *   dgesv: not the Cholesky or the recursion under test), SISO and MIMO, well- and
 *   ill-conditioned;
 * - the update's rounding error estimate (a second recursion perturbed by rounding-size
 *   changes), against the error of u_next measured with an independent long double solution
 *   (the dense normal equations; the Riccati recursion where its errors grow), and its verdict.
 *
 * The norm estimator's known factor: every estimate is |A x|_1 / |x|_1 for some x, so it never
 * exceeds the norm (up to the rounding of the products: the solves of a matrix of condition
 * kappa are good to about kappa eps, 1e-3 here); Higham (1988) finds it within a factor of 3,
 * usually exact. No factor is guaranteed, so the tests take 10 for a norm and for a condition
 * number (the product of two estimates), as test_checks does for LAPACK's dpocon (the same
 * algorithm), and print how close each came. */
#include "testutil.h"

#include <float.h>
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

/* Whether long double arithmetic is finer than double here, at run time (x86-64: 64-bit
 * significand; not under valgrind, which computes it in double, nor where long double is
 * double): the error measurements below need it, and are skipped without it. */
static bool long_double_is_finer(void)
{
    volatile long double one = 1.0L, tiny = 0x1p-60L;
    return one + tiny != one;
}

/* The update's u_next in long double (64-bit significand, 2^11 times finer than double), by the
 * dense normal equations: T from the impulse responses, H = T'WT + Wu + lambda I and
 * rhs = T'W e - Wu u_k + H u_k, H = R'R by Cholesky. For the forward error of the double
 * solvers on problems of condition up to about 1e12 (error kappa 5e-20 < 1e-7). */
static void reference_ld(const eilc_ltv *sys, const double *U, const double *e, const double *u,
                         const double *Wu, double lambda, double *out)
{
    const int N = (int)sys->N, n = sys->n, nu = sys->nu, nz = sys->nz, m = N * nu, r = N * nz;
    long double *T = calloc((size_t)r * m, sizeof *T), *H = calloc((size_t)m * m, sizeof *H);
    long double *b = calloc((size_t)m, sizeof *b), *x = calloc((size_t)n * nu, sizeof *x);
    long double *xn = calloc((size_t)n * nu, sizeof *xn), *We = calloc((size_t)r, sizeof *We);
    /* column block j of T: D(j) at row block j, C(t) A(t-1)..A(j+1) B(j) below */
    for (int j = 0; j < N; j++) {
        for (int k = 0; k < n * nu; k++)
            x[k] = sys->B[(size_t)j * sys->sB + (size_t)k];
        if (sys->D)
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++)
                    T[(size_t)(j * nu + l) * r + (size_t)(j * nz + i)] =
                        EILC_AT(sys->D + (size_t)j * sys->sD, nz, i, l);
        eilc_ltv_buf Ab;
        eilc_ltv_A_begin(sys, &Ab);
        for (int t = j + 1; t < N; t++) {
            const double *C = sys->C + (size_t)t * sys->sC, *A = eilc_ltv_A(sys, t, &Ab);
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++) {
                    long double a = 0;
                    for (int k = 0; k < n; k++)
                        a += (long double)EILC_AT(C, nz, i, k) * x[l * n + k];
                    T[(size_t)(j * nu + l) * r + (size_t)(t * nz + i)] = a;
                }
            for (int l = 0; l < nu; l++)
                for (int i = 0; i < n; i++) {
                    long double a = 0;
                    for (int k = 0; k < n; k++)
                        a += (long double)EILC_AT(A, n, i, k) * x[l * n + k];
                    xn[l * n + i] = a;
                }
            memcpy(x, xn, sizeof *x * (size_t)(n * nu));
        }
    }
    /* U T and U e in place (U(t) upper triangular) */
    for (int t = 0; t < N; t++) {
        const double *Ut = U ? U + (size_t)t * nz * nz : NULL;
        for (int i = 0; i < nz; i++) {
            long double a = 0;
            for (int k = i; k < nz; k++)
                a += (Ut ? (long double)EILC_AT(Ut, nz, i, k) : (long double)(i == k)) *
                     e[t * nz + k];
            We[t * nz + i] = a;
            for (int c = 0; c < m; c++) {
                long double s = 0;
                for (int k = i; k < nz; k++)
                    s += (Ut ? (long double)EILC_AT(Ut, nz, i, k) : (long double)(i == k)) *
                         T[(size_t)c * r + (size_t)(t * nz + k)];
                T[(size_t)c * r + (size_t)(t * nz + i)] = s; /* rows i..nz-1 of block t read */
            }
        }
    }
    for (int j = 0; j < m; j++) {
        for (int i = 0; i < m; i++) {
            long double a = 0;
            for (int k = 0; k < r; k++)
                a += T[(size_t)i * r + k] * T[(size_t)j * r + k];
            if (i / nu == j / nu)
                a += EILC_AT(Wu, nu, i % nu, j % nu);
            if (i == j)
                a += lambda;
            H[(size_t)j * m + i] = a;
        }
        long double a = 0;
        for (int k = 0; k < r; k++)
            a += T[(size_t)j * r + k] * We[k];
        b[j] = a; /* rhs of H du = T'W e - Wu u_k */
        for (int l = 0; l < nu; l++)
            b[j] -= (long double)EILC_AT(Wu, nu, j % nu, l) * u[(j / nu) * nu + l];
    }
    /* Cholesky H = R'R (upper R in H), then R'R du = b */
    for (int j = 0; j < m; j++) {
        for (int i = 0; i <= j; i++) {
            long double s = H[(size_t)j * m + i];
            for (int k = 0; k < i; k++)
                s -= H[(size_t)i * m + k] * H[(size_t)j * m + k];
            if (i < j)
                H[(size_t)j * m + i] = s / H[(size_t)i * m + i];
            else {
                assert_true(s > 0);
                H[(size_t)j * m + j] = sqrtl(s);
            }
        }
    }
    for (int i = 0; i < m; i++) {
        long double s = b[i];
        for (int k = 0; k < i; k++)
            s -= H[(size_t)i * m + k] * b[k];
        b[i] = s / H[(size_t)i * m + i];
    }
    for (int i = m - 1; i >= 0; i--) {
        long double s = b[i];
        for (int k = i + 1; k < m; k++)
            s -= H[(size_t)k * m + i] * b[k];
        b[i] = s / H[(size_t)i * m + i];
    }
    for (int i = 0; i < m; i++)
        out[i] = (double)(u[i] + b[i]);
    free(T);
    free(H);
    free(b);
    free(x);
    free(xn);
    free(We);
}

/* Solve the update on sys, estimate both condition numbers, compare with the exact ones.
 * want_refused: the update's own accuracy check must refuse. */
static void check_condition(const char *what, const eilc_ltv *sys, const double *U,
                            const double *Wu, double lambda, bool want_refused,
                            double kappa_min, double kappa_max)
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
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_riccati_ws_alloc(&ws, N, sys->n, nu, nz), EILC_OK);
    eilc_status st = eilc_riccati_update(&ws, sys, U, e, u, Wu, lambda, un, &err);
    if (st != (want_refused ? EILC_STATUS_ILL_CONDITIONED : EILC_OK))
        print_message("%s: update returned %s (%s), expected %s\n", what, eilc_strerror(st),
                      eilc_error_text(&err), want_refused ? "ill-conditioned" : "OK");
    if (want_refused && st == EILC_STATUS_ILL_CONDITIONED) {
        assert_non_null(strstr(eilc_error_text(&err), "cannot solve the ILC update accurately"));
        assert_non_null(strstr(eilc_error_text(&err), "condition number of H"));
        assert_non_null(strstr(eilc_error_text(&err), EILC_ILL_CONDITIONED_ADVICE));
    }
    const double error_estimate = ws.error_estimate;
    const bool measured = long_double_is_finer();
    double error = NAN;
    if (measured) {
        double *ref = eilc_alloc((size_t)N * nu);
        reference_ld(sys, U, e, u, Wu, lambda, ref);
        error = tu_rel_diff(un, ref, (size_t)N * nu);
        eilc_free(ref);
    }
    double kappa, kappa_s, rc, rc_s;
    int passes, passes_s;
    exact_condition(sys, U, Wu, lambda, &kappa, &kappa_s);
    assert_int_equal(eilc_riccati_rcond(&ws, sys, U, Wu, lambda, false, &rc, &passes), EILC_OK);
    assert_int_equal(eilc_riccati_rcond(&ws, sys, U, Wu, lambda, true, &rc_s, &passes_s), EILC_OK);
    const double est = 1.0 / rc, est_s = 1.0 / rc_s;
    print_message("%-32s kappa1(H) %.4g (estimate %.4g), kappa1(DHD) %.4g (estimate %.4g); "
                  "%d + %d passes; error %.2g (estimate %.2g)\n",
                  what, kappa, est, kappa_s, est_s, passes, passes_s, error, error_estimate);
    if (!(est <= kappa * 1.01 && est >= kappa / 10))
        fail_msg("%s: kappa1(H) estimate %.6g, exact %.6g", what, est, kappa);
    if (!(est_s <= kappa_s * 1.01 && est_s >= kappa_s / 10))
        fail_msg("%s: kappa1(DHD) estimate %.6g, exact %.6g", what, est_s, kappa_s);
    assert_true(passes <= 22 && passes_s <= 23);
    assert_int_equal(st, want_refused ? EILC_STATUS_ILL_CONDITIONED : EILC_OK);
    /* the verdict follows the rounding error estimate, and the estimate the error of u_next
     * measured against the long double solution: within a factor of 10 (above the 1e-14 that
     * a well-conditioned solve may differ from it in any case) */
    assert_true(want_refused ? error_estimate > EILC_RICCATI_ERROR_MAX
                             : error_estimate <= EILC_RICCATI_ERROR_MAX);
    if (measured && !(error_estimate <= 10 * error + 1e-14 && error_estimate >= error / 10))
        fail_msg("%s: rounding error estimate %.3g, error %.3g", what, error_estimate, error);
    /* the problem is what its name says */
    if (!(kappa >= kappa_min && kappa <= kappa_max))
        fail_msg("%s: kappa1(H) = %.3g, not in [%.3g, %.3g]", what, kappa, kappa_min, kappa_max);
    eilc_riccati_ws_free(&ws);
    eilc_error_free(&err);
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
        check_condition(what, &sys, U, Wu, 0.3, false, 1.0, 1e6);
        eilc_free(p);
        eilc_free(U);
    }
}

static void test_riccati_condition_graded(void **state)
{
    (void)state;
    /* xi+ = 0.5 xi + du, dz = xi, W(t) = 2^t: H spans 12 decades, but its scaled form is mild,
     * and the recursion solves it (the update accepts) */
    const long N = 40;
    double m[3] = {0.5, 1.0, 1.0};
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1, .A = m, .B = m + 1, .C = m + 2};
    double U[40];
    for (long t = 0; t < N; t++)
        U[t] = pow(2.0, 0.5 * (double)t);
    const double Wu = 0.1;
    check_condition("graded weights SISO:", &sys, U, &Wu, 1.0, false, 1e10, 1e14);
}

static void test_riccati_condition_ill_conditioned(void **state)
{
    (void)state;
    /* SISO with a zero at 2: dz(t) = du(t) - 2 du(t-1) (xi+ = du, dz = -2 xi + du), so T = I - 2S
     * and T^-1 = sum (2S)^k: H = T'T + 1e-13 I has a condition of about 4^N in every scaling,
     * 6e12 for N = 20, and u_next an error of 4e-5: refused */
    const long N = 20;
    double m[4] = {0.0, 1.0, -2.0, 1.0};
    eilc_ltv sys = {.N = N, .n = 1, .nu = 1, .nz = 1, .A = m, .B = m + 1, .C = m + 2, .D = m + 3};
    const double Wu = 0.0;
    check_condition("non-minimum-phase SISO:", &sys, NULL, &Wu, 1e-13, true, 1e11, 1e14);
    /* MIMO: two inputs through the same column of B into one output: H's direction e1 - e2
     * is held only by Wu + lambda = 1e-11, kappa1(H) = 3e11; but the right-hand side
     * T'W e - Wu u_k hardly has a component along it, and the recursion's answer is good to
     * 6e-7: accepted (a condition number alone would have refused it) */
    uint64_t s = 43;
    eilc_ltv mimo;
    double *p = fixture_random_ltv(&s, 30, 3, 2, 1, 0, 0.4, &mimo);
    double *B = (double *)mimo.B;
    for (long t = 0; t < mimo.N; t++)
        for (int i = 0; i < 3; i++)
            EILC_AT(B + t * 6, 3, i, 1) = EILC_AT(B + t * 6, 3, i, 0);
    const double Wu2[4] = {1e-11, 0.0, 0.0, 1e-11};
    check_condition("MIMO, inputs with one effect:", &mimo, NULL, Wu2, 0.0, false, 1e10, 1e14);
    eilc_free(p);
}

/* ---- a recursion whose errors grow: the weights of a Kalman filter without process noise ---- */

/* The update by the Riccati recursion in long double, for nu = nz = 1 and D = 0 (written here
 * for the test: the same mathematics as riccati.h, 2^11 times finer arithmetic). Where the
 * double recursion's errors grow by a factor G, this one's grow by the same G from 2^-11
 * times smaller roundings, so it measures the double answer's error to about 1/2048 of it. */
static void reference_riccati_ld(const eilc_ltv *sys, const double *w, const double *e,
                                 const double *u, double Wu, double lambda, double *out)
{
    enum { NMAX = 4 };
    const int n = sys->n;
    const long N = sys->N;
    long double P[NMAX * NMAX] = {0}, Pn[NMAX * NMAX], p[NMAX] = {0}, pn[NMAX], xi[NMAX] = {0};
    long double *L = calloc((size_t)N * n, sizeof *L), *l = calloc((size_t)N, sizeof *l);
    assert_true(n <= NMAX && sys->nu == 1 && sys->nz == 1 && !sys->D);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, (long)t, &Ab), *B = sys->B + t * sys->sB;
        const double *C = sys->C + t * sys->sC;
        long double PB[NMAX], g = Wu + lambda, Ln[NMAX], r = Wu * u[t];
        for (int i = 0; i < n; i++) {
            PB[i] = 0;
            for (int k = 0; k < n; k++)
                PB[i] += P[i + k * n] * B[k];
        }
        for (int i = 0; i < n; i++)
            g += B[i] * PB[i];
        for (int j = 0; j < n; j++) { /* Ln = B'P A */
            Ln[j] = 0;
            for (int i = 0; i < n; i++)
                Ln[j] += PB[i] * A[i + j * n];
        }
        for (int k = 0; k < n; k++)
            r += B[k] * p[k];
        for (int j = 0; j < n; j++)
            L[t * n + j] = Ln[j] / g;
        l[t] = r / g;
        /* P = w C'C + A'P A - Ln' L, p = -w C' e + A'p - Ln' l */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                long double a = w[t] * C[i] * C[j] - Ln[i] * L[t * n + j];
                for (int k = 0; k < n; k++)
                    for (int q = 0; q < n; q++)
                        a += A[k + i * n] * P[k + q * n] * A[q + j * n];
                Pn[i + j * n] = a;
            }
        for (int i = 0; i < n; i++) {
            long double a = -w[t] * C[i] * e[t] - Ln[i] * l[t];
            for (int k = 0; k < n; k++)
                a += A[k + i * n] * p[k];
            pn[i] = a;
        }
        memcpy(P, Pn, sizeof P);
        memcpy(p, pn, sizeof p);
    }
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < N; t++) {
        const double *A = eilc_ltv_A(sys, (long)t, &Ab), *B = sys->B + t * sys->sB;
        long double du = -l[t], xn[NMAX];
        for (int k = 0; k < n; k++)
            du -= L[t * n + k] * xi[k];
        out[t] = (double)(u[t] + du);
        for (int i = 0; i < n; i++) {
            xn[i] = B[i] * du;
            for (int k = 0; k < n; k++)
                xn[i] += A[i + k * n] * xi[k];
        }
        memcpy(xi, xn, sizeof xn);
    }
    free(L);
    free(l);
}

/* Scaled covariance weights w(t) = var(0) / var(t) of z = x1 under a Kalman filter that measures
 * y = x2 with variance R and assumes no process noise (P(0|-1) = I): P(t|t) shrinks towards 0
 * as fast as A forgets, so the weights span tens of decades over a short trial. */
static void filter_weights(const double *A, long N, double R, double *w)
{
    double P[4] = {1, 0, 0, 1}, v0 = 0;
    for (long t = 0; t < N; t++) {
        /* measurement update with y = x2: K = P c / (c'P c + R), P = P - K c'P */
        const double s = P[3] + R, k0 = P[2] / s, k1 = P[3] / s;
        const double a = P[0] - k0 * P[2], b = P[2] - k1 * P[2], d = P[3] - k1 * P[3];
        const double var = a; /* Sigma_e(t) = (P(t|t))_11 */
        if (t == 0)
            v0 = var;
        w[t] = v0 / var;
        /* time update P = A P A' (symmetric, column-major) */
        const double Pf[4] = {a, b, b, d};
        double AP[4];
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 2; i++)
                AP[i + 2 * j] = A[i] * Pf[2 * j] + A[i + 2] * Pf[1 + 2 * j];
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 2; i++)
                P[i + 2 * j] = AP[i] * A[j] + AP[i + 2] * A[j + 2];
    }
}

/* The error estimate is one sample of the change that rounding-size perturbations make, the
 * error another (the roundings that happened): their ratio is random. Over this sweep it lies
 * in [0.28, 27]; the test allows [1/10, 100], and the verdict is checked where the error is
 * 10 times away from the threshold. */
static void test_riccati_error_estimate_growing_errors(void **state)
{
    (void)state;
    if (!long_double_is_finer())
        skip(); /* no finer arithmetic to measure the error with */
    /* x1+ = x2 + du, x2+ = -0.2 x1 + 0.3 x2, z = x1: the weights grow about 10x a sample; the
     * errors of p_t grow backward through A - B L faster than p_t, so u_next loses digits the
     * longer the trial, while H scaled to a unit diagonal stays well conditioned (its condition
     * is at most about 1e5) */
    const double A[4] = {0.0, -0.2, 1.0, 0.3}, B[2] = {1.0, 0.0}, C[2] = {1.0, 0.0};
    const double Wu = 0.1, lambda = 1.0;
    const long Ns[] = {20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 80};
    bool accepted = false, refused = false;
    for (size_t c = 0; c < sizeof Ns / sizeof Ns[0]; c++) {
        const long N = Ns[c];
        eilc_ltv sys = {.N = N, .n = 2, .nu = 1, .nz = 1, .A = A, .B = B, .C = C};
        double *w = eilc_alloc((size_t)N), *U = eilc_alloc((size_t)N), *e = eilc_alloc((size_t)N);
        double *u = eilc_alloc((size_t)N), *un = eilc_alloc((size_t)N);
        double *ref = eilc_alloc((size_t)N);
        filter_weights(A, N, 1e-2, w);
        for (long t = 0; t < N; t++) {
            U[t] = sqrt(w[t]);
            e[t] = 0.3 * (1.0 - cos(0.2 * (double)t));
        }
        eilc_riccati_ws ws;
        eilc_error err = EILC_ERROR_INIT;
        assert_int_equal(eilc_riccati_ws_alloc(&ws, N, 2, 1, 1), EILC_OK);
        eilc_status st = eilc_riccati_update(&ws, &sys, U, e, u, &Wu, lambda, un, &err);
        reference_riccati_ld(&sys, w, e, u, Wu, lambda, ref);
        const double error = tu_rel_diff(un, ref, (size_t)N);
        double rc_s = 0;
        assert_int_equal(eilc_riccati_rcond(&ws, &sys, U, &Wu, lambda, true, &rc_s, NULL), EILC_OK);
        print_message("N = %ld: weights span %.1e, kappa1(DHD) about %.3g; error %.3g "
                      "(estimate %.3g): %s\n",
                      N, w[N - 1], 1.0 / rc_s, error, ws.error_estimate,
                      st == EILC_OK ? "accepted" : "refused");
        assert_true(1.0 / rc_s < 1e6);
        if (!(ws.error_estimate <= 100 * error + 1e-14 && ws.error_estimate >= error / 10))
            fail_msg("N = %ld: rounding error estimate %.3g, error %.3g", N, ws.error_estimate,
                     error);
        if (error <= EILC_RICCATI_ERROR_MAX / 10)
            assert_int_equal(st, EILC_OK);
        if (error >= EILC_RICCATI_ERROR_MAX * 10) {
            assert_int_equal(st, EILC_STATUS_ILL_CONDITIONED);
            assert_non_null(strstr(eilc_error_text(&err), EILC_ILL_CONDITIONED_ADVICE));
        }
        accepted = accepted || st == EILC_OK;
        refused = refused || st == EILC_STATUS_ILL_CONDITIONED;
        eilc_riccati_ws_free(&ws);
        eilc_error_free(&err);
        double *bufs[] = {w, U, e, u, un, ref};
        for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
            eilc_free(bufs[i]);
    }
    assert_true(accepted && refused); /* the sweep crosses the threshold */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_norm1_estimate),
        cmocka_unit_test(test_riccati_condition_well_conditioned),
        cmocka_unit_test(test_riccati_condition_graded),
        cmocka_unit_test(test_riccati_condition_ill_conditioned),
        cmocka_unit_test(test_riccati_error_estimate_growing_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
