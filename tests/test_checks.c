/* Every solve knows how good its answer is (issue 15, "silent wrong numbers"):
 * - the optimality check (eilc_ilc_check_optimality) accepts what either solver returns on
 *   random time-varying systems (ratio <= 1e3 against a refusal threshold of 1e6), and refuses a
 *   solution perturbed by 1e-6 of its size, and a NaN;
 * - the lifted update's condition estimate (dpocon) agrees with the exact 1-norm condition of H
 *   computed here by inverting it (within the estimator's factor of 10, never above it);
 * - weights spanning 1e72 make H too ill-conditioned: the lifted update refuses with what to do,
 *   while the Riccati recursion solves the same problem (its optimality check passes);
 * - through the binary, the inputs: the ill-conditioned LTI case (lifted exit 1 with the
 *   condition and what to do, Riccati exit 0 with rho_1 about 1.3 %), two 2-state plants whose
 *   weights span 1e70 and 1e199, where the Riccati recursion's answer is wrong (both solvers
 *   exit 1 with the same advice, which works: with estimator.Q > 0 both give the same rho_1),
 *   an unstable plant (exit 1,
 *   not rows of garbage), a huge x0 (exit 1 naming t), analyze on the ill-conditioned case (the
 *   bound sigma_max = lambda / (Wu + lambda), not 1 and "singular"), and a zero reference
 *   (exit 2 for run and analyze, at reference.amplitude). */
#include "testutil.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "math/linalg.h"
#include "ilc/riccati.h"
#include "fixture_ltv.h"

#ifndef EILC_BINARY
#error "EILC_BINARY must be defined"
#endif
#define BIN EILC_BINARY

/* The lifted solution of (33) for sys (weights U, error e, input u), with its workspace. */
static eilc_status lifted_solve(const eilc_ltv *sys, const double *U, const double *e,
                                const double *u, const double *Wu, double lambda, double *un,
                                eilc_ilc_ws *ws, eilc_error *err)
{
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    const size_t rows = (size_t)N * nz, cols = (size_t)N * nu;
    double *we = eilc_alloc(rows), *work = eilc_alloc(eilc_lifted_work_size(sys));
    for (long t = 0; t < N; t++)
        eilc_small_upper_mul(nz, 1, U ? U + (size_t)t * nz * nz : NULL, e + (size_t)t * nz,
                             we + (size_t)t * nz);
    assert_int_equal(eilc_ilc_ws_alloc(ws, (long)cols, (long)rows, false), EILC_OK);
    eilc_lifted_build_transposed(sys, U, ws->Mt, cols, work);
    eilc_status st = eilc_ilc_update_lifted(ws, we, u, nu, Wu, lambda, un, err);
    eilc_free(we);
    eilc_free(work);
    return st;
}

static void check_system(long N, int n, int nu, int nz, int with_d, uint64_t seed)
{
    uint64_t s = seed;
    eilc_ltv sys;
    double *p = fixture_random_ltv(&s, N, n, nu, nz, with_d, 1.2 / n, &sys);
    double *U = fixture_random_weights(&s, N, nz, 2.0, 0.5);
    const size_t cols = (size_t)N * nu;
    double *e = eilc_alloc((size_t)N * nz), *u = eilc_alloc(cols), *ul = eilc_alloc(cols);
    double *ur = eilc_alloc(cols), *work = eilc_alloc(eilc_ilc_check_work_size(&sys));
    double Wu[16] = {0};
    for (long i = 0; i < N * nz; i++)
        e[i] = tu_uniform(&s);
    for (size_t i = 0; i < cols; i++)
        u[i] = tu_uniform(&s);
    for (int i = 0; i < nu; i++)
        EILC_AT(Wu, nu, i, i) = 0.05;
    const double lambda = 0.3;
    eilc_ilc_ws ws;
    assert_int_equal(lifted_solve(&sys, U, e, u, Wu, lambda, ul, &ws, NULL), EILC_OK);
    assert_true(ws.rcond >= EILC_RCOND_MIN);
    eilc_ilc_ws_free(&ws);
    eilc_riccati_ws rws;
    assert_int_equal(eilc_riccati_ws_alloc(&rws, N, n, nu, nz), EILC_OK);
    assert_int_equal(eilc_riccati_update(&rws, &sys, U, e, u, Wu, lambda, ur, NULL), EILC_OK);
    eilc_riccati_ws_free(&rws);
    long at;
    for (int solver = 0; solver < 2; solver++) {
        double r = eilc_ilc_check_optimality(&sys, U, e, u, solver ? ur : ul, Wu, lambda, 8, &at,
                                             work);
        if (!(r <= 1e3))
            fail_msg("n=%d nu=%d nz=%d D=%d: %s solution: ratio %.3g at %ld", n, nu, nz, with_d,
                     solver ? "riccati" : "lifted", r, at);
    }
    /* a solution off by 1e-6 of its size is refused */
    double big = 0.0;
    for (size_t i = 0; i < cols; i++)
        big = fmax(big, fabs(ur[i]));
    for (size_t i = 0; i < cols; i++)
        ur[i] += 1e-6 * big * tu_uniform(&s);
    double r = eilc_ilc_check_optimality(&sys, U, e, u, ur, Wu, lambda, 8, &at, work);
    if (!(r > EILC_OPTIMALITY_RATIO_MAX))
        fail_msg("a perturbed solution passed: ratio %.3g", r);
    ur[cols / 2] = NAN;
    assert_true(isinf(eilc_ilc_check_optimality(&sys, U, e, u, ur, Wu, lambda, 8, &at, work)));
    eilc_free(p);
    eilc_free(U);
    eilc_free(e);
    eilc_free(u);
    eilc_free(ul);
    eilc_free(ur);
    eilc_free(work);
}

