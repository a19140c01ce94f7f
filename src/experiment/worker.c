/* One worker's workspace and the steps of one ILC iteration (worker.h). */
#include "experiment/worker.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

enum { NPARTS = 6 };

/* The worker's block: u, u_next (N nu), e_est (N nz), U (N nz^2); for analyze's dense
 * matrices (gram) also we (N nz: U e_est) and work (T's impulses, the simulation of the lifted
 * system). The update's own arrays (its check included) are its law's workspace. */
static void part_sizes(const eilc_config *cfg, const eilc_plant_dims *d, bool gram,
                       size_t sizes[NPARTS])
{
    const size_t N = (size_t)cfg->N, su = (size_t)d->nu, sz = (size_t)d->nz;
    eilc_ltv sys = {.N = cfg->N, .n = d->n, .nu = d->nu, .nz = d->nz};
    sizes[0] = N * su;
    sizes[1] = N * su;
    sizes[2] = N * sz;
    sizes[3] = gram ? N * sz : 0;
    sizes[4] = N * sz * sz;
    sizes[5] = gram ? eilc_lifted_work_size(&sys) + 2 * (size_t)d->n : 0;
}

/* worker_gram's Mt is built in H's storage when it is square upper triangular. */
static bool lifted_in_place(const eilc_plant_dims *d)
{
    return eilc_lifted_shape_is_triangular(d->nu, d->nz, d->has_d);
}

/* The plant's sizes for cfg (with its estimators' directness, the section's: a case's own
 * estimator measures as the section's does). */
static void plant_sizes(const eilc_config *cfg, eilc_plant_config *pc, eilc_plant_sizes *s)
{
    *pc = eilc_config_plant(cfg);
    eilc_plant_ops_of(cfg->plant_type)
        ->sizes(pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type), s);
}

/* The bytes of one instance of spec's estimator and of a record of its trial. */
static size_t estimator_bytes(const eilc_config *cfg, const eilc_plant_sizes *s,
                              const eilc_estimator_spec *spec, eilc_plant_dims *d)
{
    const eilc_filter_spec *f = &cfg->filter;
    eilc_plant_dims_of(s, spec, d);
    return eilc_estimator_spec_bytes(spec, f->nx ? f->nx : s->nxm, f->nw, s->ny, s->nx,
                                     cfg->N) +
           eilc_trial_record_bytes(d, cfg->N, 0u);
}

void worker_law_dims(const eilc_config *cfg, eilc_law_dims *dims, bool *used)
{
    eilc_plant_config pc;
    eilc_plant_sizes s;
    plant_sizes(cfg, &pc, &s);
    memset(dims, 0, sizeof *dims * EILC_LAW_COUNT);
    memset(used, 0, sizeof *used * EILC_LAW_COUNT);
    for (int c = 0; c < cfg->ncases; c++) {
        const eilc_case *cs = &cfg->cases[c];
        eilc_plant_dims d;
        eilc_plant_dims_of(&s, eilc_config_estimator(cfg, c), &d);
        eilc_law_dims *l = &dims[cs->law];
        used[cs->law] = true;
        l->N = cfg->N;
        l->nu = d.nu;
        l->nz = d.nz;
        l->n = d.n > l->n ? d.n : l->n; /* a case's own estimator may linearise another loop */
        l->has_d = l->has_d || d.has_d;
        l->constant = l->constant || d.constant;
        l->lifted = l->lifted || cs->solver == EILC_SOLVER_LIFTED;
        l->riccati = l->riccati || cs->solver == EILC_SOLVER_RICCATI;
        l->constrained = l->constrained ||
                         (cs->law == EILC_LAW_NORM_OPTIMAL && cs->has_constraints);
    }
}

