/* The prepare step (experiment.h): what a whole experiment shares, computed once before any run
 * and read by every worker — the plant's setup (noise factors, its estimator prepared: e.g. the
 * stationary filter's DARE), the reference and each case's weights. */
#include "experiment/experiment.h"
#include "experiment/reference.h"

#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"
#include "experiment/worker.h"

/* The reference, N x nz (r(t)_i at t nz + i): from the file, or the FIR-filtered step of
 * docs/definition.md §1 per component (amplitude per component when a list is given). */
eilc_status eilc_experiment_reference(const eilc_config *cfg, int nz, double *r)
{
    const long N = cfg->N;
    const size_t sN = (size_t)N, snz = (size_t)nz;
    if (cfg->reference_data) {
        memcpy(r, cfg->reference_data, sizeof(double) * sN * snz);
        return EILC_OK;
    }
    double *one = eilc_alloc(2 * sN), *work = one ? one + sN : NULL;
    if (!one)
        return EILC_ERR_NOMEM;
    if (nz == 1) {
        eilc_reference_fir_step(cfg->namplitudes > 0 ? cfg->amplitudes[0] : cfg->amplitude,
                                cfg->fir_length, cfg->fir_passes, N, r, one);
    } else {
        for (int i = 0; i < nz; i++) {
            double a = cfg->namplitudes > i ? cfg->amplitudes[i] : cfg->amplitude;
            eilc_reference_fir_step(a, cfg->fir_length, cfg->fir_passes, N, one, work);
            for (long t = 0; t < N; t++)
                r[(size_t)t * snz + (size_t)i] = one[t];
        }
    }
    eilc_free(one);
    return EILC_OK;
}

/* The case's input weight as an nu x nu matrix (Wu I for a scalar Wu), and its error weight for
 * `weighting: identity` (none: the identity, We = 1). */
static void case_weights(const eilc_case *cs, int nu, int nz, worker_case *wc)
{
    memset(wc, 0, sizeof *wc);
    if (cs->Wu_dim > 0)
        memcpy(wc->Wu, cs->Wu_mat, sizeof(double) * (size_t)nu * (size_t)nu);
    else
        for (int i = 0; i < nu; i++)
            EILC_AT(wc->Wu, nu, i, i) = cs->Wu;
    if (cs->We_dim > 0) {
        memcpy(wc->We, cs->We_mat, sizeof(double) * (size_t)nz * (size_t)nz);
        wc->has_We = true;
    } else if (cs->We != 1.0) {
        for (int i = 0; i < nz; i++)
            EILC_AT(wc->We, nz, i, i) = cs->We;
        wc->has_We = true;
    }
}

/* rho_k = |e_k| / |e_0| needs a first trial with an error: a reference the plant already
 * follows without noise (a zero reference from rest, a file of zeros) leaves it 0/0 — a
 * property of the configuration. Checked on the noise-free first trial (a trial that fails here
 * is left to the run, which reports it with its case, run and iteration). */
static eilc_status check_first_error(const eilc_prepared *p, eilc_error *err)
{
    worker w;
    eilc_status st = worker_init(&w, p, false, false);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "out of memory for a trial of N = %ld", p->cfg->N);
    p->plant.ops->silence(w.plant);
    eilc_rng g, ge;
    worker_streams(p->cfg, 0, 0, &g, &ge);
    double sum_true = 1.0, sum_est;
    eilc_error ignored = EILC_ERROR_INIT;
    bool zero = worker_trial(&w, &g, &ge, &sum_true, &sum_est, &ignored) == EILC_OK &&
                sum_true == 0.0;
    eilc_error_free(&ignored);
    worker_free(&w);
    if (!zero)
        return EILC_OK;
    const char *at = eilc_config_origin(p->cfg, "reference.file");
    if (!at)
        at = eilc_config_origin(p->cfg, "reference.amplitude");
    return eilc_error_set(err, EILC_ERR_CONFIG,
                          "%s: the error r - z of the first trial without noise is zero at every "
                          "t >= 1 (the plant rests on this reference), so rho_k = |e_k| / |e_0| "
                          "is undefined: give a reference the plant does not follow already",
                          at ? at : "reference");
}

