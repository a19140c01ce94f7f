/**
 * @file plant.h
 * @brief The plant interface — what the experiment needs of a simulated system — and the
 *        registry of plant.type.
 *
 * A plant type is its class (eilc_plant_class): what it offers its estimators, its
 * configuration keys (rows into its own settings struct, whose size it gives), how it reads
 * the keys the rows cannot (matrices whose sizes come from one another, a library to load),
 * and its operations. A new plant type is its module (a class, plants/NAME/) and one line in
 * EILC_PLANT_LIST.
 *
 * The operations are the pieces of one trial (docs/definition.md §2) that depend on the
 * system: its measurement, its controller, its step, its controlled output, what the ILC sees
 * of an estimate, and the lifted system along a trial (§3). The trial loop itself — the noise
 * draws, the estimator's updates and predictions, the smoother's pass, the particle filter's
 * figures, the NIS on a log — is written once, in experiment/trial.c; a plant knows nothing of
 * estimators but the model it gives them. A plant is prepared once per experiment (its setup:
 * parameters, noise factors), and each worker makes its own workspace from the setup.
 */
#ifndef EILC_PLANT_H
#define EILC_PLANT_H

#include <stdbool.h>
#include <stddef.h>

#include "base/input.h"
#include "eilc/error.h"
#include "estimators/estimator.h"
#include "estimators/model.h"
#include "ilc/lifted.h"
#include "schema/cfg_rows.h"


/* ------------------------------------------------------------------------------------------ */
/* What a plant sees of a configuration                                                        */

/** The configuration as a plant type's code sees it: its own settings, the filter's block,
 *  the estimator section's type, the sampling, and where keys were given. */
typedef struct eilc_plant_config {
    void *settings;           ///< the plant type's settings (its class's struct)
    eilc_filter_spec *filter; ///< what a filter assumes: the block its reader sizes and fills
    int estimator;            ///< the estimator section's type (eilc_estimator_type)
    double Ts;                ///< sample time [s]
    long N;                   ///< samples per trial
    /** Where key was given ("FILE:LINE:COL: key: VALUE"; NULL: not given), for properties of
     *  the configuration found when preparing (eilc_config_origin). */
    const char *(*origin)(const void *ctx, const char *key);
    const void *origin_ctx;
} eilc_plant_config;

/* ------------------------------------------------------------------------------------------ */
/* Sizes and the trial record                                                                  */

/** A plant's own sizes, whatever its estimator. */
typedef struct {
    int nu;  ///< components of the ILC input u(t)
    int nz;  ///< components of the controlled output z(t)
    int nx;  ///< states of the simulated plant
    int nxm; ///< states of the model (the estimator's)
    int ny;  ///< measurements y of the model
    int nv;  ///< components of the measurement noise v: ny, or nz when z is measured directly
    int nw;  ///< components of the plant's process noise w
    int nin; ///< components of the known input `in` of f (and h) that control gives
    int n;   ///< states of the lifted system
    bool has_d;  ///< the lifted system has a direct feedthrough D (T not strictly causal)
    bool linear; ///< its lifted system is the model's, the same in every trial
    /** what Sigma_e is, for messages: from x_hat(t|t) and P(t|t), and from the smoothed pair */
    const char *covariance_name, *smoothed_covariance_name;
} eilc_plant_sizes;

/** The sizes of a plant's ILC problem and trial record with one estimator. */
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

/** The dimensions of a plant of sizes s with estimator est (its registry flags and smoother). */
void eilc_plant_dims_of(const eilc_plant_sizes *s, const eilc_estimator_spec *est,
                        eilc_plant_dims *d);

/** Does estimator t measure z directly, adding the plant's noise v to it (none: the registry's
 *  EILC_EST_MEASURED without EILC_EST_TRUTH)? Then there is no y, and no update. */
bool eilc_plant_direct(eilc_estimator_type t);

/** The record of one trial: N samples of each signal, column-major per sample. Allocated by
 *  eilc_trial_record_alloc from the plant's dimensions; filled by the trial loop. */
typedef struct {
    long N;
    double *xhat;  ///< the estimate x_hat(t|t), nxh per sample (NULL when nxh is 0); for an
                   ///< estimator that sees the truth (EILC_EST_TRUTH), the simulated state x(t)
    double *z;     ///< the true controlled output z(t), nz per sample
    double *zhat;  ///< what the ILC sees, z_hat(t), nz per sample
    double *Sigma; ///< Sigma_e(t), nz x nz per sample (NULL without a covariance)
    double *K;     ///< the estimator's gain K(t), nxh x ny per sample: recorded only when a
                   ///< caller allocates it (tests); NULL otherwise
    double *y;     ///< the measurement given to the estimator, nmeas per sample: recorded only
                   ///< with EILC_RECORD_MEASUREMENTS (simulate writes it); NULL otherwise
    double *block;
    double ess_mean;  ///< the particle filter's mean effective sample size over the trial (else 0)
    long resamplings; ///< the particle filter's resamplings in the trial (else 0)
} eilc_trial_record;

