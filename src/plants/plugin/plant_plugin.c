/* A plugin's model as a plant (plant.h, plugin.h): the plugin's dynamics under the configured
 * feedback controller (controller.h), and the closed loop of model and controller linearised
 * along the trial for the ILC (docs/definition.md §3), generic in the sizes. The estimators
 * see the plugin through eilc_model (plugin_model.h); the trial loop that drives it, on a
 * simulation or on a log, is experiment/trial.c. A non-finite value is traced to the plugin
 * function that gave it. */
#include "plants/plant.h"
#include "plants/plugin/controller.h"
#include "plants/plugin/plugin_guard.h"
#include "plants/plugin/plugin_load.h"
#include "plants/plugin/plugin_model.h"
#include "plants/plugin/plugin_settings.h"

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
    double *G;       /* nx x nw: the model's df/dw at (x0, 0, 0), the estimators' constant G */
    double *Lw, *Lv; /* noise factors: w = Lw n, v = Lv n */
    double *block;
    long N;
    int n, nu; /* states and inputs of the linearised loop */
} plugin_setup;

/* One worker's workspace. */
typedef struct {
    const plugin_setup *s;
    eilc_controller_state cs;   /* the controller's memory within a trial */
    double *tau;                /* tau(t) of the last trial, ntau per sample (the linearisation) */
    double *Abar, *bbar, *cbar; /* the linearised loop, per sample */
    double *block;
} plugin_ws;

static const eilc_plugin_settings *settings(const eilc_plant_config *pc)
{
    return pc->settings;
}

static const eilc_plugin *desc(const eilc_plant_config *pc)
{
    return settings(pc)->lib->d;
}

static eilc_controller controller_of(const eilc_plant_config *pc)
{
    const eilc_plugin *d = desc(pc);
    const eilc_plugin_settings *ps = settings(pc);
    eilc_controller c = {.ny = d->ny,
                         .nz = d->nz,
                         .ntau = d->ntau,
                         .Cy = ps->Cy,
                         .Kp = ps->Kp,
                         .Ki = ps->Ki,
                         .Kd = ps->Kd,
                         .Ts = pc->Ts,
                         .injection = ps->injection};
    eilc_controller_init(&c);
    return c;
}

static void plugin_sizes(const eilc_plant_config *pc, bool direct, eilc_plant_sizes *s)
{
    (void)direct;
    const eilc_plugin *d = desc(pc);
    const eilc_controller c = controller_of(pc);
    *s = (eilc_plant_sizes){.nu = eilc_controller_nu(&c),
                            .nz = d->nz,
                            .nx = d->nx,
                            .nxm = d->nx,
                            .ny = d->ny,
                            .nv = d->ny,
                            .nw = d->nw,
                            .nin = d->ntau,
                            .n = d->nx + eilc_controller_states(&c),
                            .has_d = false,
                            .linear = false,
                            .covariance_name = "Gz P(t|t) Gz'",
                            .smoothed_covariance_name = "Gz P(t|N-1) Gz'"};
}

/* Doubles of a workspace's arrays, in the order of plugin_ws. */
static void ws_sizes(int n, int nu, int nz, int ntau, long N, size_t sizes[4])
{
    const size_t sn = (size_t)n, T = (size_t)N;
    sizes[0] = T * (size_t)ntau;
    sizes[1] = T * sn * sn;
    sizes[2] = T * sn * (size_t)nu;
    sizes[3] = T * (size_t)nz * sn;
}

static size_t plugin_workspace_bytes(const eilc_plant_config *pc, bool direct)
{
    eilc_plant_sizes s;
    plugin_sizes(pc, direct, &s);
    size_t sizes[4], total = 0;
    ws_sizes(s.n, s.nu, s.nz, s.nin, pc->N, sizes);
    for (int i = 0; i < 4; i++)
        total += sizes[i];
    return sizeof(plugin_ws) + sizeof(double) * total;
}

