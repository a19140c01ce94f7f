/* A user-defined linear plant (plant.h): the system S of the paper's Fig. 1, eq. (23)-(24), with
 * its estimator (kf, stationary_kf, or none: z measured directly), one trial in the order of
 * docs/definition.md §2, and the model's constant lifted system (lti.h). */
#include "config/config.h"
#include "estimators/estimator.h"
#include "plants/lti.h"
#include "plants/plant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

/* Scratch on the stack: the dimensions are limited by the configuration (<= 64). */
enum { LTI_DIM_MAX = 64 };

/* What every trial of the experiment shares. */
typedef struct {
    const eilc_lti_matrices *plant; /* the simulated system (the configuration's) */
    const eilc_lti_matrices *model; /* what the estimator and the ILC assume */
    const double *x0;               /* plant initial state (plant nx) */
    int nv;                         /* measurement-noise components: ny, or nz when z is measured */
    double *Lw;                     /* plant nw x nw, Lw Lw' = process_noise_cov */
    double *Lv;                     /* nv x nv, Lv Lv' = measurement_noise_cov */
    double *block;
    eilc_ltv lsys; /* the model's constant lifted system */
    eilc_est_prepared est;
} lti_setup;

/* One worker's workspace. */
typedef struct {
    const lti_setup *s;
    void *est;
    double *Lw, *Lv; /* this workspace's noise factors (silence() zeroes them) */
    double *block;
} lti_ws;

/* z measured directly (estimator none): the ILC sees z + v, and no y is formed. */
static bool measures_z(eilc_estimator_type e)
{
    return eilc_estimator_has(e, EILC_EST_MEASURED);
}

static bool feedthrough(const eilc_lti_matrices *m)
{
    for (int i = 0; i < m->nz * m->nu; i++)
        if (m->Dzu[i] != 0.0)
            return true;
    return false;
}

static void lti_dims(const eilc_config *cfg, eilc_plant_dims *d)
{
    const eilc_lti_matrices *m = &cfg->lti_model;
    const eilc_estimator_type e = cfg->estimator_type;
    const bool cov = eilc_estimator_has(e, EILC_EST_COVARIANCE);
    *d = (eilc_plant_dims){
        .nu = m->nu,
        .nz = m->nz,
        .nx = cfg->lti.nx,
        .nxh = eilc_estimator_has(e, EILC_EST_FILTER) ? m->nx : 0,
        .ny = m->ny,
        .n = m->nx,
        .has_d = feedthrough(m),
        .covariance = cov,
        /* T is the model's; Sigma_e is data-independent for a Kalman filter, absent without */
        /* the smoothed covariance P(t|N-1) of a Kalman filter is data-independent too */
        .constant = !cov || eilc_estimator_has(e, EILC_EST_FIXED_COVARIANCE),
        .covariance_name = cfg->est_params.smoother == EILC_SMOOTHER_RTS ? "Sigma_e = Cz P(t|N-1) Cz'"
                                                                  : "Sigma_e = Cz P(t|t) Cz'",
        .nmeas = measures_z(e) ? m->nz : m->ny};
}

static eilc_est_settings estimator_settings(const eilc_config *cfg)
{
    return (eilc_est_settings){.model = eilc_lti_model(&cfg->lti_model),
                               .Q = cfg->lti_Q,
                               .R = cfg->lti_R,
                               .P0 = cfg->lti_P0,
                               .x0 = cfg->lti_xhat0,
                               .nx_true = cfg->lti.nx,
                               .smoother = cfg->est_params.smoother,
                               .N = cfg->N,
                               .params = &cfg->est_params};
}

static int noise_components(const eilc_config *cfg)
{
    return measures_z(cfg->estimator_type) ? cfg->lti.nz : cfg->lti.ny;
}

static size_t lti_workspace_bytes(const eilc_config *cfg)
{
    const size_t nw = (size_t)cfg->lti.nw, nv = (size_t)noise_components(cfg);
    eilc_est_settings es = estimator_settings(cfg);
    return sizeof(lti_ws) + sizeof(double) * (nw * nw + nv * nv) +
           eilc_estimator_get(cfg->estimator_type)->ops->bytes(&es);
}

