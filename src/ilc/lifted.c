/* Lifted matrix of a linear time-varying system by impulse propagation (lifted.h). */
#include "ilc/lifted.h"

#include <cblas.h>
#include <string.h>

#include "math/linalg.h"

#define SYS_B(s, t) ((s)->B + (size_t)(t) * (s)->sB)
#define SYS_C(s, t) ((s)->C + (size_t)(t) * (s)->sC)
#define SYS_D(s, t) ((s)->D + (size_t)(t) * (s)->sD)

size_t eilc_lifted_work_size(const eilc_ltv *sys)
{
    size_t rows = (size_t)sys->N * (size_t)sys->nu;
    return 2 * rows * (size_t)sys->n + (size_t)sys->nz * ((size_t)sys->n + (size_t)sys->nu);
}

bool eilc_lifted_shape_is_triangular(int nu, int nz, bool has_d)
{
    return nu == nz && (!has_d || nu == 1);
}

bool eilc_lifted_is_triangular(const eilc_ltv *sys)
{
    return eilc_lifted_shape_is_triangular(sys->nu, sys->nz, sys->D != NULL);
}

void eilc_lifted_build_transposed(const eilc_ltv *sys, const double *U, double *Mt, size_t ldmt,
                                  double *work)
{
    const long N = sys->N;
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    const size_t rows_all = (size_t)N * (size_t)nu, snz = (size_t)nz * (size_t)nz;
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    /* X(t): row j nu + l holds xi'(t) of the impulse in input l at sample j (j < t), so that a
     * sample step is one product X(t+1) = X(t) A(t)' over all impulses; ldx = N nu */
    double *X = work, *Xn = work + rows_all * (size_t)n;
    double *UC = Xn + rows_all * (size_t)n, *UD = UC + (size_t)nz * (size_t)n;
    const int ldx = (int)rows_all;

    for (long t = 0; t < N; t++) {
        const int rows = (int)((size_t)t * (size_t)nu); /* impulses j < t */
        const double *Ut = U ? U + (size_t)t * snz : NULL;
        double *col = Mt + (size_t)t * (size_t)nz * ldmt;

        /* output block t: Mt[j nu + l, t nz + i] = (U(t) C(t) xi_jl(t))_i for j < t ... */
        eilc_small_upper_mul(nz, n, Ut, SYS_C(sys, t), UC);
        if (rows > 0)
            cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, rows, nz, n, 1.0, X, ldx, UC, nz,
                        0.0, col, (int)ldmt);
        /* ... U(t) D(t) at j = t (direct feedthrough), 0 for j > t (causality) */
        if (sys->D)
            eilc_small_upper_mul(nz, nu, Ut, SYS_D(sys, t), UD);
        for (int i = 0; i < nz; i++) {
            double *c = col + (size_t)i * ldmt;
            for (int l = 0; l < nu; l++)
                c[rows + l] = sys->D ? EILC_AT(UD, nz, i, l) : 0.0;
            memset(c + rows + nu, 0, sizeof(double) * (rows_all - (size_t)rows - (size_t)nu));
        }
        if (t + 1 == N)
            break;

        /* propagate: xi(t+1) = A(t) xi(t) for the old impulses, B(t) e_l for the new ones */
        if (rows > 0)
            cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, rows, n, n, 1.0, X, ldx,
                        eilc_ltv_A(sys, t, &Ab), n, 0.0, Xn, ldx);
        const double *B = SYS_B(sys, t);
        for (int l = 0; l < nu; l++)
            for (int k = 0; k < n; k++)
                Xn[(size_t)k * rows_all + (size_t)(rows + l)] = EILC_AT(B, n, k, l);
        double *sw = X;
        X = Xn;
        Xn = sw;
    }
}

void eilc_ltv_simulate(const eilc_ltv *sys, const double *du, double *dz, double *work)
{
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    double *xi = work, *xn = work + n;
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    memset(xi, 0, sizeof(double) * (size_t)n);
    for (long t = 0; t < sys->N; t++) {
        const double *ut = du + (size_t)t * (size_t)nu;
        double *zt = dz + (size_t)t * (size_t)nz;
        eilc_small_mul(nz, n, 1, SYS_C(sys, t), xi, zt);
        if (sys->D)
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++)
                    zt[i] += EILC_AT(SYS_D(sys, t), nz, i, l) * ut[l];
        eilc_small_mul(n, n, 1, eilc_ltv_A(sys, t, &Ab), xi, xn);
        for (int i = 0; i < n; i++)
            for (int l = 0; l < nu; l++)
                xn[i] += EILC_AT(SYS_B(sys, t), n, i, l) * ut[l];
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
}
