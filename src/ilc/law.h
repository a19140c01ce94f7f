/**
 * @file law.h
 * @brief Learning laws: how u_{k+1} is made from u_k and the estimated error e = ē_k the ILC sees
 *        (14), one table of operations per law and the registry of the law's name.
 *
 * With e taken as 0 outside t = 0..N-1 and Qf the Q filter of qfilter.h (the identity when none
 * is set):
 *
 *   norm_optimal  u_{k+1} = Qf[ argmin of (33) ]                              (ilc.h, riccati.h)
 *   pd            u_{k+1}(t) = Qf[ u_k(t) + kp e(t+d) + kd (e(t+d) - e(t+d-1)) ]
 *   gradient      u_{k+1} = Qf[ u_k + beta T'W e ]
 *
 * T is the lifted system of the trial just run (lifted.h) and W = blockdiag(U(t)'U(t)) the error
 * weight of (20)/(22), both exactly those the norm-optimal update uses. A law computes the part
 * inside Qf[...] (its ops->update); eilc_law_update then applies the Q filter and refuses a
 * non-finite u_{k+1} (EILC_STATUS_NONFINITE), whichever law made it.
 *
 * Memory: a law's workspace is made once per worker by ops->create from eilc_law_dims (the sizes
 * and which solvers its cases use) and serves every case of that law; the case's settings and
 * the trial's data come with each update. No update allocates.
 *
 * Adding a law: its module (an eilc_law_ops table and its settings struct in eilc_law_settings),
 * one line in EILC_LAW_LIST, its rules in eilc_law_check, tests.
 */
#ifndef EILC_LAW_H
#define EILC_LAW_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/error.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "ilc/qp.h"

/** Largest nu or nz of a matrix-valued gain of a law (the configuration's EILC_WEIGHT_DIM_MAX;
 *  a scalar gain applies to any size). */
#define EILC_LAW_DIM_MAX 8

/** Largest nu or nz a law takes (the largest of any plant type). */
#define EILC_LAW_SIZE_MAX 64

/** A gain of a law: a scalar (times the identity), or a rows x cols matrix. */
typedef struct {
    int rows, cols; ///< 0 x 0: the scalar `value`; else the matrix M (rows x cols)
    double value;   ///< the scalar gain, when rows == 0
    /** column-major and packed: entry (i, j) at j * rows + i; zero when rows == 0 */
    double M[EILC_LAW_DIM_MAX * EILC_LAW_DIM_MAX];
} eilc_law_gain;

/** Entry (i, j) of gain g as a matrix: M(i, j), or value * (i == j) for a scalar. */
double eilc_law_gain_at(const eilc_law_gain *g, int i, int j);

/** A scalar gain (0 x 0). */
eilc_law_gain eilc_law_gain_scalar(double value);

/** The Q filter (qfilter.h), for any law; applied to the law's u_{k+1}. */
typedef struct {
    bool enabled;  ///< false (the default): no filter, Qf is the identity
    double cutoff; ///< f_c [Hz], > 0 and finite: the corner frequency of each pass
} eilc_qfilter_settings;

/** norm_optimal: the update (33) of ilc.h / riccati.h, unchanged. */
typedef struct {
    /** nu x nu weight on |u_{k+1}(t)|^2, symmetric positive semidefinite, column-major and
     *  packed (ld nu), in the error weight's units per [u]^2; the caller's memory; default
     *  0.1 I */
    const double *Wu;
    double lambda; ///< weight on |u_{k+1}(t) - u_k(t)|^2, >= 0; default 1; Wu + lambda I > 0
    /** bounds of the update (qp.h: the caller's memory; all NULL, the default: (33) as it is);
     *  with a bound, u_{k+1} is the constrained optimum of the interior-point method */
    eilc_qp_bounds bounds;
    /** meet the input and rate bounds by clipping the unconstrained update instead (a baseline:
     *  not the constrained optimum; no output bounds) */
    bool clip;
} eilc_law_norm_optimal_settings;

/** pd: a proportional-derivative update with a lead of d samples. */
typedef struct {
    eilc_law_gain kp; ///< gain on e(t+d), [u]/[z]: a scalar (needs nu = nz) or nu x nz; default 0
    eilc_law_gain kd; ///< gain on e(t+d) - e(t+d-1), [u]/[z]: like kp; default 0
    long lead;        ///< d [samples], >= 0; default 1 (the relative degree of a strictly
                      ///< proper plant: u(t) first shows in z(t+1))
} eilc_law_pd_settings;

/** gradient: a steepest-descent step on |e|^2_W. */
typedef struct {
    /** beta, [u]^2 per unit of |e|^2_W: a scalar, or nu x nu (T'W e has nu components per
     *  sample); no useful default (a stable step depends on |T'WT|): eilc_law_defaults sets 0,
     *  so the key should be required */
    eilc_law_gain beta;
} eilc_law_gradient_settings;

/* X(ID, name as written in YAML, operations); the first is the default */
#define EILC_LAW_LIST(X)                                                                           \
    X(NORM_OPTIMAL, "norm_optimal", &eilc_law_norm_optimal_ops)                                    \
    X(PD, "pd", &eilc_law_pd_ops)                                                                  \
    X(GRADIENT, "gradient", &eilc_law_gradient_ops)

typedef enum {
#define EILC_X_LAW_ENUM(id, name, ops) EILC_LAW_##id,
    EILC_LAW_LIST(EILC_X_LAW_ENUM)
#undef EILC_X_LAW_ENUM
        EILC_LAW_COUNT
} eilc_law_type;

