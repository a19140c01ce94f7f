/* Test fixture: a configuration's plant and the estimator section's estimator, prepared as the
 * experiment prepares them, and one trial loop (experiment/trial.h) over them — for the tests
 * that look at single trials, replays and lifted systems. Header-only. */
#ifndef EILC_FIXTURE_TRIAL_H
#define EILC_FIXTURE_TRIAL_H

#include <string.h>

#include "config/config_plant.h"
#include "experiment/trial.h"
#include "plants/plant.h"
#include "base/rng.h"

typedef struct {
    eilc_plant_config pc;
    eilc_plant plant;
    eilc_est_prepared est;
    void *est_ws;
    eilc_trial trial;
    eilc_plant_dims dims;  /* the plant's with the estimator */
    eilc_trial_record rec; /* the last trial */
} trial_fixture;

/* cfg's plant and estimator section; rec with the optional arrays parts (EILC_RECORD_*). cfg
 * outlives f. Returns the status of the first step that fails (err: its message). */
static inline eilc_status ft_init(trial_fixture *f, const eilc_config *cfg, unsigned parts,
                                  eilc_error *err)
{
    memset(f, 0, sizeof *f);
    f->pc = eilc_config_plant(cfg);
    const eilc_estimator_spec *spec = &cfg->estimator;
    eilc_status st = eilc_plant_prepare(
        cfg->plant_type, &f->pc, eilc_plant_direct((eilc_estimator_type)spec->type), &f->plant,
        err);
    if (st != EILC_OK)
        return st;
    const eilc_est_settings s = {.model = f->plant.ops->model(f->plant.setup),
                                 .Q = cfg->filter.Q,
                                 .R = cfg->filter.R,
                                 .P0 = cfg->filter.P0,
                                 .x0 = cfg->filter.x0,
                                 .nx_true = f->plant.sizes.nx,
                                 .smoother = spec->smoother,
                                 .N = cfg->N,
                                 .own = spec->own.bytes};
    eilc_plant_dims_of(&f->plant.sizes, spec, &f->dims);
    if ((st = eilc_est_prepare(&f->est, (eilc_estimator_type)spec->type, &s, err)) != EILC_OK)
        return st;
    if ((st = f->est.info->ops->create(&f->est.settings, f->est.shared, &f->est_ws)) != EILC_OK ||
        (st = eilc_trial_init(&f->trial, &f->plant)) != EILC_OK ||
        (st = eilc_trial_record_alloc(&f->rec, &f->dims, cfg->N, parts)) != EILC_OK)
        return eilc_error_set(err, st, "out of memory for a trial");
    return EILC_OK;
}

static inline eilc_trial_estimator ft_estimator(const trial_fixture *f)
{
    return (eilc_trial_estimator){.ops = f->est.info->ops,
                                  .st = f->est_ws,
                                  .flags = f->est.info->flags,
                                  .smoother = f->est.settings.smoother};
}

/* Trial k of run m (the noise streams of seed 1) with reference r and input u. */
static inline eilc_status ft_run(trial_fixture *f, const double *r, const double *u, uint64_t m,
                                 uint64_t k, eilc_error *err)
{
    eilc_rng g, ge;
    eilc_rng_stream(&g, 1, m, k);
    eilc_rng_stream_tagged(&ge, 1, m, k, EILC_STREAM_ESTIMATOR);
    const eilc_trial_estimator e = ft_estimator(f);
    return eilc_trial_run(&f->trial, &e, r, u, &g, &ge, &f->rec, err);
}

/* The lifted system along the last trial. */
static inline void ft_lifted(trial_fixture *f, eilc_ltv *sys)
{
    f->plant.ops->lifted(f->trial.ws, &f->rec, f->est.info->flags, sys);
}

static inline void ft_free(trial_fixture *f)
{
    eilc_trial_record_free(&f->rec);
    eilc_trial_free(&f->trial);
    if (f->est.info && f->est_ws)
        f->est.info->ops->destroy(f->est_ws);
    eilc_est_release(&f->est);
    eilc_plant_release(&f->plant);
    memset(f, 0, sizeof *f);
}

#endif
