/* A plugin's model as a discrete-time system (plugin_model.h): the integrator, the Jacobians
 * carried through it, central differences where the plugin gives none. */
#include "plants/plugin/plugin_model.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "math/linalg.h"
#include "plants/plugin/plugin_guard.h"

enum { DIM = EILC_PLUGIN_DIM_MAX };

double eilc_pmodel_fd_step(double v)
{
    /* balances the O(h^2) truncation error of a central difference against its O(eps/h)
     * rounding error: h ~ eps^(1/3) relative to the component (absolute near 0) */
    return cbrt(DBL_EPSILON) * fmax(fabs(v), 1.0);
}

bool eilc_pmodel_analytic(const eilc_plugin *d)
{
    return d->f_x && d->f_tau && d->f_w && d->h_x && d->g_x;
}

/* One RK4 step of length h from xs (k: work). */
static void rk4(const eilc_pmodel *m, const double *xs, const double *tau, const double *w,
                double h, double *out)
{
    const int nx = m->d->nx;
    double k[DIM], xi[DIM];
    memcpy(out, xs, sizeof(double) * (size_t)nx);
    memcpy(xi, xs, sizeof(double) * (size_t)nx);
    for (int q = 0; q < 4; q++) {
        EILC_PLUGIN_CALLED(m->d, "f", m->d->f(xi, tau, w, m->p, m->Ts, k));
        const double c = (q == 0 || q == 3) ? h / 6.0 : h / 3.0, a = q < 2 ? 0.5 * h : h;
        for (int i = 0; i < nx; i++) {
            out[i] += c * k[i];
            xi[i] = xs[i] + a * k[i];
        }
    }
}

void eilc_pmodel_step(const eilc_pmodel *m, const double *x, const double *tau, const double *w,
                      double *xn)
{
    const eilc_plugin *d = m->d;
    const int nx = d->nx;
    if (d->time == EILC_PLUGIN_DISCRETE) {
        EILC_PLUGIN_CALLED(d, "f", d->f(x, tau, w, m->p, m->Ts, xn));
    } else if (d->integrator == EILC_PLUGIN_EULER) {
        /* x(t+1) = x + Ts f~(x, tau, w) */
        double xdot[DIM];
        EILC_PLUGIN_CALLED(d, "f", d->f(x, tau, w, m->p, m->Ts, xdot));
        for (int i = 0; i < nx; i++)
            xn[i] = x[i] + m->Ts * xdot[i];
    } else {
        double xs[DIM];
        const double h = m->Ts / d->substeps;
        memcpy(xs, x, sizeof(double) * (size_t)nx);
        for (int s = 0; s < d->substeps; s++) {
            rk4(m, xs, tau, w, h, xn);
            memcpy(xs, xn, sizeof(double) * (size_t)nx);
        }
    }
}

/* The argument `which` (0 x, 1 tau, 2 w): its size, the plugin's partial derivative of f. */
static int arg_size(const eilc_plugin *d, int which)
{
    return which == 0 ? d->nx : which == 1 ? d->ntau : d->nw;
}

static eilc_plugin_dyn_fn arg_partial(const eilc_plugin *d, int which)
{
    return which == 0 ? d->f_x : which == 1 ? d->f_tau : d->f_w;
}

static const char *arg_partial_name(int which)
{
    return which == 0 ? "f_x" : which == 1 ? "f_tau" : "f_w";
}

/* The step F (rate false) or, for a continuous plugin, its own f = dx/dt (rate true). */
static void eval_f(const eilc_pmodel *m, bool rate, const double *x, const double *tau,
                   const double *w, double *out)
{
    if (rate)
        EILC_PLUGIN_CALLED(m->d, "f", m->d->f(x, tau, w, m->p, m->Ts, out));
    else
        eilc_pmodel_step(m, x, tau, w, out);
}

/* dF/d(arg) of the step (or df/d(arg) of the rate) by central differences with the steps
 * scale h_j, nx x n. */
static void fd_step_scaled(const eilc_pmodel *m, bool rate, const double *x, const double *tau,
                           const double *w, int which, double scale, double *J)
{
    const int nx = m->d->nx, n = arg_size(m->d, which);
    double v[3][DIM], fp[DIM], fm[DIM];
    memcpy(v[0], x, sizeof(double) * (size_t)nx);
    memcpy(v[1], tau, sizeof(double) * (size_t)m->d->ntau);
    memcpy(v[2], w, sizeof(double) * (size_t)m->d->nw);
    double *a = v[which];
    for (int j = 0; j < n; j++) {
        const double a0 = a[j], h = scale * eilc_pmodel_fd_step(a0);
        const double ap = a0 + h, am = a0 - h; /* the steps actually taken */
        a[j] = ap;
        eval_f(m, rate, v[0], v[1], v[2], fp);
        a[j] = am;
        eval_f(m, rate, v[0], v[1], v[2], fm);
        a[j] = a0;
        for (int i = 0; i < nx; i++)
            EILC_AT(J, nx, i, j) = (fp[i] - fm[i]) / (ap - am);
    }
}

