/**
 * @file linalg.h
 * @brief Dense linear algebra: column-major storage, small fixed-size kernels, LAPACK wrappers.
 *
 * Every matrix in eilc is column-major with an explicit leading dimension; EILC_AT is the one
 * element-access macro. LAPACK is called only here (BLAS, which has no status, is called where
 * it is used): each wrapper maps its routine's `info` to eilc's codes — info < 0 is a bug
 * (EILC_ERR_BUG) for all; info > 0 means what that routine says: dpotrf not positive definite
 * (EILC_STATUS_NOT_PD), dgesv and zgesv exactly singular (EILC_STATUS_SINGULAR), dsyev and
 * dgeev not converged (EILC_STATUS_NOT_CONVERGED).
 * The small kernels (n <= EILC_SMALL_MAX) serve the per-sample filter and Riccati steps, where
 * a LAPACK call would cost more than the arithmetic; they apply the same checks.
 */
#ifndef EILC_LINALG_H
#define EILC_LINALG_H

#include <math.h>
#include <stddef.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "eilc/error.h"

/** Element (i, j) of a column-major matrix with leading dimension ld. */
#define EILC_AT(a, ld, i, j) ((a)[(size_t)(j) * (size_t)(ld) + (size_t)(i)])

/** Largest dimension the small kernels accept. */
#define EILC_SMALL_MAX 64

/* The small kernels are defined here, inline, so that callers that know their dimensions at
 * compile time (the 4-state joint, the 2-output EKF) get them unrolled and vectorised. */
#if defined(__GNUC__)
#define EILC_SMALL_INLINE static inline __attribute__((always_inline))
#else
#define EILC_SMALL_INLINE static inline
#endif

/** Two doubles computed side by side (GCC/Clang vector extension, SSE2 on x86-64): each lane's
 *  sum, product and quotient are the scalars', rounded the same (no contraction: C11 mode). */
typedef double eilc_pair __attribute__((vector_size(16)));

/** C = A B (m x k times k x n), all packed (ld = rows). C must not alias A or B. */
EILC_SMALL_INLINE void eilc_small_mul(int m, int k, int n, const double *A, const double *B,
                                      double *C)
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

/** C = A B' (m x k times (n x k)'), packed. */
EILC_SMALL_INLINE void eilc_small_mul_nt(int m, int k, int n, const double *A, const double *B,
                                         double *C)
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

/** C = A' B ((k x m)' times k x n), packed. */
EILC_SMALL_INLINE void eilc_small_mul_tn(int m, int k, int n, const double *A, const double *B,
                                         double *C)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < m; i++) {
            double s = 0.0;
            for (int p = 0; p < k; p++)
                s += EILC_AT(A, k, p, i) * EILC_AT(B, k, p, j);
            EILC_AT(C, m, i, j) = s;
        }
}

/** out = U X (nz x cols, packed) for an upper-triangular U (nz x nz, packed; NULL: the
 *  identity, out = X): the error weights' factor applied to a block of outputs. */
EILC_SMALL_INLINE void eilc_small_upper_mul(int nz, int cols, const double *U, const double *X,
                                            double *out)
{
    for (int c = 0; c < cols; c++)
        for (int i = 0; i < nz; i++) {
            double s = U ? 0.0 : EILC_AT(X, nz, i, c);
            if (U)
                for (int k = i; k < nz; k++)
                    s += EILC_AT(U, nz, i, k) * EILC_AT(X, nz, k, c);
            EILC_AT(out, nz, i, c) = s;
        }
}

/** Replace the square matrix A (n x n, packed) by (A + A')/2. */
EILC_SMALL_INLINE void eilc_small_symmetrize(int n, double *A)
{
    for (int j = 0; j < n; j++)
        for (int i = j + 1; i < n; i++) {
            double s = 0.5 * (EILC_AT(A, n, i, j) + EILC_AT(A, n, j, i));
            EILC_AT(A, n, i, j) = s;
            EILC_AT(A, n, j, i) = s;
        }
}

/** True when all n entries of v are finite (no NaN, no Inf). */
/** 2^e exactly, as ldexp(1, e): from its bits when the result is normal (no libm call). */
EILC_SMALL_INLINE double eilc_pow2(int e)
{
    if (e < -1022 || e > 1023)
        return ldexp(1.0, e);
    const uint64_t bits = (uint64_t)(e + 1023) << 52;
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

/** The exponent frexp gives a finite x (0 for 0): from its bits when x is normal. */
EILC_SMALL_INLINE int eilc_frexp_exponent(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    const int biased = (int)((bits >> 52) & 0x7ff);
    if (biased == 0) { /* 0 or subnormal */
        int e;
        (void)frexp(x, &e);
        return e;
    }
    return biased - 1022;
}

EILC_SMALL_INLINE bool eilc_all_finite(const double *v, int n)
{
    /* a double is Inf or NaN when its 11 exponent bits are all set: (e + 1) >> 11 is 1 then,
     * 0 otherwise; or'ed over v without a branch, a loop the compiler vectorises */
    uint64_t special = 0;
    for (int i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &v[i], sizeof bits);
        special |= (((bits >> 52) & 0x7ff) + 1) >> 11;
    }
    return special == 0;
}

