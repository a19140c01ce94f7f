/* A plugin's model as a plant (plant.h, plugin.h): the plugin's dynamics under the configured
 * feedback controller (controller.h), its estimator running along (SPEC.md §2), and the closed
 * loop of model and controller linearised along the trial for the ILC (§3), generic in the
 * sizes. The estimators see the plugin through eilc_model (plugin_model.h) and are used only
 * through their operations, so every estimator that fits plant.type plugin works here (the
 * smoother's backward pass and the particle filter's figures at the end of a trial, as the
 * built-in plants do). The same loop runs on a log (replay: eilc step, offline.h). */
#include "config/config.h"
#include "plants/controller.h"
#include "estimators/estimator.h"
#include "plants/plant.h"
#include "plants/plugin_guard.h"
#include "plants/plugin_load.h"
#include "plants/plugin_model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

enum { DIM = EILC_PLUGIN_DIM_MAX };

/* What every trial of the experiment shares. */
typedef struct {
    const eilc_plugin *d;
    eilc_pmodel plant, model; /* the simulated system, and what the estimator and T assume */
    eilc_controller ctl;
    const double *x0;
    double *G;      /* nx x nw: the model's df/dw at (x0, 0, 0), the estimators' constant G */
    double *Lw, *Lv; /* noise factors: w = Lw n, v = Lv n */
    double *block;
    eilc_est_prepared est;
    long N;
    int n, nu; /* states and inputs of the linearised loop */
} plugin_setup;

/* One worker's workspace. */
typedef struct {
    const plugin_setup *s;
    void *est;
    double *Lw, *Lv;          /* this workspace's noise factors (silence() zeroes them) */
    double *tau;              /* tau(t) of the last trial, ntau per sample (the linearisation) */
    double *Abar, *bbar, *cbar; /* the linearised loop, per sample */
    double *block;
} plugin_ws;

static const eilc_plugin *desc(const eilc_config *cfg)
{
    return cfg->plugin->d;
}

static eilc_controller controller_of(const eilc_config *cfg)
{
    const eilc_plugin *d = desc(cfg);
    eilc_controller c = {.ny = d->ny,
                         .nz = d->nz,
                         .ntau = d->ntau,
                         .Cy = cfg->ctrl_Cy,
                         .Kp = cfg->ctrl_Kp,
                         .Ki = cfg->ctrl_Ki,
                         .Kd = cfg->ctrl_Kd,
                         .Ts = cfg->Ts,
                         .injection = cfg->injection};
    eilc_controller_init(&c);
    return c;
}

static void plugin_dims(const eilc_config *cfg, eilc_plant_dims *dd)
{
    const eilc_plugin *d = desc(cfg);
    const eilc_controller c = controller_of(cfg);
    *dd = (eilc_plant_dims){.nu = eilc_controller_nu(&c),
                            .nz = d->nz,
                            .nx = d->nx,
                            .nxh = d->nx,
                            .ny = d->ny,
                            .n = d->nx + eilc_controller_states(&c),
                            .has_d = false,
                            .covariance = eilc_estimator_has(cfg->estimator_type,
                                                             EILC_EST_COVARIANCE),
                            .constant = false,
                            .covariance_name = cfg->est_params.smoother == EILC_SMOOTHER_RTS
                                                   ? "Gz P(t|N-1) Gz'"
                                                   : "Gz P(t|t) Gz'",
                            .nmeas = d->ny};
}

static eilc_est_settings estimator_settings(const eilc_config *cfg, const eilc_pmodel *model)
{
    return (eilc_est_settings){.model = eilc_pmodel_model(model),
                               .Q = cfg->plugin_Q,
                               .R = cfg->plugin_R,
                               .P0 = cfg->plugin_P0,
                               .x0 = cfg->plugin_xhat0,
                               .nx_true = desc(cfg)->nx,
                               .smoother = cfg->est_params.smoother,
                               .N = cfg->N,
                               .params = &cfg->est_params};
}