/* The plants of the cases with their own estimator (cases[].estimator): one per such case, from
 * a copy of cfg with that estimator, so that its setup (the estimator prepared) is the case's and
 * the plant's noise the same as every other case's. */
static eilc_status prepare_case_plants(eilc_prepared *p, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    bool any = false;
    for (int c = 0; c < cfg->ncases; c++)
        any = any || cfg->cases[c].has_estimator;
    if (!any)
        return EILC_OK;
    p->case_cfg = calloc((size_t)cfg->ncases, sizeof *p->case_cfg);
    p->case_plant = calloc((size_t)cfg->ncases, sizeof *p->case_plant);
    if (!p->case_cfg || !p->case_plant)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the cases' estimators");
    for (int c = 0; c < cfg->ncases; c++) {
        if (!cfg->cases[c].has_estimator)
            continue;
        worker_case_config(cfg, c, &p->case_cfg[c]);
        eilc_status st = eilc_plant_prepare(cfg->plant_type, &p->case_cfg[c], &p->case_plant[c], err);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s' (estimator %s): ", cfg->cases[c].name,
                                     eilc_estimator_name(cfg->cases[c].estimator_type));
    }
    return EILC_OK;
}

eilc_status eilc_experiment_prepare(const eilc_config *cfg, eilc_prepared **out, eilc_error *err)
{
    *out = NULL;
    eilc_prepared *p = calloc(1, sizeof *p);
    if (!p)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    p->cfg = cfg;
    for (int c = 0; c < cfg->ncases; c++) {
        p->lifted = p->lifted || cfg->cases[c].solver == EILC_SOLVER_LIFTED;
        p->riccati = p->riccati || cfg->cases[c].solver == EILC_SOLVER_RICCATI;
    }
    eilc_status st = eilc_plant_prepare(cfg->plant_type, cfg, &p->plant, err);
    if (st == EILC_OK)
        st = prepare_case_plants(p, err);
    if (st != EILC_OK) {
        eilc_experiment_prepared_free(p);
        return st;
    }
    const eilc_plant_dims *d = &p->plant.dims;
    p->r = eilc_alloc((size_t)cfg->N * (size_t)d->nz);
    p->cases = calloc((size_t)cfg->ncases, sizeof *p->cases);
    st = p->r && p->cases ? eilc_experiment_reference(cfg, d->nz, p->r) : EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        eilc_experiment_prepared_free(p);
        return eilc_error_set(err, st, "out of memory for the reference (N = %ld)", cfg->N);
    }
    for (int c = 0; c < cfg->ncases; c++)
        case_weights(&cfg->cases[c], d->nu, d->nz, &p->cases[c]);
    if ((st = check_first_error(p, err)) != EILC_OK) {
        eilc_experiment_prepared_free(p);
        return st;
    }
    *out = p;
    return EILC_OK;
}

void eilc_experiment_prepared_free(eilc_prepared *p)
{
    if (!p)
        return;
    eilc_plant_release(&p->plant);
    for (int c = 0; p->case_plant && c < p->cfg->ncases; c++)
        if (p->case_plant[c].ops)
            eilc_plant_release(&p->case_plant[c]);
    free(p->case_plant);
    free(p->case_cfg);
    eilc_free(p->r);
    free(p->cases);
    free(p);
}

size_t eilc_experiment_shared_bytes(const eilc_config *cfg)
{
    eilc_plant_dims d;
    eilc_plant_ops_of(cfg->plant_type)->dims(cfg, &d);
    /* the plant's setup is a few matrices of the model's size: counted as one workspace */
    size_t own = 0; /* the cases' own plants' setups, counted as a workspace each */
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].has_estimator) {
            eilc_config cc;
            worker_case_config(cfg, c, &cc);
            own += sizeof(eilc_config) + sizeof(eilc_plant) +
                   eilc_plant_ops_of(cfg->plant_type)->workspace_bytes(&cc);
        }
    return sizeof(eilc_prepared) + sizeof(double) * (size_t)cfg->N * (size_t)d.nz +
           sizeof(worker_case) * (size_t)cfg->ncases +
           eilc_plant_ops_of(cfg->plant_type)->workspace_bytes(cfg) + own;
}

const eilc_config *eilc_prepared_config(const eilc_prepared *p)
{
    return p->cfg;
}