size_t worker_bytes(const eilc_config *cfg, bool gram, bool learn)
{
    eilc_plant_config pc;
    eilc_plant_sizes s;
    plant_sizes(cfg, &pc, &s);
    const bool direct = eilc_plant_direct((eilc_estimator_type)cfg->estimator.type);
    eilc_plant_dims d, dc;
    size_t bytes = sizeof(worker) + eilc_trial_bytes(&s) +
                   eilc_plant_ops_of(cfg->plant_type)->workspace_bytes(&pc, direct) +
                   estimator_bytes(cfg, &s, &cfg->estimator, &d);
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].has_estimator)
            bytes += estimator_bytes(cfg, &s, &cfg->cases[c].estimator, &dc) + 2 * sizeof(void *);
    size_t sizes[NPARTS];
    part_sizes(cfg, &d, gram, sizes);
    for (int i = 0; i < NPARTS; i++)
        bytes += sizeof(double) * sizes[i];
    if (gram)
        bytes += eilc_ilc_ws_bytes(cfg->N * d.nu, cfg->N * d.nz, lifted_in_place(&d));
    if (learn) {
        eilc_law_dims dims[EILC_LAW_COUNT];
        bool used[EILC_LAW_COUNT];
        worker_law_dims(cfg, dims, used);
        for (int l = 0; l < EILC_LAW_COUNT; l++)
            if (used[l])
                bytes += eilc_law_ops_of((eilc_law_type)l)->workspace_bytes(&dims[l]);
    }
    return bytes;
}

size_t worker_tape_doubles(const eilc_config *cfg)
{
    eilc_plant_config pc;
    eilc_plant_sizes s;
    plant_sizes(cfg, &pc, &s);
    const size_t per_trial = eilc_trial_tape_size(&s, cfg->N), trials = (size_t)cfg->iterations + 1;
    const size_t cap = WORKER_TAPE_MAX_BYTES / sizeof(double);
    return cfg->ncases > 1 && per_trial > 0 && per_trial <= cap / trials ? per_trial * trials : 0;
}

void worker_free(worker *w)
{
    for (int e = 0; w->p && w->est_ws && e < w->p->nest; e++)
        if (w->est_ws[e])
            w->p->est[e].info->ops->destroy(w->est_ws[e]);
    for (int e = 0; w->p && w->recs && e < w->p->nest; e++)
        eilc_trial_record_free(&w->recs[e]);
    free(w->est_ws);
    free(w->recs);
    eilc_trial_free(&w->trial);
    eilc_free(w->block);
    eilc_ilc_ws_free(&w->ilc);
    for (int l = 0; l < EILC_LAW_COUNT; l++)
        if (w->law_ws[l])
            eilc_law_ops_of((eilc_law_type)l)->destroy(w->law_ws[l]);
    memset(w, 0, sizeof *w);
}

eilc_status worker_init(worker *w, const struct eilc_prepared *p, unsigned what)
{
    const bool gram = what & WORKER_GRAM, learn = what & WORKER_LEARN;
    memset(w, 0, sizeof *w);
    const eilc_plant_dims *d = &p->est_dims[0];
    w->p = p;
    w->N = p->cfg->N;
    w->nu = d->nu;
    w->nz = d->nz;
    eilc_status st = eilc_trial_init(&w->trial, &p->plant);
    if (st == EILC_OK) {
        w->est_ws = calloc((size_t)p->nest, sizeof *w->est_ws);
        w->recs = calloc((size_t)p->nest, sizeof *w->recs);
        if (!w->est_ws || !w->recs)
            st = EILC_ERR_NOMEM;
    }
    for (int e = 0; st == EILC_OK && e < p->nest; e++) {
        const eilc_est_prepared *ep = &p->est[e];
        st = ep->info->ops->create(&ep->settings, ep->shared, &w->est_ws[e]);
        if (st == EILC_OK)
            st = eilc_trial_record_alloc(&w->recs[e], &p->est_dims[e], w->N,
                                         (what & WORKER_MEASUREMENTS) ? EILC_RECORD_MEASUREMENTS
                                                                      : 0u);
    }
    if (st == EILC_OK)
        worker_select(w, -1);
    size_t sizes[NPARTS];
    part_sizes(p->cfg, d, gram, sizes);
    double **const parts[NPARTS] = {&w->u, &w->u_next, &w->e_est, &w->we, &w->U, &w->work};
    if (st == EILC_OK && !(w->block = eilc_alloc_parts(NPARTS, sizes, parts)))
        st = EILC_ERR_NOMEM;
    if (st == EILC_OK && gram)
        st = eilc_ilc_ws_alloc(&w->ilc, w->N * w->nu, w->N * w->nz, lifted_in_place(d));
    /* a law's workspace serves every case of that law (a constant plant's T and W do not change
     * between iterations nor runs: the law keeps what depends only on them per case) */
    for (int l = 0; learn && st == EILC_OK && l < EILC_LAW_COUNT; l++)
        if (p->law_used[l])
            st = eilc_law_ops_of((eilc_law_type)l)->create(&p->law_dims[l], &w->law_ws[l]);
    if (st != EILC_OK)
        worker_free(w);
    return st;
}