/* Doubles of a workspace's arrays, in the order of plugin_ws. */
static void ws_sizes(const eilc_plant_dims *dd, int ntau, int nw, long N, size_t sizes[6])
{
    const size_t n = (size_t)dd->n, T = (size_t)N;
    sizes[0] = (size_t)nw * (size_t)nw;
    sizes[1] = (size_t)dd->ny * (size_t)dd->ny;
    sizes[2] = T * (size_t)ntau;
    sizes[3] = T * n * n;
    sizes[4] = T * n * (size_t)dd->nu;
    sizes[5] = T * (size_t)dd->nz * n;
}

static size_t plugin_workspace_bytes(const eilc_config *cfg)
{
    const eilc_plugin *d = desc(cfg);
    eilc_plant_dims dd;
    plugin_dims(cfg, &dd);
    size_t sizes[6], total = 0;
    ws_sizes(&dd, d->ntau, d->nw, cfg->N, sizes);
    for (int i = 0; i < 6; i++)
        total += sizes[i];
    eilc_pmodel m = {.d = d, .p = cfg->plugin_model_params, .Ts = cfg->Ts};
    eilc_est_settings es = estimator_settings(cfg, &m);
    return sizeof(plugin_ws) + sizeof(double) * total +
           eilc_estimator_get(cfg->estimator_type)->ops->bytes(&es);
}

static void plugin_release(void *p)
{
    plugin_setup *s = p;
    if (!s)
        return;
    eilc_est_release(&s->est);
    eilc_free(s->block);
    free(s);
}

/* A factor L with L L' = S: the square roots of a diagonal S (so that a scalar variance gives
 * exactly sqrt(var), as the built-in joint draws), else from the eigendecomposition (S may be
 * singular). */
static eilc_status noise_factor(int n, const double *S, double *L)
{
    bool diagonal = true;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            if (i != j && EILC_AT(S, n, i, j) != 0.0)
                diagonal = false;
    if (!diagonal)
        return eilc_sym_sqrt(n, S, L);
    memset(L, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (int i = 0; i < n; i++)
        EILC_AT(L, n, i, i) = sqrt(EILC_AT(S, n, i, i));
    return EILC_OK;
}

static eilc_status plugin_prepare(const eilc_config *cfg, void **setup, eilc_error *err)
{
    const eilc_plugin *d = desc(cfg);
    plugin_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    s->d = d;
    s->plant = (eilc_pmodel){.d = d, .p = cfg->plugin_params, .Ts = cfg->Ts};
    s->model = (eilc_pmodel){.d = d, .p = cfg->plugin_model_params, .Ts = cfg->Ts};
    s->ctl = controller_of(cfg);
    s->x0 = cfg->plugin_x0;
    s->N = cfg->N;
    eilc_plant_dims dd;
    plugin_dims(cfg, &dd);
    s->n = dd.n;
    s->nu = dd.nu;
    const size_t sizes[] = {(size_t)d->nx * (size_t)d->nw, (size_t)d->nw * (size_t)d->nw,
                            (size_t)d->ny * (size_t)d->ny};
    double **const parts[] = {&s->G, &s->Lw, &s->Lv};
    if (!(s->block = eilc_alloc_parts(3, sizes, parts))) {
        free(s);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    }
    eilc_status st = noise_factor(d->nw, cfg->plugin_process_cov, s->Lw);
    if (st == EILC_OK)
        st = noise_factor(d->ny, cfg->plugin_meas_cov, s->Lv);
    if (st != EILC_OK) {
        plugin_release(s);
        return eilc_error_set(err, st,
                              "cannot factor the plant's noise covariances (LAPACK dsyev: %s)",
                              eilc_strerror(st));
    }
    /* G = df/dw of the model at (x0, tau = 0, w = 0), taken as constant by the estimators */
    const double zero[DIM] = {0};
    eilc_pmodel_jac(&s->model, cfg->plugin_x0, zero, zero, NULL, NULL, s->G);
    if (!eilc_all_finite(s->G, d->nx * d->nw)) {
        plugin_release(s);
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "the plugin '%s': df/dw at (plant.x0, tau = 0, w = 0) is not "
                              "finite (function %s)",
                              d->name, d->f_w ? "f_w" : "f, by central differences");
    }
    s->model.G = s->G;
    s->plant.G = s->G;
    eilc_est_settings es = estimator_settings(cfg, &s->model);
    st = eilc_est_prepare(&s->est, cfg->estimator_type, &es, err);
    if (st != EILC_OK) {
        plugin_release(s);
        return st;
    }
    *setup = s;
    return EILC_OK;
}

