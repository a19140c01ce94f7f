/**
 * @file plant.h
 * @brief The plant interface — what the experiment needs of a simulated system — and the
 *        registry of plant.type.
 *
 * A plant is prepared once per experiment from the configuration (its setup: parameters, noise
 * factors, the estimator it runs with), and each worker makes its own workspace from the setup.
 * One trial simulates the plant under its feedback loop with the estimator running along
 * (docs/definition.md §2) and fills a trial record: the true controlled output z(t), what the ILC
 * sees (z_hat(t), Sigma_e(t)) and the states. After a trial the plant gives the linearised lifted
 * system of the map from the ILC input to what the ILC sees (docs/definition.md §3), along that
 * trial. The experiment calls nothing else of a plant, so a new plant is one module with an
 * eilc_plant_ops table and one line in EILC_PLANT_LIST (plus its configuration keys).
 */
#ifndef EILC_PLANT_H
#define EILC_PLANT_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/error.h"
#include "ilc/lifted.h"
#include "base/rng.h"

struct eilc_config;

/** The sizes of a plant's ILC problem and trial record. */
typedef struct {
    int nu;   ///< components of the ILC input u(t)
    int nz;   ///< components of the controlled output z(t) (and of what the ILC sees)
    int nx;   ///< states of the simulated plant
    int nxh;  ///< states of the estimate x_hat(t|t) (0: the estimator has none)
    int ny;   ///< measurements (the estimator's gain is nxh x ny)
    int n;    ///< states of the lifted system
    bool has_d; ///< the lifted system has a direct feedthrough D (T not strictly causal)
    bool covariance; ///< the record carries Sigma_e(t) (the estimator provides it)
    /** the lifted system and Sigma_e are the same in every trial of every run (a linear model
     *  with a data-independent covariance): the lifted solver may factor H once per case */
    bool constant;
    const char *covariance_name; ///< what Sigma_e is, for messages ("P11(t|t)", ...)
    /** components of the measurement the estimator is given at each sample, y(t) as a machine
     *  logs it (the joint: qm, acc; an LTI plant: y, or z with estimator none); 0: the plant
     *  records none and cannot run on a log (offline.h) */
    int nmeas;
} eilc_plant_dims;

/** The record of one trial: N samples of each signal, column-major per sample. Allocated by
 *  eilc_trial_record_alloc from the plant's dimensions; filled by the plant's trial. */
typedef struct {
    long N;
    double *x;     ///< the simulated state x(t), nx per sample
    double *xhat;  ///< the estimate x_hat(t|t), nxh per sample (NULL when nxh is 0)
    double *z;     ///< the true controlled output z(t), nz per sample
    double *zhat;  ///< what the ILC sees, z_hat(t), nz per sample
    double *Sigma; ///< Sigma_e(t), nz x nz per sample (NULL without a covariance)
    double *K;     ///< the estimator's gain K(t), nxh x ny per sample: recorded only when a
                   ///< caller allocates it (tests); NULL otherwise
    double *y;     ///< the measurement given to the estimator, nmeas per sample (NULL if 0)
    double *block;
    double ess_mean;  ///< the particle filter's mean effective sample size over the trial (else 0)
    long resamplings; ///< the particle filter's resamplings in the trial (else 0)
} eilc_trial_record;

/** Bytes of a record of N samples (with_gain: K too). */
size_t eilc_trial_record_bytes(const eilc_plant_dims *d, long N, bool with_gain);
eilc_status eilc_trial_record_alloc(eilc_trial_record *rec, const eilc_plant_dims *d, long N,
                                    bool with_gain);
void eilc_trial_record_free(eilc_trial_record *rec);

/**
 * The table of operations of a plant. `setup` is what prepare made (shared, read-only after
 * it); `ws` one worker's workspace.
 */
