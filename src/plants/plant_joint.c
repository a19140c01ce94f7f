/* The flexible joint as a plant (plant.h): the joint of docs/definition.md §1 under the P
 * controller on the measured motor angle, with its estimator running along (§2), and the 4-state
 * closed loop linearised along the trial for the ILC (§3, closedloop.h). */
#include "plants/closedloop.h"
#include "config/config.h"
#include "estimators/estimator.h"
#include "plants/joint.h"
#include "plants/plant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

/* What every trial of the experiment shares. */
typedef struct {
    eilc_joint plant, model; /* the simulated joint, and what the estimator and T assume */
    double kp;               /* P gain [Nm/rad] */
    double x0[4];            /* plant initial state */
    double w_sd, v_sd[2];    /* standard deviations of the plant's noise */
    double Q[1], R[4], P0[16], xhat0[4]; /* what the estimator assumes */
    eilc_est_params params;              /* ukf and pf keys */
    eilc_est_prepared est;
    long N;
    eilc_smoother smoother; /* estimator.smoother */
} joint_setup;

/* One worker's workspace. */
typedef struct {
    const joint_setup *s;
    void *est;            /* the estimator's instance */
    double w_sd, v_sd[2]; /* the noise of this workspace (silence() zeroes them) */
    double *cl;           /* the linearised loop: A 16 N, B 4, C 4 */
} joint_ws;

static void joint_dims(const eilc_config *cfg, eilc_plant_dims *d)
{
    const eilc_estimator_type e = cfg->estimator_type;
    *d = (eilc_plant_dims){.nu = 1,
                           .nz = 1,
                           .nx = 4,
                           .nxh = 4, /* the EKF's estimate, or the true state */
                           .ny = 2,
                           .n = 4,
                           .has_d = false,
                           .covariance = eilc_estimator_has(e, EILC_EST_COVARIANCE),
                           .constant = false, /* linearised along each trial */
                           .covariance_name = cfg->est_params.smoother == EILC_SMOOTHER_RTS
                                                  ? "P11(t|N-1)"
                                                  : "P11(t|t)",
                           .nmeas = 2};
}

/* The estimator's settings as the setup holds them (the model points into the setup). */
static eilc_est_settings estimator_settings(joint_setup *s)
{
    return (eilc_est_settings){.model = eilc_joint_model(&s->model),
                               .Q = s->Q,
                               .R = s->R,
                               .P0 = s->P0,
                               .x0 = s->xhat0,
                               .nx_true = 4,
                               .smoother = s->smoother,
                               .N = s->N,
                               .params = &s->params};
}

static size_t joint_workspace_bytes(const eilc_config *cfg)
{
    joint_setup s; /* the sizes only: the estimator's are those of the joint's model */
    memset(&s, 0, sizeof s);
    eilc_joint_init(&s.model, &cfg->model_joint, cfg->Ts);
    s.smoother = cfg->est_params.smoother;
    s.N = cfg->N;
    s.params = cfg->est_params;
    eilc_est_settings es = estimator_settings(&s);
    return sizeof(joint_ws) + sizeof(double) * eilc_closedloop4_size(cfg->N) +
           eilc_estimator_get(cfg->estimator_type)->ops->bytes(&es);
}

static void joint_release(void *p)
{
    joint_setup *s = p;
    if (!s)
        return;
    eilc_est_release(&s->est);
    free(s);
}

static eilc_status joint_prepare(const eilc_config *cfg, void **setup, eilc_error *err)
{
    joint_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    eilc_joint_init(&s->plant, &cfg->joint, cfg->Ts);
    eilc_joint_init(&s->model, &cfg->model_joint, cfg->Ts);
    s->kp = cfg->kp;
    s->N = cfg->N;
    s->smoother = cfg->est_params.smoother;
    memcpy(s->x0, cfg->plant_x0, sizeof s->x0);
    s->w_sd = sqrt(cfg->process_noise_var);
    s->v_sd[0] = sqrt(cfg->measurement_noise_var[0]);
    s->v_sd[1] = sqrt(cfg->measurement_noise_var[1]);
    /* the estimator: Q (the torque disturbance), R = diag, P0 = diag, x_hat(0|-1) */
    s->Q[0] = cfg->est_Q;
    EILC_AT(s->R, 2, 0, 0) = cfg->est_R[0];
    EILC_AT(s->R, 2, 1, 1) = cfg->est_R[1];
    for (int i = 0; i < 4; i++)
        EILC_AT(s->P0, 4, i, i) = cfg->est_P0[i];
    memcpy(s->xhat0, cfg->est_x0, sizeof s->xhat0);
    s->params = cfg->est_params;
    eilc_est_settings es = estimator_settings(s);
    eilc_status st = eilc_est_prepare(&s->est, cfg->estimator_type, &es, err);
    if (st != EILC_OK) {
        joint_release(s);
        return st;
    }
    *setup = s;
    return EILC_OK;
}

