/* The flexible joint as a plant (plant.h): the joint of docs/definition.md §1 under the P
 * controller on the measured motor angle, and the 4-state closed loop linearised along the
 * trial for the ILC (§3, closedloop.h). The trial loop that drives it is experiment/trial.c. */
#include "plants/joint/closedloop.h"
#include "plants/joint/joint.h"
#include "plants/joint/joint_settings.h"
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
    double Lv[4], Lw[1];     /* the plant's noise factors: diag of the standard deviations */
    long N;
} joint_setup;

/* One worker's workspace. */
typedef struct {
    const joint_setup *s;
    double *cl; /* the linearised loop (closedloop.h): compact A, B, C */
    /* the filter's Jacobians taken into cl during the trial being recorded in lin_rec: samples
     * 0 .. lin_taken-1 (joint_linearised) */
    const eilc_trial_record *lin_rec;
    long lin_taken;
} joint_ws;

static void joint_sizes(const eilc_plant_config *pc, bool direct, eilc_plant_sizes *s)
{
    (void)pc;
    (void)direct;
    *s = (eilc_plant_sizes){.nu = 1,
                            .nz = 1,
                            .nx = 4,
                            .nxm = 4,
                            .ny = 2,
                            .nv = 2,
                            .nw = 1,
                            .nin = 1, /* the torque */
                            .n = 4,
                            .has_d = false,
                            .linear = false, /* linearised along each trial */
                            .covariance_name = "P11(t|t)",
                            .smoothed_covariance_name = "P11(t|N-1)"};
}

static size_t joint_workspace_bytes(const eilc_plant_config *pc, bool direct)
{
    (void)direct;
    return sizeof(joint_ws) + sizeof(double) * eilc_closedloop4_size(pc->N);
}

static void joint_release(void *p)
{
    free(p);
}

static eilc_status joint_prepare(const eilc_plant_config *pc, bool direct, void **setup,
                                 eilc_error *err)
{
    (void)direct;
    const eilc_joint_settings *js = pc->settings;
    joint_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    eilc_joint_init(&s->plant, &js->plant, pc->Ts);
    eilc_joint_init(&s->model, &js->model, pc->Ts);
    s->kp = js->kp;
    s->N = pc->N;
    memcpy(s->x0, js->x0, sizeof s->x0);
    /* v = (sd_qm n0, sd_acc n1), w = sd_w n2 (§2: v(t) then w(t)) */
    EILC_AT(s->Lv, 2, 0, 0) = sqrt(js->measurement_noise_var[0]);
    EILC_AT(s->Lv, 2, 1, 1) = sqrt(js->measurement_noise_var[1]);
    s->Lw[0] = sqrt(js->process_noise_var);
    *setup = s;
    return EILC_OK;
}

static eilc_model joint_model(const void *setup)
{
    return eilc_joint_model(&((const joint_setup *)setup)->model);
}

static void joint_noise(const void *setup, const double **Lv, const double **Lw)
{
    const joint_setup *s = setup;
    *Lv = s->Lv;
    *Lw = s->Lw;
}

static void joint_destroy(void *p)
{
    joint_ws *w = p;
    if (!w)
        return;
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
    if (!(w->cl = eilc_alloc(eilc_closedloop4_size(s->N)))) {
        joint_destroy(w);
        return EILC_ERR_NOMEM;
    }
    *ws = w;
    return EILC_OK;
}

static void joint_start(void *ws, double *x)
{
    joint_ws *w = ws;
    w->lin_rec = NULL;
    w->lin_taken = 0;
    if (x)
        memcpy(x, w->s->x0, sizeof w->s->x0);
}

/* y = h(x): the motor encoder and the tool acceleration (no tau term) */
static eilc_status joint_measure(void *ws, const double *x, const double *u, const double *r,
                                 long t, double *y, eilc_error *err)
{
    (void)u;
    (void)r;
    (void)t;
    (void)err;
    eilc_joint_meas(&((const joint_ws *)ws)->s->plant, x, y);
    return EILC_OK;
}

/* §2 step 3: the P controller on the measured motor angle, the ILC signal added to the
 * reference: tau = kp (r + u - y1) */
static void joint_control(void *ws, const double *r, const double *u, const double *y, long t,
                          double *in)
{
    (void)t;
    in[0] = ((const joint_ws *)ws)->s->kp * (r[0] + u[0] - y[0]);
}

static eilc_status joint_output(void *ws, const double *x, const double *u, const double *r,
                                long t, double *z, eilc_error *err)
{
    (void)ws;
    (void)u;
    (void)r;
    (void)t;
    (void)err;
    z[0] = x[0]; /* the arm angle */
    return EILC_OK;
}

