/* The experiment loop (experiment.h) on small configurations:
 * - rho_0 = 100 exactly, rmse definitions (sums from t = 1);
 * - a linear joint (k3 = 0, fc = 0) with an exact model and no noise: the weighted true error
 *   decreases monotonically over the iterations (norm-optimal ILC with Wu = 0, [23, Thm 9]);
 * - lifted and Riccati solvers give the same rho_k over a whole deterministic run (1e-8);
 * - common random numbers: every case sees the same noise (same rho at k = 0 for all cases,
 *   same rmse at k = 0), results are reproducible, and runs differ from each other;
 * - the noise tape (a worker draws a run's noise once for all its cases): every case's numbers
 *   are bit for bit those of the case run alone (its own draws, no tape), on 1 and 2 workers,
 *   also when an earlier case of the run stopped part way through a trial. */
#include "testutil.h"
#include "testcfg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "experiment/experiment.h"

/* Prepare and run cfg (no options). */
static eilc_status run_cfg(const eilc_config *cfg, eilc_results *res, eilc_error *err)
{
    eilc_prepared *p = NULL;
    eilc_status st = eilc_experiment_prepare(cfg, &p, err);
    if (st == EILC_OK)
        st = eilc_experiment_run(p, NULL, res, err);
    eilc_experiment_prepared_free(p);
    return st;
}

static void small_config(eilc_config *c, long N, long K, long runs, int ncases)
{
    assert_int_equal(eilc_config_defaults(c), EILC_OK);
    c->N = N;
    c->iterations = K;
    c->runs = runs;
    eilc_case proto = c->cases[0];
    proto.name = NULL;
    free(c->cases[0].name);
    free(c->cases);
    c->cases = calloc((size_t)ncases, sizeof *c->cases);
    c->ncases = ncases;
    for (int i = 0; i < ncases; i++) {
        c->cases[i] = proto;
        c->cases[i].name = malloc(16);
        snprintf(c->cases[i].name, 16, "c%d", i);
    }
}

static void test_rho0_and_rmse(void **state)
{
    (void)state;
    eilc_config c;
    small_config(&c, 300, 3, 2, 2);
    c.cases[1].Wu.value = 1.0;
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, c.runs), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    assert_int_equal(run_cfg(&c, &res, &err), EILC_OK);
    for (int cs = 0; cs < 2; cs++)
        for (long m = 0; m < 2; m++) {
            size_t i0 = eilc_results_index(&res, cs, m, 0);
            assert_true(res.rho[i0] == 100.0);
            assert_true(res.done[cs * 2 + m]);
            for (long k = 1; k <= 3; k++) {
                size_t i = eilc_results_index(&res, cs, m, k);
                /* rho_k = 100 rmse_k / rmse_0 (same normalisation 1/(N-1) in both) */
                assert_close(res.rho[i], 100.0 * res.rmse[i] / res.rmse[i0], 1e-12);
            }
        }
    /* common random numbers: trial 0 of run m is the same in every case */
    for (long m = 0; m < 2; m++)
        assert_true(res.rmse[eilc_results_index(&res, 0, m, 0)] ==
                    res.rmse[eilc_results_index(&res, 1, m, 0)]);
    /* different runs see different noise */
    assert_true(res.rmse[eilc_results_index(&res, 0, 0, 0)] !=
                res.rmse[eilc_results_index(&res, 0, 1, 0)]);
    /* cases differ after the first update */
    assert_true(res.rho[eilc_results_index(&res, 0, 0, 2)] !=
                res.rho[eilc_results_index(&res, 1, 0, 2)]);

    /* reproducible: a second run gives the same numbers bit for bit */
    eilc_results again;
    assert_int_equal(eilc_results_alloc(&again, &c, 0, c.runs), EILC_OK);
    assert_int_equal(run_cfg(&c, &again, &err), EILC_OK);
    size_t n = 2 * 2 * 4;
    assert_memory_equal(res.rho, again.rho, n * sizeof(double));
    assert_memory_equal(res.rmse_est, again.rmse_est, n * sizeof(double));
    eilc_results_free(&again);
    eilc_results_free(&res);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* Monotone convergence on a linear plant with exact model and no noise. With k3 = 0 and fc = 0
 * the joint is linear, the EKF is the Kalman filter, and with an exact initial estimate the
 * estimate equals the state, so e = epsilon. Norm-optimal ILC with Wu = 0 then satisfies
 * |e_{k+1}|_W^2 + lambda |u_{k+1} - u_k|^2 <= |e_k|_W^2 (u_k is feasible), so with identity
 * weights rmse_k is non-increasing. */