static void plugin_destroy(void *p)
{
    plugin_ws *w = p;
    if (!w)
        return;
    if (w->s)
        w->s->est.info->ops->destroy(w->est);
    eilc_free(w->block);
    free(w);
}

static eilc_status plugin_create(const void *setup, void **ws)
{
    const plugin_setup *s = setup;
    const eilc_plugin *d = s->d;
    plugin_ws *w = calloc(1, sizeof *w);
    if (!w)
        return EILC_ERR_NOMEM;
    w->s = s;
    eilc_plant_dims dd = {.n = s->n, .nu = s->nu, .nz = d->nz, .ny = d->ny};
    size_t sizes[6];
    ws_sizes(&dd, d->ntau, d->nw, s->N, sizes);
    double **const parts[] = {&w->Lw, &w->Lv, &w->tau, &w->Abar, &w->bbar, &w->cbar};
    w->block = eilc_alloc_parts(6, sizes, parts);
    eilc_status st = w->block ? s->est.info->ops->create(&s->est.settings, s->est.shared, &w->est)
                              : EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        plugin_destroy(w);
        return st;
    }
    memcpy(w->Lw, s->Lw, sizeof(double) * sizes[0]);
    memcpy(w->Lv, s->Lv, sizeof(double) * sizes[1]);
    *ws = w;
    return EILC_OK;
}

static void plugin_silence(void *ws)
{
    plugin_ws *w = ws;
    const eilc_plugin *d = w->s->d;
    memset(w->Lw, 0, sizeof(double) * (size_t)d->nw * (size_t)d->nw);
    memset(w->Lv, 0, sizeof(double) * (size_t)d->ny * (size_t)d->ny);
}

/* A plugin function gave a non-finite value: the runtime error names it and t. */
static eilc_status nonfinite(eilc_error *err, const eilc_plugin *d, const char *fn, long t,
                             const double *x)
{
    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                          "t = %ld: the plugin '%s' returned a non-finite value from %s (at the "
                          "state %s = %g, ...)",
                          t, d->name, fn, d->state_names[0], x[0]);
}

/* The estimator found a non-finite value at t: which of the model's functions gave it? The
 * prediction came from x_hat(t-1|t-1) and tau(t-1) (recorded); the update evaluates h, dh/dx
 * at the prediction. Replaces the estimator's message when one of them is not finite. */
