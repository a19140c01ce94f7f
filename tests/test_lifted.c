/* Lifted matrix T (docs/definition.md §3): against simulation of random LTV systems, against
 * central differences of the nonlinear trial, causality, and the separation along the linearisation
 * (T on the 8-state loop of plant + controller + EKF = T on the 4-state loop). */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>

#include "plants/joint/closedloop.h"
#include "ilc/lifted.h"
#include "fixture_joint.h"
#include "fixture_ltv.h"

static void check_lifted_against_simulation(long N, int n, int nu, int nz, int with_d, int weighted)
{
    uint64_t s = 7 + (uint64_t)(N * 131 + n * 17 + nu * 5 + nz + with_d + weighted * 3);
    eilc_ltv sys;
    double *store = fixture_random_ltv(&s, N, n, nu, nz, with_d, 1.35 / n, &sys);
    size_t rows = (size_t)N * nz, cols = (size_t)N * nu;
    double *Mt = eilc_alloc(rows * cols), *du = eilc_alloc(cols), *dz = eilc_alloc(rows);
    double *U = NULL, *work = eilc_alloc(eilc_lifted_work_size(&sys));
    if (weighted)
        U = fixture_random_weights(&s, N, nz, 1.0, 0.3);
    /* fill with NaN first: every entry, zeros included, must be written */
    for (size_t i = 0; i < rows * cols; i++)
        Mt[i] = NAN;
    eilc_lifted_build_transposed(&sys, U, Mt, cols, work);
    /* column (j, l) of U T is U times the response to a unit impulse in du_l(j) */
    for (size_t c = 0; c < cols; c++) {
        for (size_t i = 0; i < cols; i++)
            du[i] = i == c ? 1.0 : 0.0;
        eilc_ltv_simulate(&sys, du, dz, work);
        for (long t = 0; t < N; t++) {
            double *zt = dz + t * nz, w[16];
            for (int i = 0; i < nz; i++) {
                w[i] = zt[i];
                if (U) {
                    w[i] = 0;
                    for (int k = i; k < nz; k++)
                        w[i] += EILC_AT(U + t * nz * nz, nz, i, k) * zt[k];
                }
            }
            for (int i = 0; i < nz; i++) {
                double a = EILC_AT(Mt, cols, c, (size_t)t * nz + i);
                if (!(fabs(a - w[i]) <= 1e-13 * fmax(1.0, fabs(w[i]))))
                    fail_msg(
                        "N=%ld n=%d nu=%d nz=%d D=%d U=%d: T(%zu,%zu) = %.17g, simulated %.17g", N,
                        n, nu, nz, with_d, weighted, (size_t)t * nz + i, c, a, w[i]);
            }
        }
    }
    eilc_free(Mt);
    eilc_free(work);
    eilc_free(du);
    eilc_free(dz);
    eilc_free(U);
    eilc_free(store);
}

static void test_lifted_siso(void **state)
{
    (void)state;
    check_lifted_against_simulation(40, 4, 1, 1, 0, 0);
    check_lifted_against_simulation(40, 4, 1, 1, 0, 1);
}

static void test_lifted_mimo_with_feedthrough(void **state)
{
    (void)state;
    check_lifted_against_simulation(25, 3, 2, 2, 1, 0);
    check_lifted_against_simulation(25, 5, 2, 3, 1, 1);
    check_lifted_against_simulation(12, 1, 1, 1, 1, 1);
}

/* T of the joint's 4-state loop along a noise-free trial with exact initial estimate. */
static void test_joint_T_causal_and_against_central_differences(void **state)
{
    (void)state;
    const long N = 300;
    fixture_joint f;
    fixture_init(&f, N, 0, 0.0);
    /* a non-trivial operating trajectory: some ILC input already applied */
    for (long t = 0; t < N; t++)
        f.u[t] = 0.05 * sin(0.02 * (double)t);
    assert_int_equal(fixture_trial(&f, NULL, 0), EILC_OK);
    double *store = eilc_alloc(eilc_closedloop4_size(N));
    eilc_ltv sys;
    eilc_closedloop4(&f.model, 1.0, N, f.tr.xhat, 0, store, &sys);
    double *work = eilc_alloc(eilc_lifted_work_size(&sys));
    double *Tt = eilc_alloc((size_t)N * N); /* T' as built */
    eilc_lifted_build_transposed(&sys, NULL, Tt, (size_t)N, work);
#define T_AT(t, j) EILC_AT(Tt, N, j, t)

    /* strictly lower triangular; first non-zero entry of column j at t = j + 3 */
    for (long j = 0; j < N; j++)
        for (long t = 0; t <= j; t++)
            assert_true(T_AT(t, j) == 0.0);
    for (long j = 0; j + 3 < N; j += 37) {
        assert_true(T_AT(j + 1, j) == 0.0);
        assert_true(T_AT(j + 2, j) == 0.0);
        assert_true(fabs(T_AT(j + 3, j)) > 0.0);
    }

    /* columns against the central difference of z_hat(t) = x_hat_1(t|t) of the nonlinear trial */
    double *up = eilc_alloc((size_t)N), *zp = eilc_alloc((size_t)N), *zm = eilc_alloc((size_t)N);
    const long cols[] = {0, 17, 120, 250, N - 5};
    const double h = 1e-5;
    for (size_t c = 0; c < sizeof cols / sizeof cols[0]; c++) {
        long j = cols[c];
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            for (long t = 0; t < N; t++)
                up[t] = f.u[t] + (t == j ? sgn * h : 0.0);
            assert_int_equal(fixture_trial(&f, up, 0), EILC_OK);
            double *z = sgn > 0 ? zp : zm;
            for (long t = 0; t < N; t++)
                z[t] = f.tr.xhat[4 * t];
        }
        double colmax = 0, dmax = 0;
        for (long t = 0; t < N; t++) {
            double fd = (zp[t] - zm[t]) / (2 * h);
            colmax = fmax(colmax, fabs(T_AT(t, j)));
            dmax = fmax(dmax, fabs(fd - T_AT(t, j)));
        }
        assert_true(colmax > 0.0 || j >= N - 3);
        /* the independent implementation agrees to ~1e-8; allow 1e-6 of the column's size */
        if (dmax > 1e-6 * colmax)
            fail_msg("column %ld: max |T - central difference| = %.3g, column max %.3g", j, dmax,
                     colmax);
    }
    eilc_free(up);
    eilc_free(zp);
    eilc_free(zm);
