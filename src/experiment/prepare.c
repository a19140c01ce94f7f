/* The prepare step (experiment.h): what a whole experiment shares, computed once before any run
 * and read by every worker — the plant's setup (noise factors, the model it gives its
 * estimators), every estimator prepared on that model (the estimator section's and each case's
 * own: e.g. the stationary filter's DARE), the reference and each case's weights. */
#include "config/config_plant.h"
#include "experiment/experiment.h"
#include "experiment/reference.h"

#include <math.h>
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
    if (cfg->reference_file.data) {
        memcpy(r, cfg->reference_file.data, sizeof(double) * sN * snz);
        return EILC_OK;
    }
    double *one = eilc_alloc(2 * sN), *work = one ? one + sN : NULL;
    if (!one)
        return EILC_ERR_NOMEM;
    if (nz == 1) {
        eilc_reference_fir_step(cfg->amplitude.n > 0 ? cfg->amplitude.list[0]
                                                     : cfg->amplitude.value,
                                cfg->fir_length, cfg->fir_passes, N, r, one);
    } else {
        for (int i = 0; i < nz; i++) {
            double a = cfg->amplitude.n > i ? cfg->amplitude.list[i] : cfg->amplitude.value;
            eilc_reference_fir_step(a, cfg->fir_length, cfg->fir_passes, N, one, work);
            for (long t = 0; t < N; t++)
                r[(size_t)t * snz + (size_t)i] = one[t];
        }
    }
    eilc_free(one);
    return EILC_OK;
}

/* A bound as a vector of n components (a number for every one; +-INFINITY, `open`, when
 * absent), and the pointer the update reads it through (NULL when absent). */
static const double *bound_vector(const eilc_bound *b, int n, double open, double *v)
{
    for (int i = 0; i < n; i++)
        v[i] = !b->given ? open : b->n ? b->v[i] : b->v[0];
    return b->given ? v : NULL;
}

/* Case cs as the update takes it: its input weight as an nu x nu matrix (Wu I for a number),
 * its error weight for `weighting: identity` (none: the identity, We = 1), its bounds as
 * vectors, and its learning law with their settings; the law's and the bounds' rules checked
 * (the configuration's own rules have been, at load). */
static eilc_status case_setup(const eilc_config *cfg, const eilc_case *cs, int nu, int nz,
                              worker_case *wc, eilc_error *err)
{
    memset(wc, 0, sizeof *wc);
    const size_t su = (size_t)nu, sz = (size_t)nz;
    const size_t sizes[7] = {su * su, sz * sz, su, su, su, sz, sz};
    double **const parts[7] = {&wc->Wu, &wc->We, &wc->u_min, &wc->u_max,
                               &wc->du_max, &wc->z_min, &wc->z_max};
    if (!(wc->block = eilc_alloc_parts(7, sizes, parts)))
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the cases' weights");
    memset(wc->Wu, 0, sizeof(double) * su * su);
    memset(wc->We, 0, sizeof(double) * sz * sz);
    if (cs->Wu.dim > 0)
        memcpy(wc->Wu, cs->Wu.mat, sizeof(double) * su * su);
    else
        for (int i = 0; i < nu; i++)
            EILC_AT(wc->Wu, nu, i, i) = cs->Wu.value;
    if (cs->We.dim > 0) {
        memcpy(wc->We, cs->We.mat, sizeof(double) * sz * sz);
        wc->has_We = true;
    } else if (cs->We.value != 1.0) {
        for (int i = 0; i < nz; i++)
            EILC_AT(wc->We, nz, i, i) = cs->We.value;
        wc->has_We = true;
    }
    eilc_law_settings *l = &wc->law;
    l->type = (eilc_law_type)cs->law;
    l->solver = cs->solver;
    l->norm_optimal.Wu = wc->Wu;
    l->norm_optimal.lambda = cs->lambda;
    if (cs->law == EILC_LAW_NORM_OPTIMAL && cs->has_constraints) {
        eilc_qp_bounds *b = &l->norm_optimal.bounds;
        b->u_min = bound_vector(&cs->u_min, nu, -INFINITY, wc->u_min);
        b->u_max = bound_vector(&cs->u_max, nu, INFINITY, wc->u_max);
        b->du_max = bound_vector(&cs->du_max, nu, INFINITY, wc->du_max);
        b->z_min = bound_vector(&cs->z_min, nz, -INFINITY, wc->z_min);
        b->z_max = bound_vector(&cs->z_max, nz, INFINITY, wc->z_max);
        b->Ts = cfg->Ts;
        l->norm_optimal.clip = cs->bounds_method == EILC_BOUNDS_CLIP;
    }
    l->pd.kp = cs->kp;
    l->pd.kd = cs->kd;
    l->pd.lead = cs->lead;
    l->gradient.beta = cs->beta;
    l->q_filter = cs->q_filter;
    eilc_status st = eilc_law_check(l, nu, nz, err);
    if (st == EILC_OK)
        st = eilc_qp_bounds_check(&l->norm_optimal.bounds, nu, nz, err);
    return st == EILC_OK ? st : eilc_error_prefix(err, "case '%s': ", cs->name);
}

/* rho_k = |e_k| / |e_0| needs a first trial with an error: a reference the plant already
 * follows without noise (a zero reference from rest, a file of zeros) leaves it 0/0 — a
 * property of the configuration. Checked on the noise-free first trial (a trial that fails here
 * is left to the run, which reports it with its case, run and iteration). */
static eilc_status check_first_error(const eilc_prepared *p, eilc_error *err)
{
    worker w;
    eilc_status st = worker_init(&w, p, 0u);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "out of memory for a trial of N = %ld", p->cfg->N);
    worker_silence(&w);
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

