/**
 * @file estimator.h
 * @brief What the ILC learns from: the estimator interface and the registry of
 *        estimator.type.
 *
 * An estimator follows the plant through a trial (docs/definition.md §2): the plant hands it the
 * measurement of each sample (update, step 2), and the known input after the plant step
 * (predict, step 5); in between it offers its estimate x_hat(t|t) and covariance P(t|t), from
 * which the plant forms what the ILC sees (z_hat, Sigma_e). It knows nothing of the plant: the
 * model comes as f, F, h, H, G (model.h) with the covariances it assumes.
 *
 * One line per estimator in EILC_ESTIMATOR_LIST: its enumerator, its name in YAML, what it needs
 * of a plant (EILC_CAN_*: a plant type's class says what it offers, so a new plant needs no
 * line here), what it provides and its table of operations, which also holds its own
 * configuration keys (estimator.alpha ...: rows into its settings struct) and that struct's
 * size. The order is the order in which messages list the allowed values; the first estimator
 * a plant type offers is its default. Adding an estimator: its module (an eilc_estimator_ops
 * table with its keys), one line here, tests.
 */
#ifndef EILC_ESTIMATOR_H
#define EILC_ESTIMATOR_H

#include <stdbool.h>
#include <stddef.h>

#include "base/rng.h"
#include "eilc/error.h"
#include "estimators/model.h"
#include "estimators/resample.h"
#include "estimators/rts.h"
#include "schema/cfg_key.h"

/** What an estimator provides (flags of the registry). */
enum {
    /** runs a filter on the model: needs Q, R, P0, x0 (and a measured y) */
    EILC_EST_FILTER = 1u << 0,
    /** gives the covariance Sigma_e(t) of what the ILC sees: `weighting: covariance` */
    EILC_EST_COVARIANCE = 1u << 1,
    /** that covariance does not depend on the data (a Kalman filter's P(t|t)): the same every
     *  trial of a linear plant, so the lifted solver may factor once */
    EILC_EST_FIXED_COVARIANCE = 1u << 2,
    /** its estimate is the simulated state itself (no estimation): linearise along the truth */
    EILC_EST_TRUTH = 1u << 3,
    /** the ILC sees a measurement of z, not g(x_hat): the plant's measurement of its output
     *  (the joint: the motor encoder taken for the arm angle; an LTI plant: z + v) */
    EILC_EST_MEASURED = 1u << 4,
    /** it can record its trial and smooth it afterwards (`estimator.smoother: rts`, rts.h):
     *  the ops smooth, smoothed_mean and smoothed_covariance */
    EILC_EST_SMOOTHER = 1u << 5
};

/** What the plant hands its estimator at sample t (docs/definition.md §2, step 2). */
typedef struct {
    const double *y;  ///< the measurement y(t), model ny entries (NULL: the plant measures none)
    const double *in; ///< the known input of h at t, model nin entries (NULL when h takes none)
    const double *x;  ///< the simulated state x(t): read only by EILC_EST_TRUTH estimators
} eilc_est_sample;

/** What a plant type offers its estimators (its class's `offers`); an estimator's registry line
 *  says what it needs, and it works on every plant type that offers all of it. */
enum {
    EILC_CAN_LINEAR = 1u << 0,    ///< a linear model: a Kalman filter (kf, stationary_kf)
    EILC_CAN_NONLINEAR = 1u << 1, ///< a nonlinear model with Jacobians: the EKF
    EILC_CAN_TRUTH = 1u << 2,     ///< the model's state is the simulated one: oracle
    EILC_CAN_MEASURED = 1u << 3,  ///< a measurement of z among y: motor_only (the encoder)
    EILC_CAN_DIRECT = 1u << 4     ///< z measured directly, with its own noise: none
};

/** Bytes of the largest settings struct of an estimator's own keys (plain data, no pointer: a
 *  spec is copied by assignment). */
enum { EILC_EST_OWN_MAX = 64 };

/** An estimator as the configuration gives it: its type, the smoother and its own keys (the
 *  estimator section's, or a case's own: cases[].estimator). */
