/* The EKF's two kernels of the joint's pattern updates (ekf.h, ekf->avx2): the AVX2 one (a
 * column of a 4 x 4 matrix in one register) and the portable one (two rows at a time) must give
 * the same bits, and eilc_ekf_alloc must choose the AVX2 one exactly when the processor has it.
 * Two filters of the flexible joint, one with each kernel, run the same measurement and time
 * updates from the same random states and covariances; every array the filter shows (x, P, K,
 * S, yhat, F) and every status must be the same double for double: the same bits, or both NaN
 * (C fixes no NaN's payload). No tolerance: a lane whose operations came in another order, a
 * contraction to a fused multiply-add or a product left out where it is not +-0 changes the
 * last bit of some entry in a few thousand random cases. The damaged covariances (non-finite,
 * huge, indefinite) are where the kernels give up, at different points, for the full update:
 * the bits must agree there too. test_kernels compares the chosen kernel with a plain
 * transcription of the update. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "base/rng.h"
#include "estimators/ekf.h"
#include "math/avx2.h"
#include "math/linalg.h"
#include "plants/joint/joint.h"
#include "fixture_joint.h"

/* Both NaN (any payload), or the same bits (so +0 and -0 differ). */
static bool same_bits(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

static void expect_same(const char *what, long c, int step, const double *avx,
                        const double *portable, int n)
{
    for (int i = 0; i < n; i++)
        if (!same_bits(avx[i], portable[i]))
            fail_msg("case %ld, step %d: %s[%d]: AVX2 %a, portable %a", c, step, what, i, avx[i],
                     portable[i]);
}

/* everything a filter shows */
static void expect_filters_same(const eilc_ekf *a, const eilc_ekf *b, long c, int step)
{
    expect_same("x", c, step, a->x, b->x, 4);
    expect_same("P", c, step, a->P, b->P, 16);
    expect_same("K", c, step, a->K, b->K, 8);
    expect_same("S", c, step, a->S, b->S, 4);
    expect_same("yhat", c, step, a->yhat, b->yhat, 2);
    expect_same("F", c, step, a->F, b->F, 16);
}

/* The two filters, a with the kernel eilc_ekf_alloc chose, b with the portable one. */
typedef struct {
    eilc_joint joint;
    eilc_model model;
    eilc_ekf a, b;
} two_filters;

static void two_filters_init(two_filters *t)
{
    eilc_joint_init(&t->joint, &fixture_params, 1e-3);
    t->model = eilc_joint_model(&t->joint);
    assert_int_equal(eilc_ekf_alloc(&t->a, &t->model), EILC_OK);
    assert_int_equal(eilc_ekf_alloc(&t->b, &t->model), EILC_OK);
    t->b.avx2 = false;
}

static void two_filters_free(two_filters *t)
{
    eilc_ekf_free(&t->a);
    eilc_ekf_free(&t->b);
}

/* cmocka's setup and teardown: the two filters as the test's state */
static int setup(void **state)
{
    static two_filters t;
    two_filters_init(&t);
    *state = &t;
    return 0;
}

static int teardown(void **state)
{
    two_filters_free(*state);
    return 0;
}

/* the measurement update in both, the same status and arrays; the status */
static eilc_status measure_both(two_filters *t, const double y[2], long c, int step)
{
    const eilc_status st = eilc_ekf_measure(&t->a, y, NULL);
    assert_int_equal(st, eilc_ekf_measure(&t->b, y, NULL));
    expect_filters_same(&t->a, &t->b, c, step);
    return st;
}

/* the time update in both, the same arrays */
static void predict_both(two_filters *t, double tau, long c, int step)
{
    eilc_ekf_predict(&t->a, &tau);
    eilc_ekf_predict(&t->b, &tau);
    expect_filters_same(&t->a, &t->b, c, step);
}

/* Q, R (diagonal, the joint's measurement pattern) and the start, the same in both; the
 * arrays the filters show but do not set on every path are cleared alike */
static void two_filters_reset(two_filters *t, double q, double r0, double r1, const double x[4],
                              const double P[16])
{
    eilc_ekf *f[2] = {&t->a, &t->b};
    for (int k = 0; k < 2; k++) {
        f[k]->Q[0] = q;
        const double R[4] = {r0, 0.0, 0.0, r1};
        memcpy(f[k]->R, R, sizeof R);
        eilc_ekf_reset(f[k], x, P);
        memset(f[k]->K, 0, 8 * sizeof(double));
        memset(f[k]->S, 0, 4 * sizeof(double));
        memset(f[k]->yhat, 0, 2 * sizeof(double));
        memset(f[k]->F, 0, 16 * sizeof(double));
    }
}

/* P = s (A A' + 1e-9 I), A with standard normal entries: symmetric positive definite */
static void random_definite(eilc_rng *g, double s, double P[16])
{
    double A[16];
    for (int i = 0; i < 16; i++)
        A[i] = eilc_rng_normal(g);
    eilc_small_mul_nt(4, 4, 4, A, A, P);
    for (int i = 0; i < 16; i++)
        P[i] = s * (P[i] + (i % 5 == 0 ? 1e-9 : 0.0));
}

/* A state of the joint: positions of a few tenths of a radian, velocities up to a few rad/s
 * (across the friction's steep region near qm' = 0) */
static void random_state(eilc_rng *g, double x[4])
{
    for (int i = 0; i < 4; i++)
        x[i] = (i < 2 ? 0.3 : 2.0 * pow(10.0, -3.0 * eilc_rng_uniform(g))) * eilc_rng_normal(g);
}

static void test_dispatch(void **state)
{
    const two_filters *t = *state;
#if EILC_HAVE_AVX2
    const bool has = __builtin_cpu_supports("avx2");
#else
    const bool has = false;
#endif
    assert_int_equal(t->a.avx2, has);
    assert_false(t->b.avx2);
}

/* 20000 random starts of the joint's filter (states, covariances from 1e-10 to 1 in scale, q
 * and the measurement variances from 1e-10 to 1e-2), each 4 measurement and time updates on
 * measurements of the state with noise: every array the same in both kernels. */
static void test_kernels_same_bits(void **state)
{
    two_filters *t = *state;
    if (!t->a.avx2)
        skip();
    eilc_rng g;
    eilc_rng_stream(&g, 2024, 1, 0);
    long differ = 0, notpd = 0; /* steps where P(1, 1) changed; S not positive definite */
    for (long c = 0; c < 20000; c++) {
        double x[4], P[16];
        random_state(&g, x);
        random_definite(&g, pow(10.0, -10.0 * eilc_rng_uniform(&g)), P);
        const double q = pow(10.0, -10.0 + 8.0 * eilc_rng_uniform(&g));
        const double r0 = pow(10.0, -10.0 + 8.0 * eilc_rng_uniform(&g));
        const double r1 = pow(10.0, -10.0 + 8.0 * eilc_rng_uniform(&g));
        two_filters_reset(t, q, r0, r1, x, P);
        for (int step = 0; step < 4; step++) {
            double y[2];
            eilc_joint_meas(&t->joint, x, y);
            y[0] += sqrt(r0) * eilc_rng_normal(&g);
            y[1] += sqrt(r1) * eilc_rng_normal(&g);
            if (measure_both(t, y, c, step) != EILC_OK) {
                notpd++;
                break;
            }
            const double tau = 0.3 * eilc_rng_normal(&g), before = t->a.P[5];
            predict_both(t, tau, c, step);
            differ += t->a.P[5] != before;
            eilc_joint_step(&t->joint, x, tau, x);
        }
    }
    print_message("steps where P(1, 1) changed: %ld, S not positive definite: %ld\n", differ,
                  notpd);
    /* the updates did change the covariance (the comparison is not of copies) */
    assert_true(differ > 70000);
}

/* Where the kernels give up: P(0|-1) with +-Inf, NaN or +-1e308 in a symmetric pair, scaled to
 * 1e303 .. 1e308, with negative variances (S not positive definite), with -0 off the diagonal,
 * or near 1e308 in a direction H does not see (S small, the Joseph form near overflow; the
 * AVX2 kernel's check of a sum of all entries gives up where the portable one's does not); the
 * time update on it directly (its kernel's own check of P) in half the cases, then up to two
 * measurement and time updates. 20000 cases: statuses and arrays the same in both; the counts
 * (fixed seed) show each outcome of the measurement update was met. */
static void test_damaged_same_bits(void **state)
{
    two_filters *t = *state;
    if (!t->a.avx2)
        skip();
    eilc_rng g;
    eilc_rng_stream(&g, 2024, 2, 0);
    long notpd = 0, ok_nonfinite = 0, ok_finite = 0;
    for (long c = 0; c < 20000; c++) {
        double x[4], P[16];
        random_state(&g, x);
        const long kind = (long)(9.0 * eilc_rng_uniform(&g)) % 9;
        random_definite(&g, 1e-4, P);
        if (kind <= 4) {
            const double bad[5] = {INFINITY, -INFINITY, NAN, 1e308, -1e308};
            const int i = (int)(4.0 * eilc_rng_uniform(&g)) % 4;
            const int j = (int)(4.0 * eilc_rng_uniform(&g)) % 4;
            EILC_AT(P, 4, i, j) = EILC_AT(P, 4, j, i) = bad[kind];
        } else if (kind == 5) {
            const double s = pow(10.0, 303.0 + 5.0 * eilc_rng_uniform(&g)) / P[0];
            for (int i = 0; i < 16; i++)
                P[i] *= s;
        } else if (kind == 6) {
            for (int i = 0; i < 16; i++)
                P[i] = i % 5 == 0 ? -P[i] * eilc_rng_uniform(&g) : P[i];
        } else if (kind == 7) {
            for (int i = 0; i < 16; i++)
                P[i] = i % 5 == 0 ? P[i] : -0.0;
        } else { /* + s u u', u = (h(1, 2), 0, -h(1, 0), 0) in H's null space: S stays small,
                  * the Joseph form of a P near 1e308 may overflow */
            double H[8];
            eilc_joint_jac_meas(&t->joint, x, H);
            const double u[4] = {H[5], 0.0, -H[1], 0.0};
            const double s = pow(10.0, 305.0 + 3.3 * eilc_rng_uniform(&g)) /
                             (u[0] * u[0] + u[2] * u[2]);
            for (int j = 0; j < 4; j++)
                for (int i = 0; i < 4; i++)
                    EILC_AT(P, 4, i, j) += s * u[i] * u[j];
        }
        two_filters_reset(t, 1e-6, 1e-4, 1e-4, x, P);
        if (eilc_rng_uniform(&g) < 0.5) /* the time update on the damaged P */
            predict_both(t, 0.1, c, 0);
        for (int step = 1; step < 3; step++) {
            double y[2];
            eilc_joint_meas(&t->joint, x, y);
            if (measure_both(t, y, c, step) != EILC_OK) {
                notpd++;
                break;
            }
            if (!eilc_all_finite(t->a.P, 16) || !eilc_all_finite(t->a.K, 8)) {
                ok_nonfinite++;
                break;
            }
            ok_finite++;
            predict_both(t, -0.1, c, step);
        }
    }
    print_message("NOT_PD: %ld, OK not finite: %ld, OK finite: %ld\n", notpd, ok_nonfinite,
                  ok_finite);
    /* each outcome was met (fixed seed) */
    assert_true(notpd > 1000 && ok_nonfinite >= 10 && ok_finite > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_dispatch, setup, teardown),
        cmocka_unit_test_setup_teardown(test_kernels_same_bits, setup, teardown),
        cmocka_unit_test_setup_teardown(test_damaged_same_bits, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