static void diagnose_estimator(const plugin_ws *w, const eilc_trial_record *rec, long t,
                               eilc_error *err)
{
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const int nx = d->nx;
    if (t == 0 || (s->est.info->flags & EILC_EST_TRUTH))
        return;
    const double *xh = rec->xhat + (size_t)nx * (size_t)(t - 1);
    const double *tau = w->tau + (size_t)d->ntau * (size_t)(t - 1);
    const double zero[DIM] = {0};
    double xp[DIM], y[DIM], J[DIM * DIM];
    const char *fn = NULL;
    eilc_pmodel_step(&s->model, xh, tau, zero, xp);
    if (!eilc_all_finite(xp, nx)) {
        fn = "f (the time update from t - 1)";
    } else {
        eilc_pmodel_jac(&s->model, xh, tau, zero, J, NULL, NULL);
        if (!eilc_all_finite(J, nx * nx))
            fn = d->f_x ? "f_x (the time update from t - 1)" : "f (its central differences)";
    }
    if (!fn) {
        eilc_pmodel_h(&s->model, xp, y);
        eilc_pmodel_hx(&s->model, xp, J);
        if (!eilc_all_finite(y, d->ny))
            fn = "h (the measurement update)";
        else if (!eilc_all_finite(J, d->ny * nx))
            fn = d->h_x ? "h_x (the measurement update)" : "h (its central differences)";
    }
    if (!fn)
        return;
    eilc_error_clear(err); /* the estimator's own message, said more precisely */
    eilc_error_set(err, EILC_STATUS_NONFINITE,
                   "t = %ld: the estimate is not finite: the plugin '%s' returned a non-finite "
                   "value from %s of the estimator's model (at x_hat(t-1|t-1): %s = %g, ...)",
                   t, d->name, fn, d->state_names[0], xh[0]);
}

/* What the ILC sees of an estimate (x_hat, P) at sample t: x_hat recorded (the linearisation
 * runs along it), z_hat = g(x_hat) of the model, Sigma_e = Gz P Gz' (Gz = dg/dx at x_hat, the
 * product made exactly symmetric), the gain when the record keeps it. which: "" or " smoothed",
 * for the message of a non-finite value. */
static eilc_status record_estimate(const plugin_setup *s, const double *xh, const double *P,
                                   const double *K, long t, const char *which,
                                   eilc_trial_record *rec, eilc_error *err)
{
    const eilc_plugin *d = s->d;
    const int nx = d->nx, ny = d->ny, nz = d->nz;
    double Gz[DIM * DIM], GP[DIM * DIM];
    char fn[64];
    memcpy(rec->xhat + (size_t)nx * (size_t)t, xh, sizeof(double) * (size_t)nx);
    if (rec->K && K)
        memcpy(rec->K + (size_t)nx * (size_t)ny * (size_t)t, K,
               sizeof(double) * (size_t)nx * (size_t)ny);
    double *zh = rec->zhat + (size_t)nz * (size_t)t;
    eilc_pmodel_g(&s->model, xh, zh);
    if (!eilc_all_finite(zh, nz)) {
        snprintf(fn, sizeof fn, "g (at the%s estimate)", which);
        return nonfinite(err, d, fn, t, xh);
    }
    if (rec->Sigma) {
        eilc_pmodel_gx(&s->model, xh, Gz);
        eilc_small_mul(nz, nx, nx, Gz, P, GP);
        double *S = rec->Sigma + (size_t)nz * (size_t)nz * (size_t)t;
        eilc_small_mul_nt(nz, nx, nz, GP, Gz, S);
        eilc_small_symmetrize(nz, S);
        if (!eilc_all_finite(S, nz * nz)) {
            snprintf(fn, sizeof fn, "g_x (at the%s estimate)", which);
            return nonfinite(err, d, fn, t, xh);
        }
    }
    return EILC_OK;
}

/* The end of a trial or a replay: the particle filter's figures into rec, and with the smoother
 * the backward pass, after which what the ILC sees is g(x_hat(t|N-1)) with Gz P(t|N-1) Gz', and
 * the linearisation (lifted) runs along x_hat(t|N-1) (as the built-in plants do). */
static eilc_status finish_trial(plugin_ws *w, eilc_trial_record *rec, eilc_error *err)
{
    const plugin_setup *s = w->s;
    const eilc_estimator_ops *est = s->est.info->ops;
    if (est->stats)
        est->stats(w->est, &rec->ess_mean, &rec->resamplings);
    if (s->est.settings.smoother != EILC_SMOOTHER_RTS)
        return EILC_OK;
    eilc_status st = est->smooth(w->est, rec->N, err);
    for (long t = 0; st == EILC_OK && t < rec->N; t++)
        st = record_estimate(s, est->smoothed_mean(w->est, t), est->smoothed_covariance(w->est, t),
                             NULL, t, " smoothed", rec, err);
    return st;
}