static void test_monotone_on_linear_plant(void **state)
{
    (void)state;
    eilc_config c;
    small_config(&c, 400, 12, 1, 3);
    tu_joint(&c)->plant.k3 = 0.0;
    tu_joint(&c)->plant.fc = 0.0;
    tu_joint(&c)->model = tu_joint(&c)->plant; /* the exact model */
    tu_joint(&c)->process_noise_var = 0.0;
    tu_joint(&c)->measurement_noise_var[0] = tu_joint(&c)->measurement_noise_var[1] = 0.0;
    for (int i = 0; i < 3; i++) {
        c.cases[i].Wu.value = 0.0;
        c.cases[i].weighting = EILC_WEIGHTING_IDENTITY;
    }
    c.cases[0].lambda = 1.0;
    c.cases[1].lambda = 0.1;
    c.cases[2].lambda = 10.0;
    c.cases[2].solver = EILC_SOLVER_RICCATI;
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, c.runs), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    assert_int_equal(run_cfg(&c, &res, &err), EILC_OK);
    for (int cs = 0; cs < 3; cs++) {
        for (long k = 1; k <= 12; k++) {
            double prev = res.rmse[eilc_results_index(&res, cs, 0, k - 1)];
            double cur = res.rmse[eilc_results_index(&res, cs, 0, k)];
            if (!(cur <= prev * (1 + 1e-12)))
                fail_msg("case %d: rmse rose from %.17g to %.17g at k = %ld", cs, prev, cur, k);
            /* estimate = truth on the noise-free linear plant */
            assert_close(res.rmse_est[eilc_results_index(&res, cs, 0, k)], cur, 1e-9);
        }
        /* and it converges: rho_12 is about 19, 12 and 57 % for lambda = 1, 0.1, 10 */
        assert_true(res.rho[eilc_results_index(&res, cs, 0, 12)] < (cs == 2 ? 70.0 : 25.0));
    }
    /* a larger lambda converges more slowly */
    assert_true(res.rho[eilc_results_index(&res, 1, 0, 3)] <
                res.rho[eilc_results_index(&res, 0, 0, 3)]);
    assert_true(res.rho[eilc_results_index(&res, 0, 0, 3)] <
                res.rho[eilc_results_index(&res, 2, 0, 3)]);
    eilc_results_free(&res);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* The two solvers over a whole deterministic run: same rho_k sequence to 1e-8. */
static void test_lifted_and_riccati_same_run(void **state)
{
    (void)state;
    eilc_config c;
    small_config(&c, 500, 10, 1, 6);
    tu_joint(&c)->process_noise_var = 0.0;
    tu_joint(&c)->measurement_noise_var[0] = tu_joint(&c)->measurement_noise_var[1] = 0.0;
    c.filter.x0[0] = 0.005;
    c.filter.x0[2] = -0.01;
    const double wl[3][2] = {{0.1, 1}, {0.01, 1}, {0.1, 0.1}};
    for (int i = 0; i < 3; i++) {
        c.cases[i].Wu.value = c.cases[i + 3].Wu.value = wl[i][0];
        c.cases[i].lambda = c.cases[i + 3].lambda = wl[i][1];
        c.cases[i].solver = EILC_SOLVER_LIFTED;
        c.cases[i + 3].solver = EILC_SOLVER_RICCATI;
    }
    c.cases[2].weighting = c.cases[5].weighting = EILC_WEIGHTING_IDENTITY;
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, c.runs), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    assert_int_equal(run_cfg(&c, &res, &err), EILC_OK);
    for (int i = 0; i < 3; i++)
        for (long k = 0; k <= 10; k++) {
            size_t a = eilc_results_index(&res, i, 0, k), b = eilc_results_index(&res, i + 3, 0, k);
            if (fabs(res.rho[a] - res.rho[b]) > 1e-8 * res.rho[a])
                fail_msg("case %d k %ld: lifted rho %.17g, riccati %.17g", i, k, res.rho[a],
                         res.rho[b]);
            assert_true(fabs(res.rmse_est[a] - res.rmse_est[b]) <= 1e-8 * res.rmse_est[a]);
        }
    eilc_results_free(&res);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* Leaving the stable region of explicit Euler is a runtime status naming case, run,
 * iteration, t and the deflection, and runs completed before it are kept. */
