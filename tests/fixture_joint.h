/* Test fixture: the default flexible joint (SPEC.md §1) with its EKF, P controller and
 * reference, ready to run trials. Header-only, for the tests. */
#ifndef EILC_FIXTURE_JOINT_H
#define EILC_FIXTURE_JOINT_H

#include <math.h>
#include <string.h>

#include "eilc/ekf.h"
#include "eilc/linalg.h"
#include "eilc/joint.h"
#include "eilc/reference.h"
#include "eilc/rng.h"
#include "eilc/trial.h"

typedef struct {
    eilc_joint plant, model;
    eilc_trial_setup setup;
    eilc_ekf ekf;
    eilc_trial tr;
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
    eilc_joint_init(&f->plant, &fixture_params, 1e-3);
    eilc_joint_init(&f->model, &fixture_params, 1e-3);
    f->setup.plant = &f->plant;
    f->setup.model = &f->model;
    f->setup.kp = 1.0;
    f->setup.w_sd = noise ? 1e-3 : 0.0;
    f->setup.v_sd[0] = f->setup.v_sd[1] = noise ? 1e-2 : 0.0;
    f->setup.xhat0[0] = xhat_err;
    f->setup.xhat0[2] = -2 * xhat_err;
    for (int i = 0; i < 4; i++)
        EILC_AT(f->setup.P0, 4, i, i) = 1e-4;
    eilc_model mod = eilc_joint_model(&f->model);
    eilc_ekf_alloc(&f->ekf, &mod);
    f->ekf.Q[0] = 1e-6;
    f->ekf.R[0] = f->ekf.R[3] = 1e-4;
    eilc_trial_alloc(&f->tr, N);
    f->r = eilc_alloc((size_t)N);
    f->u = eilc_alloc((size_t)N);
    f->work = eilc_alloc((size_t)N);
    eilc_reference_fir_step(0.25, 100, 4, N, f->r, f->work);
}

static inline eilc_status fixture_trial(fixture_joint *f, const double *u, uint64_t k)
{
    eilc_rng g;
    eilc_rng_stream(&g, 1, 0, k);
    return eilc_trial_run(&f->setup, &f->ekf, f->r, u ? u : f->u, &g, &f->tr, NULL);
}

static inline void fixture_free(fixture_joint *f)
{
    eilc_ekf_free(&f->ekf);
    eilc_trial_free(&f->tr);
    eilc_free(f->r);
    eilc_free(f->u);
    eilc_free(f->work);
}

#endif
