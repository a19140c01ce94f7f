/* The unscented Kalman filter (est_ukf.c), against closed forms:
 *   - on a linear model the unscented transform is exact, so the UKF is the Kalman filter:
 *     x_hat(t|t), P(t|t) and the gain of the `kf` estimator at every t to 1e-10 (relative to
 *     the largest entry), for the default alpha, beta, kappa and two other choices;
 *   - the time update through a quadratic map f_i(x) = c_i + b_i'x + x'A_i x of x ~ N(m, P):
 *     the mean is exact in n = 4 for any alpha, kappa (E f_i = c_i + b_i'm + m'A_i m + tr(A_i P));
 *     in n = 1 the variance of a + b x + q x^2 is exact, b^2 s + 4 b q m s + q^2 (4 m^2 s + 2 s^2)
 *     (s = sigma^2), exactly when kappa + beta = 2 with alpha = 1 (the defaults), and off by
 *     (kappa + beta - 2) q^2 s^2 otherwise (the UT's fourth moment is (1 + kappa) s^2, not 3 s^2);
 *   - the measurement update through y = a + b x + q x^2 + v in n = 1: gain Pxy / S and
 *     P(t|t) = s - Pxy^2 / S with Pxy = (b + 2 q m) s, S = Var y + R;
 *   - a covariance that is not positive definite is a runtime error naming t. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "estimators/estimator.h"
#include "math/linalg.h"
#include "plants/lti/lti.h"
#include "testutil.h"
#include "estimators/est_ukf.h"

enum { NX = 3, NU = 1, NY = 2, NZ = 1, NW = 2, NSTEPS = 200 };

typedef struct {
    double A[NX * NX], Bu[NX * NU], Br[NX * NZ], G[NX * NW], Cy[NY * NX], Dyu[NY * NU],
        Dyr[NY * NZ], Cz[NZ * NX], Dzu[NZ * NU], Dzr[NZ * NZ];
    double Q[NW * NW], R[NY * NY], P0[NX * NX], x0[NX];
    eilc_lti_matrices m;
} lti_case;

/* a random stable system with full noise covariances */
static void lti_case_init(lti_case *c, uint64_t seed)
{
    memset(c, 0, sizeof *c);
    uint64_t s = seed;
    for (int i = 0; i < NX * NX; i++)
        c->A[i] = 0.3 * tu_uniform(&s);
    for (int i = 0; i < NX; i++)
        EILC_AT(c->A, NX, i, i) += 0.5;
    for (int i = 0; i < NX * NU; i++)
        c->Bu[i] = tu_uniform(&s);
    for (int i = 0; i < NX * NZ; i++)
        c->Br[i] = tu_uniform(&s);
    for (int i = 0; i < NX * NW; i++)
        c->G[i] = tu_uniform(&s);
    for (int i = 0; i < NY * NX; i++)
        c->Cy[i] = tu_uniform(&s);
    for (int i = 0; i < NY * NU; i++)
        c->Dyu[i] = 0.2 * tu_uniform(&s);
    for (int i = 0; i < NZ * NX; i++)
        c->Cz[i] = tu_uniform(&s);
    /* Q = B B' + 0.1 I, R likewise, P0 likewise */
    double B[NX * NX];
    for (int i = 0; i < NX * NX; i++)
        B[i] = tu_uniform(&s);
    eilc_small_mul_nt(NW, NW, NW, B, B, c->Q);
    eilc_small_mul_nt(NY, NY, NY, B + 1, B + 1, c->R);
    eilc_small_mul_nt(NX, NX, NX, B, B, c->P0);
    for (int i = 0; i < NW; i++)
        EILC_AT(c->Q, NW, i, i) += 0.1;
    for (int i = 0; i < NY; i++)
        EILC_AT(c->R, NY, i, i) += 0.1;
    for (int i = 0; i < NX; i++) {
        EILC_AT(c->P0, NX, i, i) += 0.1;
        c->x0[i] = tu_uniform(&s);
    }
    c->m = (eilc_lti_matrices){.nx = NX, .nu = NU, .ny = NY, .nz = NZ, .nw = NW, .A = c->A,
                               .Bu = c->Bu, .Br = c->Br, .G = c->G, .Cy = c->Cy, .Dyu = c->Dyu,
                               .Dyr = c->Dyr, .Cz = c->Cz, .Dzu = c->Dzu, .Dzr = c->Dzr};
}

