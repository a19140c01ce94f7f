/**
 * @file config.h
 * @brief The experiment configuration: what is the same for every plant type (sampling, the
 *        reference, the ILC's cases, the Monte Carlo batch, the output), the plant type with its
 *        own settings, and the estimator type with its own.
 *
 * Defaults are the paper's experiment (docs/definition.md §1). eilc_config_load() reads a YAML
 * file, applies `KEY=VALUE` overrides (the command line's --set), rejects unknown keys, wrong
 * types and out-of-range values with `file:line:column: key.path: value: what is allowed`, and
 * fills the struct. plant.type is read first: it decides the keys of plant, controller, model
 * and estimator, which the plant type's module declares (plants/, plant.h) along with the
 * struct they are stored in. Input files named in the configuration resolve against the
 * configuration file's folder and are read at load time. eilc_config_write_effective() writes
 * the full configuration back as YAML, so that a run can be repeated from its output.
 */
#ifndef EILC_CONFIG_H
#define EILC_CONFIG_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "base/input.h"
#include "config/cfg_log.h"
#include "eilc/error.h"
#include "estimators/estimator.h"
#include "ilc/ilc.h"
#include "ilc/law.h"
#include "schema/cfg_rows.h"

/** How a case meets its bounds (ilc.constraints.method). */
typedef enum {
    EILC_BOUNDS_OPTIMUM, ///< the constrained optimum of (33) (qp.h)
    EILC_BOUNDS_CLIP,    ///< the unconstrained update, then clipped (u and du bounds only)
    EILC_BOUNDS_METHOD_COUNT
} eilc_bounds_method;

extern const char *const eilc_bounds_method_names[EILC_BOUNDS_METHOD_COUNT];

/** One ILC case (a row of the paper's Table 1). */
typedef struct {
    char *name;               ///< case name as written to the CSV (owned)
    eilc_weight Wu;           ///< input weight: a number >= 0 (Wu I) or a symmetric PSD matrix
    eilc_weight We;           ///< error weight with `weighting: identity`: > 0, or PD
    double lambda;            ///< step weight, >= 0; lambda > 0 or Wu positive definite
    eilc_weighting weighting; ///< error weight: Sigma_e(t)^-1 or We
    bool scale_weights;       ///< divide the weights by their value at t = 0
    double weight_floor;      ///< covariance weights: the eigenvalues of Sigma_e(t) raised to at
                              ///< least weight_floor lambda_max(Sigma_e(0)) before inversion
                              ///< (0: off; docs/definition.md §3.4)
    eilc_solver solver;       ///< lifted Cholesky (33) or the equivalent Riccati recursion
    /* the learning law (ilc/law.h) and its settings; a law's keys are read only with it */
    int law;                          ///< eilc_law_type; norm_optimal by default
    eilc_law_gain kp, kd;             ///< pd: gains on e(t+d) and its difference
    long lead;                        ///< pd: d [samples]
    eilc_law_gain beta;               ///< gradient: the step (NaN until given: required)
    eilc_qfilter_settings q_filter;   ///< the zero-phase low-pass on u_{k+1}, any law (enabled:
                                      ///< the mapping q_filter given)
    /** constraints given: the bounds of the update (norm_optimal); a case's mapping replaces
     *  the ilc section's */
    bool has_constraints;
    eilc_bound u_min, u_max, du_max, z_min, z_max;
    int bounds_method; ///< eilc_bounds_method: the constrained optimum, or the unconstrained
                       ///< update clipped (a baseline to compare with)
    /** the case's own estimator (`cases[].estimator`) on the same plant noise; what the filter
     *  assumes (Q, R, P0, x0) is the estimator section's */
    bool has_estimator;
    eilc_estimator_spec estimator; ///< with has_estimator
} eilc_case;

struct eilc_config_origin;

