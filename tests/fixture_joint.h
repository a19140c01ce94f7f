/* Test fixture: the default flexible joint (docs/definition.md §1) as the plant interface runs it —
 * its EKF, P controller and reference — ready to run trials. Header-only, for the tests. */
#ifndef EILC_FIXTURE_JOINT_H
#define EILC_FIXTURE_JOINT_H

#include <math.h>
#include <string.h>

#include "config/config.h"
#include "fixture_trial.h"
#include "testcfg.h"
#include "plants/joint/joint.h"
#include "math/linalg.h"
#include "plants/plant.h"
#include "experiment/reference.h"
#include "base/rng.h"

typedef struct {
    eilc_config cfg;
    trial_fixture ft;       /* the plant and its EKF prepared from cfg, a trial over them */
    eilc_joint model;       /* what the EKF and the linearisation assume */
    eilc_trial_record tr;   /* the last trial, with the EKF's gains (ft's record) */
    long N;
    double *r, *u, *work;
} fixture_joint;

static const eilc_joint_params fixture_params = {.Jm = 5.0e-3,
                                                 .Ja = 0.042,
                                                 .k1 = 16.7,
                                                 .k3 = 1.5e4,
                                                 .d = 0.1,
                                                 .fv = 6.0e-3,
                                                 .fc = 0.01,
                                                 .mu_k = 0.5,
                                                 .alpha = 100,
                                                 .beta = 10,
                                                 .arm_length = 1.53,
                                                 .gear_ratio = 220};

/* noise: 0 = noise-free plant; otherwise the default variances. xhat_err: initial estimate
 * error on qa and qa' (0 = exact initial estimate). */
static inline void fixture_init(fixture_joint *f, long N, int noise, double xhat_err)
{
    memset(f, 0, sizeof *f);
    f->N = N;
    assert_int_equal(eilc_config_defaults(&f->cfg), EILC_OK);
    f->cfg.N = N;
    tu_joint(&f->cfg)->plant = tu_joint(&f->cfg)->model = fixture_params;
    tu_joint(&f->cfg)->process_noise_var = noise ? 1e-6 : 0.0;
    tu_joint(&f->cfg)->measurement_noise_var[0] = tu_joint(&f->cfg)->measurement_noise_var[1] = noise ? 1e-4 : 0.0;
    f->cfg.filter.x0[0] = xhat_err;
    f->cfg.filter.x0[2] = -2 * xhat_err;
    assert_int_equal(ft_init(&f->ft, &f->cfg, EILC_RECORD_GAIN, NULL), EILC_OK);
    f->tr = f->ft.rec;
    eilc_joint_init(&f->model, &fixture_params, 1e-3);
    f->r = eilc_alloc((size_t)N);
    f->u = eilc_alloc((size_t)N);
    f->work = eilc_alloc((size_t)N);
    eilc_reference_fir_step(0.25, 100, 4, N, f->r, f->work);
}

static inline eilc_status fixture_trial(fixture_joint *f, const double *u, uint64_t k)
{
    eilc_status st = ft_run(&f->ft, f->r, u ? u : f->u, 0, k, NULL);
    f->tr = f->ft.rec;
    return st;
}

static inline void fixture_free(fixture_joint *f)
{
    ft_free(&f->ft);
    eilc_config_free(&f->cfg);
    eilc_free(f->r);
    eilc_free(f->u);
    eilc_free(f->work);
}

#endif
