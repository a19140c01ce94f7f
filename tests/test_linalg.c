/* The LAPACK wrappers of linalg.h and what their codes mean, routine by routine:
 * - dpotrf: a matrix that is not positive definite is EILC_STATUS_NOT_PD with the failing minor;
 * - dgesv: a manufactured solution (pick X, form B = A X, solve) to 100 eps; an exactly
 *   singular matrix is EILC_STATUS_SINGULAR, not "not positive definite"; zgesv the same on
 *   complex matrices;
 * - dgeev: the eigenvalues of a rotation by theta are exp(+-i theta);
 * - dsyev: the eigenvalues of a matrix with known spectrum (Q diag Q');
 * - the weights' triangular product against a hand computation. */
#include "testutil.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "math/linalg.h"

static void test_dpotrf_not_pd(void **state)
{
    (void)state;
    double A[9] = {4, 2, 0, 2, 1, 0, 0, 0, 1}; /* the leading 2 x 2 block is singular */
    int pivot = -1;
    assert_int_equal(eilc_dpotrf('L', 3, A, 3, &pivot), EILC_STATUS_NOT_PD);
    assert_int_equal(pivot, 2);
}

static void test_dgesv(void **state)
{
    (void)state;
    uint64_t s = 5;
    enum { n = 6, k = 2 };
    double A[n * n], LU[n * n], X[n * k], B[n * k];
    int ipiv[n];
    for (int i = 0; i < n * n; i++)
        A[i] = tu_uniform(&s) + (i % (n + 1) == 0 ? 3.0 : 0.0);
    for (int i = 0; i < n * k; i++)
        X[i] = tu_uniform(&s);
    for (int j = 0; j < k; j++)
        for (int i = 0; i < n; i++) {
            double v = 0.0;
            for (int p = 0; p < n; p++)
                v += EILC_AT(A, n, i, p) * EILC_AT(X, n, p, j);
            EILC_AT(B, n, i, j) = v;
        }
    memcpy(LU, A, sizeof A);
    assert_int_equal(eilc_dgesv(n, k, LU, n, ipiv, B, n), EILC_OK);
    assert_true(tu_rel_diff(B, X, n * k) < 100 * 2.2e-16);

    double S[4] = {1, 2, 2, 4}, b[2] = {1, 1}; /* rank 1: a zero pivot */
    assert_int_equal(eilc_dgesv(2, 1, S, 2, ipiv, b, 2), EILC_STATUS_SINGULAR);
}

static void test_zgesv(void **state)
{
    (void)state;
    uint64_t s = 8;
    enum { n = 5 };
    double complex A[n * n], LU[n * n], x[n], b[n];
    int ipiv[n];
    for (int i = 0; i < n * n; i++)
        A[i] = tu_uniform(&s) + I * tu_uniform(&s) + (i % (n + 1) == 0 ? 3.0 : 0.0);
    for (int i = 0; i < n; i++)
        x[i] = tu_uniform(&s) + I * tu_uniform(&s);
    double xmax = 0.0, dmax = 0.0;
    for (int i = 0; i < n; i++) {
        double complex v = 0.0;
        for (int p = 0; p < n; p++)
            v += A[p * n + i] * x[p];
        b[i] = v;
    }
    memcpy(LU, A, sizeof A);
    assert_int_equal(eilc_zgesv(n, 1, LU, n, ipiv, b, n), EILC_OK);
    for (int i = 0; i < n; i++) {
        dmax = fmax(dmax, cabs(b[i] - x[i]));
        xmax = fmax(xmax, cabs(x[i]));
    }
    assert_true(dmax < 100 * 2.2e-16 * xmax);

    double complex S[4] = {1, I, I, -1}, c[2] = {1, 1}; /* rank 1: a zero pivot */
    assert_int_equal(eilc_zgesv(2, 1, S, 2, ipiv, c, 2), EILC_STATUS_SINGULAR);
}

static void test_eigenvalues_general(void **state)
{
    (void)state;
    const double th = 0.3;
    double R[4] = {cos(th), sin(th), -sin(th), cos(th)}, wr[2], wi[2], work[8];
    assert_int_equal(eilc_eigenvalues_general(2, R, wr, wi, work, 8), EILC_OK);
    for (int i = 0; i < 2; i++)
        assert_close(wr[i], cos(th), 1e-15);
    assert_close(fmax(wi[0], wi[1]), sin(th), 1e-15);
    assert_close(fmin(wi[0], wi[1]), -sin(th), 1e-15);
}

