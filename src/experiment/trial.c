/* One trial, on a simulation or on a log (trial.h): the loop of docs/definition.md §2, written
 * once for every plant and estimator. */
#include "experiment/trial.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

enum { TRIAL_NPARTS = 9 };

static int max_of(int a, int b)
{
    return a > b ? a : b;
}

/* The scratch's arrays, in the order of eilc_trial. */
static void part_sizes(const eilc_plant_sizes *s, size_t sizes[TRIAL_NPARTS])
{
    const size_t nv = (size_t)s->nv, nw = (size_t)s->nw, nx = (size_t)s->nx;
    sizes[0] = nv * nv;
    sizes[1] = nw * nw;
    sizes[2] = nx;
    sizes[3] = nx;
    sizes[4] = (size_t)max_of(s->ny, s->nv);
    sizes[5] = nv;
    sizes[6] = nw;
    sizes[7] = (size_t)max_of(s->nv, s->nw);
    sizes[8] = (size_t)s->nin;
}

size_t eilc_trial_bytes(const eilc_plant_sizes *s)
{
    size_t sizes[TRIAL_NPARTS], total = 0;
    part_sizes(s, sizes);
    for (int i = 0; i < TRIAL_NPARTS; i++)
        total += sizes[i];
    return sizeof(eilc_trial) + sizeof(double) * total;
}

void eilc_trial_free(eilc_trial *tr)
{
    if (tr->plant && tr->ws)
        tr->plant->destroy(tr->ws);
    eilc_free(tr->block);
    memset(tr, 0, sizeof *tr);
}

eilc_status eilc_trial_init(eilc_trial *tr, const eilc_plant *p)
{
    memset(tr, 0, sizeof *tr);
    tr->plant = p->ops;
    tr->s = p->sizes;
    tr->direct = p->direct;
    size_t sizes[TRIAL_NPARTS];
    part_sizes(&tr->s, sizes);
    double **const parts[TRIAL_NPARTS] = {&tr->Lv, &tr->Lw, &tr->x,   &tr->xn, &tr->y,
                                          &tr->v,  &tr->w,  &tr->nrm, &tr->in};
    eilc_status st = EILC_ERR_NOMEM;
    if ((tr->block = eilc_alloc_parts(TRIAL_NPARTS, sizes, parts)))
        st = p->ops->create(p->setup, &tr->ws);
    if (st != EILC_OK) {
        eilc_trial_free(tr);
        return st;
    }
    const double *Lv, *Lw;
    p->ops->noise(p->setup, &Lv, &Lw);
    memcpy(tr->Lv, Lv, sizeof(double) * sizes[0]);
    memcpy(tr->Lw, Lw, sizeof(double) * sizes[1]);
    return EILC_OK;
}

void eilc_trial_silence(eilc_trial *tr)
{
    memset(tr->Lv, 0, sizeof(double) * (size_t)tr->s.nv * (size_t)tr->s.nv);
    memset(tr->Lw, 0, sizeof(double) * (size_t)tr->s.nw * (size_t)tr->s.nw);
}

/* The states of the estimate: the model's for a filter, the simulated ones for the truth. */
static int estimate_states(const eilc_trial *tr, const eilc_trial_estimator *e)
{
    return (e->flags & EILC_EST_FILTER) ? tr->s.nxm : (e->flags & EILC_EST_TRUTH) ? tr->s.nx : 0;
}

size_t eilc_trial_tape_size(const eilc_plant_sizes *s, long N)
{
    return (size_t)N * ((size_t)s->nv + (size_t)s->nw);
}

/* §2 step 1: the noise of sample t from the plant's stream, v(t) (nv normals) then w(t) (nw
 * normals): v = Lv n, w = Lw n. The normals go through the tape's slots of sample t when the
 * trial has one: drawn into them, or, playing it, read from them (the same numbers). */
