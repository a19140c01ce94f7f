/**
 * @file qp.h
 * @brief The constrained norm-optimal ILC update (issue 20): the update of ilc.h / riccati.h
 *        with bounds on the input, its rate and the predicted output — a convex quadratic
 *        program (QP) — its data, settings, the report of a solve and the check every answer
 *        passes. The solvers are qp_riccati.h (O(N) per Newton step) and qp_lifted.h (dense,
 *        for cross-checking); both run the interior-point method of qp_ipm.h.
 *
 * With du = u_{k+1} - u_k, dz = T du (the lifted system of lifted.h, xi(0) = 0), the estimated
 * error e_k, the error weights W(t) = U(t)'U(t), Wu (nu x nu) and lambda, u_{k+1} = u_k + du
 * where du minimises
 *   J(du) = 1/2 sum_t |e_k(t) - dz(t)|^2_W(t) + 1/2 |u_k(t) + du(t)|^2_Wu + 1/2 lambda |du(t)|^2
 * (half the objective of (33), so the same minimiser) subject to, per component,
 *   u_min <= u_{k+1}(t) <= u_max                            t = 0..N-1   (input)
 *   -du_max Ts <= u_{k+1}(t) - u_{k+1}(t-1) <= du_max Ts    t = 1..N-1   (rate, du_max in 1/s)
 *   z_min <= z_hat_k(t) + dz(t) <= z_max                    t = 1..N-1   (predicted output)
 * where z_hat_k is what the ILC sees (e_k = r - z_hat_k). Without bounds this is the
 * unconstrained update exactly. Each bound is a vector per component; absent (NULL) or an
 * infinite entry means no bound on that side.
 *
 * Rows. The solvers and the check see the bounds as rows c_i(du) with lb_i <= c_i <= ub_i, in
 * three blocks of the problem's N: input rows t nu + l, rate rows N nu + t nu + l, output rows
 * 2 N nu + t nz + i (N (2 nu + nz) rows; those of t = 0 in the rate and output blocks have no
 * bounds). The multipliers y of a solve are in this layout, signed: y_i > 0 where the upper
 * bound holds u_{k+1} back, y_i < 0 where the lower one does, 0 elsewhere; they satisfy the KKT
 * conditions of J with the rows.
 */
#ifndef EILC_QP_H
#define EILC_QP_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/error.h"
#include "ilc/lifted.h"

/** The bounds of the update; every pointer is the caller's memory, NULL = absent. */
typedef struct {
    const double *u_min, *u_max; ///< nu: bounds on u_{k+1}(t), units of u (-/+INFINITY: none)
    const double *du_max;        ///< nu: bound on |du/dt| of u_{k+1}, units of u per second, >= 0
    const double *z_min, *z_max; ///< nz: bounds on z_hat_k(t) + dz(t), units of z
    double Ts;                   ///< sample time, s (> 0 when du_max is given)
} eilc_qp_bounds;

/** The data of one constrained update; all the caller's memory, read only. */
typedef struct {
    const eilc_ltv *sys; ///< the lifted system T of the update (as eilc_riccati_update)
    const double *U;     ///< weight factors, nz x nz upper triangular per sample; NULL: W = I
    const double *e;     ///< the estimated error e_k (N nz)
    const double *zhat;  ///< z_hat_k (N nz); read only where z bounds are given (may be NULL else)
    const double *u;     ///< u_k (N nu)
    const double *Wu;    ///< input weight, nu x nu, symmetric positive semidefinite
    double lambda;       ///< lambda >= 0 (Wu + lambda I positive definite)
    eilc_qp_bounds bounds;
} eilc_qp_problem;