static void joint_destroy(void *p)
{
    joint_ws *w = p;
    if (!w)
        return;
    if (w->s)
        w->s->est.info->ops->destroy(w->est);
    eilc_free(w->cl);
    free(w);
}

static eilc_status joint_create(const void *setup, void **ws)
{
    const joint_setup *s = setup;
    joint_ws *w = calloc(1, sizeof *w);
    if (!w)
        return EILC_ERR_NOMEM;
    w->s = s;
    w->w_sd = s->w_sd;
    memcpy(w->v_sd, s->v_sd, sizeof w->v_sd);
    w->cl = eilc_alloc(eilc_closedloop4_size(s->N));
    eilc_status st = w->cl ? s->est.info->ops->create(&s->est.settings, s->est.shared, &w->est)
                           : EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        joint_destroy(w);
        return st;
    }
    *ws = w;
    return EILC_OK;
}

static void joint_silence(void *ws)
{
    joint_ws *w = ws;
    w->w_sd = 0.0;
    w->v_sd[0] = w->v_sd[1] = 0.0;
}

/* The end of a trial or a replay: the particle filter's figures into rec, and with the smoother
 * the backward pass, after which what the ILC sees is the smoothed estimate x_hat(t|N-1) and its
 * variance P11(t|N-1), and the linearisation (lifted) runs along x_hat(t|N-1). */
static eilc_status finish_trial(joint_ws *w, eilc_trial_record *rec, eilc_error *err)
{
    const eilc_estimator_ops *est = w->s->est.info->ops;
    if (est->stats)
        est->stats(w->est, &rec->ess_mean, &rec->resamplings);
    if (w->s->smoother != EILC_SMOOTHER_RTS)
        return EILC_OK;
    eilc_status st = est->smooth(w->est, rec->N, err);
    if (st != EILC_OK)
        return st;
    for (long t = 0; t < rec->N; t++) {
        const double *xs = est->smoothed_mean(w->est, t);
        memcpy(rec->xhat + 4 * t, xs, 4 * sizeof(double));
        rec->zhat[t] = xs[0];
        if (rec->Sigma)
            rec->Sigma[t] = est->smoothed_covariance(w->est, t)[0];
    }
    return EILC_OK;
}

/* What the estimator makes of sample t: x_hat(t|t), Sigma_e = P11(t|t), z_hat (the record
 * as the trial fills it). */
static void record_estimate(const eilc_estimator_ops *est, const void *st, bool measured,
                            const double *y, long t, eilc_trial_record *rec)
{
    const double *xh = est->mean(st), *P = est->covariance(st);
    memcpy(rec->xhat + 4 * t, xh, 4 * sizeof(double));
    if (rec->K && est->gain(st))
        memcpy(rec->K + 8 * t, est->gain(st), 8 * sizeof(double));
    if (rec->Sigma)
        rec->Sigma[t] = P[0];
    rec->zhat[t] = measured ? y[0] : xh[0];
}

/* docs/definition.md §2: per sample, in this order, draw v(t) (two normals) then w(t); measure
 * y = h(x) + v; the estimator's measurement update; tau = kp (r + u - y1); plant step
 * x(t+1) = f(x, tau + w), guarded (explicit Euler needs k1 + 3 k3 Delta^2 < d/Ts); the
 * estimator's time update with tau. What the ILC sees: the estimate of qa with its variance
 * P11(t|t), the true qa (oracle), or the measured motor angle (motor_only). */
