/*
 * Plugin plants (issue 13), the parts below the binary (tests/plugins/plugins.sh runs the
 * binary):
 *   - on every example plugin and the test oscillator, the Jacobians the plugin provides,
 *     carried through its integrator (discrete, explicit Euler, RK4 with sub-steps), agree
 *     with Richardson-extrapolated central differences of the discrete step at random states
 *     (normwise relative error < 1e-7), and eilc's own central differences (the ones runs use
 *     where a Jacobian is missing) agree with both to 1e-5;
 *   - the explicit Euler step is x + Ts f(x) and the estimators' model is the step at w = 0;
 *   - the controller's linearised loop (eilc_controller_loop) is the loop: a linear plant
 *     under eilc_controller_step, simulated sample by sample, gives the same output as the
 *     lifted system built from the loop matrices (to 1e-12), for P, PI, PID, with the ILC
 *     signal in the reference and in the input;
 *   - the loader refuses a path without '/' (no directory search).
 */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plants/plugin/controller.h"
#include "ilc/lifted.h"
#include "math/linalg.h"
#include "plants/plugin/plugin_load.h"
#include "plants/plugin/plugin_model.h"

enum { DIM = EILC_PLUGIN_DIM_MAX };

static void open_plugin(const char *dir, const char *name, eilc_plugin_lib *lib)
{
    char path[512], why[512];
    snprintf(path, sizeof path, "%s/lib%s.so", dir, name);
    if (!eilc_plugin_open(path, lib, why, sizeof why))
        fail_msg("%s: %s", path, why);
}

/* Random states around x_scale, inputs around tau_scale: the provided Jacobians against the
 * Richardson reference, and plain central differences against both. */
static void check_jacobians(const char *dir, const char *name, double x_scale, double tau_scale,
                            double gear)
{
    eilc_plugin_lib lib;
    open_plugin(dir, name, &lib);
    const eilc_plugin *d = lib.d;
    double p[EILC_PLUGIN_PARAM_MAX];
    for (int i = 0; i < d->np; i++)
        p[i] = d->params[i].def;
    eilc_pmodel an = {.d = d, .p = p, .Ts = 1e-3};
    eilc_pmodel ref = an, cd = an;
    ref.fd = EILC_PMODEL_FD_RICHARDSON;
    cd.fd = EILC_PMODEL_FD_CENTRAL;
    uint64_t seed = 12345;
    double worst[5] = {0}, worst_cd = 0;
    for (int trial = 0; trial < 20; trial++) {
        double x[DIM], tau[DIM], w[DIM] = {0};
        for (int i = 0; i < d->nx; i++)
            x[i] = x_scale * (2.0 * tu_uniform(&seed) - 1.0);
        if (gear > 0) /* the two-link arm: motor angles and speeds near gear x the links' */
            for (int i = 0; i < 2; i++) {
                x[2 + i] = gear * x[i] + 0.02 * (2.0 * tu_uniform(&seed) - 1.0);
                x[6 + i] = gear * x[4 + i] + 0.1 * (2.0 * tu_uniform(&seed) - 1.0);
            }
        for (int i = 0; i < d->ntau; i++)
            tau[i] = tau_scale * (2.0 * tu_uniform(&seed) - 1.0);
        double Ma[3][DIM * DIM], Mr[3][DIM * DIM], Mc[3][DIM * DIM];
        eilc_pmodel_jac(&an, x, tau, w, Ma[0], Ma[1], Ma[2]);
        eilc_pmodel_jac(&ref, x, tau, w, Mr[0], Mr[1], Mr[2]);
        eilc_pmodel_jac(&cd, x, tau, w, Mc[0], Mc[1], Mc[2]);
        const size_t n[3] = {(size_t)d->nx * (size_t)d->nx, (size_t)d->nx * (size_t)d->ntau,
                             (size_t)d->nx * (size_t)d->nw};
        for (int k = 0; k < 3; k++) {
            worst[k] = fmax(worst[k], tu_rel_diff(Ma[k], Mr[k], n[k]));
            worst_cd = fmax(worst_cd, tu_rel_diff(Mc[k], Mr[k], n[k]));
        }
        double Ha[DIM * DIM], Hr[DIM * DIM], Ga[DIM * DIM], Gr[DIM * DIM];
        eilc_pmodel_hx(&an, x, Ha);
        eilc_pmodel_hx(&ref, x, Hr);
        eilc_pmodel_gx(&an, x, Ga);
        eilc_pmodel_gx(&ref, x, Gr);
        /* a matrix the plugin does not give is eilc's central differences */
        const double eh = tu_rel_diff(Ha, Hr, (size_t)d->ny * (size_t)d->nx);
        const double eg = tu_rel_diff(Ga, Gr, (size_t)d->nz * (size_t)d->nx);
        if (d->h_x)
            worst[3] = fmax(worst[3], eh);
        else
            worst_cd = fmax(worst_cd, eh);
        if (d->g_x)
            worst[4] = fmax(worst[4], eg);
        else
            worst_cd = fmax(worst_cd, eg);
    }
    printf("%s: provided vs Richardson: A %.2e, B %.2e, G %.2e, H %.2e, Gz %.2e; central "
           "differences vs Richardson %.2e\n",
           name, worst[0], worst[1], worst[2], worst[3], worst[4], worst_cd);
    for (int k = 0; k < 5; k++)
        assert_true(worst[k] < 1e-7);
    assert_true(worst_cd < 1e-5);
    eilc_plugin_close(&lib);
}

