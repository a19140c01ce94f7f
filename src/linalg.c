/* Dense linear algebra kernels and the one place LAPACK is called (linalg.h). */
#include "eilc/linalg.h"

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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