typedef struct {
    int type;               ///< eilc_estimator_type: the registry's index
    eilc_smoother smoother; ///< none, or rts (EILC_EST_SMOOTHER estimators: ekf, kf)
    /** the settings struct of the type's own keys (its ops' `keys`), e.g. eilc_ukf_settings */
    union {
        max_align_t align;
        unsigned char bytes[EILC_EST_OWN_MAX];
    } own;
} eilc_estimator_spec;

/** What a filter assumes (estimator.Q, R, P0, x0), sized by the model: one block whatever the
 *  plant type, filled by the plant type's reader (its keys' forms and defaults are its own);
 *  all NULL (sizes 0) without a filter. */
typedef struct {
    int nx, nw, ny; ///< the model's states, process noises and measurements
    double *Q;      ///< nw x nw process-noise covariance (owned)
    double *R;      ///< ny x ny measurement-noise covariance (owned)
    double *P0;     ///< nx x nx, P(0|-1) (owned)
    double *x0;     ///< nx, x_hat(0|-1) (owned)
} eilc_filter_spec;

/** Storage for a filter's block of fixed sizes (nx states, nw noises, ny measurements), zero:
 *  for a plant type whose keys' defaults fill it. EILC_ERR_NOMEM (what was made stays in f). */
eilc_status eilc_filter_spec_alloc(eilc_filter_spec *f, int nx, int nw, int ny);

/** What an estimator assumes: the model from the plant, Q, R, P0, x0 from the configuration
 *  (eilc_filter_spec), its own keys from its spec; the memory is the prepared experiment's,
 *  which outlives every estimator made from it. */
typedef struct {
    eilc_model model; ///< f, F, h, H, G of the model (nx, ny, nw, nin)
    const double *Q;  ///< nw x nw process-noise covariance (filters)
    const double *R;  ///< ny x ny measurement-noise covariance (filters)
    const double *P0; ///< nx x nx, P(0|-1) (time-varying filters)
    const double *x0; ///< nx, x_hat(0|-1) (filters)
    int nx_true;      ///< states of the simulated plant (EILC_EST_TRUTH estimators copy them)
    eilc_smoother smoother; ///< estimator.smoother (EILC_EST_SMOOTHER estimators only)
    long N;                 ///< trial length: the history a smoother records
    const void *own;        ///< the settings struct of its own keys (eilc_estimator_spec.own)
} eilc_est_settings;

/**
 * The table of operations of an estimator. `shared` is what prepare made once per experiment
 * (NULL if it makes nothing); `st` is one worker's instance. No operation allocates but prepare
 * and create; update and predict run once per sample.
 */
