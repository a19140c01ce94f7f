/**
 * @file plant.h
 * @brief The plant interface — what the experiment needs of a simulated system — and the
 *        registry of plant.type.
 *
 * A plant is prepared once per experiment from the configuration (its setup: parameters, noise
 * factors, the estimator it runs with), and each worker makes its own workspace from the setup.
 * One trial simulates the plant under its feedback loop with the estimator running along
 * (SPEC.md §2) and fills a trial record: the true controlled output z(t), what the ILC sees
 * (z_hat(t), Sigma_e(t)) and the states. After a trial the plant gives the linearised lifted
 * system of the map from the ILC input to what the ILC sees (SPEC.md §3), along that trial.
 * The experiment calls nothing else of a plant.
 *
 * A plant type is its class (eilc_plant_class): its name, what it offers its estimators, its
 * configuration keys (rows into its own settings struct, whose size it gives), how it reads
 * the keys the rows cannot (matrices whose sizes come from one another, a library to load),
 * and its operations. A new plant type is its module (a class) and one line in
 * EILC_PLANT_LIST.
 */
#ifndef EILC_PLANT_H
#define EILC_PLANT_H

#include <stdbool.h>
#include <stddef.h>

#include "base/rng.h"
#include "eilc/error.h"
#include "estimators/estimator.h"
#include "ilc/lifted.h"
#include "schema/cfg_rows.h"

struct eilc_config;
struct eilc_config_input;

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
    /** The sizes of cfg's problem with estimator est (no allocation; for checks before a
     *  run). */
    void (*dims)(const struct eilc_config *cfg, const eilc_estimator_spec *est,
                 eilc_plant_dims *d);
    /** Bytes of one workspace for cfg (its estimator's included), for the memory check. */
    size_t (*workspace_bytes)(const struct eilc_config *cfg, const eilc_estimator_spec *est);
    /** Everything the plant needs for every trial of the experiment, into *setup: parameters,
     *  noise factors, its estimator est prepared. A property of the configuration found here is
     *  EILC_ERR_CONFIG located at the key (eilc_config_origin). cfg and est outlive the
     *  setup. */
    eilc_status (*prepare)(const struct eilc_config *cfg, const eilc_estimator_spec *est,
                           void **setup, eilc_error *err);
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
    /** The lifted system of the map from u to z_hat, linearised along the trial in rec (SPEC.md
     *  §3); its matrices live in ws (valid until the next call). */
    void (*lifted)(void *ws, const eilc_trial_record *rec, eilc_ltv *sys);
    /** The traces file's columns after `case,iteration,t` (",r,u,z,z_hat,var_z" ...). */
    void (*trace_columns)(const struct eilc_config *cfg, char *buf, size_t cap);
    /**
     * Replay (offline.h): the trial's estimator over logged data instead of a simulation — the
     * applied ILC input u (N nu), the measurements y (N nmeas, as rec->y holds them) and the
     * reference r (N nz) — in the order of the trial loop (SPEC.md §2: update with y(t), the
     * controller's input recomputed from the logged y(t), predict), filling rec as the trial does
     * (x_hat, z_hat, Sigma_e, y) except what only a simulation knows (x and z: NaN). nis, when
     * not NULL, gets the normalised innovation squared of each sample (eilc_est_nis; NaN when
     * the estimator has no innovation). ge: the estimator's own noise stream, as in trial.
     * Faults as in trial. NULL: the plant cannot replay.
     */
    eilc_status (*replay)(void *ws, const double *r, const double *u, const double *y,
                          eilc_rng *ge, eilc_trial_record *rec, double *nis, eilc_error *err);
    /** The names of the nmeas measurement columns of a log, comma-separated ("qm,acc"). */
    void (*measurement_names)(const struct eilc_config *cfg, const eilc_estimator_spec *est,
                              char *buf, size_t cap);
} eilc_plant_ops;

/* ------------------------------------------------------------------------------------------ */
/* The plant type's configuration                                                              */

/** What a plant type's reader is given (the configuration's loader makes it): the document's
 *  sections, the configuration being filled (its settings in c->plant, the filter's block in
 *  c->filter), and the loader's section reader. */
typedef struct cfg_reading {
    cfg_ctx *x;
    const yt_node *const *sec; ///< the top level's sections (CFG_NSECTIONS; NULL: absent)
    const char *file;          ///< the configuration file: inputs resolve against its folder
    struct eilc_config *c;
    const yt_node *etype; ///< the value of estimator.type (NULL: not given, the default)
    bool etype_ok;        ///< estimator.type was valid (or not given)
    /** Read section s with every key the configuration has there for this plant type (its own
     *  rows, the plant-independent ones, the estimators'): the values found, in out. h: what
     *  unknown-key messages add (NULL: nothing). */
    void (*section)(const struct cfg_reading *r, cfg_section s, const cfg_keyhint *h,
                    cfg_values *out);
    /** The names of section s's keys for the plant type named `plant` (the allowed-keys
     *  order), into out (at most max); returns the count (0 for an unknown plant type). For
     *  messages that tell a key of another plant type. */
    size_t (*keys_of)(const char *plant, cfg_section s, const char **out, size_t max);
} cfg_reading;

