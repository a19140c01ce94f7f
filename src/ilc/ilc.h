/**
 * @file ilc.h
 * @brief The estimation-based norm-optimal ILC update, paper eq. (33) / docs/definition.md §3,
 *        solved on the lifted matrices with LAPACK Cholesky. Knows nothing of robots: it takes
 *        Mt = (W^(1/2) T)', the weighted estimated error, u_k and the weights Wu, lambda.
 *
 *   H = T' W T + Wu + lambda I,   u_{k+1} = H^-1 [ (lambda I + T' W T) u_k + T' W e_k ]
 *
 * computed as rhs = lambda u_k + Mt (Mt' u_k + W^(1/2) e_k), H = Mt Mt' + Wu + lambda I, then
 * dpotrf + dpotrs on the upper triangle. When Mt is square and upper triangular (scalar input
 * and output, as for the joint), Mt is built in the workspace's H and turned into H in place by
 * dlauum (N^3/3 flops, one N x N matrix); otherwise H = Mt Mt' by dsyrk. No inverse is formed.
 */
#ifndef EILC_ILC_H
#define EILC_ILC_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/error.h"
#include "ilc/lifted.h"

/** Error weight of (20)/(22): the estimator's covariance, or a constant We. */
typedef enum { EILC_WEIGHTING_COVARIANCE, EILC_WEIGHTING_IDENTITY, EILC_WEIGHTING_COUNT } eilc_weighting;
/** How u_{k+1} is computed: Cholesky on the lifted matrices (33), or the equivalent Riccati
 *  recursion (riccati.h). */
typedef enum { EILC_SOLVER_LIFTED, EILC_SOLVER_RICCATI, EILC_SOLVER_COUNT } eilc_solver;

/** The names of the weightings and solvers as written in YAML, in the order of the enums. */
extern const char *const eilc_weighting_names[EILC_WEIGHTING_COUNT];
extern const char *const eilc_solver_names[EILC_SOLVER_COUNT];

/** The name of w or s ("covariance", "lifted" ...; "unknown" if invalid). */
const char *eilc_weighting_name(eilc_weighting w);
const char *eilc_solver_name(eilc_solver s);

/**
 * Error weights of (20)/(22) for a scalar z, as square roots: wsqrt(t) = sqrt(w(t)) with
 * w(t) = 1/var(t), divided by w(0) when scale is set (covariance weighting), or w(t) = 1
 * (identity, whatever scale).
 * var: the estimator's variance of z(t|t), N entries. Returns EILC_STATUS_NOT_PD if a variance
 * is not positive.
 */
eilc_status eilc_ilc_weights(eilc_weighting weighting, bool scale, long N, const double *var,
                             double *wsqrt);

/**
 * Error weights of (20)/(22) for nz outputs, as factors: W(t) = U(t)'U(t) with U(t) nz x nz upper
 * triangular at U + t nz^2. covariance: W(t) = Sigma_e(t)^-1 (Sigma: N blocks nz x nz), divided
 * by ||Sigma_e(0)^-1||_2 = 1/lambda_min(Sigma_e(0)) when scale is set (for nz = 1: w(t)/w(0), as
 * eilc_ilc_weights); identity: W(t) = We (nz x nz, symmetric positive definite; NULL: I), as
 * given: scale has no effect with identity weights. U(t) = R(t)^-1 for Sigma_e(t) = R(t) R(t)', R
 * upper triangular, by a triangular solve (the weight is defined as an inverse; no general inverse
 * is formed). floor > 0 (ilc.weight_floor, covariance weights only, docs/definition.md §3.4):
 * every eigenvalue of each Sigma_e(t) is first raised to at least floor lambda_max(Sigma_e(0))
 * (for nz = 1: var(t) >= floor var(0)), Sigma_e(0) included; floor = 0: as without it, to the
 * bit. Returns EILC_STATUS_NOT_PD if a Sigma_e(t) or We is not positive definite, or with a floor
 * a Sigma_e(t) is not finite or lambda_max(Sigma_e(0)) <= 0 (*bad_t: its t).
 */
eilc_status eilc_ilc_weight_factors(eilc_weighting weighting, bool scale, double floor, long N,
                                    int nz, const double *Sigma, const double *We, double *U,
                                    long *bad_t);

