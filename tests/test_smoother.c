/* The RTS smoother (rts.h, `estimator.smoother: rts`):
 * - on an LTI model the Kalman filter + RTS backward pass equals the batch smoother computed
 *   here independently: the whole trial's states x(0..N-1) stacked, their Gaussian prior from
 *   x0, P0, A, Bu u and G Q G', conditioned on all N measurements by one dense Cholesky solve
 *   (LAPACK dpotrf/dpotrs on the N ny x N ny covariance of the measurements); mean and
 *   covariance to 1e-10 relative;
 * - its covariance is below the filter's at every t in Loewner order (the smallest eigenvalue
 *   of P(t|t) - P(t|N-1) >= -1e-12), equal at t = N-1 and strictly below at t = 0;
 * - the separation lemma with the smoother: for an LTI plant with noise (the same noise every
 *   trial) u -> z_hat(.|N-1) is affine with linear part T_zu (T(t, j) = Cz A^(t-j-1) Bu,
 *   formed here), column by column to round-off; and the plant's constant lifted system is
 *   that T (the tool's `constant` holds with the smoother);
 * - a smoother's failure: P(t+1|t) not positive definite is a status naming t;
 * - the registry flag EILC_EST_SMOOTHER goes with the smoother's operations, and the memory
 *   check counts the history ((2 nx + 3 nx^2) N doubles);
 * - the joint with ekf + rts runs the paper's Tests 1 and 2 end to end (mean rho finite and
 *   falling, Test 2 below Test 1) and --jobs 1 and --jobs 2 write identical files.
 */
#include "testutil.h"
#include "testcfg.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "estimators/estimator.h"
#include "math/linalg.h"
#include "plants/lti/lti.h"
#include "plants/plant.h"
#include "experiment/experiment.h"
#include "fixture_trial.h"
#include "base/rng.h"
#include "estimators/rts.h"

static void assert_contains(const char *text, const char *part)
{
    if (!strstr(text, part))
        fail_msg("expected to find\n  %s\nin\n  %s", part, text);
}

enum { NX = 3, NU = 1, NY = 1, NZ = 1, NW = 1, NS = 40 };

/* A stable, non-singular A with the noise entering one state only (G Q G' singular). */
static double A[NX * NX] = {0.9, -0.1, 0.0, 0.2, 0.8, -0.2, 0.0, 0.3, 0.7}; /* column-major */
static double Bu[NX] = {0.0, 0.0, 1.0}, Br[NX] = {0, 0, 0}, G[NX] = {0.0, 0.5, 1.0};
static double Cy[NX] = {1.0, 0.0, 0.2}, Dyu[1] = {0.1}, Dyr[1] = {0.0};
static double Cz[NX] = {0.0, 1.0, 0.0}, Dzu[1] = {0.0}, Dzr[1] = {0.0};
static double Q[1] = {0.1}, R[1] = {0.05};
static double P0[NX * NX] = {1.0, 0.1, 0.0, 0.1, 0.5, 0.05, 0.0, 0.05, 0.2};
static double X0[NX] = {0.3, -0.2, 0.1};

static eilc_lti_matrices system_matrices(void)
{
    return (eilc_lti_matrices){.nx = NX, .nu = NU, .ny = NY, .nz = NZ, .nw = NW, .A = A, .Bu = Bu,
                               .Br = Br, .G = G, .Cy = Cy, .Dyu = Dyu, .Dyr = Dyr, .Cz = Cz,
                               .Dzu = Dzu, .Dzr = Dzr};
}

/* A simulated trial: u(t), y(t) (the data both smoothers get). */
static void simulate(double *u, double *y)
{
    eilc_rng g;
    eilc_rng_stream(&g, 11, 0, 0);
    double x[NX] = {0.5, 0.0, -0.4}, xn[NX];
    for (int t = 0; t < NS; t++) {
        u[t] = sin(0.3 * t);
        y[t] = Dyu[0] * u[t] + sqrt(R[0]) * eilc_rng_normal(&g);
        for (int i = 0; i < NX; i++)
            y[t] += Cy[i] * x[i];
        const double w = sqrt(Q[0]) * eilc_rng_normal(&g);
        for (int i = 0; i < NX; i++) {
            xn[i] = Bu[i] * u[t] + G[i] * w;
            for (int j = 0; j < NX; j++)
                xn[i] += EILC_AT(A, NX, i, j) * x[j];
        }
        memcpy(x, xn, sizeof x);
    }
}