static void test_unstable_discretisation_detected(void **state)
{
    (void)state;
    eilc_config c;
    small_config(&c, 300, 3, 1, 2);
    c.cases[1].lambda = 1e-3; /* an aggressive step in the second case */
    c.cases[1].Wu.value = 1e-3;
    tu_joint(&c)->plant.k3 = 4e5;
    tu_joint(&c)->model = tu_joint(&c)->plant;
    eilc_results res;
    assert_int_equal(eilc_results_alloc(&res, &c, 0, c.runs), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    eilc_status st = run_cfg(&c, &res, &err);
    assert_int_equal(st, EILC_STATUS_UNSTABLE);
    assert_non_null(strstr(eilc_error_text(&err), "case '"));
    assert_non_null(strstr(eilc_error_text(&err), "run 0, iteration"));
    assert_non_null(strstr(eilc_error_text(&err), "t = "));
    assert_non_null(strstr(eilc_error_text(&err), "Delta"));
    eilc_results_free(&res);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* on_fault: leave the run out and go on (--keep-going), counting the faults */
static eilc_status count_fault(void *ctx, int c, long m, long k, eilc_status st, const char *msg,
                               eilc_error *err)
{
    (void)c, (void)m, (void)k, (void)st, (void)msg, (void)err;
    ++*(long *)ctx;
    return EILC_OK;
}

/* Case i of cfg as a configuration of its own (one case: its trials draw their own noise). */
static void case_alone(const eilc_config *cfg, int i, eilc_config *one)
{
    small_config(one, cfg->N, cfg->iterations, cfg->runs, 1);
    *tu_joint(one) = *tu_joint((eilc_config *)cfg);
    char *name = one->cases[0].name;
    one->cases[0] = cfg->cases[i];
    one->cases[0].name = name;
}

/* The cases of a run share each trial's noise through the worker's tape: case c's rows are the
 * same doubles as when c runs alone. Cases 0 and 3 go unstable (a step that is too aggressive
 * on a stiff spring) part way through a later trial of every run, leaving a part of that
 * trial's noise on the tape, which the case after each (1 and 4) must draw again, not take. */
static void test_noise_tape_same_as_alone(void **state)
{
    (void)state;
    eilc_config c;
    small_config(&c, 300, 4, 5, 5);
    tu_joint(&c)->plant.k3 = 5e4;
    tu_joint(&c)->model = tu_joint(&c)->plant;
    for (int i = 0; i < 4; i += 3) { /* cases 0 and 3 go unstable */
        c.cases[i].lambda = 1e-6;
        c.cases[i].Wu.value = 0.0;
    }
    c.cases[1].Wu.value = 1.0;
    c.cases[1].lambda = 10.0;
    c.cases[2].lambda = 100.0;
    c.cases[4].lambda = 30.0;
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    eilc_prepared *p = NULL;
    assert_int_equal(eilc_experiment_prepare(&c, &p, &err), EILC_OK);
    for (int jobs = 1; jobs <= 2; jobs++) {
        long faults = 0;
        eilc_experiment_opts opts = {.jobs = jobs, .on_fault = count_fault, .ctx = &faults};
        eilc_results res;
        assert_int_equal(eilc_results_alloc(&res, &c, 0, c.runs), EILC_OK);
        eilc_status st = eilc_experiment_run(p, &opts, &res, &err);
        /* every run of cases 0 and 3 faults after its first trial; the others are whole */
        assert_int_equal(st, EILC_STATUS_UNSTABLE);
        assert_int_equal(faults, 2 * c.runs);
        for (long m = 0; m < c.runs; m++)
            for (int i = 0; i < 4; i += 3)
                assert_false(res.done[eilc_results_run(&res, i, m)]);
        for (int i = 1; i < c.ncases; i++) {
            if (i == 3)
                continue;
            eilc_config one;
            case_alone(&c, i, &one);
            eilc_results alone;
            assert_int_equal(eilc_results_alloc(&alone, &one, 0, one.runs), EILC_OK);
            eilc_error_clear(&err);
            assert_int_equal(run_cfg(&one, &alone, &err), EILC_OK);
            for (long m = 0; m < c.runs; m++) {
                assert_true(res.done[eilc_results_run(&res, i, m)]);
                for (long k = 0; k <= c.iterations; k++) {
                    const size_t a = eilc_results_index(&res, i, m, k),
                                 b = eilc_results_index(&alone, 0, m, k);
                    assert_memory_equal(&res.rho[a], &alone.rho[b], sizeof(double));
                    assert_memory_equal(&res.rmse[a], &alone.rmse[b], sizeof(double));
                    assert_memory_equal(&res.rmse_est[a], &alone.rmse_est[b], sizeof(double));
                }
            }
            eilc_results_free(&alone);
            eilc_config_free(&one);
        }
        eilc_results_free(&res);
        eilc_error_clear(&err);
    }
    eilc_experiment_prepared_free(p);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rho0_and_rmse),
        cmocka_unit_test(test_monotone_on_linear_plant),
        cmocka_unit_test(test_lifted_and_riccati_same_run),
        cmocka_unit_test(test_unstable_discretisation_detected),
        cmocka_unit_test(test_noise_tape_same_as_alone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