static void lti_release(void *p)
{
    lti_setup *s = p;
    if (!s)
        return;
    eilc_est_release(&s->est);
    eilc_free(s->block);
    free(s);
}

static eilc_status lti_prepare(const eilc_config *cfg, void **setup, eilc_error *err)
{
    lti_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the LTI plant's setup");
    const eilc_lti_matrices *p = &cfg->lti;
    s->plant = p;
    s->model = &cfg->lti_model;
    s->x0 = cfg->lti_x0;
    s->nv = noise_components(cfg);
    const size_t nw = (size_t)p->nw, nv = (size_t)s->nv;
    const size_t sizes[] = {nw * nw, nv * nv};
    double **const parts[] = {&s->Lw, &s->Lv};
    if (!(s->block = eilc_alloc_parts(2, sizes, parts))) {
        free(s);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the LTI plant's setup");
    }
    /* noise factors: w = Lw n, v = Lv n with Lw Lw' = cov(w), Lv Lv' = cov(v) (PSD) */
    eilc_status st = eilc_sym_sqrt(p->nw, cfg->lti_process_cov, s->Lw);
    if (st == EILC_OK && s->nv > 0)
        st = eilc_sym_sqrt(s->nv, cfg->lti_meas_cov, s->Lv);
    if (st != EILC_OK) {
        lti_release(s);
        return eilc_error_set(err, st,
                              "cannot factor the plant's noise covariances (LAPACK dsyev: %s)",
                              eilc_strerror(st));
    }
    eilc_lti_lifted_system(s->model, cfg->N, &s->lsys);
    eilc_est_settings es = estimator_settings(cfg);
    st = eilc_est_prepare(&s->est, cfg->estimator_type, &es, err);
    if (st != EILC_OK) {
        /* a property of the model: a configuration error at the estimator's key */
        const char *at = eilc_config_origin(cfg, "estimator.type");
        if (st == EILC_ERR_CONFIG)
            eilc_error_prefix(err, "%s: ", at ? at : "estimator.type");
        lti_release(s);
        return st;
    }
    *setup = s;
    return EILC_OK;
}

static void lti_destroy(void *p)
{
    lti_ws *w = p;
    if (!w)
        return;
    if (w->s)
        w->s->est.info->ops->destroy(w->est);
    eilc_free(w->block);
    free(w);
}

static eilc_status lti_create(const void *setup, void **ws)
{
    const lti_setup *s = setup;
    lti_ws *w = calloc(1, sizeof *w);
    if (!w)
        return EILC_ERR_NOMEM;
    w->s = s;
    const size_t nw = (size_t)s->plant->nw, nv = (size_t)s->nv;
    const size_t sizes[] = {nw * nw, nv * nv};
    double **const parts[] = {&w->Lw, &w->Lv};
    eilc_status st = EILC_ERR_NOMEM;
    if ((w->block = eilc_alloc_parts(2, sizes, parts))) {
        memcpy(w->Lw, s->Lw, sizeof(double) * nw * nw);
        memcpy(w->Lv, s->Lv, sizeof(double) * nv * nv);
        st = s->est.info->ops->create(&s->est.settings, s->est.shared, &w->est);
    }
    if (st != EILC_OK) {
        lti_destroy(w);
        return st;
    }
    *ws = w;
    return EILC_OK;
}

static void lti_silence(void *ws)
{
    lti_ws *w = ws;
    memset(w->Lw, 0, sizeof(double) * (size_t)w->s->plant->nw * (size_t)w->s->plant->nw);
    memset(w->Lv, 0, sizeof(double) * (size_t)w->s->nv * (size_t)w->s->nv);
}

/* Sigma = Cz P Cz' (nz x nz), exactly symmetric; work: nz x nx */
static void output_covariance(const eilc_lti_matrices *m, const double *P, double *work,
                              double *Sigma)
{
    eilc_small_mul(m->nz, m->nx, m->nx, m->Cz, P, work);
    eilc_small_mul_nt(m->nz, m->nx, m->nz, work, m->Cz, Sigma);
    eilc_small_symmetrize(m->nz, Sigma);
}