/* The tool's kf + rts through the estimator table: filtered covariances Pf (NS nx^2), then the
 * smoothed mean xs and covariance Ps. */
static void tool_smoother(const double *u, const double *y, double *Pf, double *xs, double *Ps)
{
    eilc_lti_matrices m = system_matrices();
    const eilc_est_settings s = {.model = eilc_lti_model(&m), .Q = Q, .R = R, .P0 = P0, .x0 = X0,
                                 .nx_true = NX, .smoother = EILC_SMOOTHER_RTS, .N = NS};
    const eilc_estimator_ops *ops = eilc_estimator_get(EILC_ESTIMATOR_KF)->ops;
    assert_true(eilc_estimator_has(EILC_ESTIMATOR_KF, EILC_EST_SMOOTHER));
    assert_true(ops->bytes(&s) >= eilc_rts_bytes(NX, NS));
    void *st = NULL;
    assert_int_equal(ops->create(&s, NULL, &st), EILC_OK);
    ops->reset(st, NULL);
    eilc_error err = EILC_ERROR_INIT;
    for (int t = 0; t < NS; t++) {
        double in[2] = {u[t], 0.0};
        const eilc_est_sample smp = {.y = &y[t], .in = in, .x = NULL};
        assert_int_equal(ops->update(st, &smp, t, &err), EILC_OK);
        memcpy(Pf + t * NX * NX, ops->covariance(st), sizeof(double) * NX * NX);
        ops->predict(st, in);
    }
    if (ops->smooth(st, NS, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    for (int t = 0; t < NS; t++) {
        memcpy(xs + t * NX, ops->smoothed_mean(st, t), sizeof(double) * NX);
        memcpy(Ps + t * NX * NX, ops->smoothed_covariance(st, t), sizeof(double) * NX * NX);
    }
    ops->destroy(st);
    eilc_error_free(&err);
}

/* The batch smoother: X = (x(0), ..., x(N-1)) has the Gaussian prior mean mu (mu(0) = x0,
 * mu(t+1) = A mu(t) + Bu u(t)) and covariance S with blocks S(i, j) = A^(i-j) Pprior(j) for
 * i >= j (Pprior(0) = P0, Pprior(t+1) = A Pprior A' + G Q G'); Y = C X + Dyu u + V with
 * C = blockdiag(Cy), cov(V) = I (x) R. The posterior: mean mu + S C' W^-1 (y - C mu - Dyu u),
 * covariance S - S C' W^-1 C S, W = C S C' + I (x) R (Cholesky). */
static void batch_smoother(const double *u, const double *y, double *xs, double *Ps)
{
    const int n = NX * NS, q = NY * NS;
    double *S = calloc((size_t)n * n, sizeof *S), *mu = calloc((size_t)n, sizeof *mu);
    double *Pp = calloc((size_t)NX * NX * NS, sizeof *Pp);
    double *CS = calloc((size_t)q * n, sizeof *CS), *W = calloc((size_t)q * q, sizeof *W);
    double *rhs = calloc((size_t)q, sizeof *rhs), *CSs = calloc((size_t)q * n, sizeof *CSs);
    double T1[NX * NX], T2[NX * NX];
    memcpy(mu, X0, sizeof X0);
    memcpy(Pp, P0, sizeof P0);
    for (int t = 0; t + 1 < NS; t++) {
        for (int i = 0; i < NX; i++) {
            mu[(t + 1) * NX + i] = Bu[i] * u[t];
            for (int j = 0; j < NX; j++)
                mu[(t + 1) * NX + i] += EILC_AT(A, NX, i, j) * mu[t * NX + j];
        }
        eilc_small_mul(NX, NX, NX, A, Pp + t * NX * NX, T1);
        eilc_small_mul_nt(NX, NX, NX, T1, A, T2);
        for (int i = 0; i < NX; i++)
            for (int j = 0; j < NX; j++)
                T2[j * NX + i] += G[i] * Q[0] * G[j];
        memcpy(Pp + (t + 1) * NX * NX, T2, sizeof T2);
    }
    /* S(i, j) = A^(i-j) Pprior(j), i >= j, and its transpose */
    for (int j = 0; j < NS; j++) {
        memcpy(T1, Pp + j * NX * NX, sizeof T1);
        for (int i = j; i < NS; i++) {
            for (int a = 0; a < NX; a++)
                for (int b = 0; b < NX; b++) {
                    EILC_AT(S, n, i * NX + a, j * NX + b) = EILC_AT(T1, NX, a, b);
                    EILC_AT(S, n, j * NX + b, i * NX + a) = EILC_AT(T1, NX, a, b);
                }
            eilc_small_mul(NX, NX, NX, A, T1, T2);
            memcpy(T1, T2, sizeof T1);
        }
    }
    /* C S (q x n), W = C S C' + I (x) R, the innovation y - C mu - Dyu u */
    for (int t = 0; t < NS; t++)
        for (int c = 0; c < n; c++)
            for (int a = 0; a < NX; a++)
                EILC_AT(CS, q, t, c) += Cy[a] * EILC_AT(S, n, t * NX + a, c);
    for (int t = 0; t < NS; t++) {
        for (int s = 0; s < NS; s++)
            for (int a = 0; a < NX; a++)
                EILC_AT(W, q, t, s) += EILC_AT(CS, q, t, s * NX + a) * Cy[a];
        EILC_AT(W, q, t, t) += R[0];
        rhs[t] = y[t] - Dyu[0] * u[t];
        for (int a = 0; a < NX; a++)
            rhs[t] -= Cy[a] * mu[t * NX + a];
    }
    memcpy(CSs, CS, sizeof(double) * (size_t)q * n);
    assert_int_equal(LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'L', q, W, q), 0);
    assert_int_equal(LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'L', q, 1, W, q, rhs, q), 0);
    assert_int_equal(LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'L', q, n, W, q, CSs, q), 0);
    /* mean mu + (C S)' W^-1 r; covariance blocks S - (C S)' W^-1 (C S) */
    for (int t = 0; t < NS; t++)
        for (int a = 0; a < NX; a++) {
            double m = mu[t * NX + a];
            for (int k = 0; k < q; k++)
                m += EILC_AT(CS, q, k, t * NX + a) * rhs[k];
            xs[t * NX + a] = m;
            for (int b = 0; b < NX; b++) {
                double p = EILC_AT(S, n, t * NX + a, t * NX + b);
                for (int k = 0; k < q; k++)
                    p -= EILC_AT(CS, q, k, t * NX + a) * EILC_AT(CSs, q, k, t * NX + b);
                Ps[t * NX * NX + b * NX + a] = p;
            }
        }
    free(S), free(mu), free(Pp), free(CS), free(W), free(rhs), free(CSs);
}