/** How far the covariance weights Sigma_e(t)^-1 spread over a trial (the diagnosis of an update
 *  that fails on them). Eigenvalues are of the floored Sigma_e(t) when a floor is given. */
typedef struct {
    long t_min;     ///< the sample whose smallest eigenvalue of Sigma_e(t) is the smallest
    double min;     ///< that eigenvalue (<= 0: the weights are undefined there)
    double at0;     ///< the smallest eigenvalue of Sigma_e(0)
    double max;     ///< the largest eigenvalue of any Sigma_e(t)
    double decades; ///< log10(max / min): the decades the weights span (INFINITY if min <= 0)
} eilc_weight_span;

/** A span of the weights, in decades, from which a failing update is blamed on them rather
 *  than on its own terms: half the digits of double precision. */
#define EILC_WEIGHT_SPAN_DECADES 8.0

/** The spread of the weights of Sigma (N blocks nz x nz, lower triangles read) with the floor of
 *  eilc_ilc_weight_factors (0: none), into *s. EILC_STATUS_NONFINITE if a Sigma_e(t) is not
 *  finite, EILC_STATUS_NOT_CONVERGED if an eigenvalue computation failed. No allocation. */
eilc_status eilc_ilc_weight_span(long N, int nz, const double *Sigma, double floor,
                                 eilc_weight_span *s);

/** Workspace of the lifted update for n unknowns (N nu) and m weighted errors (N nz). */
typedef struct {
    long n, m;
    bool triangular; ///< Mt shares H's storage (square upper-triangular Mt)
    bool factored;   ///< H holds the factor of the current Mt: set by the update when the
                     ///< caller sets `reuse`, cleared by the caller when Mt changes
    bool reuse;      ///< T and W are the same every iteration: factor once, then only solve
    double *H;       ///< n x n: the Hessian, then its Cholesky factor (upper)
    double *Mt;      ///< n x m (ld n): where the caller builds (W^(1/2) T)'
    double *v;       ///< m: Mt' u_k + W^(1/2) e_k
    double *w;       ///< n: Mt v
    double *cwork;   ///< 3 n: the condition estimate's work
    int *iwork;      ///< n
    double rcond;    ///< reciprocal condition number (1-norm) of the H last factored
} eilc_ilc_ws;

/** The smallest reciprocal condition number of H the lifted update accepts: below it the
 *  relative error bound cond(H) eps of its solution exceeds 2e-6, and the answer may be wrong
 *  in every digit that matters. (The configurations of this repository have rcond >= 2.7e-6.) */
#define EILC_RCOND_MIN 1e-10

/** What to do about normal equations too ill-conditioned to solve (both solvers' refusal). */
#define EILC_ILL_CONDITIONED_ADVICE                                                                \
    "a floor under the estimator's covariance (ilc.weight_floor, or process noise, "           \
    "estimator.Q > 0) so that the weights Sigma_e^-1 span fewer decades, or unscaled or "         \
    "identity weights"

/** Whether Wu + lambda I (nu x nu) is positive definite, by its Cholesky factor in work (nu^2
 *  doubles): a normal equation that is not positive definite although it is failed on rounding,
 *  not on the weights' values. */
bool eilc_ilc_input_weight_pd(int nu, const double *Wu, double lambda, double *work);

/** Bytes the workspace needs (for the memory check before a run). */
size_t eilc_ilc_ws_bytes(long n, long m, bool triangular);

/** Allocate for n unknowns and m errors; triangular requires m == n (see file comment). */
eilc_status eilc_ilc_ws_alloc(eilc_ilc_ws *ws, long n, long m, bool triangular);
void eilc_ilc_ws_free(eilc_ilc_ws *ws);

/**
 * The lifted update, with (W^(1/2) T)' already in ws->Mt (destroyed when triangular).
 * we: W^(1/2) e_k (m); u: u_k (n); Wu: nu x nu input weight applied to every sample's block;
 * u_next: n (may not alias u). After the Cholesky factorisation the condition of H is estimated
 * (LAPACK dpocon, from its 1-norm): below EILC_RCOND_MIN the update is refused. Returns
 * EILC_STATUS_NOT_PD (H not positive definite, with the failing minor in err),
 * EILC_STATUS_ILL_CONDITIONED (with the condition estimate and what to do), EILC_STATUS_NONFINITE,
 * or EILC_OK.
 */
