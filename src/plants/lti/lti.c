/* A user-defined linear system: the filter's view of it and its lifted system (lti.h). */
#include "plants/lti/lti.h"

#include <math.h>
#include <string.h>

#include "math/linalg.h"

/* ------------------------------------------------------------------------------------------ */
/* The filter's view: f = A x + Bu u + Br r, h = Cy x + Dyu u + Dyr r, in = (u, r)             */

void eilc_lti_next(const eilc_lti_matrices *m, const double *x, const double *in, double *xn)
{
    const double *u = in, *r = in + m->nu;
    eilc_small_mul(m->nx, m->nx, 1, m->A, x, xn);
    for (int i = 0; i < m->nx; i++) {
        double s = 0.0;
        for (int l = 0; l < m->nu; l++)
            s += EILC_AT(m->Bu, m->nx, i, l) * u[l];
        for (int l = 0; l < m->nz; l++)
            s += EILC_AT(m->Br, m->nx, i, l) * r[l];
        xn[i] += s;
    }
}

static void lti_f(const void *ctx, const double *x, const double *in, double *xn)
{
    eilc_lti_next(ctx, x, in, xn);
}

static void lti_jac_f(const void *ctx, const double *x, const double *in, double *F)
{
    (void)x;
    (void)in;
    const eilc_lti_matrices *m = ctx;
    memcpy(F, m->A, sizeof(double) * (size_t)m->nx * (size_t)m->nx);
}

void eilc_lti_output(int rows, int nx, int nu, int nz, const double *C, const double *Du,
                     const double *Dr, const double *x, const double *u, const double *r, double *y)
{
    for (int i = 0; i < rows; i++) {
        double s = 0.0;
        for (int k = 0; k < nx; k++)
            s += EILC_AT(C, rows, i, k) * x[k];
        for (int l = 0; l < nu; l++)
            s += EILC_AT(Du, rows, i, l) * u[l];
        for (int l = 0; l < nz; l++)
            s += EILC_AT(Dr, rows, i, l) * r[l];
        y[i] = s;
    }
}

static void lti_h(const void *ctx, const double *x, const double *in, double *y)
{
    const eilc_lti_matrices *m = ctx;
    eilc_lti_output(m->ny, m->nx, m->nu, m->nz, m->Cy, m->Dyu, m->Dyr, x, in, in + m->nu, y);
}

static void lti_jac_h(const void *ctx, const double *x, const double *in, double *H)
{
    (void)x;
    (void)in;
    const eilc_lti_matrices *m = ctx;
    memcpy(H, m->Cy, sizeof(double) * (size_t)m->ny * (size_t)m->nx);
}

eilc_model eilc_lti_model(const eilc_lti_matrices *m)
{
    return (eilc_model){.nx = m->nx,
                        .ny = m->ny,
                        .nw = m->nw,
                        .nin = m->nu + m->nz,
                        .ctx = m,
                        .f = lti_f,
                        .jac_f = lti_jac_f,
                        .h = lti_h,
                        .jac_h = lti_jac_h,
                        .G = m->G};
}

/* ------------------------------------------------------------------------------------------ */

void eilc_lti_lifted_system(const eilc_lti_matrices *model, long N, eilc_ltv *sys)
{
    bool d_zero = true;
    for (int i = 0; i < model->nz * model->nu; i++)
        if (model->Dzu[i] != 0.0)
            d_zero = false;
    *sys = (eilc_ltv){.N = N,
                      .n = model->nx,
                      .nu = model->nu,
                      .nz = model->nz,
                      .A = model->A,
                      .sA = 0,
                      .B = model->Bu,
                      .sB = 0,
                      .C = model->Cz,
                      .sC = 0,
                      .D = d_zero ? NULL : model->Dzu,
                      .sD = 0};
}