/* §2 step 4, guarded: explicit Euler needs k1 + 3 k3 Delta^2 < d/Ts */
static eilc_status joint_step(void *ws, const double *x, const double *in, const double *w,
                              long t, double *xn, eilc_error *err)
{
    const eilc_joint *plant = &((const joint_ws *)ws)->s->plant;
    const double tau = in[0];
    const double stiffness_limit = plant->p.d / plant->Ts;
    const double delta = x[1] - x[0];
    if (!eilc_all_finite(x, 4) || !isfinite(tau))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the simulated state is not finite (qa = %g, qm = %g, "
                              "qa' = %g, qm' = %g, tau = %g)",
                              t, x[0], x[1], x[2], x[3], tau);
    const double ks = eilc_joint_tangent_stiffness(&plant->p, delta);
    if (ks >= stiffness_limit)
        return eilc_error_set(err, EILC_STATUS_UNSTABLE,
                              "t = %ld: deflection Delta = qm - qa = %.6g rad gives a tangent "
                              "stiffness k1 + 3 k3 Delta^2 = %.6g Nm/rad >= d/Ts = %.6g Nm/rad: "
                              "explicit Euler is unstable there (reduce Ts, k3 or the ILC "
                              "step size: a larger lambda)",
                              t, delta, ks, stiffness_limit);
    eilc_joint_step(plant, x, tau + w[0], xn);
    return EILC_OK;
}

/* On a log: the torque recomputed from the logged motor angle is finite. */
static eilc_status joint_check_input(void *ws, const double *in, long t, eilc_error *err)
{
    (void)ws;
    if (isfinite(in[0]))
        return EILC_OK;
    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                          "t = %ld: the controller's torque is not finite (tau = %g)", t, in[0]);
}

/* What the ILC sees: the estimate of qa with its variance P11 */
static eilc_status joint_see(void *ws, const double *xh, const double *P, const double *u,
                             const double *r, long t, bool smoothed, double *zh, double *Sigma,
                             eilc_error *err)
{
    (void)ws;
    (void)u;
    (void)r;
    (void)t;
    (void)smoothed;
    (void)err;
    zh[0] = xh[0];
    if (Sigma)
        Sigma[0] = P[0];
    return EILC_OK;
}

/* motor_only: the measured motor angle taken for the arm angle */
static void joint_measured(void *ws, const double *y, double *zh)
{
    (void)ws;
    zh[0] = y[0];
}

static void joint_measurement_names(const eilc_plant_config *pc, bool direct, char *buf,
                                    size_t cap)
{
    (void)pc;
    (void)direct;
    snprintf(buf, cap, "qm,acc");
}

/* The 4-state loop of model + P controller along the estimate (by the separation along the
 * linearisation it equals the 8-state loop with the EKF, docs/definition.md §3), or along the
 * true state for estimators that see the truth; output qa, or qm for motor_only. */
static void joint_lifted(void *ws, const eilc_trial_record *rec, unsigned flags, eilc_ltv *sys)
{
    joint_ws *w = ws;
    const int output = flags & EILC_EST_MEASURED ? 1 : 0;
    if (w->lin_rec == rec && w->lin_taken == rec->N)
        eilc_closedloop4_finish(&w->s->model, w->s->kp, rec->N, rec->xhat, output, w->cl, sys);
    else {
        w->lin_rec = NULL; /* cl now holds rec's */
        eilc_closedloop4(&w->s->model, w->s->kp, rec->N, rec->xhat, output, w->cl, sys);
    }
}

/* The EKF's F(t) at x_hat(t|t) is the model's df/dx there, the Jacobian the loop's A(t) is
 * made of (eilc_closedloop4): kept, so that lifted need not evaluate the friction again. */
static void joint_linearised(void *ws, const eilc_trial_record *rec, long t, const double *F)
{
    joint_ws *w = ws;
    if (t == 0) {
        w->lin_rec = rec;
        w->lin_taken = 0;
    }
    if (w->lin_rec != rec || t != w->lin_taken)
        return;
    eilc_closedloop4_take(w->cl, t, F);
    w->lin_taken++;
}

static void joint_trace_columns(const eilc_plant_config *pc, char *buf, size_t cap)
{
    (void)pc;
    eilc_plant_trace_columns(1, 1, buf, cap);
}

const eilc_plant_ops eilc_plant_joint_ops = {
    .sizes = joint_sizes,
    .workspace_bytes = joint_workspace_bytes,
    .prepare = joint_prepare,
    .release = joint_release,
    .model = joint_model,
    .noise = joint_noise,
    .create = joint_create,
    .destroy = joint_destroy,
    .start = joint_start,
    .measure = joint_measure,
    .control = joint_control,
    .output = joint_output,
    .step = joint_step,
    .check_input = joint_check_input,
    .see = joint_see,
    .measured = joint_measured,
    .linearised = joint_linearised,
    .lifted = joint_lifted,
    .trace_columns = joint_trace_columns,
    .measurement_names = joint_measurement_names,
};