static void test_optimality_check(void **state)
{
    (void)state;
    check_system(150, 4, 1, 1, 0, 31);
    check_system(80, 3, 2, 2, 1, 32);
    check_system(60, 5, 1, 2, 1, 33);
    check_system(50, 2, 3, 1, 0, 34);
}

/* The scalar system xi(t+1) = a xi + du, dz = xi over N samples (storage: 3 doubles). */
static eilc_ltv scalar_system(long N, double *m)
{
    return (eilc_ltv){.N = N, .n = 1, .nu = 1, .nz = 1, .A = m, .B = m + 1, .C = m + 2};
}

static void test_condition_estimate(void **state)
{
    (void)state;
    const int N = 60;
    uint64_t s = 8;
    double m[3] = {0.8, 1.0, 1.0};
    eilc_ltv sys = scalar_system(N, m);
    double *U = eilc_alloc(N), *e = eilc_alloc(N), *u = eilc_alloc(N), *un = eilc_alloc(N);
    for (int t = 0; t < N; t++) {
        U[t] = 1.0 + 3.0 * (0.5 + 0.5 * tu_uniform(&s));
        e[t] = tu_uniform(&s);
    }
    const double Wu = 0.01, lambda = 0.02;
    eilc_ilc_ws ws;
    assert_int_equal(lifted_solve(&sys, U, e, u, &Wu, lambda, un, &ws, NULL), EILC_OK);
    /* H = T'WT + (Wu + lambda) I written out, and its inverse by LU: the exact 1-norm condition */
    double *T = eilc_alloc(N * N), *H = eilc_alloc(N * N), *Hi = eilc_alloc(N * N);
    for (int j = 0; j < N; j++)
        for (int t = j + 1; t < N; t++)
            EILC_AT(T, N, t, j) = pow(m[0], t - j - 1);
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            double a = i == j ? Wu + lambda : 0.0;
            for (int t = 0; t < N; t++)
                a += EILC_AT(T, N, t, i) * U[t] * U[t] * EILC_AT(T, N, t, j);
            EILC_AT(H, N, i, j) = a;
            EILC_AT(Hi, N, i, j) = i == j;
        }
    lapack_int ipiv[N];
    double *LU = eilc_alloc(N * N);
    memcpy(LU, H, sizeof(double) * N * N);
    assert_int_equal(LAPACKE_dgesv(LAPACK_COL_MAJOR, N, N, LU, N, ipiv, Hi, N), 0);
    double n1 = 0.0, ni = 0.0;
    for (int j = 0; j < N; j++) {
        double c = 0.0, ci = 0.0;
        for (int i = 0; i < N; i++) {
            c += fabs(EILC_AT(H, N, i, j));
            ci += fabs(EILC_AT(Hi, N, i, j));
        }
        n1 = fmax(n1, c);
        ni = fmax(ni, ci);
    }
    const double kappa = n1 * ni, estimate = 1.0 / ws.rcond;
    if (!(estimate <= kappa * (1 + 1e-8) && estimate >= kappa / 10))
        fail_msg("condition estimate %.4g, exact %.4g", estimate, kappa);
    assert_true(kappa > 1e3); /* a problem whose condition is worth estimating */
    eilc_ilc_ws_free(&ws);
    double *bufs[] = {U, e, u, un, T, H, Hi, LU};
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        eilc_free(bufs[i]);
}

