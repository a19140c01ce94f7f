/* EKF (ekf.h): on a linear model it must be the Kalman filter. The comparison filter below is
 * written independently, in the textbook form: gain from the 2 x 2 inverse by Cramer's rule and
 * the short covariance update P = (I - K H) P, which equals the Joseph form for the optimal
 * gain. P must stay symmetric positive definite. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "estimators/ekf.h"
#include "math/linalg.h"

/* A linear model x+ = A x + B in, y = H x: a damped oscillator with 3 states, 2 outputs. */
typedef struct {
    double A[9], B[3], H[6], G[3];
} lin_model;

static void lin_f(const void *ctx, const double *x, const double *in, double *xn)
{
    const lin_model *m = ctx;
    for (int i = 0; i < 3; i++) {
        xn[i] = m->B[i] * in[0];
        for (int j = 0; j < 3; j++)
            xn[i] += EILC_AT(m->A, 3, i, j) * x[j];
    }
}
static void lin_F(const void *ctx, const double *x, const double *in, double *F)
{
    (void)x;
    (void)in;
    memcpy(F, ((const lin_model *)ctx)->A, sizeof(double) * 9);
}
static void lin_h(const void *ctx, const double *x, const double *in, double *y)
{
    (void)in;
    const lin_model *m = ctx;
    for (int i = 0; i < 2; i++) {
        y[i] = 0;
        for (int j = 0; j < 3; j++)
            y[i] += EILC_AT(m->H, 2, i, j) * x[j];
    }
}
static void lin_H(const void *ctx, const double *x, const double *in, double *H)
{
    (void)x;
    (void)in;
    memcpy(H, ((const lin_model *)ctx)->H, sizeof(double) * 6);
}

/* textbook KF, plain loops, row-major 2D arrays */
typedef struct {
    double x[3], P[3][3];
} kf_state;

static void kf_measure(kf_state *s, const lin_model *m, const double R[2][2], const double y[2])
{
    double H[2][3], PHt[3][2], S[2][2], Si[2][2], K[3][2];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 3; j++)
            H[i][j] = EILC_AT(m->H, 2, i, j);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++) {
            PHt[i][j] = 0;
            for (int k = 0; k < 3; k++)
                PHt[i][j] += s->P[i][k] * H[j][k];
        }
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            S[i][j] = R[i][j];
            for (int k = 0; k < 3; k++)
                S[i][j] += H[i][k] * PHt[k][j];
        }
    double det = S[0][0] * S[1][1] - S[0][1] * S[1][0];
    Si[0][0] = S[1][1] / det;
    Si[1][1] = S[0][0] / det;
    Si[0][1] = -S[0][1] / det;
    Si[1][0] = -S[1][0] / det;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++)
            K[i][j] = PHt[i][0] * Si[0][j] + PHt[i][1] * Si[1][j];
    double innov[2];
    for (int i = 0; i < 2; i++) {
        innov[i] = y[i];
        for (int k = 0; k < 3; k++)
            innov[i] -= H[i][k] * s->x[k];
    }
    for (int i = 0; i < 3; i++)
        s->x[i] += K[i][0] * innov[0] + K[i][1] * innov[1];
    double IKH[3][3], Pn[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            IKH[i][j] = (i == j) - K[i][0] * H[0][j] - K[i][1] * H[1][j];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            Pn[i][j] = 0;
            for (int k = 0; k < 3; k++)
                Pn[i][j] += IKH[i][k] * s->P[k][j];
        }
    memcpy(s->P, Pn, sizeof Pn);
}

static void kf_predict(kf_state *s, const lin_model *m, double q, double in)
{
    double xn[3], AP[3][3], Pn[3][3];
    for (int i = 0; i < 3; i++) {
        xn[i] = m->B[i] * in;
        for (int j = 0; j < 3; j++)
            xn[i] += EILC_AT(m->A, 3, i, j) * s->x[j];
    }
    memcpy(s->x, xn, sizeof xn);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            AP[i][j] = 0;
            for (int k = 0; k < 3; k++)
                AP[i][j] += EILC_AT(m->A, 3, i, k) * s->P[k][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            Pn[i][j] = q * m->G[i] * m->G[j];
            for (int k = 0; k < 3; k++)
                Pn[i][j] += AP[i][k] * EILC_AT(m->A, 3, j, k);
        }
    memcpy(s->P, Pn, sizeof Pn);
}