static eilc_status joint_trial(void *ws, const double *r, const double *u, eilc_rng *g,
                               eilc_rng *ge, eilc_trial_record *rec, eilc_error *err)
{
    joint_ws *w = ws;
    const joint_setup *s = w->s;
    const eilc_joint *plant = &s->plant;
    const eilc_estimator_ops *est = s->est.info->ops;
    const bool measured = (s->est.info->flags & EILC_EST_MEASURED) != 0;
    const double stiffness_limit = plant->p.d / plant->Ts;
    double x[4], y[2];
    memcpy(x, s->x0, sizeof x);
    est->reset(w->est, ge);

    for (long t = 0; t < rec->N; t++) {
        /* 1. noise v(t) (two normals) then w(t); measurement y = h(x) + v */
        double v0 = w->v_sd[0] * eilc_rng_normal(g);
        double v1 = w->v_sd[1] * eilc_rng_normal(g);
        double wt = w->w_sd * eilc_rng_normal(g);
        eilc_joint_meas(plant, x, y);
        y[0] += v0;
        y[1] += v1;
        if (rec->y)
            memcpy(rec->y + 2 * t, y, sizeof y);

        /* 2. measurement update -> x_hat(t|t), P(t|t); h has no tau term */
        const eilc_est_sample sample = {.y = y, .in = NULL, .x = x};
        eilc_status st = est->update(w->est, &sample, t, err);
        if (st != EILC_OK)
            return st;
        record_estimate(est, w->est, measured, y, t, rec);

        /* 3. P controller on the measured motor angle, ILC signal added to the reference */
        double tau = s->kp * (r[t] + u[t] - y[0]);
        memcpy(rec->x + 4 * t, x, sizeof x);
        rec->z[t] = x[0];

        /* 4. plant step, guarded: explicit Euler needs k1 + 3 k3 Delta^2 < d/Ts */
        double delta = x[1] - x[0];
        if (!eilc_all_finite(x, 4) || !isfinite(tau))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the simulated state is not finite (qa = %g, qm = %g, "
                                  "qa' = %g, qm' = %g, tau = %g)",
                                  t, x[0], x[1], x[2], x[3], tau);
        double ks = eilc_joint_tangent_stiffness(&plant->p, delta);
        if (ks >= stiffness_limit)
            return eilc_error_set(
                err, EILC_STATUS_UNSTABLE,
                "t = %ld: deflection Delta = qm - qa = %.6g rad gives a tangent "
                "stiffness k1 + 3 k3 Delta^2 = %.6g Nm/rad >= d/Ts = %.6g Nm/rad: "
                "explicit Euler is unstable there (reduce Ts, k3 or the ILC "
                "step size: a larger lambda)",
                t, delta, ks, stiffness_limit);
        eilc_joint_step(plant, x, tau + wt, x);

        /* 5. time update with the torque the controller applied */
        est->predict(w->est, &tau);
    }
    return finish_trial(w, rec, err);
}

/* The trial loop of joint_trial on a log (plant.h, replay): per sample the estimator's update
 * with the logged y(t) = (qm, acc), tau = kp (r + u - y1) from the logged motor angle, the time
 * update with tau. The truth is unknown: x and z are NaN. */
static eilc_status joint_replay(void *ws, const double *r, const double *u, const double *y,
                                eilc_rng *ge, eilc_trial_record *rec, double *nis,
                                eilc_error *err)
{
    joint_ws *w = ws;
    const joint_setup *s = w->s;
    const eilc_estimator_ops *est = s->est.info->ops;
    const bool measured = (s->est.info->flags & EILC_EST_MEASURED) != 0;
    est->reset(w->est, ge);
    for (long t = 0; t < rec->N; t++) {
        const double *yt = y + 2 * t;
        memcpy(rec->y + 2 * t, yt, 2 * sizeof(double));
        const eilc_est_sample sample = {.y = yt, .in = NULL, .x = NULL};
        eilc_status st = est->update(w->est, &sample, t, err);
        if (st != EILC_OK)
            return st;
        if (nis)
            nis[t] = eilc_est_nis(est, w->est, yt, 2);
        record_estimate(est, w->est, measured, yt, t, rec);
        double tau = s->kp * (r[t] + u[t] - yt[0]);
        for (int i = 0; i < 4; i++)
            rec->x[4 * t + i] = NAN;
        rec->z[t] = NAN;
        if (!isfinite(tau))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the controller's torque is not finite (tau = %g)", t,
                                  tau);
        est->predict(w->est, &tau);
    }
    return finish_trial(w, rec, err);
}

static void joint_measurement_names(const eilc_config *cfg, char *buf, size_t cap)
{
    (void)cfg;
    snprintf(buf, cap, "qm,acc");
}

/* The 4-state loop of model + P controller along the estimate (by the separation along the
 * linearisation it equals the 8-state loop with the EKF, docs/definition.md §3), or along the true
 * state for estimators that see the truth; output qa, or qm for motor_only. */
static void joint_lifted(void *ws, const eilc_trial_record *rec, eilc_ltv *sys)
{
    joint_ws *w = ws;
    const unsigned flags = w->s->est.info->flags;
    eilc_closedloop4(&w->s->model, w->s->kp, rec->N, flags & EILC_EST_TRUTH ? rec->x : rec->xhat,
                     flags & EILC_EST_MEASURED ? 1 : 0, w->cl, sys);
}

static void joint_trace_columns(const eilc_config *cfg, char *buf, size_t cap)
{
    (void)cfg;
    eilc_plant_trace_columns(1, 1, buf, cap);
}

const eilc_plant_ops eilc_plant_joint_ops = {
    .dims = joint_dims,
    .workspace_bytes = joint_workspace_bytes,
    .prepare = joint_prepare,
    .release = joint_release,
    .create = joint_create,
    .destroy = joint_destroy,
    .silence = joint_silence,
    .trial = joint_trial,
    .lifted = joint_lifted,
    .trace_columns = joint_trace_columns,
    .replay = joint_replay,
    .measurement_names = joint_measurement_names,
};