static void test_lifted_refuses_ill_conditioned(void **state)
{
    (void)state;
    const long N = 120;
    double m[3] = {0.5, 1.0, 1.0};
    eilc_ltv sys = scalar_system(N, m);
    /* the weights of a filter whose variance falls 4x a sample: W(t) = 4^t, 1e72 at the end */
    double *U = eilc_alloc(N), *e = eilc_alloc(N), *u = eilc_alloc(N), *un = eilc_alloc(N);
    for (long t = 0; t < N; t++) {
        U[t] = pow(2.0, (double)t);
        e[t] = 0.2 * sin(0.1 * (double)t);
    }
    const double Wu = 0.1, lambda = 1.0;
    eilc_ilc_ws ws;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(lifted_solve(&sys, U, e, u, &Wu, lambda, un, &ws, &err),
                     EILC_STATUS_ILL_CONDITIONED);
    assert_true(ws.rcond < EILC_RCOND_MIN);
    assert_non_null(strstr(eilc_error_text(&err), "too ill-conditioned"));
    assert_non_null(strstr(eilc_error_text(&err), "ilc.solver: riccati"));
    eilc_ilc_ws_free(&ws);
    /* the Riccati recursion, on the same problem, passes its check */
    eilc_riccati_ws rws;
    assert_int_equal(eilc_riccati_ws_alloc(&rws, N, 1, 1, 1), EILC_OK);
    assert_int_equal(eilc_riccati_update(&rws, &sys, U, e, u, &Wu, lambda, un, NULL), EILC_OK);
    double *work = eilc_alloc(eilc_ilc_check_work_size(&sys));
    long at;
    double r = eilc_ilc_check_optimality(&sys, U, e, u, un, &Wu, lambda, 8, &at, work);
    if (!(r <= 1e3))
        fail_msg("riccati on graded weights: ratio %.3g at %ld", r, at);
    eilc_riccati_ws_free(&rws);
    eilc_error_free(&err);
    double *bufs[] = {U, e, u, un, work};
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        eilc_free(bufs[i]);
}

/* ---- the inputs through the binary --------------------------------------------------- */

static const char ill_yaml[] =
    "plant: {type: lti, A: 0.5, Bu: 1, Cy: 1, Cz: 1, measurement_noise_cov: 1e-2}\n"
    "sampling: {N: 200}\n"
    "reference: {fir_length: 10}\n"
    "ilc: {iterations: 3}\n";

/* rho at (run 0, k = 1) from a results CSV, -1 if not found. */
static double rho_1(const char *csv)
{
    char *text = tu_read_file(csv);
    if (!text)
        return -1;
    double rho = -1;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        char *f[8];
        if (line[0] != '#' && tu_split_csv(line, f, 8) == 6 && !strcmp(f[1], "0") &&
            !strcmp(f[2], "1"))
            rho = atof(f[3]);
    }
    free(text);
    return rho;
}

static void test_ill_conditioned_through_the_binary(void **state)
{
    (void)state;
    char out[16384];
    const char *cfg = tu_write_temp("ill.yaml", ill_yaml);
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out, "%s run %s --runs 2 -q --set ilc.solver=lifted -o %s/lifted.csv", BIN, cfg, dir);
    if (rc != 1)
        fail_msg("lifted: exit %d, expected 1: %s", rc, out);
    assert_non_null(strstr(out, "case 'default', run "));
    /* the weights named first (issue 24), then the solver's words */
    assert_non_null(strstr(out, ", iteration 0: the estimator's covariance of z, Sigma_e = Cz "
                                "P(t|t) Cz', falls to "));
    assert_non_null(strstr(out, "decades, more than the update can solve in double precision: "
                                "the lifted normal equations are too ill-conditioned"));
    assert_non_null(strstr(out, "the condition number of H"));
    assert_non_null(strstr(out, "ilc.solver: riccati"));
    rc = tu_run(out, sizeof out, "%s run %s --runs 2 -q --set ilc.solver=riccati -o %s/ric.csv",
                BIN, cfg, dir);
    if (rc != 0)
        fail_msg("riccati: exit %d: %s", rc, out);
    char path[1024];
    snprintf(path, sizeof path, "%s/ric.csv", dir);
    double rho = rho_1(path);
    if (!(rho > 0.5 && rho < 3.0))
        fail_msg("riccati: rho_1 = %g %%, expected about 1.3 %%", rho);
    /* analyze: the bound of Theorem 4, not sigma_max = 1 and "singular" */
    rc = tu_run(out, sizeof out, "%s analyze %s", BIN, cfg);
    if (rc != 0)
        fail_msg("analyze: exit %d: %s", rc, out);
    assert_non_null(strstr(out, "0.909091"));
    assert_non_null(strstr(out, "n/a"));
    assert_null(strstr(out, "(singular)"));
}

