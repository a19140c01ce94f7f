/* The estimator interface and registry (estimator.h) and the plant interface around them:
 * - the registry: every entry has its operations, unique names, the plant types' lists in the
 *   order messages show them, the defaults;
 * - each estimator through its table does what its flags say: a filter's covariance is
 *   symmetric positive definite, `truth` estimators return the simulated state, `none` none;
 * - the EKF through the table equals the EKF module called directly, bit for bit;
 * - streams: tag 0 is the plant's noise stream itself, another tag an independent one;
 * - common random numbers across estimators: trial 0 of a run (u = 0) sees the same plant noise
 *   whatever the estimator (the same true trajectory, bit for bit), for the joint's ekf,
 *   oracle and motor_only. */
#include "testutil.h"
#include "testcfg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "estimators/ekf.h"
#include "estimators/estimator.h"
#include "experiment/experiment.h"
#include "plants/joint/joint.h"
#include "math/linalg.h"
#include "plants/plant.h"
#include "base/rng.h"

static void test_registry(void **state)
{
    (void)state;
    for (int t = 0; t < EILC_ESTIMATOR_COUNT; t++) {
        const eilc_estimator_info *e = eilc_estimator_get((eilc_estimator_type)t);
        assert_non_null(e);
        assert_non_null(e->ops);
        assert_non_null(e->ops->create);
        assert_non_null(e->ops->update);
        assert_non_null(e->ops->mean);
        /* it works on some plant type */
        bool fits = false;
        for (int p = 0; p < EILC_PLANT_COUNT; p++)
            fits = fits || eilc_plant_fits(p, (eilc_estimator_type)t);
        assert_true(fits);
        /* a covariance needs a filter; a data-independent one needs a covariance */
        if (e->flags & EILC_EST_COVARIANCE)
            assert_true(e->flags & EILC_EST_FILTER);
        if (e->flags & EILC_EST_FIXED_COVARIANCE)
            assert_true(e->flags & EILC_EST_COVARIANCE);
        for (int u = 0; u < t; u++)
            assert_string_not_equal(e->name, eilc_estimator_name((eilc_estimator_type)u));
    }
    assert_null(eilc_estimator_get(EILC_ESTIMATOR_COUNT));
    assert_string_equal(eilc_estimator_name(EILC_ESTIMATOR_COUNT), "unknown");
    eilc_estimator_type list[8];
    assert_int_equal(eilc_plant_estimators(EILC_PLANT_FLEXIBLE_JOINT, list, 8), 5);
    assert_int_equal(list[0], EILC_ESTIMATOR_EKF);
    assert_int_equal(list[1], EILC_ESTIMATOR_ORACLE);
    assert_int_equal(list[2], EILC_ESTIMATOR_MOTOR_ONLY);
    assert_int_equal(list[3], EILC_ESTIMATOR_UKF);
    assert_int_equal(list[4], EILC_ESTIMATOR_PF);
    assert_int_equal(eilc_plant_estimators(EILC_PLANT_LTI, list, 8), 5);
    assert_int_equal(list[0], EILC_ESTIMATOR_KF);
    assert_int_equal(list[1], EILC_ESTIMATOR_STATIONARY_KF);
    assert_int_equal(list[2], EILC_ESTIMATOR_NONE);
    assert_int_equal(list[3], EILC_ESTIMATOR_UKF);
    assert_int_equal(list[4], EILC_ESTIMATOR_PF);
    assert_true(eilc_plant_fits(EILC_PLANT_FLEXIBLE_JOINT, EILC_ESTIMATOR_EKF));
    assert_false(eilc_plant_fits(EILC_PLANT_LTI, EILC_ESTIMATOR_EKF));
    for (int p = 0; p < EILC_PLANT_COUNT; p++)
        assert_non_null(eilc_plant_ops_of(p));
    assert_string_equal(eilc_plant_type_name(EILC_PLANT_LTI), "lti");
    assert_null(eilc_plant_ops_of(EILC_PLANT_COUNT));
}

