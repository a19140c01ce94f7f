/* The trial's replay (trial.h) and the NIS of eilc step (estimator.h: eilc_est_nis):
 *  - replay of a simulated trial's measurements fills the record bit for bit as the trial did
 *    (x_hat, z_hat, Sigma_e, y), for the joint (ekf) and LTI plants (kf, stationary_kf, none),
 *    with a random ILC input: the property behind "the offline loop equals eilc run";
 *  - the NIS of the kf and of stationary_kf on the mass-spring-damper (ny = 1) against a Kalman
 *    filter written here from the configuration's matrices (stationary: its covariance by
 *    iterating the Riccati recursion 20000 times), to 1e-9 relative at every sample;
 *  - over 10 trials of 600 samples the mean NIS of the kf is within 3 standard deviations
 *    (sqrt(2 ny / n)) of ny = 1, as a consistent filter's must be. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "testcfg.h"

#include "config/config.h"
#include "estimators/estimator.h"
#include "experiment/experiment.h"
#include "math/linalg.h"
#include "plants/plant.h"
#include "fixture_trial.h"
#include "experiment/worker.h"

static const char msd_yaml[] =
    "plant:\n"
    "  type: lti\n"
    "  A: [[1.0, 0.01], [-0.05, 0.995]]\n"
    "  Bu: [[0.0], [0.04]]\n"
    "  Br: [[0.0], [0.04]]\n"
    "  Cy: [[1.0, 0.0]]\n"
    "  Cz: [[1.0, 0.0]]\n"
    "  process_noise_cov: [1.0e-8, 1.0e-6]\n"
    "  measurement_noise_cov: [[1.0e-4]]\n"
    "sampling: {Ts: 0.01, N: 600}\n"
    "reference: {amplitude: 1.0, fir_length: 50, fir_passes: 4}\n"
    "estimator: {type: kf, P0: [1.0e-4, 1.0e-4]}\n"
    "ilc: {iterations: 1}\n";

typedef struct {
    eilc_config cfg;
    eilc_prepared *p; /* its reference */
    trial_fixture ft; /* the plant and estimator as the experiment prepares them */
    eilc_trial_record rec, rep;
    double *u, *nis, *y;
} fixture;

static void setup(fixture *f, const char *yaml, const char *const *sets, int nsets)
{
    memset(f, 0, sizeof *f);
    eilc_error err = EILC_ERROR_INIT;
    const char *path = tu_write_temp("offline.yaml", yaml);
    assert_int_equal(eilc_config_load(&f->cfg, path, sets, nsets, &err), EILC_OK);
    assert_int_equal(eilc_experiment_prepare(&f->cfg, &f->p, &err), EILC_OK);
    assert_int_equal(ft_init(&f->ft, &f->cfg, EILC_RECORD_MEASUREMENTS, &err), EILC_OK);
    const eilc_plant_dims *d = &f->ft.dims;
    assert_int_equal(eilc_trial_record_alloc(&f->rec, d, f->cfg.N, EILC_RECORD_MEASUREMENTS), EILC_OK);
    assert_int_equal(eilc_trial_record_alloc(&f->rep, d, f->cfg.N, EILC_RECORD_MEASUREMENTS), EILC_OK);
    const size_t N = (size_t)f->cfg.N;
    f->u = calloc(N * (size_t)d->nu, sizeof(double));
    f->nis = calloc(N, sizeof(double));
    f->y = calloc(N * (size_t)d->nmeas, sizeof(double));
    assert_non_null(f->u);
    assert_non_null(f->nis);
    assert_non_null(f->y);
    uint64_t s = 12345;
    for (size_t i = 0; i < N * (size_t)d->nu; i++)
        f->u[i] = 0.05 * tu_uniform(&s);
    eilc_error_free(&err);
}

static void teardown(fixture *f)
{
    ft_free(&f->ft);
    eilc_trial_record_free(&f->rec);
    eilc_trial_record_free(&f->rep);
    free(f->u);
    free(f->nis);
    free(f->y);
    eilc_experiment_prepared_free(f->p);
    eilc_config_free(&f->cfg);
}