/* The end of a trial or a replay: the particle filter's figures into rec, and with the smoother
 * (a filter: not with z measured, direct) the backward pass, after which z_hat(t) =
 * Cz x_hat(t|N-1) + Dzu u + Dzr r and Sigma_e(t) = Cz P(t|N-1) Cz' (work: nz x nx). */
static eilc_status finish_trial(lti_ws *lw, const double *r, const double *u, bool direct,
                                eilc_trial_record *rec, double *work, eilc_error *err)
{
    const eilc_lti_matrices *m = lw->s->model;
    const eilc_estimator_ops *est = lw->s->est.info->ops;
    const size_t nx = (size_t)m->nx, nu = (size_t)m->nu, nz = (size_t)m->nz;
    if (est->stats)
        est->stats(lw->est, &rec->ess_mean, &rec->resamplings);
    if (lw->s->est.settings.smoother != EILC_SMOOTHER_RTS || direct)
        return EILC_OK;
    eilc_status st = est->smooth(lw->est, rec->N, err);
    if (st != EILC_OK)
        return st;
    for (long t = 0; t < rec->N; t++) {
        const double *xs = est->smoothed_mean(lw->est, t);
        const size_t ts = (size_t)t;
        memcpy(rec->xhat + ts * nx, xs, sizeof(double) * nx);
        eilc_lti_output(m->nz, m->nx, m->nu, m->nz, m->Cz, m->Dzu, m->Dzr, xs, u + ts * nu,
                        r + ts * nz, rec->zhat + ts * nz);
        if (rec->Sigma)
            output_covariance(m, est->smoothed_covariance(lw->est, t), work,
                              rec->Sigma + ts * nz * nz);
    }
    return EILC_OK;
}

/* What the estimator makes of sample t: x_hat(t|t), z_hat = Cz x_hat(t|t) + Dzu u + Dzr r and
 * Sigma_e = Cz P(t|t) Cz' (18c)-(19c); work: nz x nx. */
static void record_estimate(const lti_setup *s, const eilc_estimator_ops *est, const void *st,
                            const double *ut, const double *rt, long t, double *work,
                            eilc_trial_record *rec)
{
    const eilc_lti_matrices *m = s->model;
    const int nxm = m->nx, nz = m->nz, nu = m->nu, ny = m->ny;
    const double *xh = est->mean(st), *P = est->covariance(st);
    memcpy(rec->xhat + (size_t)t * (size_t)nxm, xh, sizeof(double) * (size_t)nxm);
    if (rec->K && est->gain(st))
        memcpy(rec->K + (size_t)t * (size_t)nxm * (size_t)ny, est->gain(st),
               sizeof(double) * (size_t)nxm * (size_t)ny);
    eilc_lti_output(nz, nxm, nu, nz, m->Cz, m->Dzu, m->Dzr, xh, ut, rt,
                    rec->zhat + (size_t)t * (size_t)nz);
    if (rec->Sigma)
        output_covariance(m, P, work, rec->Sigma + (size_t)t * (size_t)nz * (size_t)nz);
}

/* Per sample t = 0..N-1, in this order: draw v(t) (nv normals) then w(t) (nw normals); measure
 * y(t); the estimator's update (innovation y - Cy x_hat(t|t-1) - Dyu u - Dyr r); z_hat =
 * Cz x_hat(t|t) + Dzu u + Dzr r and Sigma_e(t) = Cz P(t|t) Cz' (18c)-(19c), or z + v when z is
 * measured; step the plant; the estimator's time update with (u, r). The estimator works on the
 * model's matrices, the simulation on the plant's. */