static void test_sym_eigenvalues(void **state)
{
    (void)state;
    /* Q = a Householder reflection I - 2 v v'/|v|^2, A = Q diag(1, 2, 5) Q' */
    const double v[3] = {1, 2, 3}, d[3] = {1, 2, 5}, vv = 14;
    double Q[9], A[9], w[3];
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++)
            EILC_AT(Q, 3, i, j) = (i == j) - 2 * v[i] * v[j] / vv;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
            double a = 0.0;
            for (int p = 0; p < 3; p++)
                a += EILC_AT(Q, 3, i, p) * d[p] * EILC_AT(Q, 3, j, p);
            EILC_AT(A, 3, i, j) = a;
        }
    assert_int_equal(eilc_sym_eigenvalues(3, A, w), EILC_OK);
    for (int i = 0; i < 3; i++)
        assert_close(w[i], d[i], 1e-14);
}

static void test_upper_mul(void **state)
{
    (void)state;
    const double U[4] = {2, 0, 3, 5}; /* [[2, 3], [0, 5]] column-major */
    const double X[4] = {1, 2, -1, 4};
    double out[4];
    eilc_small_upper_mul(2, 2, U, X, out);
    assert_true(out[0] == 2 * 1 + 3 * 2 && out[1] == 5 * 2);
    assert_true(out[2] == 2 * -1 + 3 * 4 && out[3] == 5 * 4);
    eilc_small_upper_mul(2, 2, NULL, X, out);
    assert_memory_equal(out, X, sizeof X);
}

/* eilc_pow2 and eilc_frexp_exponent against libm's ldexp and frexp, bit for bit: every exponent
 * of a double's range and beyond, and x over normal and subnormal numbers of both signs. */
static void test_pow2_exponent(void **state)
{
    (void)state;
    for (int e = -1200; e <= 1200; e++) {
        const double a = eilc_pow2(e), b = ldexp(1.0, e);
        assert_memory_equal(&a, &b, sizeof a);
    }
    const double xs[] = {0.0, -0.0, 1.0, 0.75, 3.0, 1e-300, 4.9e-324, 2.2250738585072014e-308,
                         2.2250738585072009e-308, 1.7976931348623157e308, 123456.789, -2.5e-310};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        int e;
        (void)frexp(xs[i], &e);
        assert_int_equal(eilc_frexp_exponent(xs[i]), e);
    }
    for (int k = -1074; k <= 1023; k++) { /* 2^k and its neighbours */
        const double x = ldexp(1.0, k), xs2[3] = {x, nextafter(x, 0.0), nextafter(x, INFINITY)};
        for (int i = 0; i < 3; i++) {
            int e;
            (void)frexp(xs2[i], &e);
            assert_int_equal(eilc_frexp_exponent(xs2[i]), e);
        }
    }
}

/* eilc_all_finite against isfinite: every length to 40 with one special value at each place,
 * and the largest finite, subnormal and signed-zero values, which are finite. */
static void test_all_finite(void **state)
{
    (void)state;
    const double finite[] = {0.0, -0.0, 1.0, -1.7976931348623157e308, 4.9e-324, -2.5e-310};
    const double special[] = {INFINITY, -INFINITY, NAN, -NAN};
    double v[40];
    for (int n = 0; n <= 40; n++) {
        for (int i = 0; i < n; i++)
            v[i] = finite[i % 6];
        assert_true(eilc_all_finite(v, n));
        for (int at = 0; at < n; at++)
            for (int k = 0; k < 4; k++) {
                const double keep = v[at];
                v[at] = special[k];
                assert_false(eilc_all_finite(v, n));
                assert_true(eilc_all_finite(v, at)); /* the part before it */
                v[at] = keep;
            }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dpotrf_not_pd),     cmocka_unit_test(test_dgesv),
        cmocka_unit_test(test_zgesv),
        cmocka_unit_test(test_eigenvalues_general), cmocka_unit_test(test_sym_eigenvalues),
        cmocka_unit_test(test_upper_mul),
        cmocka_unit_test(test_pow2_exponent),
        cmocka_unit_test(test_all_finite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