static void plugin_release(void *p)
{
    plugin_setup *s = p;
    if (!s)
        return;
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

static eilc_status plugin_prepare(const eilc_plant_config *pc, bool direct, void **setup,
                                  eilc_error *err)
{
    const eilc_plugin *d = desc(pc);
    const eilc_plugin_settings *ps = settings(pc);
    plugin_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    s->d = d;
    s->plant = (eilc_pmodel){.d = d, .p = ps->params, .Ts = pc->Ts};
    s->model = (eilc_pmodel){.d = d, .p = ps->model_params, .Ts = pc->Ts};
    s->ctl = controller_of(pc);
    s->x0 = ps->x0;
    s->N = pc->N;
    eilc_plant_sizes sz;
    plugin_sizes(pc, direct, &sz);
    s->n = sz.n;
    s->nu = sz.nu;
    const size_t sizes[] = {(size_t)d->nx * (size_t)d->nw, (size_t)d->nw * (size_t)d->nw,
                            (size_t)d->ny * (size_t)d->ny};
    double **const parts[] = {&s->G, &s->Lw, &s->Lv};
    if (!(s->block = eilc_alloc_parts(3, sizes, parts))) {
        free(s);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    }
    eilc_status st = noise_factor(d->nw, ps->process_cov, s->Lw);
    if (st == EILC_OK)
        st = noise_factor(d->ny, ps->meas_cov, s->Lv);
    if (st != EILC_OK) {
        plugin_release(s);
        return eilc_error_set(err, st,
                              "cannot factor the plant's noise covariances (LAPACK dsyev: %s)",
                              eilc_strerror(st));
    }
    /* G = df/dw of the model at (x0, tau = 0, w = 0), taken as constant by the estimators */
    const double zero[DIM] = {0};
    eilc_pmodel_jac(&s->model, ps->x0, zero, zero, NULL, NULL, s->G);
    if (!eilc_all_finite(s->G, d->nx * d->nw)) {
        plugin_release(s);
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "the plugin '%s': df/dw at (plant.x0, tau = 0, w = 0) is not "
                              "finite (function %s)",
                              d->name, d->f_w ? "f_w" : "f, by central differences");
    }
    s->model.G = s->G;
    s->plant.G = s->G;
    *setup = s;
    return EILC_OK;
}

static eilc_model plugin_model(const void *setup)
{
    return eilc_pmodel_model(&((const plugin_setup *)setup)->model);
}

static void plugin_noise(const void *setup, const double **Lv, const double **Lw)
{
    const plugin_setup *s = setup;
    *Lv = s->Lv;
    *Lw = s->Lw;
}

static void plugin_destroy(void *p)
{
    plugin_ws *w = p;
    if (!w)
        return;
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
    size_t sizes[4];
    ws_sizes(s->n, s->nu, d->nz, d->ntau, s->N, sizes);
    double **const parts[] = {&w->tau, &w->Abar, &w->bbar, &w->cbar};
    if (!(w->block = eilc_alloc_parts(4, sizes, parts))) {
        plugin_destroy(w);
        return EILC_ERR_NOMEM;
    }
    *ws = w;
    return EILC_OK;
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

static void plugin_start(void *ws, double *x)
{
    plugin_ws *w = ws;
    eilc_controller_reset(&w->cs);
    if (x)
        memcpy(x, w->s->x0, sizeof(double) * (size_t)w->s->d->nx);
}

static eilc_status plugin_measure(void *ws, const double *x, const double *u, const double *r,
                                  long t, double *y, eilc_error *err)
{
    (void)u;
    (void)r;
    const plugin_setup *s = ((const plugin_ws *)ws)->s;
    eilc_pmodel_h(&s->plant, x, y);
    return eilc_all_finite(y, s->d->ny) ? EILC_OK : nonfinite(err, s->d, "h", t, x);
}

/* The configured controller from the measurement y(t); tau(t) is kept for the linearisation */
static void plugin_control(void *ws, const double *r, const double *u, const double *y, long t,
                           double *in)
{
    plugin_ws *w = ws;
    const int ntau = w->s->d->ntau;
    eilc_controller_step(&w->s->ctl, &w->cs, r, u, y, in);
    memcpy(w->tau + (size_t)ntau * (size_t)t, in, sizeof(double) * (size_t)ntau);
}

static eilc_status plugin_output(void *ws, const double *x, const double *u, const double *r,
                                 long t, double *z, eilc_error *err)
{
    (void)u;
    (void)r;
    const plugin_setup *s = ((const plugin_ws *)ws)->s;
    eilc_pmodel_g(&s->plant, x, z);
    return eilc_all_finite(z, s->d->nz) ? EILC_OK : nonfinite(err, s->d, "g", t, x);
}

static eilc_status check_tau(const eilc_plugin *d, const double *tau, long t, eilc_error *err)
{
    if (eilc_all_finite(tau, d->ntau))
        return EILC_OK;
    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                          "t = %ld: the controller's input tau is not finite (%s = %g)", t,
                          d->input_names[0], tau[0]);
}