static void draw(eilc_trial *tr, eilc_rng *g, long t)
{
    const int nv = tr->s.nv, nw = tr->s.nw;
    double *nv_at = tr->nrm, *nw_at = tr->nrm;
    if (tr->tape) {
        nv_at = tr->tape + (size_t)t * ((size_t)nv + (size_t)nw);
        nw_at = nv_at + nv;
    }
    const bool fresh = !(tr->tape && tr->tape_play);
    for (int i = 0; fresh && i < nv; i++)
        nv_at[i] = eilc_rng_normal(g);
    eilc_small_mul(nv, nv, 1, tr->Lv, nv_at, tr->v);
    for (int i = 0; fresh && i < nw; i++)
        nw_at[i] = eilc_rng_normal(g);
    eilc_small_mul(nw, nw, 1, tr->Lw, nw_at, tr->w);
}

/* What the estimator makes of sample t after its update with y: x_hat(t|t) (and the gain,
 * when the record keeps it), and what the ILC sees — the plant's measurement of z
 * (EILC_EST_MEASURED), or z_hat and Sigma_e from x_hat and P(t|t). */
static eilc_status record_estimate(eilc_trial *tr, const eilc_trial_estimator *e,
                                   const double *y, const double *ut, const double *rt, long t,
                                   eilc_trial_record *rec, eilc_error *err)
{
    const size_t nxh = (size_t)estimate_states(tr, e), nz = (size_t)tr->s.nz, ts = (size_t)t;
    const double *xh = e->ops->mean(e->st);
    if (rec->xhat && xh)
        memcpy(rec->xhat + ts * nxh, xh, sizeof(double) * nxh);
    const double *K = rec->K && e->ops->gain ? e->ops->gain(e->st) : NULL;
    if (K) {
        const size_t nk = nxh * (size_t)tr->s.ny;
        memcpy(rec->K + ts * nk, K, sizeof(double) * nk);
    }
    double *zh = rec->zhat + ts * nz;
    if (e->flags & EILC_EST_MEASURED) {
        tr->plant->measured(tr->ws, y, zh);
        return EILC_OK;
    }
    const double *P = e->ops->covariance ? e->ops->covariance(e->st) : NULL;
    return tr->plant->see(tr->ws, xh, P, ut, rt, t, false, zh,
                          rec->Sigma ? rec->Sigma + ts * nz * nz : NULL, err);
}

/* The measurement update at t with y and the known input in: x_hat(t|t), P(t|t), a
 * non-finite value (or a covariance the update finds not positive definite) traced to the model
 * function that gave it (the plant's diagnose). */
static eilc_status update(eilc_trial *tr, const eilc_trial_estimator *e, const double *y,
                          const double *x, long t, const eilc_trial_record *rec, eilc_error *err)
{
    const eilc_est_sample sample = {.y = y, .in = tr->in, .x = x};
    eilc_status st = e->ops->update(e->st, &sample, t, err);
    /* a NaN from the model makes the covariance NaN, which the update may report as not
     * positive definite: the model's function is the cause to name */
    if ((st == EILC_STATUS_NONFINITE || st == EILC_STATUS_NOT_PD) && tr->plant->diagnose &&
        !(e->flags & EILC_EST_TRUTH) && tr->plant->diagnose(tr->ws, rec, t, err))
        st = EILC_STATUS_NONFINITE;
    return st;
}

/* The end of a trial or a replay: the particle filter's figures into rec, and with the smoother
 * (a filter: not with z measured directly) the backward pass, after which what the ILC sees is
 * the smoothed x_hat(t|N-1) with its P(t|N-1), and the linearisation runs along x_hat(t|N-1). */
