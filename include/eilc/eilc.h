/**
 * @file eilc.h
 * @brief The eilc library for a program of its own: load an experiment's configuration (the
 *        YAML file `eilc run` reads, with `--set`-style overrides), run its Monte Carlo batch,
 *        read rho_k, rmse_k and the estimated error per case, run and iteration.
 *
 * Everything is reached through opaque handles; the library allocates them and the caller frees
 * them with the matching function. Errors are values (eilc/error.h): every function that can
 * fail returns an eilc_status and fills an eilc_error with the message `eilc` would print.
 * Nothing here prints or exits. What the numbers are is docs/definition.md.
 *
 *     eilc_error err = EILC_ERROR_INIT;
 *     eilc_experiment_config *c;
 *     if (eilc_open("paper.yaml", NULL, 0, &c, &err) != EILC_OK) { ... eilc_error_text(&err) }
 *     eilc_rho_table *t;
 *     eilc_run_options o = {.jobs = 2};
 *     if (eilc_run(c, &o, &t, &err) == EILC_OK)
 *         printf("%g\n", eilc_table_rho(t, 0, 0, eilc_iterations(c)));
 *     eilc_table_free(t);
 *     eilc_close(c);
 *     eilc_error_free(&err);
 */
#ifndef EILC_EILC_H
#define EILC_EILC_H

#include <stdint.h>
#include <stdio.h>

#include "eilc/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A loaded configuration (opaque). */
typedef struct eilc_experiment_config eilc_experiment_config;

/** The results of a run (opaque): rho, rmse, rmse_est per (case, run, iteration). */
typedef struct eilc_rho_table eilc_rho_table;

/**
 * Load the configuration at path (NULL: every default, the paper's experiment) with overrides
 * `dotted.key=VALUE` (as `eilc run --set`; may be NULL when noverrides is 0) into *out.
 * EILC_ERR_CONFIG (with every problem located, one per line), EILC_ERR_IO or EILC_ERR_NOMEM.
 */
eilc_status eilc_open(const char *path, const char *const *overrides, int noverrides,
                      eilc_experiment_config **out, eilc_error *err);
/** Free a configuration (NULL is fine). */
void eilc_close(eilc_experiment_config *c);

/** The configuration as YAML with every default written out (what `eilc run` writes next to its
 *  results); EILC_ERR_IO when out cannot be written. */
eilc_status eilc_write_config(const eilc_experiment_config *c, FILE *out);
/** The hash of what determines the numbers (the effective file's `config-hash`). */
uint64_t eilc_config_digest(const eilc_experiment_config *c);

/** Its cases (the rows of the paper's Table 1, or the one case `default`) and their names. */
int eilc_cases(const eilc_experiment_config *c);
const char *eilc_case_name(const eilc_experiment_config *c, int i);
/** K: the trials are k = 0..K. */
long eilc_iterations(const eilc_experiment_config *c);
/** montecarlo.runs. */
long eilc_runs(const eilc_experiment_config *c);

/** How to run; zero-initialised: every run of the configuration, one thread. */
typedef struct {
    long run0, run_end; ///< runs [run0, run_end) (both 0: all of montecarlo.runs)
    int jobs;           ///< worker threads (0 or 1: one); the numbers do not depend on it
} eilc_run_options;

/**
 * Run the experiment (docs/definition.md §2–§5) into a new table *out. A numerical fault is its
 * status with case, run, iteration and t in err (*out NULL then).
 */
eilc_status eilc_run(const eilc_experiment_config *c, const eilc_run_options *o,
                     eilc_rho_table **out, eilc_error *err);
/** rho_k [%], the true RMS error and the estimated RMS error of case, run m (one of the runs
 *  run) and iteration k; NaN outside the table. */
double eilc_table_rho(const eilc_rho_table *t, int c, long m, long k);
double eilc_table_rmse(const eilc_rho_table *t, int c, long m, long k);
double eilc_table_rmse_est(const eilc_rho_table *t, int c, long m, long k);
void eilc_table_free(eilc_rho_table *t);

#ifdef __cplusplus
}
#endif

#endif
