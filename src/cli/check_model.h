/**
 * @file check_model.h
 * @brief `eilc check-model`: the Jacobians a plugin provides (plugin.h), carried through its
 *        integrator, against central differences of the same discrete map, at states sampled
 *        along a noise-free trial of the configured loop (u = 0).
 *
 * For each matrix M in A = dF/dx, B = dF/dtau, G = dF/dw (of the discrete step F, at w = 0),
 * H = dh/dx and Gz = dg/dx, at each sampled (x(t), tau(t)) with the model's parameters, the
 * normwise relative error max_ij |M_ij - M~_ij| / max(max_ij |M~_ij|, DBL_MIN) against the
 * central-difference M~ (Richardson-extrapolated, plugin_model.h). For A the scale is
 * max(max_ij |A~ - I|, EILC_CHECK_STEP_FLOOR max_ij |A~|): the identity of a step x + ... would
 * hide an error in the rest, and the floor keeps a step that is the identity, or nearly, from
 * being judged against nothing. The worst over the samples is printed per matrix, with its
 * sample and entry. G, which the estimators take as constant, is also
 * compared with its value at (x0, 0, 0) (reported, and held to the same tolerance).
 */
#ifndef EILC_CHECK_MODEL_H
#define EILC_CHECK_MODEL_H

#include <stdio.h>

#include "config/config.h"
#include "eilc/error.h"

/** Default tolerance of `eilc check-model`. */
#define EILC_CHECK_MODEL_TOL 1e-6

/** The least scale of A - I, relative to A (the identity, for a step): a step whose Jacobian
 *  is the identity to within 1e-3 (an integrator, dF/dx = I; a state that changes little in a
 *  sample) is judged against a thousandth of A. The central differences resolve A - I only to
 *  their rounding, about eps^(2/3) ~ 4e-11 of max |A~| (plugin_model.h: h_j = cbrt(eps)
 *  max(|v_j|, 1)), which against A - I = 0 would be a relative error of one or more ("1 vs 1");
 *  against the floor it is about 4e-8, well below the default tolerance. */
#define EILC_CHECK_STEP_FLOOR 1e-3

/** Samples of the trial at which the matrices are compared (at most; all when N is smaller). */
#define EILC_CHECK_MODEL_SAMPLES 50

/** One matrix's result. */
typedef struct {
    const char *name;  ///< "A = dF/dx", ...
    int provided;      ///< the plugin gives it (else the comparison is skipped)
    double worst;      ///< worst relative error over the samples
    long t;            ///< where
    int i, j;          ///< its worst entry there
    double got, want;  ///< the provided value and the central difference there
} eilc_check_entry;

/** The matrices compared. For a continuous plugin also its own f_x, f_tau, f_w against central
 *  differences of f = dx/dt itself (not only through the integrator, where Ts and the identity
 *  make an error in them small): the f_x row's scale is at least EILC_CHECK_STEP_FLOOR / Ts, so
 *  that an error e in df/dx is judged as the error Ts e it makes in A = dF/dx. Rows that do not
 *  apply (the continuous ones of a discrete plugin) have name NULL. */
enum { EILC_CHECK_A, EILC_CHECK_B, EILC_CHECK_G, EILC_CHECK_H, EILC_CHECK_GZ, EILC_CHECK_FX,
       EILC_CHECK_FTAU, EILC_CHECK_FW, EILC_CHECK_GVAR, EILC_CHECK_COUNT };

/**
 * Check cfg's plugin (EILC_ERR_CONFIG if plant.type is not plugin), filling res. A non-finite
 * value along the trial is EILC_STATUS_NONFINITE with t and the function in err.
 */
eilc_status eilc_check_model(const eilc_config *cfg, eilc_check_entry res[EILC_CHECK_COUNT],
                             int *samples, eilc_error *err);

/** `eilc check-model CONFIG.yaml [--tolerance T] [--set KEY=VALUE]...` (argv[0] is
 *  "check-model"): prints the table; EILC_STATUS_MODEL_CHECK when a matrix exceeds T. */
eilc_status eilc_check_model_command(int argc, char **argv);

#endif