static void test_streams(void **state)
{
    (void)state;
    eilc_rng a, b, c, d;
    eilc_rng_stream(&a, 7, 3, 5);
    eilc_rng_stream_tagged(&b, 7, 3, 5, 0);
    eilc_rng_stream_tagged(&c, 7, 3, 5, EILC_STREAM_ESTIMATOR);
    eilc_rng_stream_tagged(&d, 7, 3, 5, 2);
    int same_c = 0, same_d = 0;
    for (int i = 0; i < 1000; i++) {
        uint64_t x = eilc_rng_next(&a), y = eilc_rng_next(&b);
        assert_true(x == y); /* tag 0 is the plant's stream itself */
        uint64_t z = eilc_rng_next(&c), w = eilc_rng_next(&d);
        same_c += z == x;
        same_d += w == z;
    }
    assert_int_equal(same_c, 0);
    assert_int_equal(same_d, 0);
    /* the tagged stream is as uniform as any: mean of 1e5 uniforms within 5 sigma of 1/2 */
    double s = 0.0;
    const int n = 100000;
    for (int i = 0; i < n; i++)
        s += eilc_rng_uniform(&c);
    assert_true(fabs(s / n - 0.5) < 5.0 * sqrt(1.0 / 12.0 / n));
}

/* The joint's EKF settings as the default configuration gives them. */
typedef struct {
    eilc_joint model;
    double Q[1], R[4], P0[16], x0[4];
    eilc_est_settings s;
} joint_filter;

static void joint_filter_init(joint_filter *f)
{
    memset(f, 0, sizeof *f);
    eilc_joint_params p = {.Jm = 5.0e-3, .Ja = 0.042, .k1 = 16.7, .k3 = 1.5e4, .d = 0.1,
                           .fv = 6.0e-3, .fc = 0.01, .mu_k = 0.5, .alpha = 100, .beta = 10,
                           .arm_length = 1.53, .gear_ratio = 220};
    eilc_joint_init(&f->model, &p, 1e-3);
    f->Q[0] = 1e-6;
    f->R[0] = f->R[3] = 1e-4;
    for (int i = 0; i < 4; i++)
        EILC_AT(f->P0, 4, i, i) = 1e-4;
    f->x0[0] = 0.01;
    f->s = (eilc_est_settings){.model = eilc_joint_model(&f->model),
                               .Q = f->Q,
                               .R = f->R,
                               .P0 = f->P0,
                               .x0 = f->x0,
                               .nx_true = 4};
}

/* A trajectory of the joint to measure: a few hundred samples of the motor turning. */
static void joint_path(const eilc_joint *m, long N, double *x, double *tau)
{
    double s[4] = {0, 0, 0, 0};
    for (long t = 0; t < N; t++) {
        tau[t] = 0.05 * sin(0.02 * (double)t);
        memcpy(x + 4 * t, s, sizeof s);
        eilc_joint_step(m, s, tau[t], s);
    }
}