/* Sample t of a trial or a replay (SPEC.md §2, step 2): y(t) recorded, the estimator's
 * measurement update (a non-finite estimate traced to the plugin function that gave it), the
 * NIS of the update when nis is given, and what the ILC sees recorded. x: the simulated state
 * (NULL on a log). */
static eilc_status update_and_record(plugin_ws *w, const double *y, const double *x, long t,
                                     double *nis, eilc_trial_record *rec, eilc_error *err)
{
    const plugin_setup *s = w->s;
    const eilc_estimator_ops *est = s->est.info->ops;
    const int ny = s->d->ny;
    if (rec->y)
        memcpy(rec->y + (size_t)ny * (size_t)t, y, sizeof(double) * (size_t)ny);
    const eilc_est_sample sample = {.y = y, .in = NULL, .x = x};
    eilc_status st = est->update(w->est, &sample, t, err);
    if (st == EILC_STATUS_NONFINITE)
        diagnose_estimator(w, rec, t, err);
    if (st != EILC_OK)
        return st;
    if (nis)
        nis[t] = eilc_est_nis(est, w->est, y, ny);
    return record_estimate(s, est->mean(w->est), est->covariance(w->est), est->gain(w->est), t,
                           "", rec, err);
}

/* SPEC.md §2 for a plugin: per sample, draw v(t) (ny normals) then w(t) (nw normals); measure
 * y = h(x) + v; the estimator's measurement update; tau from the controller; the plant step
 * x(t+1) = f(x, tau, w) (after the plugin's own check of its region of validity); the
 * estimator's time update with tau. What the ILC sees: g(x_hat(t|t)) of the model with the
 * covariance Gz P(t|t) Gz' (Gz = dg/dx at x_hat), or g of the true state (oracle). */
static eilc_status plugin_trial(void *ws, const double *r, const double *u, eilc_rng *g,
                                eilc_rng *ge, eilc_trial_record *rec, eilc_error *err)
{
    plugin_ws *w = ws;
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const eilc_estimator_ops *est = s->est.info->ops;
    const int nx = d->nx, ny = d->ny, nz = d->nz, nw = d->nw, ntau = d->ntau, nu = s->nu;
    double x[DIM], xn[DIM], y[DIM], v[DIM], wn[DIM], nrm[DIM], tau[DIM];
    char why[256];
    eilc_controller_state cs;
    eilc_controller_reset(&cs);
    memcpy(x, s->x0, sizeof(double) * (size_t)nx);
    est->reset(w->est, ge);

    for (long t = 0; t < rec->N; t++) {
        /* 1. noise v(t) then w(t); measurement y = h(x) + v */
        for (int i = 0; i < ny; i++)
            nrm[i] = eilc_rng_normal(g);
        eilc_small_mul(ny, ny, 1, w->Lv, nrm, v);
        for (int i = 0; i < nw; i++)
            nrm[i] = eilc_rng_normal(g);
        eilc_small_mul(nw, nw, 1, w->Lw, nrm, wn);
        eilc_pmodel_h(&s->plant, x, y);
        if (!eilc_all_finite(y, ny))
            return nonfinite(err, d, "h", t, x);
        for (int i = 0; i < ny; i++)
            y[i] += v[i];

        /* 2. measurement update -> x_hat(t|t), P(t|t) */
        eilc_status st = update_and_record(w, y, x, t, NULL, rec, err);
        if (st != EILC_OK)
            return st;

        /* 3. the controller */
        eilc_controller_step(&s->ctl, &cs, r + (size_t)nz * (size_t)t, u + (size_t)nu * (size_t)t,
                             y, tau);
        memcpy(w->tau + (size_t)ntau * (size_t)t, tau, sizeof(double) * (size_t)ntau);
        memcpy(rec->x + (size_t)nx * (size_t)t, x, sizeof(double) * (size_t)nx);
        eilc_pmodel_g(&s->plant, x, rec->z + (size_t)nz * (size_t)t);
        if (!eilc_all_finite(rec->z + (size_t)nz * (size_t)t, nz))
            return nonfinite(err, d, "g", t, x);

        /* 4. plant step, inside the model's region of validity */
        if (!eilc_all_finite(tau, ntau))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the controller's input tau is not finite (%s = %g)",
                                  t, d->input_names[0], tau[0]);
        if (d->check) {
            why[0] = '\0';
            int bad = 0;
            EILC_PLUGIN_CALLED(d, "check",
                               bad = d->check(x, s->plant.p, s->plant.Ts, why, sizeof why));
            if (bad != 0) {
                why[sizeof why - 1] = '\0';
                return eilc_error_set(err, EILC_STATUS_UNSTABLE, "t = %ld: the plugin '%s': %s",
                                      t, d->name, why);
            }
        }
        eilc_pmodel_step(&s->plant, x, tau, wn, xn);
        if (!eilc_all_finite(xn, nx))
            return nonfinite(err, d, "f", t, x);
        memcpy(x, xn, sizeof(double) * (size_t)nx);

        /* 5. time update with the input the controller applied */
        est->predict(w->est, tau);
    }
    return finish_trial(w, rec, err);
}