eilc_status eilc_ilc_update_lifted(eilc_ilc_ws *ws, const double *we, const double *u, int nu,
                                   const double *Wu, double lambda, double *u_next,
                                   eilc_error *err);

/**
 * The joint's loop (4 states, one input, one output, no D): the first two rows of A(t) are those
 * of the Euler-discretised double integrators, qa(t+1) = qa + Ts qa', qm(t+1) = qm + Ts qm'; the
 * torque acts on qm'' alone, B = (0, 0, 0, b); the output is the first state, C = (1, 0, 0, 0).
 * True when every sample of sys has these zeros (checked, never assumed). The kernels for it
 * leave out the products with them: a product x 0 is +-0, and adding +-0 to a sum that starts
 * at +0 and only adds and subtracts (so is never -0) changes nothing, so their answers are the
 * full products' to the bit.
 */
bool eilc_ltv_joint_pattern(const eilc_ltv *sys);
/** The zeros of eilc_ltv_joint_pattern: A(i, j), B(i), C(i). */
#define EILC_JOINT_A_ZERO(i, j)                                                                    \
    (((i) == 0 && ((j) == 1 || (j) == 3)) || ((i) == 1 && ((j) == 0 || (j) == 2)))
#define EILC_JOINT_B_ZERO(i) ((i) < 3)
#define EILC_JOINT_C_ZERO(i) ((i) > 0)

/** A solution whose optimality residual is this many times its rounding floor is refused (a
 *  correct one is within a few hundred; see eilc_ilc_check_optimality). */
#define EILC_OPTIMALITY_RATIO_MAX 1e6

/** Doubles of work eilc_ilc_check_optimality needs for sys. */
size_t eilc_ilc_check_work_size(const eilc_ltv *sys);

/**
 * Check that u_next solves the update of (33) — whichever solver found it — by the optimality
 * condition of its objective
 *   J(u) = sum_t |e_k(t) - dz(t)|^2_W(t) + |u(t)|^2_Wu + lambda |u(t) - u_k(t)|^2,
 *   dz = T du, du = u - u_k.
 * Half its gradient at u_next, for input l at sample j, is
 *   g = -(T e_jl)' W (e_k - T du) + lambda du_jl + (Wu u_next(j))_l,
 * computed by simulating the system — T du, and the impulse response T e_jl — so independently
 * of H, its factor or the Riccati recursion. `samples` components spread over the trial are each
 * compared with the rounding floor of their terms, eps (sum_t |U T e_jl|'|U| (|e_k| + |T du|) +
 * lambda |du_jl| + |Wu| |u_next(j)|). Returns the largest ratio |g| / floor (0 when the gradient
 * is exactly zero) and in *at the sample j where it is largest. U (weight factors, NULL: I), e
 * (N nz), u, u_next (N nu), Wu (nu x nu) as the solvers take them; work:
 * eilc_ilc_check_work_size(sys) doubles.
 */
double eilc_ilc_check_optimality(const eilc_ltv *sys, const double *U, const double *e,
                                 const double *u, const double *u_next, const double *Wu,
                                 double lambda, int samples, long *at, double *work);

/**
 * eilc_ilc_check_optimality with its kernel chosen by the caller: avx2 true (what
 * eilc_ilc_check_optimality passes) takes the AVX2 kernel for a system of the joint's pattern
 * (eilc_ltv_joint_pattern) when it is built and the processor has AVX2 (eilc_ilc_check_avx2),
 * false the portable pass. Both return the same bits (and the same *at); a test compares them.
 */
double eilc_ilc_check_optimality_kernel(const eilc_ltv *sys, const double *U, const double *e,
                                        const double *u, const double *u_next, const double *Wu,
                                        double lambda, int samples, long *at, double *work,
                                        bool avx2);

/** Whether eilc_ilc_check_optimality_kernel's AVX2 kernel is built and the processor has AVX2. */
bool eilc_ilc_check_avx2(void);

#endif