static void test_ekf_equals_kalman_filter_on_linear_model(void **state)
{
    (void)state;
    lin_model m = {
        .A = {0.98, -0.05, 0.0, 0.04, 0.97, 0.01, 0.0, 0.02, 0.9}, /* column-major */
        .B = {0.0, 0.1, 0.05},
        .H = {1.0, 0.0, 0.0, 0.5, 0.2, 1.0},
        .G = {0.1, 1.0, 0.3},
    };
    eilc_model mod = {.nx = 3,
                      .ny = 2,
                      .nw = 1,
                      .nin = 1,
                      .ctx = &m,
                      .f = lin_f,
                      .jac_f = lin_F,
                      .h = lin_h,
                      .jac_h = lin_H,
                      .G = m.G};
    eilc_ekf ekf;
    assert_int_equal(eilc_ekf_alloc(&ekf, &mod), EILC_OK);
    const double q = 0.02, R[2][2] = {{0.01, 0.002}, {0.002, 0.03}};
    ekf.Q[0] = q;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            EILC_AT(ekf.R, 2, i, j) = R[i][j];
    double x0[3] = {0.3, -0.2, 0.1}, P0[9] = {0.5, 0.1, 0, 0.1, 0.4, 0.05, 0, 0.05, 0.3};
    eilc_ekf_reset(&ekf, x0, P0);
    kf_state kf;
    memcpy(kf.x, x0, sizeof x0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            kf.P[i][j] = EILC_AT(P0, 3, i, j);

    uint64_t s = 99;
    for (int t = 0; t < 300; t++) {
        double y[2] = {tu_uniform(&s), 0.5 * tu_uniform(&s)}, in = sin(0.05 * t);
        assert_int_equal(eilc_ekf_measure(&ekf, y, NULL), EILC_OK);
        kf_measure(&kf, &m, R, y);
        for (int i = 0; i < 3; i++) {
            assert_close(ekf.x[i], kf.x[i], 1e-12);
            for (int j = 0; j < 3; j++) {
                assert_close(EILC_AT(ekf.P, 3, i, j), kf.P[i][j], 1e-12);
                /* exactly symmetric */
                assert_true(EILC_AT(ekf.P, 3, i, j) == EILC_AT(ekf.P, 3, j, i));
            }
        }
        /* positive definite: Cholesky succeeds */
        double L[9];
        memcpy(L, ekf.P, sizeof L);
        assert_int_equal(eilc_small_chol(3, L), EILC_OK);
        eilc_ekf_predict(&ekf, &in);
        kf_predict(&kf, &m, q, in);
        for (int i = 0; i < 3; i++)
            assert_close(ekf.x[i], kf.x[i], 1e-12);
    }
    eilc_ekf_free(&ekf);
}

static void test_innovation_not_positive_definite(void **state)
{
    (void)state;
    lin_model m = {.A = {1, 0, 0, 0, 1, 0, 0, 0, 1}, .H = {1, 1, 0, 0, 0, 0}, .G = {0, 0, 0}};
    eilc_model mod = {.nx = 3,
                      .ny = 2,
                      .nw = 1,
                      .nin = 1,
                      .ctx = &m,
                      .f = lin_f,
                      .jac_f = lin_F,
                      .h = lin_h,
                      .jac_h = lin_H,
                      .G = m.G};
    eilc_ekf ekf;
    assert_int_equal(eilc_ekf_alloc(&ekf, &mod), EILC_OK);
    /* both outputs measure x1 and R = 0: S = P11 [1 1; 1 1] is singular */
    double x0[3] = {0}, P0[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, y[2] = {0, 0};
    eilc_ekf_reset(&ekf, x0, P0);
    assert_int_equal(eilc_ekf_measure(&ekf, y, NULL), EILC_STATUS_NOT_PD);
    eilc_ekf_free(&ekf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ekf_equals_kalman_filter_on_linear_model),
        cmocka_unit_test(test_innovation_not_positive_definite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