static void ukf_equals_kf(double alpha, double beta, double kappa)
{
    lti_case c;
    lti_case_init(&c, 42);
    eilc_ukf_settings par = {.alpha = alpha, .beta = beta, .kappa = kappa};
    eilc_est_settings s = {.model = eilc_lti_model(&c.m),
                           .Q = c.Q, .R = c.R, .P0 = c.P0, .x0 = c.x0, .nx_true = NX,
                           .own = &par};
    const eilc_estimator_ops *kf = eilc_estimator_get(EILC_ESTIMATOR_KF)->ops;
    const eilc_estimator_ops *uk = eilc_estimator_get(EILC_ESTIMATOR_UKF)->ops;
    eilc_error err = EILC_ERROR_INIT;
    void *shared = NULL, *a = NULL, *b = NULL;
    assert_int_equal(uk->prepare(&s, &shared, &err), EILC_OK);
    assert_int_equal(kf->create(&s, NULL, &a), EILC_OK);
    assert_int_equal(uk->create(&s, NULL, &b), EILC_OK);
    kf->reset(a, NULL);
    uk->reset(b, NULL);
    uint64_t rs = 7;
    double worst_x = 0, worst_P = 0, worst_K = 0;
    for (long t = 0; t < NSTEPS; t++) {
        double y[NY], in[NU + NZ];
        for (int i = 0; i < NY; i++)
            y[i] = 3.0 * tu_uniform(&rs);
        for (int i = 0; i < NU + NZ; i++)
            in[i] = tu_uniform(&rs);
        eilc_est_sample smp = {.y = y, .in = in, .x = NULL};
        assert_int_equal(kf->update(a, &smp, t, &err), EILC_OK);
        assert_int_equal(uk->update(b, &smp, t, &err), EILC_OK);
        double dx = tu_rel_diff(uk->mean(b), kf->mean(a), NX);
        double dP = tu_rel_diff(uk->covariance(b), kf->covariance(a), NX * NX);
        double dK = tu_rel_diff(uk->gain(b), kf->gain(a), NX * NY);
        worst_x = fmax(worst_x, dx);
        worst_P = fmax(worst_P, dP);
        worst_K = fmax(worst_K, dK);
        /* P(t|t) exactly symmetric */
        const double *P = uk->covariance(b);
        for (int i = 0; i < NX; i++)
            for (int j = 0; j < NX; j++)
                assert_true(EILC_AT(P, NX, i, j) == EILC_AT(P, NX, j, i));
        kf->predict(a, in);
        uk->predict(b, in);
        worst_x = fmax(worst_x, tu_rel_diff(uk->mean(b), kf->mean(a), NX));
        worst_P = fmax(worst_P, tu_rel_diff(uk->covariance(b), kf->covariance(a), NX * NX));
    }
    print_message("alpha %g beta %g kappa %g: max rel. diff. x %.2e, P %.2e, K %.2e\n", alpha,
                  beta, kappa, worst_x, worst_P, worst_K);
    assert_true(worst_x <= 1e-10);
    assert_true(worst_P <= 1e-10);
    assert_true(worst_K <= 1e-10);
    kf->destroy(a);
    uk->destroy(b);
    eilc_error_free(&err);
}

static void test_ukf_equals_kf(void **state)
{
    (void)state;
    ukf_equals_kf(1.0, 2.0, 0.0); /* the defaults */
    ukf_equals_kf(0.5, 2.0, 1.0);
    ukf_equals_kf(1e-2, 2.0, 0.0); /* tiny spread, large weights: still the KF */
}

/* A quadratic model in n states: f_i(x) = c_i + b_i'x + x'A_i x (A_i symmetric), h = x_0. */
enum { QN = 4 };
typedef struct {
    int n;
    double c[QN], b[QN * QN], A[QN * QN * QN]; /* b_i: row i of b; A_i at A + i n n */
} quad;