/* Estimator e of p with spec: prepared on the plant's model with the filter's assumptions (a
 * property of the configuration found here, e.g. a model without a stationary Kalman filter, is
 * located at estimator.type), and the plant's dimensions with it. */
static eilc_status prepare_estimator(eilc_prepared *p, int e, const eilc_estimator_spec *spec,
                                     eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const eilc_filter_spec *f = &cfg->filter;
    const eilc_est_settings s = {.model = p->plant.ops->model(p->plant.setup),
                                 .Q = f->Q,
                                 .R = f->R,
                                 .P0 = f->P0,
                                 .x0 = f->x0,
                                 .nx_true = p->plant.sizes.nx,
                                 .smoother = spec->smoother,
                                 .N = cfg->N,
                                 .own = spec->own.bytes};
    eilc_plant_dims_of(&p->plant.sizes, spec, &p->est_dims[e]);
    eilc_status st = eilc_est_prepare(&p->est[e], (eilc_estimator_type)spec->type, &s, err);
    if (st == EILC_ERR_CONFIG) {
        const char *at = eilc_config_origin(cfg, "estimator.type");
        eilc_error_prefix(err, "%s: ", at ? at : "estimator.type");
    }
    return st;
}

/* The estimators: the section's, then each case's own (cases[].estimator) on the same plant, so
 * that the plant's noise is the same for every case. */
static eilc_status prepare_estimators(eilc_prepared *p, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    int n = 1;
    for (int c = 0; c < cfg->ncases; c++)
        n += cfg->cases[c].has_estimator;
    p->est = calloc((size_t)n, sizeof *p->est);
    p->est_dims = calloc((size_t)n, sizeof *p->est_dims);
    p->case_est = calloc((size_t)cfg->ncases, sizeof *p->case_est);
    if (!p->est || !p->est_dims || !p->case_est)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the estimators");
    eilc_status st = prepare_estimator(p, 0, &cfg->estimator, err);
    p->nest = 1;
    for (int c = 0; st == EILC_OK && c < cfg->ncases; c++) {
        if (!cfg->cases[c].has_estimator)
            continue;
        p->case_est[c] = p->nest;
        st = prepare_estimator(p, p->nest++, &cfg->cases[c].estimator, err);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s' (estimator %s): ", cfg->cases[c].name,
                                     eilc_estimator_name(worker_case_estimator(cfg, c)));
    }
    return st;
}

eilc_status eilc_experiment_prepare(const eilc_config *cfg, eilc_prepared **out, eilc_error *err)
{
    *out = NULL;
    eilc_prepared *p = calloc(1, sizeof *p);
    if (!p)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    p->cfg = cfg;
    p->pc = eilc_config_plant(cfg);
    worker_law_dims(cfg, p->law_dims, p->law_used);
    eilc_status st = eilc_plant_prepare(
        cfg->plant_type, &p->pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type),
        &p->plant, err);
    if (st == EILC_OK)
        st = prepare_estimators(p, err);
    if (st != EILC_OK) {
        eilc_experiment_prepared_free(p);
        return st;
    }
    const eilc_plant_dims *d = &p->est_dims[0];
    p->r = eilc_alloc((size_t)cfg->N * (size_t)d->nz);
    p->cases = calloc((size_t)cfg->ncases, sizeof *p->cases);
    st = p->r && p->cases ? eilc_experiment_reference(cfg, d->nz, p->r) : EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        eilc_experiment_prepared_free(p);
        return eilc_error_set(err, st, "out of memory for the reference (N = %ld)", cfg->N);
    }
    for (int c = 0; st == EILC_OK && c < cfg->ncases; c++)
        st = case_setup(cfg, &cfg->cases[c], d->nu, d->nz, &p->cases[c], err);
    if (st != EILC_OK || (st = check_first_error(p, err)) != EILC_OK) {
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
    for (int e = 0; p->est && e < p->nest; e++)
        eilc_est_release(&p->est[e]);
    free(p->est);
    free(p->est_dims);
    free(p->case_est);
    eilc_plant_release(&p->plant);
    eilc_free(p->r);
    for (int c = 0; p->cases && c < p->cfg->ncases; c++)
        eilc_free(p->cases[c].block);
    free(p->cases);
    free(p);
}

size_t eilc_experiment_shared_bytes(const eilc_config *cfg)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    const eilc_plant_ops *ops = eilc_plant_ops_of(cfg->plant_type);
    const bool direct = eilc_plant_direct((eilc_estimator_type)cfg->estimator.type);
    eilc_plant_sizes s;
    ops->sizes(&pc, direct, &s);
    /* the plant's setup is a few matrices of the model's size: counted as one workspace; an
     * estimator's prepared data (the stationary filter's gain) as its dimensions */
    int nest = 1;
    for (int c = 0; c < cfg->ncases; c++)
        nest += cfg->cases[c].has_estimator;
    const size_t case_doubles = (size_t)s.nu * (size_t)s.nu + (size_t)s.nz * (size_t)s.nz +
                                3 * (size_t)s.nu + 2 * (size_t)s.nz;
    return sizeof(eilc_prepared) + sizeof(double) * (size_t)cfg->N * (size_t)s.nz +
           (sizeof(worker_case) + sizeof(double) * case_doubles) * (size_t)cfg->ncases +
           ops->workspace_bytes(&pc, direct) +
           (size_t)nest * (sizeof(eilc_est_prepared) + sizeof(eilc_plant_dims)) +
           sizeof(int) * (size_t)cfg->ncases;
}

const eilc_config *eilc_prepared_config(const eilc_prepared *p)
{
    return p->cfg;
}