/* x(t+1) = f(x, tau, w), inside the model's region of validity (the plugin's own check) */
static eilc_status plugin_step(void *ws, const double *x, const double *in, const double *w,
                               long t, double *xn, eilc_error *err)
{
    const plugin_setup *s = ((const plugin_ws *)ws)->s;
    const eilc_plugin *d = s->d;
    eilc_status st = check_tau(d, in, t, err);
    if (st != EILC_OK)
        return st;
    if (d->check) {
        char why[256] = "";
        int bad = 0;
        EILC_PLUGIN_CALLED(d, "check", bad = d->check(x, s->plant.p, s->plant.Ts, why, sizeof why));
        if (bad != 0) {
            why[sizeof why - 1] = '\0';
            return eilc_error_set(err, EILC_STATUS_UNSTABLE, "t = %ld: the plugin '%s': %s", t,
                                  d->name, why);
        }
    }
    eilc_pmodel_step(&s->plant, x, in, w, xn);
    return eilc_all_finite(xn, d->nx) ? EILC_OK : nonfinite(err, d, "f", t, x);
}

static eilc_status plugin_check_input(void *ws, const double *in, long t, eilc_error *err)
{
    return check_tau(((const plugin_ws *)ws)->s->d, in, t, err);
}

/* What the ILC sees of an estimate (x_hat, P): z_hat = g(x_hat) of the model, Sigma_e = Gz P
 * Gz' (Gz = dg/dx at x_hat, the product made exactly symmetric). */
static eilc_status plugin_see(void *ws, const double *xh, const double *P, const double *u,
                              const double *r, long t, bool smoothed, double *zh, double *Sigma,
                              eilc_error *err)
{
    (void)u;
    (void)r;
    const plugin_setup *s = ((const plugin_ws *)ws)->s;
    const eilc_plugin *d = s->d;
    const int nx = d->nx, nz = d->nz;
    const char *which = smoothed ? " smoothed" : "";
    char fn[64];
    eilc_pmodel_g(&s->model, xh, zh);
    if (!eilc_all_finite(zh, nz)) {
        snprintf(fn, sizeof fn, "g (at the%s estimate)", which);
        return nonfinite(err, d, fn, t, xh);
    }
    if (Sigma) {
        double Gz[DIM * DIM], GP[DIM * DIM];
        eilc_pmodel_gx(&s->model, xh, Gz);
        eilc_small_mul(nz, nx, nx, Gz, P, GP);
        eilc_small_mul_nt(nz, nx, nz, GP, Gz, Sigma);
        eilc_small_symmetrize(nz, Sigma);
        if (!eilc_all_finite(Sigma, nz * nz)) {
            snprintf(fn, sizeof fn, "g_x (at the%s estimate)", which);
            return nonfinite(err, d, fn, t, xh);
        }
    }
    return EILC_OK;
}

/* The estimator found a non-finite value at t: which of the model's functions gave it? The
 * prediction came from x_hat(t-1|t-1) and tau(t-1) (recorded); the update evaluates h, dh/dx
 * at the prediction. Replaces the estimator's message when one of them is not finite. */