static void test_ekf_through_the_table(void **state)
{
    (void)state;
    joint_filter f;
    joint_filter_init(&f);
    const long N = 300;
    double *x = eilc_alloc(4 * N), *tau = eilc_alloc(N);
    joint_path(&f.model, N, x, tau);

    const eilc_estimator_ops *ops = eilc_estimator_get(EILC_ESTIMATOR_EKF)->ops;
    void *st = NULL;
    assert_int_equal(ops->create(&f.s, NULL, &st), EILC_OK);
    eilc_ekf direct;
    assert_int_equal(eilc_ekf_alloc(&direct, &f.s.model), EILC_OK);
    direct.Q[0] = f.Q[0];
    memcpy(direct.R, f.R, sizeof f.R);
    eilc_rng g;
    eilc_rng_stream(&g, 1, 0, 0);
    ops->reset(st, &g);
    eilc_ekf_reset(&direct, f.x0, f.P0);
    eilc_error err = EILC_ERROR_INIT;
    for (long t = 0; t < N; t++) {
        double y[2];
        eilc_joint_meas(&f.model, x + 4 * t, y);
        y[0] += 1e-3 * sin((double)t); /* a measurement error the filter must absorb */
        eilc_est_sample s = {.y = y, .in = NULL, .x = x + 4 * t};
        assert_int_equal(ops->update(st, &s, t, &err), EILC_OK);
        assert_int_equal(eilc_ekf_measure(&direct, y, NULL), EILC_OK);
        assert_memory_equal(ops->mean(st), direct.x, 4 * sizeof(double));
        assert_memory_equal(ops->covariance(st), direct.P, 16 * sizeof(double));
        assert_memory_equal(ops->gain(st), direct.K, 8 * sizeof(double));
        ops->predict(st, &tau[t]);
        eilc_ekf_predict(&direct, &tau[t]);
    }
    /* what the flags promise: a covariance, symmetric and positive definite */
    const double *P = ops->covariance(st);
    double L[16];
    memcpy(L, P, sizeof L);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            assert_true(EILC_AT(P, 4, i, j) == EILC_AT(P, 4, j, i));
    assert_int_equal(eilc_small_chol(4, L), EILC_OK);
    ops->destroy(st);
    eilc_ekf_free(&direct);
    eilc_error_free(&err);
    eilc_free(x);
    eilc_free(tau);
}

static void test_truth_and_none(void **state)
{
    (void)state;
    joint_filter f;
    joint_filter_init(&f);
    const eilc_estimator_ops *truth = eilc_estimator_get(EILC_ESTIMATOR_ORACLE)->ops;
    assert_ptr_equal(truth, eilc_estimator_get(EILC_ESTIMATOR_MOTOR_ONLY)->ops);
    void *st = NULL;
    assert_int_equal(truth->create(&f.s, NULL, &st), EILC_OK);
    truth->reset(st, NULL);
    double x[4] = {0.1, -0.2, 0.3, -0.4}, y[2] = {9, 9};
    eilc_est_sample s = {.y = y, .in = NULL, .x = x};
    assert_int_equal(truth->update(st, &s, 0, NULL), EILC_OK);
    assert_memory_equal(truth->mean(st), x, sizeof x);
    assert_null(truth->covariance(st));
    truth->destroy(st);

    const eilc_estimator_ops *none = eilc_estimator_get(EILC_ESTIMATOR_NONE)->ops;
    assert_int_equal(none->create(&f.s, NULL, &st), EILC_OK);
    assert_int_equal(none->update(st, &s, 0, NULL), EILC_OK);
    assert_null(none->mean(st));
    assert_null(none->covariance(st));
    none->destroy(st);
    assert_false(eilc_estimator_has(EILC_ESTIMATOR_NONE, EILC_EST_COVARIANCE));
    assert_true(eilc_estimator_has(EILC_ESTIMATOR_MOTOR_ONLY, EILC_EST_TRUTH | EILC_EST_MEASURED));
}