/** What a record keeps besides x_hat, z, z_hat and Sigma_e: the gain K, the measurements y. */
enum { EILC_RECORD_GAIN = 1u << 0, EILC_RECORD_MEASUREMENTS = 1u << 1 };

/** Bytes of a record of N samples with the optional arrays parts (EILC_RECORD_*). */
size_t eilc_trial_record_bytes(const eilc_plant_dims *d, long N, unsigned parts);
eilc_status eilc_trial_record_alloc(eilc_trial_record *rec, const eilc_plant_dims *d, long N,
                                    unsigned parts);
void eilc_trial_record_free(eilc_trial_record *rec);

/* ------------------------------------------------------------------------------------------ */
/* The operations                                                                              */

/**
 * The table of operations of a plant. `setup` is what prepare made (shared, read-only after
 * it); `ws` one worker's workspace. `direct`: the estimator measures z directly
 * (eilc_plant_direct), which changes the size of the plant's measurement noise. In the trial
 * and step functions x is the simulated state, u and r the ILC input and the reference at t
 * (nu and nz entries), `in` the known input (nin entries).
 */
typedef struct {
    /** Its sizes for pc (no allocation; for checks before a run). */
    void (*sizes)(const eilc_plant_config *pc, bool direct, eilc_plant_sizes *s);
    /** Bytes of one workspace, for the memory check. */
    size_t (*workspace_bytes)(const eilc_plant_config *pc, bool direct);
    /** Everything the plant needs for every trial of the experiment, into *setup: parameters,
     *  noise factors. A property of the configuration found here is EILC_ERR_CONFIG located at
     *  the key (pc->origin). pc's settings and filter outlive the setup. */
    eilc_status (*prepare)(const eilc_plant_config *pc, bool direct, void **setup,
                           eilc_error *err);
    void (*release)(void *setup);
    /** The model its estimators see (f, F, h, H, G: model.h), pointing into setup. */
    eilc_model (*model)(const void *setup);
    /** Its noise factors: v = Lv n (nv x nv) and w = Lw n (nw x nw), in setup. */
    void (*noise)(const void *setup, const double **Lv, const double **Lw);
    /** A workspace in *ws (EILC_ERR_NOMEM); destroy is safe on NULL. */
    eilc_status (*create)(const void *setup, void **ws);
    void (*destroy)(void *ws);

    /* One trial (experiment/trial.c calls them in the order of docs/definition.md §2) */
    /** Start a trial: x(0) into x (NULL on a log), the controller's memory cleared. */
    void (*start)(void *ws, double *x);
    /** y = h(x) of the simulated plant, without noise (the plant's feedthroughs of u and r
     *  included). A non-finite value is its status, naming the function and t. */
    eilc_status (*measure)(void *ws, const double *x, const double *u, const double *r, long t,
                           double *y, eilc_error *err);
    /** The known input of f (and of h) at t from the measurement y (nv entries): the
     *  controller's plant input tau, or (u, r) for a system that contains its controller. */
    void (*control)(void *ws, const double *r, const double *u, const double *y, long t,
                    double *in);
    /** The true controlled output z(t) (nz). A non-finite value is its status. */
    eilc_status (*output)(void *ws, const double *x, const double *u, const double *r, long t,
                          double *z, eilc_error *err);
    /** The plant's step x(t+1) into xn, with process noise w, after its checks of x and in (a
     *  non-finite state or input, a region where its discretisation is unstable): a failed
     *  check is its status, with t and the cause. */
    eilc_status (*step)(void *ws, const double *x, const double *in, const double *w, long t,
                        double *xn, eilc_error *err);
    /** On a log, where there is no step: the known input is finite (NULL: no check). */
    eilc_status (*check_input)(void *ws, const double *in, long t, eilc_error *err);
    /** What the ILC sees of an estimate x_hat with covariance P (NULL without one) at t:
     *  z_hat (nz) and, when Sigma is not NULL, Sigma_e (nz x nz, exactly symmetric). smoothed:
     *  the smoother's (for messages). A non-finite value is its status. */
    eilc_status (*see)(void *ws, const double *xh, const double *P, const double *u,
                       const double *r, long t, bool smoothed, double *zh, double *Sigma,
                       eilc_error *err);
    /** With an estimator that takes a measurement of z for z (EILC_EST_MEASURED with
     *  EILC_EST_TRUTH: motor_only): that measurement among y. NULL: no such measurement. */
    void (*measured)(void *ws, const double *y, double *zh);
    /** The estimator's update at t found a non-finite value or a covariance that is not
     *  positive definite, or the linearisation after sample t - 1 is not finite: which of the
     *  model's functions gave a non-finite value around x_hat(t-1|t-1), said in err in place of
     *  the first message; true when it found one (NULL: nothing to add). */
    bool (*diagnose)(void *ws, const eilc_trial_record *rec, long t, eilc_error *err);
    /** Optional: the estimator's Jacobian F = df/dx of its time update at sample t, taken at
     *  x_hat(t|t) of the trial being recorded in rec (eilc_estimator_ops.jacobian), t = 0,
     *  1, ... in turn; only for a filter's trial whose linearisation runs along x_hat(t|t) (no
     *  smoother). A plant that keeps what lifted needs of it may skip evaluating it again,
     *  when lifted gets the same rec with all N samples taken (and start has not run since). */
    void (*linearised)(void *ws, const eilc_trial_record *rec, long t, const double *F);
    /** The lifted system of the map from u to z_hat, linearised along the trial in rec
     *  (docs/definition.md §3), with an estimator of registry flags est_flags (along the
     *  truth for EILC_EST_TRUTH, of the measured output for EILC_EST_MEASURED); its matrices
     *  live in ws (valid until the next call). */
    void (*lifted)(void *ws, const eilc_trial_record *rec, unsigned est_flags, eilc_ltv *sys);
    /** The traces file's columns after `case,iteration,t` (",r,u,z,z_hat,var_z" ...). */
    void (*trace_columns)(const eilc_plant_config *pc, char *buf, size_t cap);
    /** The names of the nmeas measurement columns of a log, comma-separated ("qm,acc");
     *  NULL: the plant cannot run on a log. */
    void (*measurement_names)(const eilc_plant_config *pc, bool direct, char *buf, size_t cap);
} eilc_plant_ops;