static bool plugin_diagnose(void *ws, const eilc_trial_record *rec, long t, eilc_error *err)
{
    const plugin_ws *w = ws;
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const int nx = d->nx;
    if (t == 0 || !rec->xhat)
        return false;
    const double *xh = rec->xhat + (size_t)nx * (size_t)(t - 1);
    const double *tau = w->tau + (size_t)d->ntau * (size_t)(t - 1);
    const double zero[DIM] = {0};
    double xp[DIM], y[DIM], A[DIM * DIM], B[DIM * DIM], G[DIM * DIM], H[DIM * DIM];
    const char *fn = NULL;
    /* the time update from t - 1 (f, f_x, f_w), the linearisation there (f_tau, g, g_x), the
     * measurement update at t (h, h_x) */
    eilc_pmodel_step(&s->model, xh, tau, zero, xp);
    eilc_pmodel_jac(&s->model, xh, tau, zero, A, B, G);
    if (!eilc_all_finite(xp, nx))
        fn = "f (the time update from t - 1)";
    else if (!eilc_all_finite(A, nx * nx))
        fn = d->f_x ? "f_x (the time update from t - 1)" : "f (its central differences)";
    else if (!eilc_all_finite(G, nx * d->nw))
        fn = d->f_w ? "f_w (the process noise of the time update from t - 1)"
                    : "f (its central differences in w)";
    else if (!eilc_all_finite(B, nx * d->ntau))
        fn = d->f_tau ? "f_tau (the linearisation at t - 1)" : "f (its central differences in tau)";
    if (!fn) {
        eilc_pmodel_g(&s->model, xh, y);
        eilc_pmodel_gx(&s->model, xh, H);
        if (!eilc_all_finite(y, d->nz))
            fn = "g (the controlled output at t - 1)";
        else if (!eilc_all_finite(H, d->nz * nx))
            fn = d->g_x ? "g_x (the linearisation at t - 1)" : "g (its central differences)";
    }
    if (!fn) {
        eilc_pmodel_h(&s->model, xp, y);
        eilc_pmodel_hx(&s->model, xp, H);
        if (!eilc_all_finite(y, d->ny))
            fn = "h (the measurement update)";
        else if (!eilc_all_finite(H, d->ny * nx))
            fn = d->h_x ? "h_x (the measurement update)" : "h (its central differences)";
    }
    if (!fn)
        return false;
    eilc_error_clear(err); /* the first message, said more precisely */
    eilc_error_set(err, EILC_STATUS_NONFINITE,
                   "t = %ld: the plugin '%s' returned a non-finite value from %s of the "
                   "estimator's model (at x_hat(t-1|t-1): %s = %g, ...)",
                   t, d->name, fn, d->state_names[0], xh[0]);
    return true;
}

/* The log's measurement columns: the plugin's measurement names ("qm,tool_acc"). */
static void plugin_measurement_names(const eilc_plant_config *pc, bool direct, char *buf,
                                     size_t cap)
{
    (void)direct;
    const eilc_plugin *d = desc(pc);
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
 * linearisation it equals the loop with the EKF, docs/definition.md §3), or along the true
 * state for estimators that see the truth: A, B at (x(t), tau(t), w = 0), H, Gz at x(t). */
static void plugin_lifted(void *ws, const eilc_trial_record *rec, unsigned flags, eilc_ltv *sys)
{
    plugin_ws *w = ws;
    const plugin_setup *s = w->s;
    const eilc_plugin *d = s->d;
    const int nx = d->nx, nz = d->nz, ntau = d->ntau, n = s->n, nu = s->nu;
    (void)flags;
    const double *xs = rec->xhat; /* for an estimator that sees the truth: x(t) */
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
static void plugin_trace_columns(const eilc_plant_config *pc, char *buf, size_t cap)
{
    const eilc_plugin *d = desc(pc);
    const bool input = settings(pc)->injection == EILC_INJECT_INPUT;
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
        const eilc_controller c = controller_of(pc);
        eilc_plant_trace_columns(eilc_controller_nu(&c), d->nz, buf, cap);
    }
}

const eilc_plant_ops eilc_plant_plugin_ops = {
    .sizes = plugin_sizes,
    .workspace_bytes = plugin_workspace_bytes,
    .prepare = plugin_prepare,
    .release = plugin_release,
    .model = plugin_model,
    .noise = plugin_noise,
    .create = plugin_create,
    .destroy = plugin_destroy,
    .start = plugin_start,
    .measure = plugin_measure,
    .control = plugin_control,
    .output = plugin_output,
    .step = plugin_step,
    .check_input = plugin_check_input,
    .see = plugin_see,
    .diagnose = plugin_diagnose,
    .lifted = plugin_lifted,
    .trace_columns = plugin_trace_columns,
    .measurement_names = plugin_measurement_names,
};