/**
 * In-place Cholesky factorisation A = L L' of a packed n x n symmetric matrix (lower triangle
 * read, L written to the lower triangle, strict upper triangle zeroed). Returns EILC_OK or
 * EILC_STATUS_NOT_PD if a pivot is not positive (or not finite).
 */
EILC_SMALL_INLINE eilc_status eilc_small_chol(int n, double *A)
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

/** Solve (L L') X = B for X in place (B: n x nrhs, packed), L from eilc_small_chol. */
EILC_SMALL_INLINE void eilc_small_chol_solve(int n, const double *L, int nrhs, double *B)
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

/**
 * LAPACK dpotrf on the uplo ('L' or 'U') triangle: A = L L' or U'U. Returns EILC_OK,
 * EILC_STATUS_NOT_PD (info > 0; *pivot set to the failing 1-based column if pivot != NULL) or
 * EILC_ERR_BUG (info < 0: an invalid argument).
 */
eilc_status eilc_dpotrf(char uplo, int n, double *A, int lda, int *pivot);

/** LAPACK dpotrs with the factor from eilc_dpotrf: solve A X = B in place. */
eilc_status eilc_dpotrs(char uplo, int n, int nrhs, const double *F, int lda, double *B, int ldb);

/** The 1-norm of a symmetric n x n matrix from its uplo triangle (LAPACK dlansy); work holds n
 *  doubles. For dpocon. */
double eilc_dlansy_1norm(char uplo, int n, const double *A, int lda, double *work);

/** The reciprocal condition number in the 1-norm of A, estimated from its Cholesky factor F (by
 *  eilc_dpotrf on the uplo triangle) and its 1-norm anorm (LAPACK dpocon); work holds 3 n
 *  doubles, iwork n ints. */
eilc_status eilc_dpocon(char uplo, int n, const double *F, int lda, double anorm, double *rcond,
                        double *work, int *iwork);

/** LAPACK dgesv: solve A X = B (n x nrhs) in place by LU with partial pivoting; A is
 *  overwritten by its factors, ipiv holds n pivots. EILC_STATUS_SINGULAR if a pivot is exactly
 *  zero. */
eilc_status eilc_dgesv(int n, int nrhs, double *A, int lda, int *ipiv, double *B, int ldb);

/** LAPACK zgesv: the complex A X = B (n x nrhs) solved in place by LU with partial pivoting; A
 *  is overwritten by its factors, ipiv holds n pivots. EILC_STATUS_SINGULAR if a pivot is
 *  exactly zero. */
eilc_status eilc_zgesv(int n, int nrhs, double _Complex *A, int lda, int *ipiv, double _Complex *B,
                       int ldb);

/** The eigenvalues wr + i wi of a general n x n matrix A (LAPACK dgeev, no vectors; A is
 *  overwritten, work holds lwork >= 4 n doubles). EILC_STATUS_NOT_CONVERGED if the QR algorithm
 *  failed. */
eilc_status eilc_eigenvalues_general(int n, double *A, double *wr, double *wi, double *work,
                                     int lwork);

/** LAPACK dlauum: for uplo 'U', replace the upper triangle of A (holding U) by that of U U';
 *  for 'L', the lower triangle (holding L) by that of L'L. */
eilc_status eilc_dlauum(char uplo, int n, double *A, int lda);

/** Eigenvalues (ascending, into w) of a symmetric n x n matrix A (lower triangle read; A is
 *  left unchanged). Setup-time use: allocates. EILC_STATUS_NOT_CONVERGED if LAPACK dsyev fails
 *  to converge, EILC_ERR_NOMEM, EILC_ERR_BUG on bad arguments. */
eilc_status eilc_sym_eigenvalues(int n, const double *A, double *w);

/** The same without allocating (for use inside the iteration loop): A is overwritten, work
 *  holds lwork >= 3 n doubles. */
eilc_status eilc_sym_eigenvalues_work(int n, double *A, double *w, double *work, int lwork);

/** Eigenvalues (ascending, into w) and eigenvectors (the columns of A, which is overwritten;
 *  its lower triangle is read) of a symmetric n x n matrix, without allocating: work holds
 *  lwork >= 3 n doubles. EILC_STATUS_NOT_CONVERGED if LAPACK dsyev fails to converge. */
eilc_status eilc_sym_eigen_work(int n, double *A, double *w, double *work, int lwork);

/** A factor F (n x n, column-major) with F F' = S for a symmetric positive semidefinite S,
 *  from the eigendecomposition S = V diag(l) V': F = V diag(sqrt(max(l, 0))). Used to draw
 *  correlated noise (covariances may be singular, where Cholesky fails). Setup-time use. */
eilc_status eilc_sym_sqrt(int n, const double *S, double *F);

/** Allocate n doubles, zeroed and 64-byte aligned (for BLAS); free with eilc_free. NULL on
 *  failure or overflow. */
double *eilc_alloc(size_t n);
void eilc_free(void *p);

/**
 * Allocate one zeroed block for several arrays and point parts[i] at sizes[i] doubles of it
 * (STYLE.md: the caller owns memory; compute sizes, allocate once, carve). Returns the block
 * (free it with eilc_free) or NULL.
 */
double *eilc_alloc_parts(size_t count, const size_t *sizes, double **const *parts);

#endif