typedef struct {
    /** The sizes of cfg's problem (no allocation; for checks before a run). */
    void (*dims)(const struct eilc_config *cfg, eilc_plant_dims *d);
    /** Bytes of one workspace for cfg (its estimator's included), for the memory check. */
    size_t (*workspace_bytes)(const struct eilc_config *cfg);
    /** Everything the plant needs for every trial of the experiment, into *setup: parameters,
     *  noise factors, its estimator prepared. A property of the configuration found here is
     *  EILC_ERR_CONFIG located at the key (eilc_config_origin). cfg outlives the setup. */
    eilc_status (*prepare)(const struct eilc_config *cfg, void **setup, eilc_error *err);
    void (*release)(void *setup);
    /** A workspace in *ws for trials of N samples (EILC_ERR_NOMEM); destroy is safe on NULL. */
    eilc_status (*create)(const void *setup, void **ws);
    void (*destroy)(void *ws);
    /** Silence the plant's noise in this workspace (the estimator keeps its Q and R): trials
     *  become the noise-free prediction `eilc analyze` starts from. */
    void (*silence)(void *ws);
    /**
     * One trial with reference r (N nz) and ILC input u (N nu): noise from g (the stream of
     * (seed, run, iteration)), the estimator's own randomness from ge. Fills rec. A numerical
     * fault (unstable discretisation, a non-finite state, a covariance not positive definite)
     * is its status, with t and the cause in err.
     */
    eilc_status (*trial)(void *ws, const double *r, const double *u, eilc_rng *g, eilc_rng *ge,
                         eilc_trial_record *rec, eilc_error *err);
    /** The lifted system of the map from u to z_hat, linearised along the trial in rec
     *  (docs/definition.md §3); its matrices live in ws (valid until the next call). */
    void (*lifted)(void *ws, const eilc_trial_record *rec, eilc_ltv *sys);
    /** The traces file's columns after `case,iteration,t` (",r,u,z,z_hat,var_z" ...). */
    void (*trace_columns)(const struct eilc_config *cfg, char *buf, size_t cap);
    /**
     * Replay (offline.h): the trial's estimator over logged data instead of a simulation — the
     * applied ILC input u (N nu), the measurements y (N nmeas, as rec->y holds them) and the
     * reference r (N nz) — in the order of the trial loop (docs/definition.md §2: update with y(t),
     * the controller's input recomputed from the logged y(t), predict), filling rec as the trial
     * does (x_hat, z_hat, Sigma_e, y) except what only a simulation knows (x and z: NaN). nis, when
     * not NULL, gets the normalised innovation squared of each sample (eilc_est_nis; NaN when
     * the estimator has no innovation). ge: the estimator's own noise stream, as in trial.
     * Faults as in trial. NULL: the plant cannot replay.
     */
    eilc_status (*replay)(void *ws, const double *r, const double *u, const double *y,
                          eilc_rng *ge, eilc_trial_record *rec, double *nis, eilc_error *err);
    /** The names of the nmeas measurement columns of a log, comma-separated ("qm,acc"). */
    void (*measurement_names)(const struct eilc_config *cfg, char *buf, size_t cap);
} eilc_plant_ops;

/* The tables, one per module (plant_joint.c, plant_lti.c). */
extern const eilc_plant_ops eilc_plant_joint_ops, eilc_plant_lti_ops;
extern const eilc_plant_ops eilc_plant_plugin_ops; /* plant_plugin.c: a model from a plugin */

/* X(ID, name, operations) */
#define EILC_PLANT_LIST(X)                                                                         \
    X(FLEXIBLE_JOINT, "flexible_joint", &eilc_plant_joint_ops)                                     \
    X(LTI, "lti", &eilc_plant_lti_ops)                                                             \
    X(PLUGIN, "plugin", &eilc_plant_plugin_ops)

typedef enum {
#define EILC_X_PLANT_ENUM(id, name, ops) EILC_PLANT_##id,
    EILC_PLANT_LIST(EILC_X_PLANT_ENUM)
#undef EILC_X_PLANT_ENUM
        EILC_PLANT_COUNT
} eilc_plant_type;

/** The plant type's name as written in YAML ("flexible_joint", "lti"; "unknown" if invalid). */
const char *eilc_plant_type_name(eilc_plant_type t);

/** The plant type's operations (NULL if invalid). */
const eilc_plant_ops *eilc_plant_ops_of(eilc_plant_type t);

/** A plant prepared for an experiment: its operations and setup. */
typedef struct {
    const eilc_plant_ops *ops;
    void *setup;
    eilc_plant_dims dims;
} eilc_plant;

/** Prepare the plant of type t for cfg (errors as ops->prepare). */
eilc_status eilc_plant_prepare(eilc_plant_type t, const struct eilc_config *cfg, eilc_plant *p,
                               eilc_error *err);
void eilc_plant_release(eilc_plant *p);

/** The traces columns for u and z: ",r,u,z,z_hat,var_z" when both are scalar, else numbered
 *  per component (",r1,r2,u1,...,var_z2"). */
void eilc_plant_trace_columns(int nu, int nz, char *buf, size_t cap);

/** The noise-stream tag of an estimator's own randomness (eilc_rng_stream_tagged). */
#define EILC_STREAM_ESTIMATOR 1u

#endif
