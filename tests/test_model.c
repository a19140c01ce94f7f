/* Flexible joint (docs/definition.md §1): equations by hand, analytic Jacobians against central
 * finite differences. */
#include "testutil.h"

#include <math.h>

#include "math/linalg.h"
#include "plants/joint/joint.h"
#include "fixture_joint.h"

/* States around the operating range of the default experiment (deflections up to ~0.035 rad,
 * velocities of a few rad/s, including the friction's steep region near qm' = 0). */
static void random_state(uint64_t *s, double x[4])
{
    x[0] = 0.3 * tu_uniform(s);
    x[1] = x[0] + 0.035 * tu_uniform(s);
    x[2] = 3.0 * tu_uniform(s);
    x[3] = tu_uniform(s) > 0 ? 3.0 * tu_uniform(s) : 0.02 * tu_uniform(s);
}

static void test_derivative_by_hand(void **state)
{
    (void)state;
    eilc_joint m;
    eilc_joint_init(&m, &fixture_params, 1e-3);
    double x[4] = {0.1, 0.12, 0.5, -0.3}, xdot[4];
    double tau = 0.7;
    eilc_joint_deriv(&m, x, tau, xdot);
    double delta = 0.02, ddelta = -0.8;
    double taus = 16.7 * delta + 1.5e4 * delta * delta * delta;
    double taud = 0.1 * ddelta;
    double v = -0.3;
    double F = 6e-3 * v + 0.01 * (0.5 + 0.5 / cosh(10 * v)) * tanh(100 * v);
    assert_close(xdot[0], 0.5, 1e-15);
    assert_close(xdot[1], -0.3, 1e-15);
    assert_close(xdot[2], (taus + taud) / 0.042, 1e-14);
    assert_close(xdot[3], (tau - taus - taud - F) / 5e-3, 1e-14);

    double y[2];
    eilc_joint_meas(&m, x, y);
    assert_close(y[0], 0.12, 1e-15);
    assert_close(y[1], 1.53 / 220 * (taus + taud) / 0.042, 1e-14);

    double xn[4];
    eilc_joint_step(&m, x, tau, xn);
    for (int i = 0; i < 4; i++)
        assert_close(xn[i], x[i] + 1e-3 * xdot[i], 1e-15);
    assert_close(eilc_joint_tangent_stiffness(&fixture_params, 0.02), 16.7 + 3 * 1.5e4 * 4e-4,
                 1e-15);
}

static void test_friction_derivative(void **state)
{
    (void)state;
    const double vs[] = {-2.0, -0.05, -0.004, 0.0, 0.001, 0.013, 0.2, 3.0};
    for (size_t i = 0; i < sizeof vs / sizeof vs[0]; i++) {
        double h = 1e-7, dF;
        eilc_joint_friction(&fixture_params, vs[i], &dF);
        double fd = (eilc_joint_friction(&fixture_params, vs[i] + h, NULL) -
                     eilc_joint_friction(&fixture_params, vs[i] - h, NULL)) /
                    (2 * h);
        /* central difference error ~ h^2 F''' ~ 1e-14 * alpha^3 fc = 1e-8 */
        assert_close(dF, fd, 1e-6);
    }
}

static void test_jacobians_against_central_differences(void **state)
{
    (void)state;
    eilc_joint m;
    eilc_joint_init(&m, &fixture_params, 1e-3);
    uint64_t s = 12345;
    for (int trial = 0; trial < 50; trial++) {
        double x[4], A[16], C[8];
        random_state(&s, x);
        double tau = 2.0 * tu_uniform(&s);
        eilc_joint_jac_state(&m, x, A);
        eilc_joint_jac_meas(&m, x, C);
        for (int j = 0; j < 4; j++) {
            double h = 1e-6 * fmax(1.0, fabs(x[j]));
            double xp[4], xm[4], fp[4], fm[4], yp[2], ym[2];
            for (int i = 0; i < 4; i++)
                xp[i] = xm[i] = x[i];
            xp[j] += h;
            xm[j] -= h;
            eilc_joint_step(&m, xp, tau, fp);
            eilc_joint_step(&m, xm, tau, fm);
            eilc_joint_meas(&m, xp, yp);
            eilc_joint_meas(&m, xm, ym);
            for (int i = 0; i < 4; i++) {
                double fd = (fp[i] - fm[i]) / (2 * h);
                /* entries are O(1) (identity part) or O(Ts k/J) ~ 0.1..20; FD error ~1e-8 */
                if (fabs(EILC_AT(A, 4, i, j) - fd) > 1e-7 * fmax(1.0, fabs(fd)))
                    fail_msg("A(%d,%d) = %.12g, central difference %.12g at x = (%g,%g,%g,%g)", i,
                             j, EILC_AT(A, 4, i, j), fd, x[0], x[1], x[2], x[3]);
            }
            for (int i = 0; i < 2; i++) {
                double fd = (yp[i] - ym[i]) / (2 * h);
                if (fabs(EILC_AT(C, 2, i, j) - fd) > 1e-7 * fmax(1.0, fabs(fd)))
                    fail_msg("C(%d,%d) = %.12g, central difference %.12g", i, j,
                             EILC_AT(C, 2, i, j), fd);
            }
        }
        /* B = df/dtau = (0, 0, 0, Ts/Jm): the step is affine in tau */
        double fp[4], fm[4];
        eilc_joint_step(&m, x, tau + 1e-3, fp);
        eilc_joint_step(&m, x, tau - 1e-3, fm);
        for (int i = 0; i < 4; i++)
            assert_close((fp[i] - fm[i]) / 2e-3, m.G[i], 1e-9);
    }
    assert_close(m.G[3], 1e-3 / 5e-3, 1e-15);
}

static void test_generic_model_adapter(void **state)
{
    (void)state;
    eilc_joint m;
    eilc_joint_init(&m, &fixture_params, 1e-3);
    eilc_model mod = eilc_joint_model(&m);
    assert_int_equal(mod.nx, 4);
    assert_int_equal(mod.ny, 2);
    double x[4] = {0.01, 0.03, 0.2, 0.1}, tau = 0.3, a[4], b[4];
    mod.f(mod.ctx, x, &tau, a);
    eilc_joint_step(&m, x, tau, b);
    for (int i = 0; i < 4; i++)
        assert_true(a[i] == b[i]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_derivative_by_hand),
        cmocka_unit_test(test_friction_derivative),
        cmocka_unit_test(test_jacobians_against_central_differences),
        cmocka_unit_test(test_generic_model_adapter),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
