/* Dense linear algebra kernels and the one place LAPACK is called (linalg.h). */
#include "eilc/linalg.h"

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void eilc_small_mul(int m, int k, int n, const double *A, const double *B, double *C)
{
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++)
            EILC_AT(C, m, i, j) = 0.0;
        for (int p = 0; p < k; p++) {
            double b = EILC_AT(B, k, p, j);
            for (int i = 0; i < m; i++)
                EILC_AT(C, m, i, j) += EILC_AT(A, m, i, p) * b;
        }
    }
}

void eilc_small_mul_nt(int m, int k, int n, const double *A, const double *B, double *C)
{
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++)
            EILC_AT(C, m, i, j) = 0.0;
        for (int p = 0; p < k; p++) {
            double b = EILC_AT(B, n, j, p);
            for (int i = 0; i < m; i++)
                EILC_AT(C, m, i, j) += EILC_AT(A, m, i, p) * b;
        }
    }
}

void eilc_small_mul_tn(int m, int k, int n, const double *A, const double *B, double *C)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++) {
            double s = 0.0;
            for (int p = 0; p < k; p++)
                s += EILC_AT(A, k, p, i) * EILC_AT(B, k, p, j);
            EILC_AT(C, m, i, j) = s;
        }
}

void eilc_small_symmetrize(int n, double *A)
{
    for (int j = 0; j < n; j++)
        for (int i = j + 1; i < n; i++) {
            double s = 0.5 * (EILC_AT(A, n, i, j) + EILC_AT(A, n, j, i));
            EILC_AT(A, n, i, j) = s;
            EILC_AT(A, n, j, i) = s;
        }
}

eilc_status eilc_small_chol(int n, double *A)
{
    /* Left-looking Cholesky, column by column: L(j,j) = sqrt(A(j,j) - sum_k L(j,k)^2). */
    for (int j = 0; j < n; j++) {
        double d = EILC_AT(A, n, j, j);
        for (int k = 0; k < j; k++)
            d -= EILC_AT(A, n, j, k) * EILC_AT(A, n, j, k);
        if (!(d > 0.0) || !isfinite(d))
            return EILC_STATUS_NOT_PD;
        double ljj = sqrt(d);
        EILC_AT(A, n, j, j) = ljj;
        for (int i = j + 1; i < n; i++) {
            double s = EILC_AT(A, n, i, j);
            for (int k = 0; k < j; k++)
                s -= EILC_AT(A, n, i, k) * EILC_AT(A, n, j, k);
            EILC_AT(A, n, i, j) = s / ljj;
        }
        for (int i = 0; i < j; i++)
            EILC_AT(A, n, i, j) = 0.0;
    }
    return EILC_OK;
}

void eilc_small_chol_solve(int n, const double *L, int nrhs, double *B)
{
    for (int c = 0; c < nrhs; c++) {
        double *b = B + (size_t)c * (size_t)n;
        /* forward: L y = b */
        for (int i = 0; i < n; i++) {
            double s = b[i];
            for (int k = 0; k < i; k++)
                s -= EILC_AT(L, n, i, k) * b[k];
            b[i] = s / EILC_AT(L, n, i, i);
        }
        /* backward: L' x = y */
        for (int i = n - 1; i >= 0; i--) {
            double s = b[i];
            for (int k = i + 1; k < n; k++)
                s -= EILC_AT(L, n, k, i) * b[k];
            b[i] = s / EILC_AT(L, n, i, i);
        }
    }
}

eilc_status eilc_dpotrf_l(int n, double *A, int lda, int *pivot)
{
    lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', n, A, lda);
    if (pivot)
        *pivot = info > 0 ? (int)info : 0;
    if (info > 0)
        return EILC_STATUS_NOT_PD;
    if (info < 0)
        return EILC_ERR_BUG;
    return EILC_OK;
}

eilc_status eilc_dpotrs_l(int n, int nrhs, const double *L, int lda, double *B, int ldb)
{
    lapack_int info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', n, nrhs, L, lda, B, ldb);
    return info == 0 ? EILC_OK : EILC_ERR_BUG;
}

double *eilc_alloc(size_t n)
{
    if (n == 0)
        n = 1;
    if (n > SIZE_MAX / sizeof(double) - 64)
        return NULL;
    size_t bytes = (n * sizeof(double) + 63) / 64 * 64;
    void *p = aligned_alloc(64, bytes);
    if (p)
        memset(p, 0, bytes);
    return p;
}

void eilc_free(void *p)
{
    free(p);
}

double *eilc_alloc_parts(size_t count, const size_t *sizes, double **const *parts)
{
    size_t total = 0;
    for (size_t i = 0; i < count; i++)
        total += sizes[i];
    double *block = eilc_alloc(total);
    if (!block)
        return NULL;
    double *next = block;
    for (size_t i = 0; i < count; i++) {
        *parts[i] = next;
        next += sizes[i];
    }
    return block;
}