/* trial 0 (u = 0) of run m: the true error depends only on the plant's noise */
static void run_trial0(eilc_estimator_type est, long runs, double *rmse)
{
    eilc_config c;
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    c.N = 400;
    c.iterations = 1;
    c.runs = runs;
    assert_int_equal(eilc_estimator_spec_init(&c.estimator, est), EILC_OK);
    c.cases[0].weighting = eilc_estimator_has(est, EILC_EST_COVARIANCE) ? EILC_WEIGHTING_COVARIANCE
                                                                        : EILC_WEIGHTING_IDENTITY;
    eilc_prepared *p = NULL;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_experiment_prepare(&c, &p, &err), EILC_OK);
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, runs), EILC_OK);
    if (eilc_experiment_run(p, NULL, &res, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    for (long m = 0; m < runs; m++)
        rmse[m] = res.rmse[eilc_results_index(&res, 0, m, 0)];
    eilc_results_free(&res);
    eilc_experiment_prepared_free(p);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

static void test_common_random_numbers(void **state)
{
    (void)state;
    double a[3], b[3], c[3], d[3], e[3];
    run_trial0(EILC_ESTIMATOR_EKF, 3, a);
    run_trial0(EILC_ESTIMATOR_ORACLE, 3, b);
    run_trial0(EILC_ESTIMATOR_MOTOR_ONLY, 3, c);
    run_trial0(EILC_ESTIMATOR_UKF, 3, d);
    run_trial0(EILC_ESTIMATOR_PF, 3, e); /* draws from its own stream only */
    for (int m = 0; m < 3; m++) {
        assert_true(a[m] == b[m]);
        assert_true(a[m] == c[m]);
        assert_true(a[m] == d[m]);
        assert_true(a[m] == e[m]);
        assert_true(a[m] > 0.0);
    }
    assert_true(a[0] != a[1]); /* and runs differ */
}

/* Cases with their own estimators (cases[].estimator) on one configuration: the true error of
 * trial 0 is the same in every case (the plant's noise does not depend on the estimator), and a
 * case's estimate is its estimator's: the ekf case equals a run with the section's ekf. */
static void test_common_random_numbers_per_case(void **state)
{
    (void)state;
    eilc_config c;
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    c.N = 400; /* as run_trial0 */
    c.iterations = 1;
    c.runs = 2;
    const eilc_estimator_type own[] = {EILC_ESTIMATOR_COUNT, EILC_ESTIMATOR_UKF, EILC_ESTIMATOR_PF,
                                       EILC_ESTIMATOR_ORACLE, EILC_ESTIMATOR_MOTOR_ONLY};
    enum { NC = sizeof own / sizeof own[0] };
    eilc_case *cases = calloc(NC, sizeof *cases);
    assert_non_null(cases);
    for (int i = 0; i < NC; i++) {
        cases[i] = c.cases[0];
        cases[i].name = strdup("x");
        cases[i].has_estimator = own[i] != EILC_ESTIMATOR_COUNT;
        if (cases[i].has_estimator)
            assert_int_equal(eilc_estimator_spec_init(&cases[i].estimator, own[i]), EILC_OK);
        if (own[i] == EILC_ESTIMATOR_PF)
            tu_pf(&cases[i].estimator)->particles = 200;
        if (!eilc_estimator_has(own[i], EILC_EST_COVARIANCE) && cases[i].has_estimator)
            cases[i].weighting = EILC_WEIGHTING_IDENTITY;
    }
    free(c.cases[0].name);
    free(c.cases);
    c.cases = cases;
    c.ncases = NC;
    eilc_prepared *p = NULL;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_experiment_prepare(&c, &p, &err), EILC_OK);
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, 2), EILC_OK);
    if (eilc_experiment_run(p, NULL, &res, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    double ekf[2];
    run_trial0(EILC_ESTIMATOR_EKF, 2, ekf);
    for (long m = 0; m < 2; m++) {
        const double t0 = res.rmse[eilc_results_index(&res, 0, m, 0)];
        assert_true(t0 == ekf[m]);
        for (int i = 1; i < NC; i++)
            assert_true(res.rmse[eilc_results_index(&res, i, m, 0)] == t0);
        /* the estimated errors differ: each case ran its own estimator */
        for (int i = 1; i < NC; i++)
            assert_true(res.rmse_est[eilc_results_index(&res, i, m, 0)] !=
                        res.rmse_est[eilc_results_index(&res, 0, m, 0)]);
    }
    /* the pf case alone has the particle filter's figures */
    assert_non_null(res.ess);
    assert_true(isfinite(res.ess[eilc_results_index(&res, 2, 0, 1)]));
    assert_true(isnan(res.ess[eilc_results_index(&res, 1, 0, 1)]));
    eilc_results_free(&res);
    eilc_experiment_prepared_free(p);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_registry),
        cmocka_unit_test(test_streams),
        cmocka_unit_test(test_ekf_through_the_table),
        cmocka_unit_test(test_truth_and_none),
        cmocka_unit_test(test_common_random_numbers),
        cmocka_unit_test(test_common_random_numbers_per_case),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