static void quad_f(const void *ctx, const double *x, const double *in, double *xn)
{
    (void)in;
    const quad *q = ctx;
    const int n = q->n;
    for (int i = 0; i < n; i++) {
        double v = q->c[i];
        for (int j = 0; j < n; j++)
            v += EILC_AT(q->b, n, i, j) * x[j];
        const double *Ai = q->A + (size_t)i * (size_t)n * (size_t)n;
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++)
                v += x[j] * EILC_AT(Ai, n, j, k) * x[k];
        xn[i] = v;
    }
}

/* y = f_0(x): the quadratic as a measurement */
static void quad_h(const void *ctx, const double *x, const double *in, double *y)
{
    double xn[QN];
    quad_f(ctx, x, in, xn);
    y[0] = xn[0];
}

static void *ukf_on(const quad *q, const double *m, const double *P, const double *Q,
                    const double *R, const double *G, eilc_ukf_settings *par, eilc_est_settings *s)
{
    *s = (eilc_est_settings){.model = {.nx = q->n, .ny = 1, .nw = 1, .nin = 0, .ctx = q,
                                       .f = quad_f, .h = quad_h, .G = G},
                             .Q = Q, .R = R, .P0 = P, .x0 = m, .nx_true = q->n, .own = par};
    const eilc_estimator_ops *uk = eilc_estimator_get(EILC_ESTIMATOR_UKF)->ops;
    void *st = NULL;
    assert_int_equal(uk->create(s, NULL, &st), EILC_OK);
    uk->reset(st, NULL);
    return st;
}

static void test_ut_quadratic_mean(void **state)
{
    (void)state;
    const eilc_estimator_ops *uk = eilc_estimator_get(EILC_ESTIMATOR_UKF)->ops;
    quad q = {.n = QN};
    uint64_t r = 11;
    for (int i = 0; i < QN; i++)
        q.c[i] = tu_uniform(&r);
    for (int i = 0; i < QN * QN; i++)
        q.b[i] = tu_uniform(&r);
    for (int i = 0; i < QN; i++) {
        double *Ai = q.A + (size_t)i * QN * QN;
        for (int j = 0; j < QN; j++)
            for (int k = 0; k <= j; k++)
                EILC_AT(Ai, QN, j, k) = EILC_AT(Ai, QN, k, j) = tu_uniform(&r);
    }
    double m[QN], P[QN * QN], B[QN * QN], G[QN] = {0}, Q0[1] = {0}, R[1] = {1};
    for (int i = 0; i < QN; i++)
        m[i] = tu_uniform(&r);
    for (int i = 0; i < QN * QN; i++)
        B[i] = tu_uniform(&r);
    eilc_small_mul_nt(QN, QN, QN, B, B, P);
    for (int i = 0; i < QN; i++)
        EILC_AT(P, QN, i, i) += 0.2;
    /* E f_i = c_i + b_i'm + m'A_i m + tr(A_i P) */
    double want[QN];
    quad_f(&q, m, NULL, want);
    for (int i = 0; i < QN; i++) {
        const double *Ai = q.A + (size_t)i * QN * QN;
        for (int j = 0; j < QN; j++)
            for (int k = 0; k < QN; k++)
                want[i] += EILC_AT(Ai, QN, j, k) * EILC_AT(P, QN, k, j);
    }
    const double params[][3] = {{1, 2, 0}, {0.5, 2, 1}, {1, 0, -1}, {0.1, 2, 3}};
    for (size_t p = 0; p < sizeof params / sizeof params[0]; p++) {
        eilc_ukf_settings par = {.alpha = params[p][0], .beta = params[p][1], .kappa = params[p][2]};
        eilc_est_settings s;
        void *st = ukf_on(&q, m, P, Q0, R, G, &par, &s);
        uk->predict(st, NULL);
        double d = tu_rel_diff(uk->mean(st), want, QN);
        print_message("quadratic mean, alpha %g kappa %g: rel. diff. %.2e\n", par.alpha, par.kappa,
                      d);
        assert_true(d <= 1e-12 / (par.alpha * par.alpha));
        uk->destroy(st);
    }
}