static void test_equals_batch_smoother(void **state)
{
    (void)state;
    double u[NS], y[NS], Pf[NS * NX * NX], xs[NS * NX], Ps[NS * NX * NX];
    double bx[NS * NX], bP[NS * NX * NX];
    simulate(u, y);
    tool_smoother(u, y, Pf, xs, Ps);
    batch_smoother(u, y, bx, bP);
    const double ex = tu_rel_diff(xs, bx, NS * NX), eP = tu_rel_diff(Ps, bP, NS * NX * NX);
    print_message("RTS vs batch smoother: mean %.2e, covariance %.2e (relative)\n", ex, eP);
    assert_true(ex < 1e-10);
    assert_true(eP < 1e-10);
    /* the smoother changes the estimate: x(0|N-1) is not x(0|0) (the filter's first step) */
    assert_true(fabs(bP[0] - Pf[0]) > 1e-3);
}

static void test_covariance_below_filter(void **state)
{
    (void)state;
    double u[NS], y[NS], Pf[NS * NX * NX], xs[NS * NX], Ps[NS * NX * NX];
    simulate(u, y);
    tool_smoother(u, y, Pf, xs, Ps);
    double lowest = INFINITY;
    for (int t = 0; t < NS; t++) {
        double D[NX * NX], w[NX];
        for (int i = 0; i < NX * NX; i++)
            D[i] = Pf[t * NX * NX + i] - Ps[t * NX * NX + i];
        /* symmetric to the last bit */
        for (int i = 0; i < NX; i++)
            for (int j = 0; j < NX; j++)
                assert_true(Ps[t * NX * NX + j * NX + i] == Ps[t * NX * NX + i * NX + j]);
        assert_int_equal(eilc_sym_eigenvalues(NX, D, w), EILC_OK);
        if (w[0] < lowest)
            lowest = w[0];
        assert_true(w[0] >= -1e-12);
        if (t == NS - 1) /* the last sample: the smoother is the filter */
            assert_true(fabs(w[0]) < 1e-15 && fabs(w[NX - 1]) < 1e-15);
        if (t == 0) /* the first: strictly smaller in some direction */
            assert_true(w[NX - 1] > 1e-2);
    }
    print_message("smallest eigenvalue of P(t|t) - P(t|N-1) over t: %.3g\n", lowest);
}

