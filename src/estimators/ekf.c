/* Extended Kalman filter: measurement update (Joseph form) and time update (ekf.h). */
#include "estimators/ekf.h"

#include <string.h>

#include "math/linalg.h"

enum { NPARTS = 16 };

/* The doubles of each array, in the order of the struct:
 * x | P | K | Q | R | H | PHt | S | HP | IKH | T1 | T2 | KR | yhat | F | xn */
static void part_sizes(const eilc_model *model, size_t sizes[NPARTS])
{
    size_t nx = (size_t)model->nx, ny = (size_t)model->ny, nw = (size_t)model->nw;
    const size_t s[NPARTS] = {nx,      nx * nx, nx * ny, nw * nw, ny * ny, ny * nx,
                              nx * ny, ny * ny, ny * nx, nx * nx, nx * nx, nx * nx,
                              nx * ny, ny,      nx * nx, nx};
    memcpy(sizes, s, sizeof s);
}

size_t eilc_ekf_bytes(const eilc_model *model)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(model, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_ekf_alloc(eilc_ekf *ekf, const eilc_model *model)
{
    memset(ekf, 0, sizeof *ekf);
    ekf->model = *model;
    ekf->nx = model->nx;
    ekf->ny = model->ny;
    ekf->nw = model->nw;
    size_t sizes[NPARTS];
    part_sizes(model, sizes);
    double **const parts[NPARTS] = {&ekf->x,   &ekf->P,    &ekf->K,  &ekf->Q,   &ekf->R,  &ekf->H,
                                    &ekf->PHt, &ekf->S,    &ekf->HP, &ekf->IKH, &ekf->T1, &ekf->T2,
                                    &ekf->KR,  &ekf->yhat, &ekf->F,  &ekf->xn};
    ekf->block = eilc_alloc_parts(NPARTS, sizes, parts);
    if (!ekf->block)
        return EILC_ERR_NOMEM;
    return EILC_OK;
}

void eilc_ekf_free(eilc_ekf *ekf)
{
    eilc_free(ekf->block);
    memset(ekf, 0, sizeof *ekf);
}

void eilc_ekf_reset(eilc_ekf *ekf, const double *x0, const double *P0)
{
    memcpy(ekf->x, x0, sizeof(double) * (size_t)ekf->nx);
    memcpy(ekf->P, P0, sizeof(double) * (size_t)ekf->nx * (size_t)ekf->nx);
}

/* The bodies take the dimensions as arguments and are inlined into dispatchers, so that the
 * common sizes (the joint: nx = 4, ny = 2) compile to unrolled code. */
EILC_SMALL_INLINE eilc_status measure(eilc_ekf *ekf, const double *y, const double *in,
                                      const int nx, const int ny)
{
    double *H = ekf->H, *PHt = ekf->PHt, *S = ekf->S, *HP = ekf->HP, *IKH = ekf->IKH;
    double *T1 = ekf->T1, *T2 = ekf->T2, *KR = ekf->KR, *yhat = ekf->yhat;
    double *P = ekf->P, *K = ekf->K;

    /* H = dh/dx at x_hat(t|t-1); innovation covariance S = H P H' + R */
    ekf->model.jac_h(ekf->model.ctx, ekf->x, in, H);
    eilc_small_mul_nt(nx, nx, ny, P, H, PHt);
    eilc_small_mul(ny, nx, ny, H, PHt, S);
    for (int i = 0; i < ny * ny; i++)
        S[i] += ekf->R[i];
    eilc_small_symmetrize(ny, S);

    /* K = P H' S^-1: solve S K' = H P (S symmetric, H P = (P H')') by Cholesky */
    if (eilc_small_chol(ny, S) != EILC_OK)
        return EILC_STATUS_NOT_PD;
    for (int i = 0; i < ny; i++)
        for (int j = 0; j < nx; j++)
            EILC_AT(HP, ny, i, j) = EILC_AT(PHt, nx, j, i);
    eilc_small_chol_solve(ny, S, nx, HP);
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            EILC_AT(K, nx, i, j) = EILC_AT(HP, ny, j, i);

    /* x_hat(t|t) = x_hat(t|t-1) + K (y - h(x_hat(t|t-1))) */
    ekf->model.h(ekf->model.ctx, ekf->x, in, yhat);
    for (int j = 0; j < ny; j++) {
        double innov = y[j] - yhat[j];
        for (int i = 0; i < nx; i++)
            ekf->x[i] += EILC_AT(K, nx, i, j) * innov;
    }

    /* Joseph form: P = (I - K H) P (I - K H)' + K R K' */
    eilc_small_mul(nx, ny, nx, K, H, IKH);
    for (int i = 0; i < nx * nx; i++)
        IKH[i] = -IKH[i];
    for (int i = 0; i < nx; i++)
        EILC_AT(IKH, nx, i, i) += 1.0;
    eilc_small_mul(nx, nx, nx, IKH, P, T1);
    eilc_small_mul_nt(nx, nx, nx, T1, IKH, T2);
    eilc_small_mul(nx, ny, ny, K, ekf->R, KR);
    eilc_small_mul_nt(nx, ny, nx, KR, K, T1);
    for (int i = 0; i < nx * nx; i++)
        P[i] = T2[i] + T1[i];
    eilc_small_symmetrize(nx, P);
    return EILC_OK;
}

eilc_status eilc_ekf_measure(eilc_ekf *ekf, const double *y, const double *in)
{
    if (ekf->nx == 4 && ekf->ny == 2)
        return measure(ekf, y, in, 4, 2);
    return measure(ekf, y, in, ekf->nx, ekf->ny);
}

EILC_SMALL_INLINE void predict(eilc_ekf *ekf, const double *in, const int nx, const int nw)
{
    double *T1 = ekf->T1, *T2 = ekf->T2, *F = ekf->F, *xn = ekf->xn, *P = ekf->P;

    /* F = df/dx at (x_hat(t|t), in), then x_hat(t+1|t) = f(x_hat(t|t), in) */
    ekf->model.jac_f(ekf->model.ctx, ekf->x, in, F);
    ekf->model.f(ekf->model.ctx, ekf->x, in, xn);
    memcpy(ekf->x, xn, sizeof(double) * (size_t)nx);

    /* P(t+1|t) = F P F' + G Q G' */
    eilc_small_mul(nx, nx, nx, F, P, T1);
    eilc_small_mul_nt(nx, nx, nx, T1, F, T2);
    const double *G = ekf->model.G;
    for (int a = 0; a < nw; a++)
        for (int b = 0; b < nw; b++) {
            double q = EILC_AT(ekf->Q, nw, a, b);
            if (q == 0.0)
                continue;
            for (int j = 0; j < nx; j++)
                for (int i = 0; i < nx; i++)
                    EILC_AT(T2, nx, i, j) += EILC_AT(G, nx, i, a) * q * EILC_AT(G, nx, j, b);
        }
    memcpy(P, T2, sizeof(double) * (size_t)nx * (size_t)nx);
    eilc_small_symmetrize(nx, P);
}

void eilc_ekf_predict(eilc_ekf *ekf, const double *in)
{
    if (ekf->nx == 4 && ekf->nw == 1)
        predict(ekf, in, 4, 1);
    else
        predict(ekf, in, ekf->nx, ekf->nw);
}