typedef struct {
    /** Its own configuration keys (rows of the estimator section with base CFG_IN_EST_OWN and
     *  `estimators` its bit; NULL: none), and the size of the struct they point into (at most
     *  EILC_EST_OWN_MAX); the defaults come from the rows. */
    const cfg_key *keys;
    size_t nkeys;
    size_t own_size;
    /** A rule of its own keys that involves the model (nx: the model's states), checked when
     *  the configuration is read: NULL if they fit, else the name of the key at fault with the
     *  reason in why (cap bytes). May be NULL. */
    const char *(*check)(const void *own, int nx, char *why, size_t cap);
    /** Its own key that scales its memory (the particle filter's "particles"; NULL: none), and
     *  what to call it in the memory check's message ("the particle filter"). */
    const char *memory_key, *memory_what;
    /** Work that is the same for every trial of the experiment (e.g. the stationary filter's
     *  DARE), into *shared. A property of the configuration (no such filter exists) is
     *  EILC_ERR_CONFIG, with the reason in err. May be NULL. */
    eilc_status (*prepare)(const eilc_est_settings *s, void **shared, eilc_error *err);
    void (*release)(void *shared);
    /** Bytes one instance takes (for the memory check before a run). */
    size_t (*bytes)(const eilc_est_settings *s);
    /** A new instance in *st (EILC_ERR_NOMEM); destroy is safe on NULL. */
    eilc_status (*create)(const eilc_est_settings *s, const void *shared, void **st);
    void (*destroy)(void *st);
    /** Start a trial: x_hat(0|-1), P(0|-1). g is the estimator's own noise stream for this
     *  trial, keyed by (seed, run, iteration, EILC_STREAM_ESTIMATOR), for estimators that draw. */
    void (*reset)(void *st, eilc_rng *g);
    /** Measurement update at sample t: x_hat(t|t), P(t|t). A numerical fault (an innovation
     *  covariance not positive definite, a non-finite estimate) is its status, with t in err. */
    eilc_status (*update)(void *st, const eilc_est_sample *s, long t, eilc_error *err);
    /** Time update with the known input of f: x_hat(t+1|t), P(t+1|t). */
    void (*predict)(void *st, const double *in);
    /** x_hat(t|t) after update (model nx, or nx_true for EILC_EST_TRUTH); NULL if none. */
    const double *(*mean)(const void *st);
    /** P(t|t) after update (nx x nx); NULL without EILC_EST_COVARIANCE. */
    const double *(*covariance)(const void *st);
    /** The gain of the last update (nx x ny), for tests that record it; NULL if none. */
    const double *(*gain)(const void *st);
    /** Optional (NULL: none): after predict, the model's Jacobian F = df/dx it used (nx x nx),
     *  at x_hat(t|t) — the point the linearisation for the ILC takes (experiment/trial.c hands
     *  it to the plant, which may keep it instead of evaluating it again). */
    const double *(*jacobian)(const void *st);
    /** With settings.smoother rts (EILC_EST_SMOOTHER estimators; NULL otherwise): after the
     *  trial's N samples, the backward pass over the history recorded during it (the history
     *  is allocated by create: bytes counts it). P(t+1|t) not positive definite, or a
     *  non-finite smoothed value, is its status, with t in err. */
    eilc_status (*smooth)(void *st, long N, eilc_error *err);
    /** x_hat(t|N-1) and P(t|N-1) after smooth (nx, nx x nx). */
    const double *(*smoothed_mean)(const void *st, long t);
    const double *(*smoothed_covariance)(const void *st, long t);
    /** Optional (NULL: no innovation, e.g. none): after update, the predicted measurement
     *  y_hat = h(x_hat(t|t-1)) (ny), and in *L the lower Cholesky factor of the innovation
     *  covariance S = L L' (ny x ny, column-major; only the lower triangle is meaningful). */
    const double *(*innovation)(const void *st, const double **L);
    /** The particle filter's figures of the trial since reset: the mean over its samples of the
     *  effective sample size and the number of resamplings; NULL for other estimators. */
    void (*stats)(const void *st, double *mean_ess, long *resamplings);
} eilc_estimator_ops;

/* The tables, one per module (est_kalman.c, est_stationary.c, est_direct.c). */
extern const eilc_estimator_ops eilc_est_ekf_ops, eilc_est_kf_ops, eilc_est_stationary_ops,
    eilc_est_truth_ops, eilc_est_none_ops;
/* est_ukf.c, est_pf.c */
extern const eilc_estimator_ops eilc_est_ukf_ops, eilc_est_pf_ops;

/* X(ID, name, what it needs of a plant (EILC_CAN_*), flags, operations) */
#define EILC_ESTIMATOR_LIST(X)                                                                     \
    X(EKF, "ekf", EILC_CAN_NONLINEAR,                                                              \
      EILC_EST_FILTER | EILC_EST_COVARIANCE | EILC_EST_SMOOTHER, &eilc_est_ekf_ops)                \
    X(KF, "kf", EILC_CAN_LINEAR,                                                                   \
      EILC_EST_FILTER | EILC_EST_COVARIANCE | EILC_EST_FIXED_COVARIANCE | EILC_EST_SMOOTHER,       \
      &eilc_est_kf_ops)                                                                            \
    X(STATIONARY_KF, "stationary_kf", EILC_CAN_LINEAR,                                             \
      EILC_EST_FILTER | EILC_EST_COVARIANCE | EILC_EST_FIXED_COVARIANCE,                           \
      &eilc_est_stationary_ops)                                                                    \
    X(NONE, "none", EILC_CAN_DIRECT, EILC_EST_MEASURED, &eilc_est_none_ops)                        \
    X(ORACLE, "oracle", EILC_CAN_TRUTH, EILC_EST_TRUTH, &eilc_est_truth_ops)                       \
    X(MOTOR_ONLY, "motor_only", EILC_CAN_TRUTH | EILC_CAN_MEASURED,                                \
      EILC_EST_TRUTH | EILC_EST_MEASURED, &eilc_est_truth_ops)                                     \
    X(UKF, "ukf", 0, EILC_EST_FILTER | EILC_EST_COVARIANCE, &eilc_est_ukf_ops)                     \
    X(PF, "pf", 0, EILC_EST_FILTER | EILC_EST_COVARIANCE, &eilc_est_pf_ops)

