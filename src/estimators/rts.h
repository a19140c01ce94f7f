/**
 * @file rts.h
 * @brief The Rauch–Tung–Striebel smoother (`estimator.smoother: rts`): the backward pass over
 *        the history a Kalman filter (or an EKF: the extended RTS smoother) recorded during one
 *        trial.
 *
 * During the trial the filter records, for t = 0..N-1, x_hat(t|t), P(t|t) after its
 * measurement update and F(t), x_hat(t+1|t), P(t+1|t) after its time update (F(t): the
 * Jacobian of f at (x_hat(t|t), input(t)), the one the EKF used). After the trial
 * eilc_rts_smooth runs, for t = N-2 … 0,
 *
 *     C(t)        = P(t|t) F(t)' P(t+1|t)^-1             (Cholesky solve, never an inverse)
 *     x_hat(t|N-1) = x_hat(t|t) + C(t) (x_hat(t+1|N-1) - x_hat(t+1|t))
 *     P(t|N-1)     = P(t|t) + C(t) (P(t+1|N-1) - P(t+1|t)) C(t)'      (symmetrised)
 *
 * starting from x_hat(N-1|N-1), P(N-1|N-1), and overwrites the filtered history with the
 * smoothed one. Memory: (2 nx + 3 nx²) N doubles for the history plus 3 nx² + nx of scratch,
 * all allocated by eilc_rts_alloc; recording and smoothing do not allocate.
 */
#ifndef EILC_RTS_H
#define EILC_RTS_H

#include <stddef.h>

#include "eilc/error.h"

/** estimator.smoother */
typedef enum { EILC_SMOOTHER_NONE, EILC_SMOOTHER_RTS, EILC_SMOOTHER_COUNT } eilc_smoother;

/** The names of estimator.smoother as written in YAML ("none", "rts"). */
extern const char *const eilc_smoother_names[EILC_SMOOTHER_COUNT];

/** The smoother's name ("unknown" if s is not one). */
const char *eilc_smoother_name(eilc_smoother s);

typedef struct {
    int nx;
    long N;    ///< samples the history holds
    double *x; ///< x_hat(t|t), nx per sample; x_hat(t|N-1) after eilc_rts_smooth
    double *P; ///< P(t|t), nx x nx per sample; P(t|N-1) after eilc_rts_smooth
    double *xp, *Pp; ///< x_hat(t+1|t), P(t+1|t) at sample t
    double *F;       ///< F(t), nx x nx at sample t
    /* scratch */
    double *L, *M, *D, *dx;
    double *block;
} eilc_rts;

/** Bytes eilc_rts_alloc takes for nx states and N samples (for the memory check). */
size_t eilc_rts_bytes(int nx, long N);

/** Allocate the history (EILC_ERR_NOMEM); eilc_rts_free is safe on a half-built one. */
eilc_status eilc_rts_alloc(eilc_rts *r, int nx, long N);
void eilc_rts_free(eilc_rts *r);

/** Record x_hat(t|t) and P(t|t) (t < N; later samples are ignored). */
void eilc_rts_filtered(eilc_rts *r, long t, const double *x, const double *P);

/** Record F(t), x_hat(t+1|t) and P(t+1|t) (t < N; later samples are ignored). */
void eilc_rts_predicted(eilc_rts *r, long t, const double *F, const double *x, const double *P);

/**
 * The backward pass over samples 0..N-1 (N <= the allocated N), in place. Returns
 * EILC_STATUS_NOT_PD when P(t+1|t) is not positive definite (Cholesky failed) and
 * EILC_STATUS_NONFINITE when a smoothed value is not finite, with the sample t in *t_fail.
 */
eilc_status eilc_rts_smooth(eilc_rts *r, long N, long *t_fail);

/** x_hat(t|N-1) after eilc_rts_smooth (x_hat(t|t) before). */
static inline const double *eilc_rts_mean(const eilc_rts *r, long t)
{
    return r->x + (size_t)t * (size_t)r->nx;
}

/** P(t|N-1) after eilc_rts_smooth (P(t|t) before). */
static inline const double *eilc_rts_covariance(const eilc_rts *r, long t)
{
    return r->P + (size_t)t * (size_t)r->nx * (size_t)r->nx;
}

#endif
