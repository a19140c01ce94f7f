/**
 * @file config.h
 * @brief The experiment configuration: every key of the YAML file, its default and its unit.
 *
 * Defaults are docs/definition.md §1 (the "paper" configuration). eilc_config_load() reads a YAML
 * file, applies `KEY=VALUE` overrides (the command line's --set), rejects unknown keys, wrong types
 * and out-of-range values with `file:line:column: key.path: value: what is allowed`, and fills the
 * struct. plant.type (flexible_joint or lti) is read first: it decides the keys of plant, model
 * and estimator. Input files named in the configuration (reference.file) resolve against the
 * configuration file's folder and are read at load time. eilc_config_write_effective() writes the
 * full configuration back as YAML, so that a run can be repeated from its output.
 */
#ifndef EILC_CONFIG_H
#define EILC_CONFIG_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "eilc/error.h"
#include "estimators/estimator.h"
#include "ilc/ilc.h"
#include "plants/joint.h"
#include "plants/lti.h"
#include "plants/plant.h"
#include "plants/controller.h"




/** Largest nu or nz for matrix-valued Wu and We (a scalar weight applies to any size). */
#define EILC_WEIGHT_DIM_MAX 8

/** One ILC case (a row of the paper's Table 1). */
typedef struct {
    char *name; ///< case name as written to the CSV (owned)
    double Wu;  ///< input weight, >= 0 (used when Wu_dim == 0: Wu I; else 0)
    int Wu_dim; ///< 0: scalar Wu; else nu, and Wu_mat holds the nu x nu matrix
    /** symmetric PSD, column-major and packed: entry (i, j) at j * Wu_dim + i (leading
     *  dimension Wu_dim, not EILC_WEIGHT_DIM_MAX); zero when Wu_dim == 0 */
    double Wu_mat[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
    double We;  ///< error weight with `weighting: identity` (We_dim == 0: We I, > 0; else 0)
    int We_dim; ///< 0: scalar We; else nz, and We_mat holds the nz x nz matrix
    /** symmetric PD, packed column-major like Wu_mat (leading dimension We_dim) */
    double We_mat[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
    double lambda;            ///< step weight, >= 0; lambda > 0 or Wu positive definite
    eilc_weighting weighting; ///< error weight: 1/P11(t|t) or 1
    bool scale_weights;       ///< divide the weights by their value at t = 0
    eilc_solver solver;       ///< lifted Cholesky (33) or the equivalent Riccati recursion
    /* the case's own estimator (`cases[].estimator`): the plant's noise is the same, the
     * estimator's assumptions (Q, R, P0, x0) those of the estimator section */
    bool has_estimator;                 ///< false: the estimator section's
    eilc_estimator_type estimator_type; ///< with has_estimator
    eilc_est_params est_params;         ///< with has_estimator (defaults: the section's)
} eilc_case;

struct eilc_config_origin;

typedef struct eilc_config {
    char *source; ///< path of the YAML file read (owned), "" if none

    /* plant: the simulated system */
    eilc_plant_type plant_type;
    eilc_joint_params joint;
    /* model: what the estimator and the ILC assume (the `model:` section over the plant's
     * values; equal to the plant when the section is absent) */
    eilc_joint_params model_joint;
    eilc_lti_matrices lti;           ///< plant.type lti: the true system (owned)
    eilc_lti_matrices lti_model;     ///< plant.type lti: the model (owned, a full copy)
    double *lti_process_cov;         ///< nw x nw, plant's w (zero when omitted)
    double *lti_meas_cov;            ///< ny x ny, plant's v (nz x nz with estimator none: v on z)
    double *lti_x0;                  ///< nx, plant initial state (zero when omitted)
    double process_noise_var;        ///< variance of w applied to the plant [Nm^2], >= 0
    double measurement_noise_var[2]; ///< variances of v applied to the plant [rad^2, (m/s^2)^2]
    double plant_x0[4];              ///< plant initial state (qa, qm, qa', qm') [rad, rad/s]

    /* controller */
    double kp; ///< P gain on the motor angle [Nm/rad]

    /* sampling */
    double Ts; ///< sample time [s], > 0
    long N;    ///< samples per trial, >= 2

    /* reference: step of `amplitude` filtered fir_passes times by a moving average, or read
     * from a CSV file */
    double amplitude;       ///< [rad, motor side]; for nz > 1 the first entry of `amplitudes`
    int namplitudes;        ///< 0: scalar amplitude (every component of z); else nz
    double *amplitudes;     ///< owned, namplitudes entries when amplitude is a list
    char *reference_file;   ///< owned; NULL unless `reference: {file: ...}`; the path resolved
                            ///< against the config's folder and made absolute
    double *reference_data; ///< owned; N x nz samples of r, r(t)_i at t * nz + i, from the file
    long fir_length;        ///< moving-average length [samples], 1..N
    long fir_passes;        ///< number of passes, >= 0

    /* estimator: what the EKF assumes */
    eilc_estimator_type estimator_type;
    double est_Q;     ///< process noise variance [Nm^2], >= 0
    double est_R[2];  ///< measurement noise variances, > 0
    double est_P0[4]; ///< diagonal of P(0|-1), > 0
    double est_x0[4]; ///< x_hat(0|-1)
    /* LTI estimators (sized by lti_model): full symmetric matrices, owned; all NULL with
     * estimator none. Defaults: Q = plant's process_noise_cov, R = measurement_noise_cov
     * (must then be PD), P0 = I, xhat0 = 0. */
    double *lti_Q;     ///< nw x nw
    double *lti_R;     ///< ny x ny
    double *lti_P0;    ///< nx x nx (kf)
    double *lti_xhat0; ///< nx
    /* estimator.smoother (written and hashed only when rts), and the keys of the ukf and the pf
     * (estimator.alpha ... estimator.ess_threshold; written and hashed only with that
     * estimator.type) */
    eilc_est_params est_params;

    /* ilc */
    long iterations; ///< K: trials k = 0..K are run, >= 0
    eilc_case ilc;   ///< the ilc section's Wu, lambda, ...: defaults for every case

    /* montecarlo */
    long runs;         ///< Monte Carlo runs, >= 1
    uint64_t seed;     ///< seed of all noise streams (docs/definition.md §5)
    long blas_threads; ///< OpenBLAS threads per run, >= 1 (--blas-threads); hashed: multi-threaded
                       ///< BLAS rounds differently

    /* cases: without a `cases` list one case "default" with the ilc section's values */
    int ncases;
    eilc_case *cases; ///< owned, ncases entries

    /* output */
    char *csv_path;          ///< owned; default "results/<config name>.csv"
    char *trajectories_path; ///< owned; NULL when not requested

    /* where keys were given, for errors found after loading (eilc_config_origin); the entries
     * are the loader's (private) */
    struct eilc_config_origin *origins; ///< owned, norigins entries, one per key given
    int norigins;

    /* plant.type plugin (plugin.h, cfg_plugin.c): sizes from the descriptor; all owned */
    struct eilc_plugin_lib *plugin; ///< the loaded library (NULL unless plant.type plugin)
    char *plugin_library;           ///< plant.library as resolved (absolute)
    double *plugin_params;          ///< np: plant.params over the plugin's defaults
    double *plugin_model_params;    ///< np: model.params over the plant's
    double *plugin_x0;              ///< nx: plant initial state
    double *plugin_process_cov;     ///< nw x nw: covariance of w
    double *plugin_meas_cov;        ///< ny x ny: covariance of v
    double *plugin_Q, *plugin_R, *plugin_P0, *plugin_xhat0; ///< what the estimator assumes
    double *ctrl_Cy;                ///< nz x ny: the measurements the controller compares
    double *ctrl_Kp, *ctrl_Ki, *ctrl_Kd; ///< ntau x nz gains
    eilc_injection injection;       ///< where the ILC signal enters the loop
} eilc_config;

/** Fill c with docs/definition.md's defaults (one case "default"). Free with eilc_config_free(). */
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
 *  docs/configuration.md shows it: the keys of the flexible joint and of every
 *  plant type, then those of plant.type lti. */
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

/** Release what the config owns; safe on a zeroed or half-filled struct. */
void eilc_config_free(eilc_config *c);

#endif