typedef struct eilc_config {
    char *source; ///< path of the YAML file read (owned), "" if none

    /* plant: the simulated system, and the model the estimator and the ILC assume */
    int plant_type; ///< eilc_plant_type: the plant registry's index (plants/plant.h)
    void *plant;    ///< that type's settings (its class's struct: owned, freed by its rows)

    /* estimator: what the ILC learns from */
    eilc_estimator_spec estimator; ///< the estimator section's type, smoother and own keys
    eilc_filter_spec filter;       ///< what its filter assumes

    /* sampling */
    double Ts; ///< sample time [s], > 0
    long N;    ///< samples per trial, >= 2

    /* reference: step of `amplitude` filtered fir_passes times by a moving average, or read
     * from a CSV file */
    eilc_amplitude amplitude;      ///< [rad for the joint]; a number, or one per component of z
    eilc_data_file reference_file; ///< reference.file: N x nz samples of r, r(t)_i at t nz + i
    long fir_length;               ///< moving-average length [samples], 1..N
    long fir_passes;               ///< number of passes, >= 0

    /* ilc */
    long iterations; ///< K: trials k = 0..K are run, >= 0
    eilc_case ilc;   ///< the ilc section's Wu, lambda, ...: defaults for every case

    /* montecarlo */
    long runs;         ///< Monte Carlo runs, >= 1
    uint64_t seed;     ///< seed of all noise streams
    long blas_threads; ///< OpenBLAS threads per run, >= 1 (--blas-threads); hashed: multi-threaded
                       ///< BLAS rounds differently

    /* cases: without a `cases` list one case "default" with the ilc section's values */
    int ncases;
    eilc_case *cases; ///< owned, ncases entries

    /* output */
    char *csv_path;          ///< owned; default "results/<config name>.csv"
    char *trajectories_path; ///< owned; NULL when not requested

    /* log: the machine's files (eilc step, eilc simulate) */
    eilc_log_format log;

    /* where keys were given, for errors found after loading (eilc_config_origin); the entries
     * are the loader's (private) */
    struct eilc_config_origin *origins; ///< owned, norigins entries, one per key given
    int norigins;
} eilc_config;

/** Fill c with the defaults (the paper's joint, one case "default"). Free with
 *  eilc_config_free(). */
eilc_status eilc_config_defaults(eilc_config *c);

/**
 * Load a YAML experiment file. Every key is optional (defaults as eilc_config_defaults()).
 * overrides: `dotted.key=VALUE` strings (VALUE is YAML: `0.5`, `[1, 2]`, `riccati`), applied to
 * the document before it is interpreted; `cases[1].Wu=0.5` addresses a list item.
 * On failure returns EILC_ERR_CONFIG (or EILC_ERR_IO / EILC_ERR_NOMEM) with one line per
 * problem in err, each `file:line:column: key.path: value: message`; c is then left freed.
 */
eilc_status eilc_config_load(eilc_config *c, const char *path, const char *const *overrides,
                             int noverrides, eilc_error *err);

/** Write the full configuration as YAML (defaults filled in), loadable by eilc_config_load(). */
eilc_status eilc_config_write_effective(const eilc_config *c, FILE *out);

/** Write the table of every key (key, default, unit, allowed, meaning) in Markdown, as the
 *  configuration reference shows it: the keys of the flexible joint and of every plant type,
 *  then those of each other plant type. */
eilc_status eilc_config_write_keys(FILE *out);

/**
 * Hash (FNV-1a 64) of everything that determines the numbers of a run — all keys but
 * montecarlo.runs and the output section — so that shards and resumed runs of the same
 * experiment can be recognised. Written to the effective file as `# config-hash: %016x`.
 */
uint64_t eilc_config_hash(const eilc_config *c);

/**
 * Where key (a dotted path such as "estimator.type") got its value, written the way a
 * configuration message starts: "FILE:LINE:COL: estimator.type: VALUE", or "--set
 * estimator.type=VALUE: estimator.type: VALUE" for an override. NULL when the key was not given
 * (its default is used). For problems found after loading — in the prepare step — that are still
 * configuration errors at the key that caused them. Valid as long as c.
 */
const char *eilc_config_origin(const eilc_config *c, const char *key);

enum { EILC_CONFIG_INPUTS_MAX = 8 };

/** The files c reads (the configuration file, reference.file, the plant type's own: a plugin's
 *  library), into out (at most max; paths valid as long as c); returns the count. No output
 *  may be one of them. */
int eilc_config_inputs(const eilc_config *c, eilc_input_file *out, int max);

/** The estimator spec case c runs with (its own, or the estimator section's; c < 0: the
 *  section's). */
const eilc_estimator_spec *eilc_config_estimator(const eilc_config *cfg, int c);

/** Release what the config owns; safe on a zeroed or half-filled struct. */
void eilc_config_free(eilc_config *c);

#endif