static eilc_status finish(eilc_trial *tr, const eilc_trial_estimator *e, const double *r,
                          const double *u, eilc_trial_record *rec, eilc_error *err)
{
    if (e->ops->stats)
        e->ops->stats(e->st, &rec->ess_mean, &rec->resamplings);
    if (e->smoother != EILC_SMOOTHER_RTS || tr->direct)
        return EILC_OK;
    eilc_status st = e->ops->smooth(e->st, rec->N, err);
    const size_t nxh = (size_t)estimate_states(tr, e), nz = (size_t)tr->s.nz,
                 nu = (size_t)tr->s.nu;
    for (long t = 0; st == EILC_OK && t < rec->N; t++) {
        const size_t ts = (size_t)t;
        const double *xs = e->ops->smoothed_mean(e->st, t);
        memcpy(rec->xhat + ts * nxh, xs, sizeof(double) * nxh);
        st = tr->plant->see(tr->ws, xs, e->ops->smoothed_covariance(e->st, t), u + ts * nu,
                            r + ts * nz, t, true, rec->zhat + ts * nz,
                            rec->Sigma ? rec->Sigma + ts * nz * nz : NULL, err);
    }
    return st;
}

/* Whether the estimator's time update hands its Jacobian to the plant (plant.h linearised):
 * a filter with one (the Kalman filters), whose linearisation for the ILC runs along its own
 * x_hat(t|t) unless it is smoothed. */
static bool hands_jacobian(const eilc_trial *tr, const eilc_trial_estimator *e)
{
    return tr->plant->linearised && e->ops->jacobian && e->smoother != EILC_SMOOTHER_RTS;
}

/* Per sample t = 0..N-1, in this order (docs/definition.md §2): draw v(t) then w(t); measure
 * y(t) = h(x) + v (or, z measured directly, z + v, with no update); the controller's input
 * from y(t); the estimator's measurement update and what the ILC sees; the true z(t); the
 * plant's step with w(t), after its checks; the estimator's time update with the input. */
eilc_status eilc_trial_run(eilc_trial *tr, const eilc_trial_estimator *e, const double *r,
                           const double *u, eilc_rng *g, eilc_rng *ge, eilc_trial_record *rec,
                           eilc_error *err)
{
    const eilc_plant_ops *pl = tr->plant;
    const size_t nu = (size_t)tr->s.nu, nz = (size_t)tr->s.nz,
                 ny = (size_t)tr->s.ny;
    double *x = tr->x, *xn = tr->xn;
    const bool lin = hands_jacobian(tr, e);
    pl->start(tr->ws, x);
    e->ops->reset(e->st, ge);
    for (long t = 0; t < rec->N; t++) {
        const size_t ts = (size_t)t;
        const double *ut = u + ts * nu, *rt = r + ts * nz;
        double *zt = rec->z + ts * nz, *zh = rec->zhat + ts * nz;
        draw(tr, g, t);
        eilc_status st;
        if (tr->direct) {
            /* z is measured: the ILC sees z + v */
            if ((st = pl->output(tr->ws, x, ut, rt, t, zt, err)) != EILC_OK)
                return st;
            for (size_t i = 0; i < nz; i++)
                zh[i] = zt[i] + tr->v[i];
            if (rec->y)
                memcpy(rec->y + ts * nz, zh, sizeof(double) * nz);
            pl->control(tr->ws, rt, ut, zh, t, tr->in);
        } else {
            double *y = tr->y;
            if ((st = pl->measure(tr->ws, x, ut, rt, t, y, err)) != EILC_OK)
                return st;
            for (size_t i = 0; i < ny; i++)
                y[i] += tr->v[i];
            if (rec->y)
                memcpy(rec->y + ts * ny, y, sizeof(double) * ny);
            pl->control(tr->ws, rt, ut, y, t, tr->in);
            if ((st = update(tr, e, y, x, t, rec, err)) != EILC_OK ||
                (st = record_estimate(tr, e, y, ut, rt, t, rec, err)) != EILC_OK ||
                (st = pl->output(tr->ws, x, ut, rt, t, zt, err)) != EILC_OK)
                return st;
        }
        if ((st = pl->step(tr->ws, x, tr->in, tr->w, t, xn, err)) != EILC_OK)
            return st;
        double *swap = x;
        x = xn;
        xn = swap;
        e->ops->predict(e->st, tr->in);
        if (lin)
            pl->linearised(tr->ws, rec, t, e->ops->jacobian(e->st));
    }
    return finish(tr, e, r, u, rec, err);
}