/* trial k of run m, then the replay of its measurements */
static void trial_and_replay(fixture *f, long m, long k)
{
    eilc_error err = EILC_ERROR_INIT;
    const eilc_trial_estimator e = ft_estimator(&f->ft);
    eilc_rng g, ge;
    worker_streams(&f->cfg, m, k, &g, &ge);
    assert_int_equal(eilc_trial_run(&f->ft.trial, &e, f->p->r, f->u, &g, &ge, &f->rec, &err),
                     EILC_OK);
    memcpy(f->y, f->rec.y, sizeof(double) * (size_t)f->cfg.N * (size_t)f->ft.dims.nmeas);
    worker_streams(&f->cfg, m, k, &g, &ge);
    assert_int_equal(eilc_trial_replay(&f->ft.trial, &e, f->p->r, f->u, f->y, &ge, &f->rep,
                                       f->nis, &err),
                     EILC_OK);
    eilc_error_free(&err);
}

static void check_replay_equals_trial(const char *yaml, const char *const *sets, int nsets)
{
    fixture f;
    setup(&f, yaml, sets, nsets);
    trial_and_replay(&f, 1, 2);
    const eilc_plant_dims *d = &f.ft.dims;
    const size_t N = (size_t)f.cfg.N;
    assert_memory_equal(f.rep.zhat, f.rec.zhat, sizeof(double) * N * (size_t)d->nz);
    assert_memory_equal(f.rep.y, f.rec.y, sizeof(double) * N * (size_t)d->nmeas);
    if (d->nxh > 0 && f.rec.xhat)
        assert_memory_equal(f.rep.xhat, f.rec.xhat, sizeof(double) * N * (size_t)d->nxh);
    if (f.rec.Sigma)
        assert_memory_equal(f.rep.Sigma, f.rec.Sigma,
                            sizeof(double) * N * (size_t)d->nz * (size_t)d->nz);
    for (size_t i = 0; i < N * (size_t)d->nz; i++)
        assert_true(isnan(f.rep.z[i])); /* the truth is unknown */
    teardown(&f);
}

static void test_replay_joint(void **state)
{
    (void)state;
    check_replay_equals_trial("plant: {type: flexible_joint}\nsampling: {N: 500}\n", NULL, 0);
}

static void test_replay_lti(void **state)
{
    (void)state;
    check_replay_equals_trial(msd_yaml, NULL, 0);
    const char *stat[] = {"estimator.type=stationary_kf"};
    check_replay_equals_trial(msd_yaml, stat, 1);
    const char *none[] = {"estimator={type: none}", "ilc.weighting=identity"};
    check_replay_equals_trial(msd_yaml, none, 2);
}

/* 2 x 2 helpers, column-major */
static void mul2(const double *A, const double *B, double *C)
{
    double c[4];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            c[i + 2 * j] = A[i] * B[2 * j] + A[i + 2] * B[2 * j + 1];
    memcpy(C, c, sizeof c);
}

static void mul2t(const double *A, const double *B, double *C) /* A B' */
{
    double c[4];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            c[i + 2 * j] = A[i] * B[j] + A[i + 2] * B[j + 2];
    memcpy(C, c, sizeof c);
}

/* P_next = A P A' + G Q G' (prior), the textbook recursion */
static void predict_cov(const eilc_config *c, double *P)
{
    const double *A = tu_lti(c)->model.A, *G = tu_lti(c)->model.G, *Q = c->filter.Q;
    double AP[4], GQ[4];
    mul2(A, P, AP);
    mul2t(AP, A, P);
    mul2(G, Q, GQ);
    double GQG[4];
    mul2t(GQ, G, GQG);
    for (int i = 0; i < 4; i++)
        P[i] += GQG[i];
}

/* The NIS of a textbook Kalman filter on the msd (ny = 1, Cy = [1 0]) along the logged y; P
 * fixed at Pfix when given (the stationary filter). */