/* ------------------------------------------------------------------------------------------ */
/* The plant type's configuration                                                              */

/** What a plant type's reader is given (the configuration's loader makes it): the document's
 *  sections, the plant's view of the configuration being filled (its settings, the filter's
 *  block, the estimator section's type), and the loader's section reader. */
typedef struct cfg_reading {
    cfg_ctx *x;
    const yt_node *const *sec; ///< the top level's sections (CFG_NSECTIONS; NULL: absent)
    const char *file;          ///< the configuration file: inputs resolve against its folder
    const eilc_plant_config *pc;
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
    /** Section s has no keys for this plant type: a non-empty one is reported (one message at
     *  the section), to be left out. */
    void (*unused)(const struct cfg_reading *r, cfg_section s);
    const void *ctx; ///< the loader's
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
    eilc_status (*init)(const eilc_plant_config *pc);
    /** Read its sections (r->section for each, in its order), the keys of custom types, the
     *  filter's block; set r->x's nu, nz and their sources for the weights' messages. */
    void (*read)(const cfg_reading *r);
    /** Free what its rows do not (a library handle); may be NULL. */
    void (*free)(void *settings);
    /** Dimension d (CFG_D_*) of the system its matrix row k describes. */
    int (*key_dim)(const eilc_plant_config *pc, const cfg_key *k, int d);
    /** Its CFG_CUSTOM rows: whether row k is written, and its line(s) (canonical: the text the
     *  hash covers). May be NULL without such rows. */
    bool (*key_written)(const eilc_plant_config *pc, const cfg_key *k);
    void (*put_key)(cfg_writer *w, const eilc_plant_config *pc, const cfg_key *k,
                    const char *lead, const char *indent, bool canonical);
    /** The files its settings name that a run reads (a plugin's library): path and key, into
     *  out (at most max); returns the count. May be NULL. */
    int (*inputs)(const eilc_plant_config *pc, eilc_input_file *out, int max);
    const eilc_plant_ops *ops; ///< its operations in an experiment
} eilc_plant_class;

/* ------------------------------------------------------------------------------------------ */
/* The registry                                                                                */

/* X(ID, plant.type as written in YAML, its class: defined in its module plants/NAME/); the
 * first is the default plant type. */
#define EILC_PLANT_LIST(X)                                                                         \
    X(FLEXIBLE_JOINT, "flexible_joint", eilc_plant_joint)                                          \
    X(LTI, "lti", eilc_plant_lti)                                                                  \
    X(PLUGIN, "plugin", eilc_plant_plugin)                                                         \
    X(INTEGRATOR, "integrator", eilc_plant_integrator)

#define EILC_X_PLANT_EXTERN(id, name, cls) extern const eilc_plant_class cls;
EILC_PLANT_LIST(EILC_X_PLANT_EXTERN)
#undef EILC_X_PLANT_EXTERN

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

/** A plant prepared for an experiment: its operations, setup, sizes and model. */
typedef struct {
    const eilc_plant_ops *ops;
    void *setup;
    eilc_plant_sizes sizes;
    bool direct; ///< prepared for an estimator that measures z directly
} eilc_plant;

/** Prepare plant type t for pc, direct as eilc_plant_direct() of the estimators it runs with
 *  (errors as ops->prepare). */
eilc_status eilc_plant_prepare(int t, const eilc_plant_config *pc, bool direct, eilc_plant *p,
                               eilc_error *err);
void eilc_plant_release(eilc_plant *p);

/** The traces columns for u and z: ",r,u,z,z_hat,var_z" when both are scalar, else numbered
 *  per component (",r1,r2,u1,...,var_z2"). */
void eilc_plant_trace_columns(int nu, int nz, char *buf, size_t cap);

/** The noise-stream tag of an estimator's own randomness (eilc_rng_stream_tagged). */
#define EILC_STREAM_ESTIMATOR 1u

#endif