void worker_select(worker *w, int c)
{
    w->sel = c >= 0 ? w->p->case_est[c] : 0;
    w->rec = w->recs[w->sel];
}

void worker_silence(worker *w)
{
    eilc_trial_silence(&w->trial);
}

/* The selected estimator as the trial runs it. */
static eilc_trial_estimator selected(const worker *w)
{
    const eilc_est_prepared *ep = &w->p->est[w->sel];
    return (eilc_trial_estimator){.ops = ep->info->ops,
                                  .st = w->est_ws[w->sel],
                                  .flags = ep->info->flags,
                                  .smoother = ep->settings.smoother};
}

void worker_streams(const eilc_config *cfg, long m, long k, eilc_rng *g, eilc_rng *ge)
{
    eilc_rng_stream(g, cfg->seed, (uint64_t)m, (uint64_t)k);
    eilc_rng_stream_tagged(ge, cfg->seed, (uint64_t)m, (uint64_t)k, EILC_STREAM_ESTIMATOR);
}

eilc_status worker_errors(worker *w, const double *r, bool truth, double *sum_true,
                          double *sum_est, eilc_error *err)
{
    /* true error r - z (15), estimated r - z_hat (14); sums over t = 1..N-1 */
    const size_t nz = (size_t)w->nz;
    double s = 0.0, se = 0.0;
    for (size_t i = 0; i < (size_t)w->N * nz; i++) {
        w->e_est[i] = r[i] - w->rec.zhat[i];
        if (i >= nz) {
            double e = truth ? r[i] - w->rec.z[i] : 0.0;
            s += e * e;
            se += w->e_est[i] * w->e_est[i];
            if (!isfinite(s) || !isfinite(se)) {
                const bool est = isfinite(s);
                return eilc_error_set(
                    err, EILC_STATUS_NONFINITE,
                    "t = %ld: the sum of the squared %s error overflows (%s = %g): the plant's "
                    "output is too large to measure in double precision (is x0, the reference or "
                    "the ILC input too large, or the plant unstable?)",
                    (long)(i / nz), est ? "estimated" : "true", est ? "r - z_hat" : "r - z",
                    est ? w->e_est[i] : e);
            }
        }
    }
    *sum_true = s;
    *sum_est = se;
    return EILC_OK;
}

eilc_status worker_trial(worker *w, eilc_rng *g, eilc_rng *ge, double *sum_true,
                         double *sum_est, eilc_error *err)
{
    const eilc_trial_estimator e = selected(w);
    eilc_status st = eilc_trial_run(&w->trial, &e, w->p->r, w->u, g, ge, &w->rec, err);
    if (st != EILC_OK)
        return st;
    return worker_errors(w, w->p->r, true, sum_true, sum_est, err);
}

eilc_status worker_replay(worker *w, const double *r, const double *y, eilc_rng *ge,
                          double *nis, eilc_error *err)
{
    const eilc_trial_estimator e = selected(w);
    return eilc_trial_replay(&w->trial, &e, r, w->u, y, ge, &w->rec, nis, err);
}

void worker_lifted(worker *w, eilc_ltv *sys)
{
    w->p->plant.ops->lifted(w->trial.ws, &w->rec, w->p->est[w->sel].info->flags, sys);
}

eilc_status worker_learn(worker *w, int c, eilc_error *err)
{
    eilc_status st = worker_weights(w, c, err);
    return st == EILC_OK ? worker_update(w, c, err) : st;
}

