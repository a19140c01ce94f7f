/* A user-defined linear system: the filter's view of it and its lifted system (lti.h). */
#include "plants/lti/lti.h"

#include <math.h>
#include <string.h>

#include "math/avx2.h"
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

/* f and h over a particle set (structure of arrays, component j of state k at X[j ld + k]): the
 * same operations per state, in the same order, as eilc_lti_next and eilc_lti_output, by rows
 * over all states so that the loops vectorise. out_k = sum_p a_p X_p,k (from 0, p ascending). */
static void row_combination(size_t np, int nx, const double *a, int lda, const double *restrict X,
                            size_t ld, double *restrict out)
{
    for (size_t k = 0; k < np; k++)
        out[k] = 0.0;
    for (int p = 0; p < nx; p++) {
        const double ap = a[(size_t)p * (size_t)lda];
        const double *restrict xp = X + (size_t)p * ld;
        for (size_t k = 0; k < np; k++)
            out[k] += ap * xp[k];
    }
}

/* out_k += c for every state */
static void add_all(size_t np, double c, double *restrict out)
{
    for (size_t k = 0; k < np; k++)
        out[k] += c;
}

EILC_AVX2_CLONES static void lti_f_batch(const void *ctx, long np, const double *X, size_t ld,
                                         const double *in, double *Xn)
{
    const eilc_lti_matrices *m = ctx;
    const double *u = in, *r = in + m->nu;
    for (int i = 0; i < m->nx; i++) {
        /* A x, then the inputs' sum (the same for every state) added once */
        row_combination((size_t)np, m->nx, m->A + i, m->nx, X, ld, Xn + (size_t)i * ld);
        double s = 0.0;
        for (int l = 0; l < m->nu; l++)
            s += EILC_AT(m->Bu, m->nx, i, l) * u[l];
        for (int l = 0; l < m->nz; l++)
            s += EILC_AT(m->Br, m->nx, i, l) * r[l];
        add_all((size_t)np, s, Xn + (size_t)i * ld);
    }
}

EILC_AVX2_CLONES static void lti_h_batch(const void *ctx, long np, const double *X, size_t ld,
                                         const double *in, double *Y)
{
    const eilc_lti_matrices *m = ctx;
    const double *u = in, *r = in + m->nu;
    for (int i = 0; i < m->ny; i++) {
        /* Cy x, then each input's term added in turn */
        double *yi = Y + (size_t)i * ld;
        row_combination((size_t)np, m->nx, m->Cy + i, m->ny, X, ld, yi);
        for (int l = 0; l < m->nu; l++)
            add_all((size_t)np, EILC_AT(m->Dyu, m->ny, i, l) * u[l], yi);
        for (int l = 0; l < m->nz; l++)
            add_all((size_t)np, EILC_AT(m->Dyr, m->ny, i, l) * r[l], yi);
    }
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
                        .G = m->G,
                        .f_batch = lti_f_batch,
                        .h_batch = lti_h_batch};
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