static void independent_nis(const fixture *f, const double *Pfix, double *nis)
{
    const eilc_config *c = &f->cfg;
    const eilc_lti_matrices *m = &tu_lti(c)->model;
    double x[2] = {c->filter.x0[0], c->filter.x0[1]}, P[4];
    memcpy(P, Pfix ? Pfix : c->filter.P0, sizeof P);
    const double R = c->filter.R[0];
    for (long t = 0; t < c->N; t++) {
        const double u = f->u[t], r = f->p->r[t];
        double nu = f->y[t] - (m->Cy[0] * x[0] + m->Cy[1] * x[1]);
        /* S = C P C' + R, K = P C' / S */
        double PC[2] = {P[0] * m->Cy[0] + P[2] * m->Cy[1], P[1] * m->Cy[0] + P[3] * m->Cy[1]};
        double S = m->Cy[0] * PC[0] + m->Cy[1] * PC[1] + R;
        nis[t] = nu * nu / S;
        double K[2] = {PC[0] / S, PC[1] / S};
        x[0] += K[0] * nu;
        x[1] += K[1] * nu;
        if (!Pfix) { /* P = P - K S K' (equal to the Joseph form in exact arithmetic) */
            P[0] -= K[0] * S * K[0];
            P[1] -= K[1] * S * K[0];
            P[2] -= K[0] * S * K[1];
            P[3] -= K[1] * S * K[1];
        }
        double xn[2] = {m->A[0] * x[0] + m->A[2] * x[1] + m->Bu[0] * u + m->Br[0] * r,
                        m->A[1] * x[0] + m->A[3] * x[1] + m->Bu[1] * u + m->Br[1] * r};
        x[0] = xn[0];
        x[1] = xn[1];
        if (!Pfix)
            predict_cov(c, P);
    }
}

static void test_nis_kf(void **state)
{
    (void)state;
    fixture f;
    setup(&f, msd_yaml, NULL, 0);
    double *want = calloc((size_t)f.cfg.N, sizeof(double));
    double sum = 0.0;
    long n = 0;
    for (long k = 0; k < 10; k++) {
        trial_and_replay(&f, 0, k);
        independent_nis(&f, NULL, want);
        for (long t = 0; t < f.cfg.N; t++) {
            assert_true(tu_close(f.nis[t], want[t], 1e-9));
            sum += f.nis[t];
            n++;
        }
    }
    /* a consistent filter: mean NIS = ny = 1 within 3 sd of the mean of n chi^2(1) */
    const double mean = sum / (double)n;
    assert_true(fabs(mean - 1.0) < 3.0 * sqrt(2.0 / (double)n));
    free(want);
    teardown(&f);
}

static void test_nis_stationary(void **state)
{
    (void)state;
    const char *stat[] = {"estimator.type=stationary_kf"};
    fixture f;
    setup(&f, msd_yaml, stat, 1);
    /* the stationary prior covariance: the Riccati recursion to its limit */
    const eilc_config *c = &f.cfg;
    const double *C = tu_lti(c)->model.Cy;
    double P[4] = {1e-4, 0, 0, 1e-4};
    for (int i = 0; i < 20000; i++) {
        double PC[2] = {P[0] * C[0] + P[2] * C[1], P[1] * C[0] + P[3] * C[1]};
        double S = C[0] * PC[0] + C[1] * PC[1] + c->filter.R[0];
        P[0] -= PC[0] * PC[0] / S;
        P[1] -= PC[1] * PC[0] / S;
        P[2] -= PC[0] * PC[1] / S;
        P[3] -= PC[1] * PC[1] / S;
        predict_cov(c, P);
    }
    double *want = calloc((size_t)c->N, sizeof(double));
    trial_and_replay(&f, 0, 0);
    /* the replayed estimates use the DARE's gain; the independent filter the recursion's
     * limit: equal to about the DARE's residual (1e-12) */
    independent_nis(&f, P, want);
    for (long t = 0; t < c->N; t++)
        assert_true(tu_close(f.nis[t], want[t], 1e-9));
    free(want);
    teardown(&f);
}

static void test_nis_none(void **state)
{
    (void)state;
    const char *none[] = {"estimator={type: none}", "ilc.weighting=identity"};
    fixture f;
    setup(&f, msd_yaml, none, 2);
    trial_and_replay(&f, 0, 0);
    for (long t = 0; t < f.cfg.N; t++)
        assert_true(isnan(f.nis[t])); /* no innovation */
    teardown(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replay_joint),   cmocka_unit_test(test_replay_lti),
        cmocka_unit_test(test_nis_kf),         cmocka_unit_test(test_nis_stationary),
        cmocka_unit_test(test_nis_none),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
