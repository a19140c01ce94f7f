/**
 * @file ekf.h
 * @brief Extended Kalman filter (paper Section 3, docs/definition.md §2 steps 2 and 5).
 *
 * The filter knows nothing of the model: f, F, h, H and G come through eilc_model. The
 * measurement update uses a Cholesky solve for the gain (never an inverse) and the Joseph form
 * for the covariance; covariances are kept exactly symmetric. All storage is allocated by
 * eilc_ekf_alloc(); the per-sample functions do not allocate.
 */
#ifndef EILC_EKF_H
#define EILC_EKF_H

#include <stdbool.h>

#include "eilc/error.h"
#include "estimators/model.h"

typedef struct {
    eilc_model model;
    int nx, ny, nw;
    double *x; ///< current estimate: x_hat(t|t-1) before measure(), x_hat(t|t) after
    double *P; ///< its covariance, nx x nx
    double *K; ///< gain of the last measurement update, nx x ny
    double *Q; ///< process noise covariance, nw x nw (set by the caller)
    double *R; ///< measurement noise covariance, ny x ny (set by the caller)
    /* scratch, carved from one block by eilc_ekf_alloc */
    double *block;
    double *H, *PHt, *S, *HP, *IKH, *T1, *T2, *KR, *yhat, *F, *xn;
    /** The joint's pattern updates run as AVX2 kernels (4 doubles a column) rather than the
     *  portable ones (2 doubles a step): set by eilc_ekf_alloc when the processor has AVX2;
     *  both give the same bits, so a caller (a test) may clear it to run the portable ones. */
    bool avx2;
} eilc_ekf;

/** Bytes eilc_ekf_alloc takes for the model (for the memory check). */
size_t eilc_ekf_bytes(const eilc_model *model);

/** Allocate a filter for the model (Q, R zeroed: fill them). Returns EILC_ERR_NOMEM on failure;
 *  eilc_ekf_free is safe on a half-built filter. */
eilc_status eilc_ekf_alloc(eilc_ekf *ekf, const eilc_model *model);
void eilc_ekf_free(eilc_ekf *ekf);

/** Start a trial: x_hat(0|-1) = x0, P(0|-1) = P0 (nx x nx). */
void eilc_ekf_reset(eilc_ekf *ekf, const double *x0, const double *P0);

/**
 * Measurement update with y (ny) and the known input in (for h; NULL if h ignores it):
 *   S = H P H' + R,  K = P H' S^-1 (Cholesky solve),  x += K (y - h(x)),
 *   P = (I - K H) P (I - K H)' + K R K'  (Joseph form), H = dh/dx at x_hat(t|t-1).
 * Returns EILC_STATUS_NOT_PD if S is not positive definite.
 */
eilc_status eilc_ekf_measure(eilc_ekf *ekf, const double *y, const double *in);

/** Time update: x = f(x, in), P = F P F' + G Q G', F = df/dx at (x_hat(t|t), in). */
void eilc_ekf_predict(eilc_ekf *ekf, const double *in);

#endif
