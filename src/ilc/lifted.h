/**
 * @file lifted.h
 * @brief Linear time-varying systems and their lifted (batch) matrix T (docs/definition.md §3,
 *        paper Appendix A).
 *
 * The system xi(t+1) = A(t) xi(t) + B(t) du(t), dz(t) = C(t) xi(t) + D(t) du(t), xi(0) = 0,
 * t = 0..N-1, maps the super-vector du (N nu) to dz (N nz): dz = T du with block
 * T(t, j) = C(t) A(t-1) ... A(j+1) B(j) for t > j, D(t) for t = j, 0 for t < j. T is built by
 * propagating the impulse responses of all inputs at once, one sample at a time (two small
 * BLAS products per sample, O(N^2 n^2) in all), never from N n x N n batch matrices.
 */
#ifndef EILC_LIFTED_H
#define EILC_LIFTED_H

#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "eilc/error.h"

/** One entry of A(t) that varies in a compact system (eilc_ltv.Av): A(t)[idx] (column-major)
 *  is A0[idx] + sign v(t)[var], with sign +1 or -1. */
typedef struct {
    int idx, var;
    double sign;
} eilc_ltv_term;

/** The largest state dimension of a compact system (eilc_ltv.Av): eilc_ltv_A's buffer. */
#define EILC_LTV_COMPACT_MAX 8

/** A linear time-varying system over a trial. Matrix X(t) is at X + t * sX (column-major,
 *  packed); a stride of 0 means constant over t. D may be NULL (zero). Memory is the owner's.
 *  A(t) may instead be compact, for a system whose A(t) changes in a few entries only (the
 *  joint's linearised loop: 3 numbers per sample instead of 16): then Av holds nAv numbers per
 *  sample v(t), A is the constant part A0 (sA = 0), and A(t) is A0 with the nterms entries of
 *  terms replaced by A0[idx] + sign v(t)[var] (n <= EILC_LTV_COMPACT_MAX). Read A(t) through
 *  eilc_ltv_A, never from A directly. */
typedef struct {
    long N; ///< samples
    int n;  ///< state dimension
    int nu; ///< input dimension
    int nz; ///< output dimension
    const double *A;
    size_t sA; ///< n x n
    const double *Av;            ///< compact A(t): NULL, or nAv numbers per sample
    int nAv, nterms;             ///< numbers per sample, entries that vary
    const eilc_ltv_term *terms;  ///< the entries that vary (nterms)
    /** Optional, with Av: writes A(t)'s entries that vary into a from A0 and v(t), each the
     *  very number its term gives (A0[idx] + sign v[var]), in the system's own code instead of
     *  the loop over terms (a reader forms A(t) once or twice a sample). NULL: the loop. */
    void (*A_form)(const double *A0, const double *v, double *a);
    const double *B;
    size_t sB; ///< n x nu
    const double *C;
    size_t sC; ///< nz x n
    const double *D;
    size_t sD; ///< nz x nu, or NULL
} eilc_ltv;

/** A buffer for eilc_ltv_A, made ready by eilc_ltv_A_begin. */
typedef struct {
    double a[EILC_LTV_COMPACT_MAX * EILC_LTV_COMPACT_MAX];
} eilc_ltv_buf;

/** Make buf ready for eilc_ltv_A of sys: for a compact system, its constant part A0 (once, before
 *  a pass over t; the entries that vary are rewritten by each eilc_ltv_A). */
static inline void eilc_ltv_A_begin(const eilc_ltv *sys, eilc_ltv_buf *buf)
{
    if (sys->Av)
        memcpy(buf->a, sys->A, sizeof(double) * (size_t)sys->n * (size_t)sys->n);
}

/** A(t) of sys: a pointer into sys->A, or, for a compact system, buf (made ready by
 *  eilc_ltv_A_begin, not written by the caller since) holding it. */
static inline const double *eilc_ltv_A(const eilc_ltv *sys, long t, eilc_ltv_buf *buf)
{
    if (!sys->Av)
        return sys->A + (size_t)t * sys->sA;
    const double *v = sys->Av + (size_t)t * (size_t)sys->nAv;
    if (sys->A_form) {
        sys->A_form(sys->A, v, buf->a);
        return buf->a;
    }
    for (int k = 0; k < sys->nterms; k++) {
        const eilc_ltv_term *e = &sys->terms[k];
        buf->a[e->idx] = sys->A[e->idx] + e->sign * v[e->var];
    }
    return buf->a;
}

/** Whether A(t) changes over the trial. */
static inline bool eilc_ltv_A_varies(const eilc_ltv *sys)
{
    return sys->sA != 0 || sys->Av != NULL;
}

/** Doubles of work eilc_lifted_build_transposed needs. */
size_t eilc_lifted_work_size(const eilc_ltv *sys);

/**
 * Build Mt = (U T)', the transpose of the weighted lifted matrix, U = blockdiag(U(0), ...,
 * U(N-1)) with U(t) nz x nz upper triangular at U + t*nz*nz (W(t) = U(t)'U(t) is the error
 * weight; U == NULL means U = I). Mt is (N nu) x (N nz), column-major, leading dimension
 * ldmt >= N nu, caller's memory; row j nu + l is input l at sample j, column t nz + i is output
 * i at sample t. It is block upper triangular (causality): every entry below the block diagonal
 * is written as 0. work: eilc_lifted_work_size(sys) doubles.
 */
void eilc_lifted_build_transposed(const eilc_ltv *sys, const double *U, double *Mt, size_t ldmt,
                                  double *work);

/** True when (U T)' is square and upper triangular (nu == nz and D == 0 or scalar), so that
 *  T'WT can be formed in place by LAPACK dlauum. */
bool eilc_lifted_is_triangular(const eilc_ltv *sys);

/** The same from the sizes alone: nu inputs, nz outputs, a feedthrough D or not. */
bool eilc_lifted_shape_is_triangular(int nu, int nz, bool has_d);

/** dz = T du by simulating the system, O(N n^2); work must hold 2 n doubles. */
void eilc_ltv_simulate(const eilc_ltv *sys, const double *du, double *dz, double *work);

#endif