static void test_jacobians_flexible_joint(void **state)
{
    (void)state;
    /* deflections up to 0.02 rad keep the cubic spring in its range of the experiment */
    check_jacobians(EILC_EXAMPLE_PLUGIN_DIR, "flexible_joint", 0.02, 0.5, 0);
}

static void test_jacobians_two_link(void **state)
{
    (void)state;
    check_jacobians(EILC_EXAMPLE_PLUGIN_DIR, "two_link_flexible", 0.3, 1.0, 5.0);
}

static void test_jacobians_oscillator(void **state)
{
    (void)state;
    check_jacobians(EILC_TEST_PLUGIN_DIR, "oscillator_good", 1.0, 1.0, 0);
}

/* The oscillator is continuous with explicit Euler: x+ = x + Ts f~(x, tau, w), written out
 * here from its equations; the estimators' model is the step with w = 0. */
static void test_euler_step_and_model(void **state)
{
    (void)state;
    eilc_plugin_lib lib;
    open_plugin(EILC_TEST_PLUGIN_DIR, "oscillator_good", &lib);
    const double p[4] = {2.0, 0.3, 5.0, HUGE_VAL}, Ts = 1e-2;
    eilc_pmodel m = {.d = lib.d, .p = p, .Ts = Ts};
    const double x[2] = {0.4, -0.7}, tau[1] = {1.5}, w[1] = {0.25}, zero[1] = {0.0};
    double xn[2];
    eilc_pmodel_step(&m, x, tau, w, xn);
    const double acc = (1.5 + 0.25 - 0.3 * -0.7 - 5.0 * sin(0.4)) / 2.0;
    assert_true(tu_close(xn[0], 0.4 + Ts * -0.7, 1e-15));
    assert_true(tu_close(xn[1], -0.7 + Ts * acc, 1e-15));
    eilc_model model = eilc_pmodel_model(&m);
    double xm[2], xs[2];
    model.f(model.ctx, x, tau, xm);
    eilc_pmodel_step(&m, x, tau, zero, xs);
    assert_memory_equal(xm, xs, sizeof xm);
    eilc_plugin_close(&lib);
}

/* A linear plant x+ = A x + B tau, y = H x, z = Gz x under the controller, driven by u from
 * rest with r = 0, against the lifted system of eilc_controller_loop (the same input). */