static void test_ut_quadratic_variance(void **state)
{
    (void)state;
    const eilc_estimator_ops *uk = eilc_estimator_get(EILC_ESTIMATOR_UKF)->ops;
    const double a = 0.3, b = -1.2, qq = 0.7, mu = 0.4, s2 = 0.25;
    quad q = {.n = 1, .c = {a}, .b = {b}, .A = {qq}};
    const double var = b * b * s2 + 4.0 * b * qq * mu * s2 + qq * qq * (4 * mu * mu * s2 + 2 * s2 * s2);
    const double mean = a + b * mu + qq * (mu * mu + s2);
    double m[1] = {mu}, P[1] = {s2}, G[1] = {1}, Q0[1] = {0}, R[1] = {0.05};
    const double kappas[] = {0.0, 1.0, 2.0, -0.5};
    for (size_t k = 0; k < sizeof kappas / sizeof kappas[0]; k++) {
        /* time update: P(1|0) = Var f(x) + (kappa + beta - 2) q^2 s^2 */
        eilc_ukf_settings par = {.alpha = 1.0, .beta = 2.0, .kappa = kappas[k]};
        eilc_est_settings s;
        void *st = ukf_on(&q, m, P, Q0, R, G, &par, &s);
        uk->predict(st, NULL);
        const double want = var + (kappas[k] + par.beta - 2.0) * qq * qq * s2 * s2;
        assert_close(uk->mean(st)[0], mean, 1e-14);
        assert_close(uk->covariance(st)[0], want, 1e-14);
        uk->destroy(st);
    }
    /* the defaults: measurement update through the quadratic, K = Pxy / S, P = s - Pxy^2 / S */
    eilc_ukf_settings par = {.alpha = 1.0, .beta = 2.0, .kappa = 0.0};
    eilc_est_settings s;
    void *st = ukf_on(&q, m, P, Q0, R, G, &par, &s);
    double y[1] = {1.5};
    eilc_est_sample smp = {.y = y};
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(uk->update(st, &smp, 0, &err), EILC_OK);
    const double Pxy = (b + 2.0 * qq * mu) * s2, S = var + R[0];
    assert_close(uk->gain(st)[0], Pxy / S, 1e-14);
    assert_close(uk->mean(st)[0], mu + Pxy / S * (y[0] - mean), 1e-14);
    assert_close(uk->covariance(st)[0], s2 - Pxy * Pxy / S, 1e-14);
    uk->destroy(st);
    eilc_error_free(&err);
}

/* P(t|t-1) not positive definite: reported with t */
static void test_not_positive_definite(void **state)
{
    (void)state;
    const eilc_estimator_ops *uk = eilc_estimator_get(EILC_ESTIMATOR_UKF)->ops;
    quad q = {.n = 1, .c = {0}, .b = {1}, .A = {0}};
    double m[1] = {0}, P[1] = {1}, G[1] = {1}, Q0[1] = {0}, R[1] = {1};
    eilc_ukf_settings par = {.alpha = 1.0, .beta = 2.0, .kappa = 0.0};
    eilc_est_settings s;
    void *st = ukf_on(&q, m, P, Q0, R, G, &par, &s);
    P[0] = -1.0; /* a P0 no configuration gives: the reset copies it */
    uk->reset(st, NULL);
    double y[1] = {0};
    eilc_est_sample smp = {.y = y};
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(uk->update(st, &smp, 17, &err), EILC_STATUS_NOT_PD);
    assert_non_null(strstr(eilc_error_text(&err), "t = 17"));
    assert_non_null(strstr(eilc_error_text(&err), "not positive definite"));
    uk->destroy(st);
    eilc_error_free(&err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ukf_equals_kf),
        cmocka_unit_test(test_ut_quadratic_mean),
        cmocka_unit_test(test_ut_quadratic_variance),
        cmocka_unit_test(test_not_positive_definite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