/** The row of estimator.type in a plant type's keys: its default (the first estimator it
 *  offers) and what it means for this plant type. */
#define EILC_PLANT_ESTIMATOR_TYPE_KEY(default_, help_)                                             \
    {.key = "type", .section = CFG_S_ESTIMATOR, .base = CFG_IN_ESTIMATOR,                          \
     .offset = offsetof(eilc_estimator_spec, type), .type = CFG_ESTIMATOR_TYPE,                    \
     .names = eilc_estimator_names, .nnames = EILC_ESTIMATOR_COUNT, .def = default_,               \
     .help = help_}

/** A plant type. */
typedef struct eilc_plant_class {
    unsigned offers; ///< EILC_CAN_*: which estimators work on it (estimator.h)
    /** Its configuration keys: rows of plant, controller, model and estimator (estimator.type,
     *  with this type's help text, and Q, R, P0, x0, base CFG_IN_FILTER), in the allowed-keys
     *  order per section; most with base CFG_IN_PLANT, into its settings struct of
     *  settings_size bytes. */
    const cfg_key *keys;
    size_t nkeys;
    size_t settings_size;
    /** After the settings are zeroed and before the rows' defaults: storage the rows' defaults
     *  go into (the joint's fixed-size filter block). May be NULL. EILC_ERR_NOMEM. */
    eilc_status (*init)(struct eilc_config *c);
    /** Read its sections (r->section for each, in its order), the keys of custom types, the
     *  filter's block; set r->x's nu, nz and their sources for the weights' messages. */
    void (*read)(const cfg_reading *r);
    /** Free what its rows do not (a library handle); may be NULL. */
    void (*free)(void *settings);
    /** Dimension d (CFG_D_*) of the system its matrix row k describes. */
    int (*key_dim)(const struct eilc_config *c, const cfg_key *k, int d);
    /** Its CFG_CUSTOM rows: whether row k is written, and its line(s) (canonical: the text the
     *  hash covers). May be NULL without such rows. */
    bool (*key_written)(const struct eilc_config *c, const cfg_key *k);
    void (*put_key)(cfg_writer *w, const struct eilc_config *c, const cfg_key *k,
                    const char *lead, const char *indent, bool canonical);
    /** The files its settings name that a run reads (a plugin's library): path and key, into
     *  out (at most max); returns the count. May be NULL. */
    int (*inputs)(const struct eilc_config *c, struct eilc_config_input *out, int max);
    const eilc_plant_ops *ops; ///< its operations in an experiment
} eilc_plant_class;

/* The classes, one per module (plants/joint/, plants/lti/, plants/plugin/). */
extern const eilc_plant_class eilc_plant_joint, eilc_plant_lti, eilc_plant_plugin;

/* X(ID, plant.type as written in YAML, class); the first is the default plant type. */
#define EILC_PLANT_LIST(X)                                                                         \
    X(FLEXIBLE_JOINT, "flexible_joint", &eilc_plant_joint)                                         \
    X(LTI, "lti", &eilc_plant_lti)                                                                 \
    X(PLUGIN, "plugin", &eilc_plant_plugin)

typedef enum {
#define EILC_X_PLANT_ENUM(id, name, cls) EILC_PLANT_##id,
    EILC_PLANT_LIST(EILC_X_PLANT_ENUM)
#undef EILC_X_PLANT_ENUM
        EILC_PLANT_COUNT
} eilc_plant_type;

/** The plant types' names by index (EILC_PLANT_COUNT entries), for the schema's rows. */
extern const char *const eilc_plant_type_names[EILC_PLANT_COUNT];

/** The class of plant type t (NULL if invalid). */
const eilc_plant_class *eilc_plant_class_of(int t);

/** The plant type's name as written in YAML ("flexible_joint", "lti"; "unknown" if invalid). */
const char *eilc_plant_type_name(int t);

/** The plant type's operations (NULL if invalid). */
const eilc_plant_ops *eilc_plant_ops_of(int t);

/** The estimators plant type t offers, in registry order (the first is its default), into out
 *  (at most max); returns the count. */
int eilc_plant_estimators(int t, eilc_estimator_type *out, int max);

/** Does estimator e work on plant type t? */
bool eilc_plant_fits(int t, eilc_estimator_type e);

/** A plant prepared for an experiment: its operations and setup. */
typedef struct {
    const eilc_plant_ops *ops;
    void *setup;
    eilc_plant_dims dims;
} eilc_plant;

/** Prepare cfg's plant with estimator est (errors as ops->prepare). */
eilc_status eilc_plant_prepare(const struct eilc_config *cfg, const eilc_estimator_spec *est,
                               eilc_plant *p, eilc_error *err);
void eilc_plant_release(eilc_plant *p);

/** The traces columns for u and z: ",r,u,z,z_hat,var_z" when both are scalar, else numbered
 *  per component (",r1,r2,u1,...,var_z2"). */
void eilc_plant_trace_columns(int nu, int nz, char *buf, size_t cap);

/** The noise-stream tag of an estimator's own randomness (eilc_rng_stream_tagged). */
#define EILC_STREAM_ESTIMATOR 1u

#endif