static void loop_case(bool has_i, bool has_d, eilc_injection inj)
{
    enum { NX = 3, NT = 2, NY = 3, NZ = 2, N = 40 };
    uint64_t seed = 99 + (uint64_t)inj * 7 + (has_i ? 3 : 0) + (has_d ? 5 : 0);
    double A[NX * NX], B[NX * NT], H[NY * NX], Gz[NZ * NX], Cy[NZ * NY], Kp[NT * NZ], Ki[NT * NZ],
        Kd[NT * NZ];
    double *all[] = {A, B, H, Gz, Cy, Kp, Ki, Kd};
    const int sizes[] = {NX * NX, NX * NT, NY * NX, NZ * NX, NZ * NY, NT * NZ, NT * NZ, NT * NZ};
    for (int k = 0; k < 8; k++)
        for (int i = 0; i < sizes[k]; i++)
            all[k][i] = (k == 0 ? 0.5 : 0.2) * (2.0 * tu_uniform(&seed) - 1.0);
    if (!has_i)
        memset(Ki, 0, sizeof Ki);
    if (!has_d)
        memset(Kd, 0, sizeof Kd);
    eilc_controller c = {.ny = NY, .nz = NZ, .ntau = NT, .Cy = Cy, .Kp = Kp, .Ki = Ki, .Kd = Kd,
                         .Ts = 0.5, .injection = inj};
    eilc_controller_init(&c);
    const int nu = eilc_controller_nu(&c), n = NX + eilc_controller_states(&c);
    assert_int_equal(n, NX + (has_i || has_d ? 2 * NZ : 0));
    double u[N * NT], r[NZ] = {0, 0};
    for (int i = 0; i < N * nu; i++)
        u[i] = 2.0 * tu_uniform(&seed) - 1.0;

    /* the loop, sample by sample */
    double x[NX] = {0}, z_sim[N * NZ];
    eilc_controller_state st;
    eilc_controller_reset(&st);
    for (int t = 0; t < N; t++) {
        double y[NY], tau[NT], xn[NX], Bt[NX];
        eilc_small_mul(NY, NX, 1, H, x, y);
        eilc_small_mul(NZ, NX, 1, Gz, x, z_sim + NZ * t);
        eilc_controller_step(&c, &st, r, u + nu * t, y, tau);
        eilc_small_mul(NX, NX, 1, A, x, xn);
        eilc_small_mul(NX, NT, 1, B, tau, Bt);
        for (int i = 0; i < NX; i++)
            x[i] = xn[i] + Bt[i];
    }
    /* the lifted system of the loop matrices */
    double Abar[(NX + 2 * NZ) * (NX + 2 * NZ)], bbar[(NX + 2 * NZ) * NT], cbar[NZ * (NX + 2 * NZ)];
    eilc_controller_loop(&c, NX, A, B, H, Gz, Abar, bbar, cbar);
    eilc_ltv sys = {.N = N, .n = n, .nu = nu, .nz = NZ, .A = Abar, .sA = 0, .B = bbar, .sB = 0,
                    .C = cbar, .sC = 0, .D = NULL, .sD = 0};
    double z_lift[N * NZ], work[2 * (NX + 2 * NZ)];
    eilc_ltv_simulate(&sys, u, z_lift, work);
    double scale = 0.0, diff = 0.0;
    for (int i = 0; i < N * NZ; i++) {
        scale = fmax(scale, fabs(z_sim[i]));
        diff = fmax(diff, fabs(z_sim[i] - z_lift[i]));
    }
    printf("loop (I %d, D %d, injection %s): |z_sim - T u| / |z| = %.2e (|z| = %.3g)\n", has_i,
           has_d, eilc_injection_names[inj], diff / scale, scale);
    assert_true(scale > 1e-3);
    assert_true(diff <= 1e-12 * scale);
}

static void test_controller_loop(void **state)
{
    (void)state;
    for (int inj = 0; inj < EILC_INJECTION_COUNT; inj++) {
        loop_case(false, false, (eilc_injection)inj);
        loop_case(true, false, (eilc_injection)inj);
        loop_case(false, true, (eilc_injection)inj);
        loop_case(true, true, (eilc_injection)inj);
    }
}

static void test_loader_needs_a_path(void **state)
{
    (void)state;
    eilc_plugin_lib lib;
    char why[256];
    assert_false(eilc_plugin_open("libflexible_joint.so", &lib, why, sizeof why));
    assert_non_null(strstr(why, "does not search directories"));
    assert_null(lib.handle);
    eilc_plugin_close(&lib); /* safe on a closed one */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jacobians_flexible_joint),
        cmocka_unit_test(test_jacobians_two_link),
        cmocka_unit_test(test_jacobians_oscillator),
        cmocka_unit_test(test_euler_step_and_model),
        cmocka_unit_test(test_controller_loop),
        cmocka_unit_test(test_loader_needs_a_path),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