/** How a solve proceeds and what its check accepts. */
typedef struct {
    int max_iter;        ///< interior-point iterations at most (default 60)
    double tol;          ///< the method stops when feasibility, stationarity and the relative
                         ///< gap (as in eilc_qp_info) are all below it (default 1e-12)
    double tol_feas;     ///< the check: largest bound violation / the rows' scale (default 1e-9)
    double tol_stat;     ///< the check: stationarity residual / its terms' scale (default 1e-9)
    double tol_gap;      ///< the check: sum |y_i| dist_i / J (default 1e-9)
    double tol_active;   ///< a row counts as active where u_{k+1} is within tol_active x the
                         ///< scale of its kind's rows of one of its bounds (default 1e-7)
    bool polish;         ///< solve the QP with the rows an iterate finds active as equalities
                         ///< (exactly complementary; taken when it passes the check; default true)
    double tol_polish;   ///< polish once the iterate's residuals are below it (default 1e-6)
    bool unconstrained_first; ///< start from the unconstrained update and return it when it meets
                              ///< every bound (default true; false only for tests of the method)
} eilc_qp_settings;

/** What a solve did, for the traces. */
typedef struct {
    int iterations;    ///< interior-point iterations (0: the unconstrained update met every bound)
    long active;       ///< rows at one of their bounds at u_{k+1} (sum of the three below)
    long active_u;     ///< of them, input rows (u_min or u_max), t = 0..N-1, all components
    long active_du;    ///< of them, rate rows (du_max, either sign)
    long active_z;     ///< of them, output rows (z_min or z_max)
    long first_u, first_du, first_z; ///< the first t of an active row of each kind (-1: none)
    double feas;       ///< checked: max over rows of the bound violation / the scale of the rows
                       ///< of its kind (max |value|, |bound|)
    double stat;       ///< checked: |grad J + G'y|_inf / max(|T'W(T du - e)|, |Wu u_{k+1}|,
                       ///< |lambda du|, |G'y|)_inf (G: the rows' matrix)
    double gap;        ///< checked: sum_i |y_i| dist_i / J(du), dist_i = distance of row i to
                       ///< the bound its multiplier belongs to (bounds the suboptimality of J)
    double J;          ///< J(du) at the answer
} eilc_qp_info;

/** The defaults above. */
void eilc_qp_settings_default(eilc_qp_settings *set);

/* The method (qp_ipm.h): the unconstrained update first; if it breaks a bound, Mehrotra
 * predictor-corrector iterations from it (one factor, two solves each), a polish on the
 * active set once the residuals are below tol_polish (the answer when it passes the check),
 * else iterations down to tol; every answer passes eilc_qp_check before it is returned. */

/** Names of the bounds as they appear in messages (and the configuration). */
extern const char *const eilc_qp_bound_names[5]; /* u_min u_max du_max z_min z_max */

/**
 * Check the bounds before any work, one message line per rule broken (a NaN, u_min > u_max,
 * du_max < 0 or NaN, z_min > z_max, du_max without Ts > 0), naming the bound and component.
 * Returns EILC_OK or EILC_ERR_CONFIG.
 */
eilc_status eilc_qp_bounds_check(const eilc_qp_bounds *b, int nu, int nz, eilc_error *err);

/** True when some component of b has a finite bound (else the update is unconstrained). */
bool eilc_qp_bounds_any(const eilc_qp_bounds *b, int nu, int nz);

/** Rows of the layout for a workspace of N samples: N (2 nu + nz). */
long eilc_qp_rows(long N, int nu, int nz);

/** Doubles of work eilc_qp_check needs. */
size_t eilc_qp_check_work_size(long N, int n, int nu, int nz);

/**
 * The check every answer passes, by simulating the system (independent of the solver's
 * factors and residuals): for u_next (N nu) and multipliers y (the rows of N = qp->sys->N
 * samples), computes feas, stat, gap and J into info (and the active counts), and
 * returns EILC_OK when feas <= tol_feas, stat <= tol_stat, gap <= tol_gap and every y_i has the
 * sign of a finite bound; otherwise EILC_STATUS_QP_NOT_CONVERGED with a message naming the
 * bound (and component) and the first t where the check fails, or EILC_STATUS_NONFINITE.
 * work: eilc_qp_check_work_size doubles.
 */
eilc_status eilc_qp_check(const eilc_qp_problem *qp, const double *u_next, const double *y,
                          const eilc_qp_settings *set, eilc_qp_info *info, double *work,
                          eilc_error *err);

#endif