/* A config of the same system as an LTI plant with plant noise, kf + rts. */
static const char *plant_yaml(void)
{
    return "plant:\n"
           "  type: lti\n"
           "  A: [[0.9, 0.2, 0.0], [-0.1, 0.8, 0.3], [0.0, -0.2, 0.7]]\n"
           "  Bu: [[0.0], [0.0], [1.0]]\n"
           "  G: [[0.0], [0.5], [1.0]]\n"
           "  Cy: [[1.0, 0.0, 0.2]]\n"
           "  Dyu: [[0.1]]\n"
           "  Cz: [[0.0, 1.0, 0.0]]\n"
           "  process_noise_cov: [0.1]\n"
           "  measurement_noise_cov: [0.05]\n"
           "  x0: [0.5, 0.0, -0.4]\n"
           "estimator:\n"
           "  type: kf\n"
           "  smoother: rts\n"
           "  P0: [[1.0, 0.1, 0.0], [0.1, 0.5, 0.05], [0.0, 0.05, 0.2]]\n"
           "  x0: [0.3, -0.2, 0.1]\n"
           "sampling: {N: 40}\n"
           "reference: {fir_length: 5}\n";
}

static void plant_trial(trial_fixture *f, const double *r, const double *u,
                        eilc_trial_record *rec)
{
    eilc_rng g, ge;
    eilc_rng_stream(&g, 3, 1, 2); /* the same noise every trial */
    eilc_rng_stream_tagged(&ge, 3, 1, 2, EILC_STREAM_ESTIMATOR);
    eilc_error err = EILC_ERROR_INIT;
    const eilc_trial_estimator e = ft_estimator(f);
    if (eilc_trial_run(&f->trial, &e, r, u, &g, &ge, rec, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    eilc_error_free(&err);
}

static void test_separation_with_smoother(void **state)
{
    (void)state;
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    const char *path = tu_write_temp("smoother_lti.yaml", plant_yaml());
    if (eilc_config_load(&c, path, NULL, 0, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    assert_int_equal(c.estimator.smoother, EILC_SMOOTHER_RTS);
    trial_fixture f;
    if (ft_init(&f, &c, 0u, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    assert_true(f.dims.constant); /* the smoothed covariance is data-independent too */
    eilc_trial_record rec, rec0;
    assert_int_equal(eilc_trial_record_alloc(&rec, &f.dims, NS, 0u), EILC_OK);
    assert_int_equal(eilc_trial_record_alloc(&rec0, &f.dims, NS, 0u), EILC_OK);
    double r[NS], u[NS], zero[NS], T[NS * NS];
    uint64_t s = 5;
    for (int t = 0; t < NS; t++) {
        r[t] = tu_uniform(&s);
        zero[t] = 0.0;
    }
    /* T(t, j) = Cz A^(t-j-1) Bu for t > j, formed from the matrices */
    memset(T, 0, sizeof T);
    for (int j = 0; j < NS; j++) {
        double v[NX], vn[NX];
        memcpy(v, Bu, sizeof v);
        for (int t = j + 1; t < NS; t++) {
            for (int a = 0; a < NX; a++)
                T[j * NS + t] += Cz[a] * v[a];
            eilc_small_mul(NX, NX, 1, A, v, vn);
            memcpy(v, vn, sizeof v);
        }
    }
    /* u -> z_hat(.|N-1): column j from u = e_j against u = 0, the noise the same */
    plant_trial(&f, r, zero, &rec0);
    double worst = 0.0, tmax = 0.0;
    for (int j = 0; j < NS; j++) {
        memcpy(u, zero, sizeof u);
        u[j] = 1.0;
        plant_trial(&f, r, u, &rec);
        for (int t = 0; t < NS; t++) {
            worst = fmax(worst, fabs(rec.zhat[t] - rec0.zhat[t] - T[j * NS + t]));
            tmax = fmax(tmax, fabs(T[j * NS + t]));
        }
    }
    /* affine: a random u against the sum of its columns */
    for (int t = 0; t < NS; t++)
        u[t] = tu_uniform(&s);
    plant_trial(&f, r, u, &rec);
    double worst_affine = 0.0;
    for (int t = 0; t < NS; t++) {
        double pred = rec0.zhat[t];
        for (int j = 0; j < NS; j++)
            pred += T[j * NS + t] * u[j];
        worst_affine = fmax(worst_affine, fabs(rec.zhat[t] - pred));
    }
    /* the plant's lifted system is T */
    eilc_ltv sys;
    f.plant.ops->lifted(f.trial.ws, &rec, f.est.info->flags, &sys);
    double work[64], dz[NS], worst_lifted = 0.0;
    eilc_ltv_simulate(&sys, u, dz, work);
    for (int t = 0; t < NS; t++) {
        double want = 0.0;
        for (int j = 0; j < NS; j++)
            want += T[j * NS + t] * u[j];
        worst_lifted = fmax(worst_lifted, fabs(dz[t] - want));
    }
    print_message("u -> z_hat(.|N-1) vs T_zu: columns %.2e, affine %.2e, lifted %.2e (max |T| "
                  "%.2f)\n",
                  worst, worst_affine, worst_lifted, tmax);
    assert_true(worst < 1e-12 * tmax);
    assert_true(worst_affine < 1e-12 * tmax * NS);
    assert_true(worst_lifted < 1e-12 * tmax * NS);
    eilc_trial_record_free(&rec);
    eilc_trial_record_free(&rec0);
    ft_free(&f);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* P(t+1|t) not positive definite: a model with A = 0 and no process noise predicts P(t+1|t) =
 * 0, which the backward pass cannot factor; the status names the sample. */
static void test_not_pd_names_t(void **state)
{
    (void)state;
    double A0[NX * NX] = {0}, Q0[1] = {0.0};
    eilc_lti_matrices m = system_matrices();
    m.A = A0;
    const eilc_est_settings s = {.model = eilc_lti_model(&m), .Q = Q0, .R = R, .P0 = P0,
                                 .x0 = X0, .nx_true = NX, .smoother = EILC_SMOOTHER_RTS, .N = 5};
    const eilc_estimator_ops *ops = eilc_estimator_get(EILC_ESTIMATOR_KF)->ops;
    void *st = NULL;
    assert_int_equal(ops->create(&s, NULL, &st), EILC_OK);
    ops->reset(st, NULL);
    eilc_error err = EILC_ERROR_INIT;
    for (int t = 0; t < 5; t++) {
        double in[2] = {0.0, 0.0}, y = 0.1;
        const eilc_est_sample smp = {.y = &y, .in = in, .x = NULL};
        assert_int_equal(ops->update(st, &smp, t, &err), EILC_OK);
        ops->predict(st, in);
    }
    assert_int_equal(ops->smooth(st, 5, &err), EILC_STATUS_NOT_PD);
    assert_contains(eilc_error_text(&err), "t = 3: the RTS smoother's predicted covariance");
    ops->destroy(st);
    eilc_error_free(&err);
}

/* The registry: an estimator flagged EILC_EST_SMOOTHER has the three smoother operations and is
 * a filter with a covariance; the others have none of them. */
static void test_registry_flag(void **state)
{
    (void)state;
    int smoothers = 0;
    for (int t = 0; t < EILC_ESTIMATOR_COUNT; t++) {
        const eilc_estimator_info *e = eilc_estimator_get((eilc_estimator_type)t);
        const bool flag = (e->flags & EILC_EST_SMOOTHER) != 0;
        assert_int_equal(flag, e->ops->smooth != NULL);
        assert_int_equal(flag, e->ops->smoothed_mean != NULL);
        assert_int_equal(flag, e->ops->smoothed_covariance != NULL);
        if (flag)
            assert_true((e->flags & EILC_EST_FILTER) && (e->flags & EILC_EST_COVARIANCE));
        smoothers += flag;
    }
    assert_true(eilc_estimator_has(EILC_ESTIMATOR_EKF, EILC_EST_SMOOTHER));
    assert_true(eilc_estimator_has(EILC_ESTIMATOR_KF, EILC_EST_SMOOTHER));
    assert_true(smoothers >= 2);
    assert_string_equal(eilc_smoother_name(EILC_SMOOTHER_RTS), "rts");
    assert_string_equal(eilc_smoother_name(EILC_SMOOTHER_COUNT), "unknown");
}

/* The memory check counts the history: a worker with the smoother is larger by at least
 * (2 nx + 3 nx^2) N doubles, for the joint (nx = 4) and the LTI plant (nx = 3). */
static void test_memory_counted(void **state)
{
    (void)state;
    const char *joint = tu_write_temp("mem_joint.yaml", "sampling: {N: 2000}\n");
    const char *lti = tu_write_temp("mem_lti.yaml", plant_yaml());
    const char *paths[] = {joint, lti};
    const int nx[] = {4, NX};
    const long N[] = {2000, NS};
    for (int i = 0; i < 2; i++) {
        eilc_config c;
        eilc_error err = EILC_ERROR_INIT;
        const char *off[] = {"estimator.smoother=none"}, *on[] = {"estimator.smoother=rts"};
        assert_int_equal(eilc_config_load(&c, paths[i], off, 1, &err), EILC_OK);
        const size_t without = eilc_experiment_worker_bytes(&c);
        eilc_config_free(&c);
        assert_int_equal(eilc_config_load(&c, paths[i], on, 1, &err), EILC_OK);
        const size_t with = eilc_experiment_worker_bytes(&c);
        eilc_config_free(&c);
        const size_t history = sizeof(double) * (size_t)(2 * nx[i] + 3 * nx[i] * nx[i]) *
                               (size_t)N[i];
        print_message("%s: worker %zu bytes, %zu with the smoother (history %zu)\n",
                      i ? "lti" : "joint", without, with, history);
        assert_true(with >= without + history);
        assert_true(with - without == eilc_rts_bytes(nx[i], N[i]));
        eilc_error_free(&err);
    }
}

/* ------------------------------------------------------------------------------------------ */
/* The joint end to end, through the binary                                                    */

static const char *joint_yaml(void)
{
    return "estimator: {type: ekf, smoother: rts}\n"
           "ilc: {iterations: 10, solver: riccati}\n"
           "montecarlo: {runs: 3, seed: 1}\n"
           "cases:\n"
           "  - {name: Test 1, Wu: 0.1, lambda: 1}\n"
           "  - {name: Test 2, Wu: 0.01, lambda: 1}\n";
}

/* mean rho_k of case `name` over the runs of a results CSV */
static double mean_rho(const char *csv, const char *name, long k)
{
    char *text = tu_read_file(csv);
    assert_non_null(text);
    double s = 0.0;
    int n = 0;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '#' || strncmp(line, "case,", 5) == 0)
            continue;
        char *f[8];
        char copy[512];
        snprintf(copy, sizeof copy, "%s", line);
        if (tu_split_csv(copy, f, 8) < 4)
            continue;
        if (strcmp(f[0], name) == 0 && atol(f[2]) == k) {
            double rho = atof(f[3]);
            assert_true(isfinite(rho));
            s += rho;
            n++;
        }
    }
    free(text);
    assert_int_equal(n, 3);
    return s / n;
}

static void test_joint_tests_1_and_2(void **state)
{
    (void)state;
    const char *cfg = tu_write_temp("smoother_joint.yaml", joint_yaml());
    const char *dir = tu_temp_dir();
    char out[8192], a[600], b[600];
    snprintf(a, sizeof a, "%s/j1.csv", dir);
    snprintf(b, sizeof b, "%s/j2.csv", dir);
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q --jobs 1 -o %s", EILC_BINARY, cfg, a),
                     0);
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q --jobs 2 -o %s", EILC_BINARY, cfg, b),
                     0);
    for (int i = 0; i < 2; i++) {
        const char *name = i == 0 ? "Test 1" : "Test 2";
        const double r1 = mean_rho(a, name, 1), r5 = mean_rho(a, name, 5);
        const double r10 = mean_rho(a, name, 10);
        print_message("%s with ekf + rts: mean rho_1 %.3f, rho_5 %.3f, rho_10 %.3f\n", name, r1,
                      r5, r10);
        assert_true(r1 < 100.0 && r5 < r1 && r10 < r5);
    }
    assert_true(mean_rho(a, "Test 2", 10) < mean_rho(a, "Test 1", 10));
    /* --jobs 1 and --jobs 2: the same bytes */
    char *ta = tu_read_file(a), *tb = tu_read_file(b);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_string_equal(ta, tb);
    free(ta);
    free(tb);
    /* the effective file states the smoother */
    snprintf(a, sizeof a, "%s/j1.effective.yaml", dir);
    ta = tu_read_file(a);
    assert_non_null(ta);
    assert_contains(ta, "  smoother: rts\n");
    free(ta);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equals_batch_smoother),
        cmocka_unit_test(test_covariance_below_filter),
        cmocka_unit_test(test_separation_with_smoother),
        cmocka_unit_test(test_not_pd_names_t),
        cmocka_unit_test(test_registry_flag),
        cmocka_unit_test(test_memory_counted),
        cmocka_unit_test(test_joint_tests_1_and_2),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