#undef T_AT
    eilc_free(Tt);
    eilc_free(work);
    eilc_free(store);
    fixture_free(&f);
}

/* Separation along the linearisation (docs/definition.md §3): T of the 8-state loop with the EKF's
 * time-varying gains equals T of the 4-state loop, on a noisy trial with an initial estimation
 * error (so that x_hat != x and K(t) varies). */
static void test_separation_8_state_equals_4_state(void **state)
{
    (void)state;
    const long N = 400;
    fixture_joint f;
    fixture_init(&f, N, 1, 0.004);
    assert_int_equal(fixture_trial(&f, NULL, 3), EILC_OK);
    double *s4 = eilc_alloc(eilc_closedloop4_size(N)), *s8 = eilc_alloc(eilc_closedloop8_size(N));
    eilc_ltv sys4, sys8;
    eilc_closedloop4(&f.model, 1.0, N, f.tr.xhat, 0, s4, &sys4);
    eilc_closedloop8(&f.model, 1.0, N, f.tr.xhat, f.tr.K, s8, &sys8);
    double *work = eilc_alloc(eilc_lifted_work_size(&sys8));
    double *T4 = eilc_alloc((size_t)N * N), *T8 = eilc_alloc((size_t)N * N);
    eilc_lifted_build_transposed(&sys4, NULL, T4, (size_t)N, work);
    eilc_lifted_build_transposed(&sys8, NULL, T8, (size_t)N, work);
    double rel = tu_rel_diff(T8, T4, (size_t)N * N);
    if (!(rel < 1e-12))
        fail_msg("T(8-state) vs T(4-state): relative difference %.3g", rel);
    /* and the gains did vary (the test is not trivially about a constant K) */
    assert_true(fabs(f.tr.K[0] - f.tr.K[8 * (N - 1)]) > 1e-3 * fabs(f.tr.K[0]));
    eilc_free(T4);
    eilc_free(T8);
    eilc_free(work);
    eilc_free(s4);
    eilc_free(s8);
    fixture_free(&f);
}

/* A(t) of the plant's lifted system along rec, dense: 16 N doubles into A. */
static void joint_A_along(const trial_fixture *ft, const eilc_trial_record *rec, double *A,
                          eilc_ltv *sys)
{
    eilc_ltv_buf buf;
    ft->plant.ops->lifted(ft->trial.ws, rec, ft->est.info->flags, sys);
    eilc_ltv_A_begin(sys, &buf);
    for (long t = 0; t < rec->N; t++)
        memcpy(A + 16 * t, eilc_ltv_A(sys, t, &buf), 16 * sizeof(double));
}

/* The joint's lifted system from the EKF's own Jacobians, kept during the trial (plant.h
 * linearised), against the one evaluated again along x_hat(t|t) afterwards: the same to the
 * bit. That the kept ones are used is shown by spoiling x_hat(t|t) for t >= 1 after the trial:
 * the kept system does not change, the one evaluated again does. */
static void test_joint_kept_jacobians(void **state)
{
    (void)state;
    const long N = 700;
    fixture_joint f;
    fixture_init(&f, N, 1, 0.01);
    for (long t = 0; t < N; t++)
        f.u[t] = 0.01 * sin(0.02 * (double)t);
    assert_int_equal(fixture_trial(&f, NULL, 3), EILC_OK);
    eilc_trial_record copy = f.ft.rec; /* another record: its system is evaluated again */
    double *kept = eilc_alloc(16 * (size_t)N), *again = eilc_alloc(16 * (size_t)N);
    double *xhat = eilc_alloc(4 * (size_t)N);
    memcpy(xhat, f.ft.rec.xhat, sizeof(double) * 4 * (size_t)N);
    for (long t = 1; t < N; t++)
        f.ft.rec.xhat[4 * t + 3] = NAN; /* what evaluating again would read */
    eilc_ltv sys;
    joint_A_along(&f.ft, &f.ft.rec, kept, &sys);
    const double B[4] = {sys.B[0], sys.B[1], sys.B[2], sys.B[3]};
    memcpy(f.ft.rec.xhat, xhat, sizeof(double) * 4 * (size_t)N);
    joint_A_along(&f.ft, &copy, again, &sys);
    assert_memory_equal(kept, again, sizeof(double) * 16 * (size_t)N);
    assert_memory_equal(B, sys.B, sizeof B);
    /* and the spoiled record, evaluated again, is not finite: the kept path did not read it */
    for (long t = 1; t < N; t++)
        f.ft.rec.xhat[4 * t + 3] = NAN;
    joint_A_along(&f.ft, &copy, again, &sys);
    assert_false(isfinite(again[16 * 5 + 15]));
    eilc_free(kept);
    eilc_free(again);
    eilc_free(xhat);
    fixture_free(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lifted_siso),
        cmocka_unit_test(test_lifted_mimo_with_feedthrough),
        cmocka_unit_test(test_joint_T_causal_and_against_central_differences),
        cmocka_unit_test(test_separation_8_state_equals_4_state),
        cmocka_unit_test(test_joint_kept_jacobians),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
