/* Dense linear algebra kernels and the one place LAPACK is called (linalg.h). */
#include "math/linalg.h"

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* A LAPACK routine's info: < 0 an invalid argument (a bug here), > 0 what `positive` means for
 * that routine. */
static eilc_status lapack_status(lapack_int info, eilc_status positive)
{
    if (info > 0)
        return positive;
    return info < 0 ? EILC_ERR_BUG : EILC_OK;
}

eilc_status eilc_dpotrf(char uplo, int n, double *A, int lda, int *pivot)
{
    lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, uplo, n, A, lda);
    if (pivot)
        *pivot = info > 0 ? (int)info : 0;
    return lapack_status(info, EILC_STATUS_NOT_PD);
}

eilc_status eilc_dpotrs(char uplo, int n, int nrhs, const double *F, int lda, double *B, int ldb)
{
    return lapack_status(LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, uplo, n, nrhs, F, lda, B, ldb),
                         EILC_ERR_BUG);
}

eilc_status eilc_dlauum(char uplo, int n, double *A, int lda)
{
    return lapack_status(LAPACKE_dlauum_work(LAPACK_COL_MAJOR, uplo, n, A, lda), EILC_ERR_BUG);
}

double eilc_dlansy_1norm(char uplo, int n, const double *A, int lda, double *work)
{
    return LAPACKE_dlansy_work(LAPACK_COL_MAJOR, '1', uplo, n, A, lda, work);
}

eilc_status eilc_dpocon(char uplo, int n, const double *F, int lda, double anorm, double *rcond,
                        double *work, int *iwork)
{
    _Static_assert(sizeof(lapack_int) == sizeof(int), "iwork is an int array");
    return lapack_status(
        LAPACKE_dpocon_work(LAPACK_COL_MAJOR, uplo, n, F, lda, anorm, rcond, work, (lapack_int *)iwork),
        EILC_ERR_BUG);
}

eilc_status eilc_dgesv(int n, int nrhs, double *A, int lda, int *ipiv, double *B, int ldb)
{
    _Static_assert(sizeof(lapack_int) == sizeof(int), "ipiv is an int array");
    return lapack_status(
        LAPACKE_dgesv_work(LAPACK_COL_MAJOR, n, nrhs, A, lda, (lapack_int *)ipiv, B, ldb),
        EILC_STATUS_SINGULAR);
}

eilc_status eilc_zgesv(int n, int nrhs, double _Complex *A, int lda, int *ipiv, double _Complex *B,
                       int ldb)
{
    _Static_assert(sizeof(lapack_int) == sizeof(int), "ipiv is an int array");
    _Static_assert(sizeof(lapack_complex_double) == sizeof(double _Complex), "complex layout");
    return lapack_status(LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, nrhs, (lapack_complex_double *)A,
                                            lda, (lapack_int *)ipiv, (lapack_complex_double *)B,
                                            ldb),
                         EILC_STATUS_SINGULAR);
}

eilc_status eilc_eigenvalues_general(int n, double *A, double *wr, double *wi, double *work,
                                     int lwork)
{
    return lapack_status(LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', 'N', n, A, n, wr, wi, NULL, 1,
                                            NULL, 1, work, lwork),
                         EILC_STATUS_NOT_CONVERGED);
}

/* dsyev on a copy of A: eigenvalues into w, eigenvectors into V (if jobz == 'V') */
static eilc_status sym_eig(char jobz, int n, const double *A, double *w, double *V)
{
    double *copy = V ? V : eilc_alloc((size_t)n * (size_t)n);
    if (!copy)
        return EILC_ERR_NOMEM;
    memcpy(copy, A, sizeof(double) * (size_t)n * (size_t)n);
    eilc_status st = lapack_status(LAPACKE_dsyev(LAPACK_COL_MAJOR, jobz, 'L', n, copy, n, w),
                                   EILC_STATUS_NOT_CONVERGED);
    if (!V)
        eilc_free(copy);
    return st;
}

eilc_status eilc_sym_eigenvalues(int n, const double *A, double *w)
{
    return sym_eig('N', n, A, w, NULL);
}

eilc_status eilc_sym_eigenvalues_work(int n, double *A, double *w, double *work, int lwork)
{
    return lapack_status(LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'L', n, A, n, w, work, lwork),
                         EILC_STATUS_NOT_CONVERGED);
}

eilc_status eilc_sym_eigen_work(int n, double *A, double *w, double *work, int lwork)
{
    return lapack_status(LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'L', n, A, n, w, work, lwork),
                         EILC_STATUS_NOT_CONVERGED);
}

eilc_status eilc_sym_sqrt(int n, const double *S, double *F)
{
    double *w = eilc_alloc((size_t)n);
    if (!w)
        return EILC_ERR_NOMEM;
    eilc_status st = sym_eig('V', n, S, w, F);
    /* F = V diag(sqrt(l)): column j of V scaled by sqrt(l_j) (rounding may leave l_j < 0) */
    for (int j = 0; st == EILC_OK && j < n; j++) {
        double s = w[j] > 0.0 ? sqrt(w[j]) : 0.0;
        for (int i = 0; i < n; i++)
            EILC_AT(F, n, i, j) *= s;
    }
    eilc_free(w);
    return st;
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