/** The names of the laws as written in YAML, in the order of the enum. */
extern const char *const eilc_law_names[EILC_LAW_COUNT];

/** A case's learning law: which, and the settings of each (only its own are read). */
typedef struct {
    eilc_law_type type; ///< default norm_optimal
    /** how norm_optimal solves (33), and how gradient forms T'W e: lifted (the dense T of
     *  lifted.h) or riccati (O(N): the Riccati recursion, the adjoint recursion); default lifted */
    eilc_solver solver;
    eilc_law_norm_optimal_settings norm_optimal;
    eilc_law_pd_settings pd;
    eilc_law_gradient_settings gradient;
    eilc_qfilter_settings q_filter;
} eilc_law_settings;

/** The defaults of every field above, for nu inputs: Wu = 0.1 I written into the caller's
 *  Wu (nu x nu), which s then points at. */
void eilc_law_defaults(eilc_law_settings *s, int nu, double *Wu);

/**
 * Check settings for a problem with nu inputs and nz outputs, one message per rule broken
 * (appended to err): 1 <= nu, nz <= EILC_LAW_SIZE_MAX; a gain's size (scalar: nu = nz for kp, kd;
 * nu x nz; beta nu x nu), finite
 * gains, lead >= 0, lambda >= 0 and Wu + lambda I positive definite, cutoff > 0 and finite.
 * EILC_ERR_CONFIG when a rule is broken, else EILC_OK.
 */
eilc_status eilc_law_check(const eilc_law_settings *s, int nu, int nz, eilc_error *err);

/** What a law's workspace is made for. */
typedef struct {
    long N;      ///< samples of a trial
    int n;       ///< states of the lifted system
    int nu, nz;  ///< inputs, outputs
    bool has_d;  ///< the lifted system has a feedthrough D
    bool lifted; ///< some case of this law uses the lifted solver
    bool riccati; ///< some case of this law uses the Riccati solver
    /** some case's T and W are the same every trial (a constant plant, eilc_plant_dims): the
     *  lifted solver then keeps (U T)' apart from H, so that H's factor can be reused */
    bool constant;
    bool constrained; ///< some case of this law has bounds (norm_optimal: the QP's workspaces)
} eilc_law_dims;

/** The data of one update: the trial just run and the case it is for. */
typedef struct {
    const eilc_ltv *sys; ///< the lifted system along the trial (T); its N, nu, nz are the sizes
    /** the error weight's factors, W(t) = U(t)'U(t): N blocks nz x nz upper triangular
     *  (eilc_ilc_weight_factors); NULL: W = I */
    const double *U;
    const double *e; ///< the estimated error e = r - z_hat (14), N nz
    const double *u; ///< u_k, N nu
    double Ts;       ///< sample time [s] (the Q filter)
    /** the case (any number that tells cases apart): what depends only on T, W and the case's
     *  settings (norm_optimal's factor of H, gradient's (U T)') may be kept between updates with
     *  the same tag when `constant` */
    int tag;
    bool constant; ///< T and W are those of the last update with this tag
    const double *zhat; ///< z_hat_k (N nz), what the ILC sees: the output bounds' (may be NULL
                        ///< without them)
    eilc_qp_info *qp;   ///< out (may be NULL): what a constrained update did (iterations 0 and
                        ///< no active rows for an unconstrained one)
} eilc_law_problem;

/**
 * The table of operations of a law. `ws` is one worker's workspace of that law (NULL for a law
 * that needs none).
 */
typedef struct {
    /** Bytes of one workspace for d (for the memory check before a run). */
    size_t (*workspace_bytes)(const eilc_law_dims *d);
    /** A workspace in *ws (EILC_ERR_NOMEM); destroy is safe on NULL. */
    eilc_status (*create)(const eilc_law_dims *d, void **ws);
    void (*destroy)(void *ws);
    /** u_next (N nu; not aliasing p->u or p->e) = the law's u_{k+1} before the Q filter, for
     *  settings s that passed eilc_law_check. A numerical fault is its status with the cause
     *  in err. */
    eilc_status (*update)(void *ws, const eilc_law_settings *s, const eilc_law_problem *p,
                          double *u_next, eilc_error *err);
} eilc_law_ops;

/* The tables, one per module (law_norm_optimal.c, law_pd.c, law_gradient.c). */
extern const eilc_law_ops eilc_law_norm_optimal_ops, eilc_law_pd_ops, eilc_law_gradient_ops;

/** The law's name ("unknown" if invalid). */
const char *eilc_law_name(eilc_law_type t);

/** The law's operations (NULL if invalid). */
const eilc_law_ops *eilc_law_ops_of(eilc_law_type t);

/**
 * One learning update: u_next = Qf[ law(s->type)'s u_{k+1} ] with ws that law's workspace, then
 * the check that every entry is finite: EILC_STATUS_NONFINITE naming the sample and component
 * otherwise (a diverging law grows until it overflows; this is where that is caught). Other
 * faults as the law's update.
 */
eilc_status eilc_law_update(void *ws, const eilc_law_settings *s, const eilc_law_problem *p,
                            double *u_next, eilc_error *err);

/** out = g x for an nr x nc gain g (a scalar: nr = nc) and x of nc entries, added to out when
 *  add is set. For the laws' modules. */
void eilc_law_gain_apply(const eilc_law_gain *g, int nr, int nc, const double *x, double *out,
                         bool add);

#endif