/* Richardson's extrapolation of two central differences, (4 D(h/2) - D(h)) / 3: truncation
 * O(h^4) instead of O(h^2), for the reference of check-model (EILC_PMODEL_FD_RICHARDSON). */
static void richardson(double *J, const double *Jh, size_t n)
{
    for (size_t i = 0; i < n; i++)
        J[i] = (4.0 * J[i] - Jh[i]) / 3.0;
}

static void fd_step(const eilc_pmodel *m, bool rate, const double *x, const double *tau,
                    const double *w, int which, double *J)
{
    if (m->fd != EILC_PMODEL_FD_RICHARDSON) {
        fd_step_scaled(m, rate, x, tau, w, which, 1.0, J);
        return;
    }
    double Jh[DIM * DIM];
    fd_step_scaled(m, rate, x, tau, w, which, 1.0, Jh);
    fd_step_scaled(m, rate, x, tau, w, which, 0.5, J);
    richardson(J, Jh, (size_t)m->d->nx * (size_t)arg_size(m->d, which));
}

void eilc_pmodel_rate_jac(const eilc_pmodel *m, const double *x, const double *tau,
                          const double *w, int which, double *J)
{
    const eilc_plugin_dyn_fn part = arg_partial(m->d, which);
    if (m->fd == EILC_PMODEL_ANALYTIC && part)
        EILC_PLUGIN_CALLED(m->d, arg_partial_name(which), part(x, tau, w, m->p, m->Ts, J));
    else
        fd_step(m, true, x, tau, w, which, J);
}

/* The plugin's partials carried through its integrator: S = dF/d(arg), nx x n. Euler:
 * I + Ts df/dx, Ts df/dtau, Ts df/dw; RK4: the tangent of each stage, dk = df/dx dxi + df/dv. */
static void analytic_step(const eilc_pmodel *m, const double *x, const double *tau,
                          const double *w, int which, double *S)
{
    const eilc_plugin *d = m->d;
    const int nx = d->nx, n = arg_size(d, which);
    const size_t sz = (size_t)nx * (size_t)n;
    eilc_plugin_dyn_fn part = arg_partial(d, which);
    const char *pname = arg_partial_name(which);
    if (d->time == EILC_PLUGIN_DISCRETE) {
        EILC_PLUGIN_CALLED(d, pname, part(x, tau, w, m->p, m->Ts, S));
        return;
    }
    if (d->integrator == EILC_PLUGIN_EULER) {
        EILC_PLUGIN_CALLED(d, pname, part(x, tau, w, m->p, m->Ts, S));
        for (size_t i = 0; i < sz; i++)
            S[i] *= m->Ts;
        if (which == 0)
            for (int i = 0; i < nx; i++)
                EILC_AT(S, nx, i, i) += 1.0;
        return;
    }
    double xs[DIM], xi[DIM], k[DIM], acc[DIM];
    double Ss[DIM * DIM], dXi[DIM * DIM], dk[DIM * DIM], dacc[DIM * DIM], J[DIM * DIM],
        Fv[DIM * DIM];
    const double h = m->Ts / d->substeps;
    memcpy(xs, x, sizeof(double) * (size_t)nx);
    memset(Ss, 0, sizeof(double) * sz);
    if (which == 0)
        for (int i = 0; i < nx; i++)
            EILC_AT(Ss, nx, i, i) = 1.0;
    for (int s = 0; s < d->substeps; s++) {
        memcpy(acc, xs, sizeof(double) * (size_t)nx);
        memcpy(xi, xs, sizeof(double) * (size_t)nx);
        memcpy(dacc, Ss, sizeof(double) * sz);
        memcpy(dXi, Ss, sizeof(double) * sz);
        for (int q = 0; q < 4; q++) {
            EILC_PLUGIN_CALLED(d, "f", d->f(xi, tau, w, m->p, m->Ts, k));
            EILC_PLUGIN_CALLED(d, "f_x", d->f_x(xi, tau, w, m->p, m->Ts, J));
            eilc_small_mul(nx, nx, n, J, dXi, dk);
            if (which != 0) {
                EILC_PLUGIN_CALLED(d, pname, part(xi, tau, w, m->p, m->Ts, Fv));
                for (size_t i = 0; i < sz; i++)
                    dk[i] += Fv[i];
            }
            const double c = (q == 0 || q == 3) ? h / 6.0 : h / 3.0, a = q < 2 ? 0.5 * h : h;
            for (int i = 0; i < nx; i++) {
                acc[i] += c * k[i];
                xi[i] = xs[i] + a * k[i];
            }
            for (size_t i = 0; i < sz; i++) {
                dacc[i] += c * dk[i];
                dXi[i] = Ss[i] + a * dk[i];
            }
        }
        memcpy(xs, acc, sizeof(double) * (size_t)nx);
        memcpy(Ss, dacc, sizeof(double) * sz);
    }
    memcpy(S, Ss, sizeof(double) * sz);
}