/* The innovation of the update at sample t, when the caller asked for it (eilc_trial):
 * nu = y - y_hat(t|t-1) and S = L L' from the estimator's Cholesky factor L of S. */
static void record_innovation(const eilc_trial *tr, const eilc_trial_estimator *e,
                              const double *y, size_t t)
{
    if (!tr->nu_log || !e->ops->innovation)
        return;
    const double *L = NULL;
    const double *yhat = e->ops->innovation(e->st, &L);
    if (!yhat || !L)
        return;
    const size_t ny = (size_t)tr->s.ny, ns = ny * (ny + 1) / 2;
    size_t q = 0;
    for (size_t i = 0; i < ny; i++) {
        tr->nu_log[t * ny + i] = y[i] - yhat[i];
        for (size_t j = i; j < ny; j++, q++) {
            /* S_ij = sum_k L_ik L_jk over k <= min(i, j) = i (L lower triangular) */
            double sij = 0.0;
            for (size_t k = 0; k <= i; k++)
                sij += L[k * ny + i] * L[k * ny + j];
            if (j == i && tr->S_diag_log)
                tr->S_diag_log[t * ny + i] = sij;
            if (tr->S_log)
                tr->S_log[t * ns + q] = sij;
        }
    }
}

/* The trial loop on a log: per sample the logged y(t) (or, z measured directly, the logged
 * measurement of z, with no update), the controller's input recomputed from it (or, with
 * tr->in_log, the plant input the log holds), the estimator's update with its NIS and what the
 * ILC sees, the time update. The truth is unknown: x and z are NaN. */
eilc_status eilc_trial_replay(eilc_trial *tr, const eilc_trial_estimator *e, const double *r,
                              const double *u, const double *y, eilc_rng *ge,
                              eilc_trial_record *rec, double *nis, eilc_error *err)
{
    const eilc_plant_ops *pl = tr->plant;
    const size_t nu = (size_t)tr->s.nu, nz = (size_t)tr->s.nz,
                 ny = (size_t)tr->s.ny, nm = tr->direct ? nz : ny;
    const bool lin = hands_jacobian(tr, e);
    pl->start(tr->ws, NULL);
    e->ops->reset(e->st, ge);
    for (long t = 0; t < rec->N; t++) {
        const size_t ts = (size_t)t;
        const double *ut = u + ts * nu, *rt = r + ts * nz, *yt = y + ts * nm;
        if (rec->y)
            memcpy(rec->y + ts * nm, yt, sizeof(double) * nm);
        pl->control(tr->ws, rt, ut, yt, t, tr->in);
        /* the plant input the machine applied, when logged: the modelled one is kept aside
         * (the controller's memory still follows the logged measurement) */
        const size_t nin = (size_t)tr->s.nin;
        if (tr->in_model)
            memcpy(tr->in_model + ts * nin, tr->in, sizeof(double) * nin);
        if (tr->in_log)
            memcpy(tr->in, tr->in_log + ts * nin, sizeof(double) * nin);
        eilc_status st;
        if (tr->direct) {
            memcpy(rec->zhat + ts * nz, yt, sizeof(double) * nz);
            if (nis)
                nis[t] = NAN;
        } else {
            if ((st = update(tr, e, yt, NULL, t, rec, err)) != EILC_OK)
                return st;
            if (nis)
                nis[t] = eilc_est_nis(e->ops, e->st, yt, (int)ny);
            record_innovation(tr, e, yt, ts);
            if ((st = record_estimate(tr, e, yt, ut, rt, t, rec, err)) != EILC_OK)
                return st;
        }
        for (size_t i = 0; i < nz; i++)
            rec->z[ts * nz + i] = NAN;
        if (pl->check_input && (st = pl->check_input(tr->ws, tr->in, t, err)) != EILC_OK)
            return st;
        e->ops->predict(e->st, tr->in);
        if (lin)
            pl->linearised(tr->ws, rec, t, e->ops->jacobian(e->st));
    }
    return finish(tr, e, r, u, rec, err);
}