typedef enum {
#define EILC_X_EST_ENUM(id, name, needs, flags, ops) EILC_ESTIMATOR_##id,
    EILC_ESTIMATOR_LIST(EILC_X_EST_ENUM)
#undef EILC_X_EST_ENUM
        EILC_ESTIMATOR_COUNT
} eilc_estimator_type;

/** A registry entry. */
typedef struct {
    const char *name;              ///< as written in YAML
    unsigned needs;                ///< EILC_CAN_* a plant type must offer
    unsigned flags;                ///< EILC_EST_*
    const eilc_estimator_ops *ops; ///< its operations
} eilc_estimator_info;

/** The entry of t (NULL if t is not an estimator). */
const eilc_estimator_info *eilc_estimator_get(eilc_estimator_type t);

/** The estimator's name ("unknown" if t is not an estimator). */
const char *eilc_estimator_name(eilc_estimator_type t);

/** Does estimator t provide flag (EILC_EST_*)? */
bool eilc_estimator_has(eilc_estimator_type t, unsigned flag);

/** The estimators' names by index (EILC_ESTIMATOR_COUNT entries), for the schema's rows. */
extern const char *const eilc_estimator_names[EILC_ESTIMATOR_COUNT];

/** Does estimator t work on a plant type that offers `offers` (EILC_CAN_*)? */
bool eilc_estimator_fits(eilc_estimator_type t, unsigned offers);

/** The estimators of a plant type that offers `offers`, in registry order, into out (at most
 *  max); returns the count. The first is that plant type's default. */
int eilc_estimators_of(unsigned offers, eilc_estimator_type *out, int max);

/** A spec of type t at its defaults: no smoother, t's own keys at their rows' defaults
 *  (EILC_ERR_BUG if a row's default does not read as its type). */
eilc_status eilc_estimator_spec_init(eilc_estimator_spec *s, eilc_estimator_type t);

/** Bytes of one instance of spec's estimator on a model of nx states, nw process noises and ny
 *  measurements (a plant of nx_true states), for trials of N samples (the memory check, before
 *  any model is built). */
size_t eilc_estimator_spec_bytes(const eilc_estimator_spec *spec, int nx, int nw, int ny,
                                 int nx_true, long N);

/** An estimator prepared for an experiment: its entry, settings and shared data. */
typedef struct {
    eilc_estimator_type type;
    const eilc_estimator_info *info;
    eilc_est_settings settings; ///< points into the plant's setup
    void *shared;               ///< made by ops->prepare (owned)
} eilc_est_prepared;

/** Run the estimator's prepare step (errors as ops->prepare). */
eilc_status eilc_est_prepare(eilc_est_prepared *p, eilc_estimator_type t,
                             const eilc_est_settings *s, eilc_error *err);
void eilc_est_release(eilc_est_prepared *p);

/** The normalised innovation squared of the last update with measurement y (ny):
 *  (y - y_hat)' S^-1 (y - y_hat) = |L^-1 (y - y_hat)|^2 by a triangular solve; NaN when the
 *  estimator has no innovation op. No allocation (ny <= 64). */
double eilc_est_nis(const eilc_estimator_ops *ops, const void *st, const double *y, int ny);

#endif
