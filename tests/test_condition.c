/* The Hager-Higham 1-norm estimator (math/normest.h) on explicit matrices, against the exact
 * norm (issue 24: the estimator the Riccati update's condition estimate is built on).
 *
 * The estimator's known factor: every estimate is |A x|_1 / |x|_1 for some x, so it never
 * exceeds the norm (up to rounding); Higham (1988) finds it within a factor of 3, usually exact.
 * No factor is guaranteed, so the test takes 10, as test_checks does for LAPACK's dpocon (the
 * same algorithm), and prints how close it came. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_norm1_estimate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