/* Issue 24: a 2-state plant without process noise, its position z = x1 weighted by a Kalman
 * filter that measures x2: the scaled weights Sigma_e(0)/Sigma_e(t) grow 10x a sample, 1e199
 * at the end. The lifted solver refuses it (condition of H 9e198); the Riccati recursion wrote
 * rho ~ 3e53 % with exit 0 (u_{k+1} off by 2e52 of its size, as a 700-digit solution shows),
 * and now refuses it with the same advice. */
static const char growing_yaml[] =
    "plant: {type: lti, A: [[0.0, 1.0], [-0.1, 0.5]], Bu: [[1.0], [0.0]], Cy: [[0.0, 1.0]],\n"
    "        Cz: [[1.0, 0.0]], measurement_noise_cov: [[1.0e-2]]}\n"
    "sampling: {N: 200}\n"
    "reference: {fir_length: 10}\n"
    "ilc: {iterations: 3, weighting: covariance, scale_weights: true}\n";

/* The same kind with a faster second pole (weights 1e70 over N = 100): H scaled to a unit
 * diagonal is well conditioned (about 7e4), yet the recursion's errors grow through the
 * closed loop: u_{k+1} was off by 0.7 % of its size against a 700-digit solution, and
 * rho_1 = 7.8 % was written with exit 0. */
static const char growing_fast_yaml[] =
    "plant: {type: lti, A: [[0.0, 1.0], [-0.2, 0.3]], Bu: [[1.0], [0.0]], Cy: [[0.0, 1.0]],\n"
    "        Cz: [[1.0, 0.0]], measurement_noise_cov: [[1.0e-2]]}\n"
    "sampling: {N: 100}\n"
    "reference: {fir_length: 10}\n"
    "ilc: {iterations: 3, weighting: covariance, scale_weights: true}\n";

/* cfg with the --set arguments sets runs by both solvers (exit 0) to the same rho_1 (1e-9). */
static void both_solvers_agree(const char *cfg, const char *sets, const char *dir, int tag)
{
    char out[16384], path[1024];
    double rho[2];
    for (int solver = 0; solver < 2; solver++) {
        int rc = tu_run(out, sizeof out, "%s run %s --runs 2 --jobs 1 -q --set ilc.solver=%s %s "
                        "-o %s/a%d%d.csv",
                        BIN, cfg, solver ? "riccati" : "lifted", sets, dir, tag, solver);
        if (rc != 0)
            fail_msg("%s %s, solver %d: exit %d: %s", cfg, sets, solver, rc, out);
        snprintf(path, sizeof path, "%s/a%d%d.csv", dir, tag, solver);
        rho[solver] = rho_1(path);
    }
    if (!(rho[0] > 0 && rho[0] < 100 && fabs(rho[1] - rho[0]) <= 1e-9 * rho[0]))
        fail_msg("%s %s: rho_1 %.17g (lifted), %.17g (riccati)", cfg, sets, rho[0], rho[1]);
}

/* Both solvers refuse what they cannot solve, naming case, run and iteration, with the same
 * advice; and the advice works. */