/* What to do about covariance weights that collapse (docs/definition.md §3.4) */
#define WEIGHTS_ADVICE                                                                             \
    "use weighting: identity, a floor under the covariance (ilc.weight_floor, e.g. 1e-6: "        \
    "Sigma_e(t) is raised to at least 1e-6 lambda_max(Sigma_e(0)) before the inversion), or, "    \
    "with a particle filter, more particles or process noise in the filter (estimator.Q > 0: "    \
    "roughening)"

eilc_status worker_weights(worker *w, int c, eilc_error *err)
{
    const eilc_case *cs = &w->p->cfg->cases[c];
    const worker_case *wc = &w->p->cases[c];
    long bad = 0;
    if (wc->law.type == EILC_LAW_PD) /* weighs no error (its weighting, We and covariance are
                                      * not read): U = I, for what reads U with any law */
        return eilc_ilc_weight_factors(EILC_WEIGHTING_IDENTITY, false, 0.0, w->N, w->nz, NULL,
                                       NULL, w->U, &bad);
    if (cs->weighting == EILC_WEIGHTING_COVARIANCE && !w->rec.Sigma)
        return eilc_error_set(err, EILC_ERR_BUG, "covariance weights without a covariance");
    eilc_status st = eilc_ilc_weight_factors(cs->weighting, cs->scale_weights, cs->weight_floor,
                                             w->N, w->nz, w->rec.Sigma, wc->has_We ? wc->We : NULL,
                                             w->U, &bad);
    if (st == EILC_STATUS_NOT_PD && cs->weighting == EILC_WEIGHTING_IDENTITY)
        return eilc_error_set(err, st, "the error weight We is not positive definite");
    if (st == EILC_STATUS_NOT_CONVERGED)
        return eilc_error_set(err, st,
                              "the eigenvalues of Sigma_e(0), for the scaling of the weights: %s",
                              eilc_strerror(st));
    if (st != EILC_OK) {
        /* a Sigma_e(t) not positive definite after a positive definite start: the filter's
         * covariance collapsed (a particle filter's particles, a filter without process noise) */
        eilc_weight_span span;
        if (st == EILC_STATUS_NOT_PD && (bad > 0 || cs->weight_floor > 0.0) &&
            eilc_ilc_weight_span(bad + 1, w->nz, w->rec.Sigma, cs->weight_floor, &span) ==
                EILC_OK)
            return eilc_error_set(err, st,
                                  "t = %ld: the estimator's covariance of z, %s, is not positive "
                                  "definite (its smallest eigenvalue %.3g; %.3g at t = 0), so "
                                  "the weights Sigma_e^-1 are undefined; " WEIGHTS_ADVICE,
                                  bad, w->p->est_dims[w->sel].covariance_name, span.min,
                                  span.at0);
        return eilc_error_set(err, st,
                              "t = %ld: the estimator's covariance of z, %s, is not positive "
                              "definite, so the weights Sigma_e^-1 are undefined; " WEIGHTS_ADVICE,
                              bad, w->p->est_dims[w->sel].covariance_name);
    }
    const size_t nU = (size_t)w->N * (size_t)w->nz * (size_t)w->nz;
    for (size_t i = 0; i < nU; i++)
        if (!isfinite(w->U[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the error weight is not finite (the estimator's "
                                  "covariance of z, %s, is too small next to its value at t = 0); "
                                  WEIGHTS_ADVICE,
                                  (long)(i / ((size_t)w->nz * (size_t)w->nz)),
                                  w->p->est_dims[w->sel].covariance_name);
    return EILC_OK;
}

void worker_weigh_error(worker *w)
{
    const int nz = w->nz;
    const size_t b = (size_t)nz * (size_t)nz;
    for (long t = 0; t < w->N; t++)
        eilc_small_upper_mul(nz, 1, w->U + (size_t)t * b, w->e_est + (size_t)t * (size_t)nz,
                             w->we + (size_t)t * (size_t)nz);
}

/* Whether A(t) is finite: a compact A(t) after t = 0 in the entries that vary alone. */
static bool A_finite(const eilc_ltv *s, long t, const double *A)
{
    if (!s->Av || t == 0)
        return eilc_all_finite(A, s->n * s->n);
    for (int k = 0; k < s->nterms; k++)
        if (!isfinite(A[s->terms[k].idx]))
            return false;
    return true;
}

/* The first t whose lifted matrices hold a non-finite entry (a model's Jacobian gave one along
 * the trial), or -1. A constant system (stride 0) is read once. */
static long lifted_nonfinite(const eilc_ltv *s)
{
    const int n = s->n, nu = s->nu, nz = s->nz;
    const bool constant = !eilc_ltv_A_varies(s) && !s->sB && !s->sC && !s->sD;
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(s, &Ab);
    for (long t = 0; t < (constant ? 1 : s->N); t++) {
        const size_t tt = (size_t)t;
        /* a matrix of stride 0 is the same at every t: read at t = 0 only */
        if (!A_finite(s, t, eilc_ltv_A(s, t, &Ab)) ||
            ((t == 0 || s->sB) && !eilc_all_finite(s->B + tt * s->sB, n * nu)) ||
            ((t == 0 || s->sC) && !eilc_all_finite(s->C + tt * s->sC, nz * n)) ||
            (s->D && (t == 0 || s->sD) && !eilc_all_finite(s->D + tt * s->sD, nz * nu)))
            return t;
    }
    return -1;
}

/* An update that failed on its normal equations (H or the Riccati recursion's g not positive
 * definite, or too ill-conditioned): when the covariance weights span more decades than double
 * precision can carry next to Wu + lambda (EILC_WEIGHT_SPAN_DECADES), they are the cause, said
 * with where Sigma_e(t) is smallest (docs/numerics.md); the solver's own words follow. */
static void blame_weights(const worker *w, int c, eilc_error *err)
{
    const eilc_case *cs = &w->p->cfg->cases[c];
    eilc_weight_span span;
    if (cs->weighting != EILC_WEIGHTING_COVARIANCE || !w->rec.Sigma ||
        eilc_ilc_weight_span(w->N, w->nz, w->rec.Sigma, cs->weight_floor, &span) != EILC_OK ||
        !(span.decades >= EILC_WEIGHT_SPAN_DECADES))
        return;
    char solver[1024];
    snprintf(solver, sizeof solver, "%s", eilc_error_text(err));
    const eilc_status code = err->code;
    eilc_error_clear(err);
    /* an ill-conditioned solve's message ends with its advice (EILC_ILL_CONDITIONED_ADVICE) */
    eilc_error_set(err, code,
                   "the estimator's covariance of z, %s, falls to %.3g at t = %ld (%.3g at t = "
                   "0)%s: the weights Sigma_e^-1 span %.0f decades, more than the update can "
                   "solve in double precision: %s%s",
                   w->p->est_dims[w->sel].covariance_name, span.min, span.t_min, span.at0,
                   w->nz > 1 ? " in its smallest eigenvalue" : "", span.decades, solver,
                   code == EILC_STATUS_ILL_CONDITIONED ? "" : "; " WEIGHTS_ADVICE);
}

eilc_status worker_update(worker *w, int c, eilc_error *err)
{
    const eilc_law_settings *law = &w->p->cases[c].law;
    eilc_ltv sys;
    worker_lifted(w, &sys);
    const long bad = lifted_nonfinite(&sys);
    if (bad >= 0) {
        eilc_error_set(err, EILC_STATUS_NONFINITE,
                       "t = %ld: the linearisation along the trial is not finite there (the "
                       "model's Jacobians at the trial's state)",
                       bad);
        const eilc_plant_ops *ops = w->p->plant.ops;
        if (ops->diagnose)
            ops->diagnose(w->trial.ws, &w->rec, bad + 1, err);
        return EILC_STATUS_NONFINITE;
    }
    const eilc_law_problem pr = {.sys = &sys,
                                 .U = w->U,
                                 .e = w->e_est,
                                 .u = w->u,
                                 .Ts = w->p->cfg->Ts,
                                 .tag = c,
                                 .constant = w->p->est_dims[w->sel].constant,
                                 .zhat = w->rec.zhat,
                                 .qp = &w->qp};
    eilc_status st = eilc_law_update(w->law_ws[law->type], law, &pr, w->u_next, err);
    if (st == EILC_STATUS_NOT_PD || st == EILC_STATUS_ILL_CONDITIONED)
        blame_weights(w, c, err);
    return st;
}