static eilc_status lti_trial(void *ws, const double *r, const double *u, eilc_rng *g,
                             eilc_rng *ge, eilc_trial_record *rec, eilc_error *err)
{
    lti_ws *lw = ws;
    const lti_setup *s = lw->s;
    const eilc_lti_matrices *p = s->plant, *m = s->model;
    const eilc_estimator_ops *est = s->est.info->ops;
    const int nx = p->nx, nu = p->nu, nz = p->nz, ny = p->ny, nw = p->nw, nv = s->nv;
    const int nxm = m->nx;
    if (nx > LTI_DIM_MAX || nxm > LTI_DIM_MAX || ny > LTI_DIM_MAX || nw > LTI_DIM_MAX ||
        nz > LTI_DIM_MAX || nu > LTI_DIM_MAX)
        return eilc_error_set(err, EILC_ERR_BUG, "LTI dimensions above %d", LTI_DIM_MAX);
    double x[LTI_DIM_MAX], xn[LTI_DIM_MAX], y[LTI_DIM_MAX], v[LTI_DIM_MAX], w[LTI_DIM_MAX];
    double n[LTI_DIM_MAX], in[2 * LTI_DIM_MAX];
    double work[LTI_DIM_MAX * LTI_DIM_MAX];
    const bool direct = (s->est.info->flags & EILC_EST_MEASURED) != 0;

    memcpy(x, s->x0, sizeof(double) * (size_t)nx);
    est->reset(lw->est, ge);

    for (long t = 0; t < rec->N; t++) {
        const double *ut = u + (size_t)t * (size_t)nu, *rt = r + (size_t)t * (size_t)nz;
        double *zt = rec->z + (size_t)t * (size_t)nz, *zh = rec->zhat + (size_t)t * (size_t)nz;

        /* 1. noise: v(t) (nv normals) then w(t) (nw normals); v = Lv n, w = Lw n */
        for (int i = 0; i < nv; i++)
            n[i] = eilc_rng_normal(g);
        eilc_small_mul(nv, nv, 1, lw->Lv, n, v);
        for (int i = 0; i < nw; i++)
            n[i] = eilc_rng_normal(g);
        eilc_small_mul(nw, nw, 1, lw->Lw, n, w);

        /* true output z = Cz x + Dzu u + Dzr r (15) */
        eilc_lti_output(nz, nx, nu, nz, p->Cz, p->Dzu, p->Dzr, x, ut, rt, zt);
        memcpy(in, ut, sizeof(double) * (size_t)nu);
        memcpy(in + nu, rt, sizeof(double) * (size_t)nz);

        if (direct) {
            /* z is measured: the ILC sees z + v */
            for (int i = 0; i < nz; i++)
                zh[i] = zt[i] + v[i];
            if (rec->y)
                memcpy(rec->y + (size_t)t * (size_t)nz, zh, sizeof(double) * (size_t)nz);
        } else {
            /* 2. measurement y = Cy x + Dyu u + Dyr r + v; measurement update -> x_hat(t|t) */
            eilc_lti_output(ny, nx, nu, nz, p->Cy, p->Dyu, p->Dyr, x, ut, rt, y);
            for (int i = 0; i < ny; i++)
                y[i] += v[i];
            if (rec->y)
                memcpy(rec->y + (size_t)t * (size_t)ny, y, sizeof(double) * (size_t)ny);
            const eilc_est_sample sample = {.y = y, .in = in, .x = x};
            eilc_status st = est->update(lw->est, &sample, t, err);
            if (st != EILC_OK)
                return st;
            record_estimate(s, est, lw->est, ut, rt, t, work, rec);
        }
        memcpy(rec->x + (size_t)t * (size_t)nx, x, sizeof(double) * (size_t)nx);
        if (!eilc_all_finite(x, nx))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the plant's state is not finite (is A stable, or "
                                  "the ILC input too large?)",
                                  t);

        /* 4. plant: x(t+1) = A x + Bu u + Br r + G w */
        eilc_lti_next(p, x, in, xn);
        for (int i = 0; i < nx; i++) {
            double s_ = 0.0;
            for (int a = 0; a < nw; a++)
                s_ += EILC_AT(p->G, nx, i, a) * w[a];
            x[i] = xn[i] + s_;
        }

        /* 5. time update x_hat(t+1|t) = A x_hat(t|t) + Bu u + Br r (P(t+1|t) for kf) */
        est->predict(lw->est, in);
    }
    return finish_trial(lw, r, u, direct, rec, work, err);
}