static void test_inaccurate_riccati_through_the_binary(void **state)
{
    (void)state;
    char out[16384], path[1024];
    const char *dir = tu_temp_dir();
    const char *cfgs[] = {tu_write_temp("growing.yaml", growing_yaml),
                          tu_write_temp("growing_fast.yaml", growing_fast_yaml)};
    for (int c = 0; c < 2; c++) {
        int rc = tu_run(out, sizeof out, "%s run %s --runs 2 --jobs 1 -q --set ilc.solver=lifted -o %s/l%d.csv", BIN,
                        cfgs[c], dir, c);
        if (rc != 1)
            fail_msg("%s, lifted: exit %d, expected 1: %s", cfgs[c], rc, out);
        assert_non_null(strstr(out, "case 'default', run 0, iteration 0: the estimator's "
                                    "covariance of z, Sigma_e = Cz P(t|t) Cz', falls to "));
        assert_non_null(strstr(out, "more than the update can solve in double precision: the "
                                    "lifted normal equations are too ill-conditioned"));
        assert_non_null(strstr(out, EILC_ILL_CONDITIONED_ADVICE));
        rc = tu_run(out, sizeof out,
                    "%s run %s --runs 2 --jobs 1 -q --set ilc.solver=riccati -o %s/r%d.csv", BIN,
                    cfgs[c], dir, c);
        if (rc != 1)
            fail_msg("%s, riccati: exit %d, expected 1: %s", cfgs[c], rc, out);
        assert_non_null(strstr(out, "case 'default', run 0, iteration 0: the estimator's "
                                    "covariance of z, Sigma_e = Cz P(t|t) Cz', falls to "));
        assert_non_null(strstr(out, "more than the update can solve in double precision: the "
                                    "Riccati recursion cannot solve the ILC update accurately"));
        assert_non_null(strstr(out, "the condition number of H = T'WT + Wu + lambda I is about"));
        assert_non_null(strstr(out, "use " EILC_ILL_CONDITIONED_ADVICE));
        snprintf(path, sizeof path, "%s/r%d.csv", dir, c);
        assert_true(rho_1(path) == -1); /* no row was written */
        /* a floor under the estimator's covariance, by process noise in the filter or by
         * ilc.weight_floor (measured: 3.431 % and 7.788 %, the solvers within 3e-15): both
         * solvers accept, the same rho_1 */
        both_solvers_agree(cfgs[c], "--set 'estimator.Q=[1e-8, 1e-8]'", dir, c);
        both_solvers_agree(cfgs[c], "--set ilc.weight_floor=1e-6", dir, c);
    }
}

static void test_overflow_is_a_fault(void **state)
{
    (void)state;
    char out[16384];
    const char *dir = tu_temp_dir();
    /* an unstable plant over 1000 samples: the update cannot be computed in double precision */
    const char *unstable = tu_write_temp(
        "unstable.yaml", "plant: {type: lti, A: 1.5, Bu: 1, Cz: 1}\nestimator: {type: none}\n"
                         "ilc: {weighting: identity, solver: riccati, iterations: 3}\n"
                         "sampling: {N: 1000}\n");
    int rc = tu_run(out, sizeof out, "%s run %s --runs 2 --jobs 1 -q -o %s/u.csv", BIN, unstable,
                    dir);
    if (rc != 1)
        fail_msg("unstable plant: exit %d, expected 1: %s", rc, out);
    assert_non_null(strstr(out, "case 'default', run 0, iteration"));
    /* a finite but huge initial state: the error's square overflows */
    const char *huge = tu_write_temp(
        "huge.yaml", "plant: {type: lti, A: 0.5, Bu: 1, Cy: 1, Cz: 1, x0: [1e200], "
                     "measurement_noise_cov: 1e-2}\nsampling: {N: 200}\nilc: {iterations: 3}\n");
    rc = tu_run(out, sizeof out, "%s run %s --runs 2 -q -o %s/h.csv", BIN, huge, dir);
    if (rc != 1)
        fail_msg("x0 = 1e200: exit %d, expected 1: %s", rc, out);
    assert_non_null(strstr(out, "t = 1: the sum of the squared true error overflows"));
    /* no number that left the program is inf or nan */
    char path[1024];
    snprintf(path, sizeof path, "%s/h.csv", dir);
    char *text = tu_read_file(path);
    assert_non_null(text);
    assert_null(strstr(text, "inf"));
    assert_null(strstr(text, "nan"));
    free(text);
}

static void test_zero_reference_is_a_config_error(void **state)
{
    (void)state;
    char out[16384];
    const char *cfg = tu_write_temp(
        "zero.yaml", "plant: {type: lti, A: 0.5, Bu: 1, Cy: 1, Cz: 1, measurement_noise_cov: 1e-2}\n"
                     "reference: {amplitude: 0}\n");
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out, "%s run %s -q -o %s/z.csv", BIN, cfg, dir);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "zero.yaml:2:24: reference.amplitude: 0: the error r - z"));
    rc = tu_run(out, sizeof out, "%s analyze %s", BIN, cfg);
    assert_int_equal(rc, 2);
    char path[1024];
    snprintf(path, sizeof path, "%s/z.csv", dir);
    char *text = tu_read_file(path);
    assert_null(text); /* nothing written */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_optimality_check),
        cmocka_unit_test(test_condition_estimate),
        cmocka_unit_test(test_lifted_refuses_ill_conditioned),
        cmocka_unit_test(test_ill_conditioned_through_the_binary),
        cmocka_unit_test(test_inaccurate_riccati_through_the_binary),
        cmocka_unit_test(test_overflow_is_a_fault),
        cmocka_unit_test(test_zero_reference_is_a_config_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