/* Can dF/d(arg) come from the plugin? (RK4 carries df/dx through every stage.) */
static bool has_analytic(const eilc_pmodel *m, int which)
{
    const eilc_plugin *d = m->d;
    if (m->fd || !arg_partial(d, which))
        return false;
    return !(d->time == EILC_PLUGIN_CONTINUOUS && d->integrator == EILC_PLUGIN_RK4 && !d->f_x);
}

void eilc_pmodel_jac(const eilc_pmodel *m, const double *x, const double *tau, const double *w,
                     double *A, double *B, double *G)
{
    double *out[3] = {A, B, G};
    for (int which = 0; which < 3; which++) {
        if (!out[which])
            continue;
        if (has_analytic(m, which))
            analytic_step(m, x, tau, w, which, out[which]);
        else
            fd_step(m, false, x, tau, w, which, out[which]);
    }
}

void eilc_pmodel_h(const eilc_pmodel *m, const double *x, double *y)
{
    EILC_PLUGIN_CALLED(m->d, "h", m->d->h(x, m->p, y));
}

void eilc_pmodel_g(const eilc_pmodel *m, const double *x, double *z)
{
    EILC_PLUGIN_CALLED(m->d, "g", m->d->g(x, m->p, z));
}

/* dout/dx of h or g (rows outputs) by central differences with the steps scale h_j. */
static void fd_out_scaled(const eilc_pmodel *m, eilc_plugin_out_fn fn, const char *name, int rows,
                          const double *x, double scale, double *J)
{
    const int nx = m->d->nx;
    double v[DIM], fp[DIM], fm[DIM];
    memcpy(v, x, sizeof(double) * (size_t)nx);
    for (int j = 0; j < nx; j++) {
        const double a0 = v[j], h = scale * eilc_pmodel_fd_step(a0), ap = a0 + h, am = a0 - h;
        v[j] = ap;
        EILC_PLUGIN_CALLED(m->d, name, fn(v, m->p, fp));
        v[j] = am;
        EILC_PLUGIN_CALLED(m->d, name, fn(v, m->p, fm));
        v[j] = a0;
        for (int i = 0; i < rows; i++)
            EILC_AT(J, rows, i, j) = (fp[i] - fm[i]) / (ap - am);
    }
}

static void fd_out(const eilc_pmodel *m, eilc_plugin_out_fn fn, const char *name, int rows,
                   const double *x, double *J)
{
    if (m->fd != EILC_PMODEL_FD_RICHARDSON) {
        fd_out_scaled(m, fn, name, rows, x, 1.0, J);
        return;
    }
    double Jh[DIM * DIM];
    fd_out_scaled(m, fn, name, rows, x, 1.0, Jh);
    fd_out_scaled(m, fn, name, rows, x, 0.5, J);
    richardson(J, Jh, (size_t)rows * (size_t)m->d->nx);
}

void eilc_pmodel_hx(const eilc_pmodel *m, const double *x, double *H)
{
    if (m->d->h_x && !m->fd)
        EILC_PLUGIN_CALLED(m->d, "h_x", m->d->h_x(x, m->p, H));
    else
        fd_out(m, m->d->h, "h", m->d->ny, x, H);
}

void eilc_pmodel_gx(const eilc_pmodel *m, const double *x, double *Gz)
{
    if (m->d->g_x && !m->fd)
        EILC_PLUGIN_CALLED(m->d, "g_x", m->d->g_x(x, m->p, Gz));
    else
        fd_out(m, m->d->g, "g", m->d->nz, x, Gz);
}

/* Adapters to the estimators' model (model.h): in = tau, w = 0. */
static const double zero_w[DIM];

static void model_f(const void *ctx, const double *x, const double *in, double *x_next)
{
    eilc_pmodel_step(ctx, x, in, zero_w, x_next);
}

static void model_jac_f(const void *ctx, const double *x, const double *in, double *F)
{
    eilc_pmodel_jac(ctx, x, in, zero_w, F, NULL, NULL);
}

static void model_h(const void *ctx, const double *x, const double *in, double *y)
{
    (void)in;
    eilc_pmodel_h(ctx, x, y);
}

static void model_jac_h(const void *ctx, const double *x, const double *in, double *H)
{
    (void)in;
    eilc_pmodel_hx(ctx, x, H);
}

eilc_model eilc_pmodel_model(const eilc_pmodel *m)
{
    return (eilc_model){.nx = m->d->nx,
                        .ny = m->d->ny,
                        .nw = m->d->nw,
                        .nin = m->d->ntau,
                        .ctx = m,
                        .f = model_f,
                        .jac_f = model_jac_f,
                        .h = model_h,
                        .jac_h = model_jac_h,
                        .G = m->G};
}