/* The trial loop of plugin_trial on a log (plant.h, replay): per sample the estimator's update
 * with the logged y(t), the controller's tau(t) recomputed from the logged y(t) (its integral
 * and previous error carried from sample to sample as in the trial), the time update with tau.
 * The truth is unknown: x and z are NaN (and the plugin's check of its region of validity, a
 * property of the simulated state, is not made). */
static eilc_status plugin_replay(void *ws, const double *r, const double *u, const double *y,
                                 eilc_rng *ge, eilc_trial_record *rec, double *nis,
                                 eilc_error *err)
{
    plugin_ws *w = ws;
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const eilc_estimator_ops *est = s->est.info->ops;
    const int nx = d->nx, ny = d->ny, nz = d->nz, ntau = d->ntau, nu = s->nu;
    double tau[DIM];
    eilc_controller_state cs;
    eilc_controller_reset(&cs);
    est->reset(w->est, ge);
    for (long t = 0; t < rec->N; t++) {
        const double *yt = y + (size_t)ny * (size_t)t;
        eilc_status st = update_and_record(w, yt, NULL, t, nis, rec, err);
        if (st != EILC_OK)
            return st;
        eilc_controller_step(&s->ctl, &cs, r + (size_t)nz * (size_t)t, u + (size_t)nu * (size_t)t,
                             yt, tau);
        memcpy(w->tau + (size_t)ntau * (size_t)t, tau, sizeof(double) * (size_t)ntau);
        for (int i = 0; i < nx; i++)
            rec->x[(size_t)nx * (size_t)t + (size_t)i] = NAN;
        for (int i = 0; i < nz; i++)
            rec->z[(size_t)nz * (size_t)t + (size_t)i] = NAN;
        if (!eilc_all_finite(tau, ntau))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the controller's input tau is not finite (%s = %g)",
                                  t, d->input_names[0], tau[0]);
        est->predict(w->est, tau);
    }
    return finish_trial(w, rec, err);
}

/* The log's measurement columns: the plugin's measurement names ("qm,tool_acc"). */
static void plugin_measurement_names(const eilc_config *cfg, char *buf, size_t cap)
{
    const eilc_plugin *d = desc(cfg);
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < d->ny && o < cap; i++)
        o += (size_t)snprintf(buf + o, cap - o, "%s%s", i ? "," : "", d->meas_names[i]);
}

/* Are the n-entry blocks of a at stride n over N samples all the same? */
static bool constant_blocks(const double *a, size_t n, long N)
{
    for (long t = 1; t < N; t++)
        if (memcmp(a, a + n * (size_t)t, n * sizeof *a) != 0)
            return false;
    return true;
}