/* The trial loop of lti_trial on a log (plant.h, replay): per sample the estimator's update with
 * the logged y(t) (or, estimator none, z_hat = the logged measurement of z) and the known input
 * (u, r), the time update with (u, r). The truth is unknown: x and z are NaN. */
static eilc_status lti_replay(void *ws, const double *r, const double *u, const double *y,
                              eilc_rng *ge, eilc_trial_record *rec, double *nis, eilc_error *err)
{
    lti_ws *lw = ws;
    const lti_setup *s = lw->s;
    const eilc_lti_matrices *m = s->model;
    const eilc_estimator_ops *est = s->est.info->ops;
    const int nx = s->plant->nx, nu = m->nu, nz = m->nz, ny = m->ny;
    const bool direct = (s->est.info->flags & EILC_EST_MEASURED) != 0;
    const int nm = direct ? nz : ny;
    if (m->nx > LTI_DIM_MAX || nz > LTI_DIM_MAX || nu > LTI_DIM_MAX)
        return eilc_error_set(err, EILC_ERR_BUG, "LTI dimensions above %d", LTI_DIM_MAX);
    double in[2 * LTI_DIM_MAX], work[LTI_DIM_MAX * LTI_DIM_MAX];
    est->reset(lw->est, ge);
    for (long t = 0; t < rec->N; t++) {
        const double *ut = u + (size_t)t * (size_t)nu, *rt = r + (size_t)t * (size_t)nz;
        const double *yt = y + (size_t)t * (size_t)nm;
        memcpy(rec->y + (size_t)t * (size_t)nm, yt, sizeof(double) * (size_t)nm);
        for (int i = 0; i < nx; i++)
            rec->x[(size_t)t * (size_t)nx + (size_t)i] = NAN;
        for (int i = 0; i < nz; i++)
            rec->z[(size_t)t * (size_t)nz + (size_t)i] = NAN;
        memcpy(in, ut, sizeof(double) * (size_t)nu);
        memcpy(in + nu, rt, sizeof(double) * (size_t)nz);
        if (direct) {
            memcpy(rec->zhat + (size_t)t * (size_t)nz, yt, sizeof(double) * (size_t)nz);
            if (nis)
                nis[t] = NAN;
        } else {
            const eilc_est_sample sample = {.y = yt, .in = in, .x = NULL};
            eilc_status st = est->update(lw->est, &sample, t, err);
            if (st != EILC_OK)
                return st;
            if (nis)
                nis[t] = eilc_est_nis(est, lw->est, yt, ny);
            record_estimate(s, est, lw->est, ut, rt, t, work, rec);
        }
        est->predict(lw->est, in);
    }
    return finish_trial(lw, r, u, direct, rec, work, err);
}

static void lti_measurement_names(const eilc_config *cfg, char *buf, size_t cap)
{
    const bool direct = measures_z(cfg->estimator_type);
    const int n = direct ? cfg->lti_model.nz : cfg->lti_model.ny;
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && o < cap; i++)
        o += (size_t)snprintf(buf + o, cap - o, "%s%s%d", i ? "," : "", direct ? "z" : "y", i + 1);
}

static void lti_lifted(void *ws, const eilc_trial_record *rec, eilc_ltv *sys)
{
    (void)rec;
    *sys = ((const lti_ws *)ws)->s->lsys;
}

static void lti_trace_columns(const eilc_config *cfg, char *buf, size_t cap)
{
    eilc_plant_trace_columns(cfg->lti_model.nu, cfg->lti_model.nz, buf, cap);
}

const eilc_plant_ops eilc_plant_lti_ops = {
    .dims = lti_dims,
    .workspace_bytes = lti_workspace_bytes,
    .prepare = lti_prepare,
    .release = lti_release,
    .create = lti_create,
    .destroy = lti_destroy,
    .silence = lti_silence,
    .trial = lti_trial,
    .lifted = lti_lifted,
    .trace_columns = lti_trace_columns,
    .replay = lti_replay,
    .measurement_names = lti_measurement_names,
};