/* The loop of model + controller linearised along the estimate (by the separation along the
 * linearisation it equals the loop with the EKF, SPEC.md §3), or along the true state for
 * estimators that see the truth: A, B at (x(t), tau(t), w = 0), H, Gz at x(t). */
static void plugin_lifted(void *ws, const eilc_trial_record *rec, eilc_ltv *sys)
{
    plugin_ws *w = ws;
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const int nx = d->nx, nz = d->nz, ntau = d->ntau, n = s->n, nu = s->nu;
    const double *xs = (s->est.info->flags & EILC_EST_TRUTH) ? rec->x : rec->xhat;
    const double zero[DIM] = {0};
    double A[DIM * DIM], B[DIM * DIM], H[DIM * DIM], Gz[DIM * DIM];
    const size_t sA = (size_t)n * (size_t)n, sB = (size_t)n * (size_t)nu,
                 sC = (size_t)nz * (size_t)n;
    for (long t = 0; t < rec->N; t++) {
        const double *xt = xs + (size_t)nx * (size_t)t, *tt = w->tau + (size_t)ntau * (size_t)t;
        eilc_pmodel_jac(&s->model, xt, tt, zero, A, B, NULL);
        eilc_pmodel_hx(&s->model, xt, H);
        eilc_pmodel_gx(&s->model, xt, Gz);
        eilc_controller_loop(&s->ctl, nx, A, B, H, Gz, w->Abar + sA * (size_t)t,
                             w->bbar + sB * (size_t)t, w->cbar + sC * (size_t)t);
    }
    /* constant B and C are given as such (stride 0), as the built-in plants do */
    *sys = (eilc_ltv){.N = rec->N,
                      .n = n,
                      .nu = nu,
                      .nz = nz,
                      .A = w->Abar,
                      .sA = sA,
                      .B = w->bbar,
                      .sB = constant_blocks(w->bbar, sB, rec->N) ? 0 : sB,
                      .C = w->cbar,
                      .sC = constant_blocks(w->cbar, sC, rec->N) ? 0 : sC,
                      .D = NULL,
                      .sD = 0};
}

/* The traces' columns named after the plugin's outputs (and its inputs, for u with injection
 * input): ",r_q1,r_q2,u_q1,u_q2,z_q1,z_q2,z_hat_q1,z_hat_q2,var_q1,var_q2". The loader allows
 * only letters, digits and '_' in names. */
static void plugin_trace_columns(const eilc_config *cfg, char *buf, size_t cap)
{
    const eilc_plugin *d = desc(cfg);
    const bool input = cfg->injection == EILC_INJECT_INPUT;
    const char *prefix[] = {"r", "u", "z", "z_hat", "var"};
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < 5; k++) {
        const int n = k == 1 && input ? d->ntau : d->nz;
        const char *const *names = k == 1 && input ? d->input_names : d->output_names;
        for (int i = 0; i < n && o < cap; i++)
            o += (size_t)snprintf(buf + o, cap - o, ",%s_%s", prefix[k], names[i]);
    }
    if (o >= cap) { /* long names: the numbered columns instead of a cut header */
        eilc_plant_dims dd;
        plugin_dims(cfg, &dd);
        eilc_plant_trace_columns(dd.nu, dd.nz, buf, cap);
    }
}

const eilc_plant_ops eilc_plant_plugin_ops = {
    .dims = plugin_dims,
    .workspace_bytes = plugin_workspace_bytes,
    .prepare = plugin_prepare,
    .release = plugin_release,
    .create = plugin_create,
    .destroy = plugin_destroy,
    .silence = plugin_silence,
    .trial = plugin_trial,
    .lifted = plugin_lifted,
    .trace_columns = plugin_trace_columns,
    .replay = plugin_replay,
    .measurement_names = plugin_measurement_names,
};
