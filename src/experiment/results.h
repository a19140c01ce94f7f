/**
 * @file results.h
 * @brief The results table of an experiment — rho, rmse, rmse_est per case, Monte Carlo run and
 *        iteration — and the files made of it: the results CSV (written and read back exactly,
 *        %.17g) and the per-sample traces of run 0.
 */
#ifndef EILC_RESULTS_H
#define EILC_RESULTS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "config/config.h"
#include "eilc/error.h"

/** Header of the results CSV. */
#define EILC_CSV_HEADER "case,run,iteration,rho,rmse,rmse_est"

/** Results: rho, rmse, rmse_est for every case, for runs run0 .. run0 + runs - 1 (a shard of
 *  the experiment, or all of it with run0 = 0), and every iteration. */
typedef struct {
    int ncases;
    long run0;           ///< first run held
    long runs;           ///< number of runs held
    long iterations;     ///< K + 1 rows per run (k = 0..K)
    double *rho;         ///< [(c * runs + m - run0) * iterations + k], percent
    double *rmse;        ///< true error, rad
    double *rmse_est;    ///< estimated error, rad
    unsigned char *done; ///< [c * runs + m - run0]: 1 when every iteration of that run is known
    /** the particle filter's per trial (indexed as rho; NULL for other estimators): mean ESS
     *  and resamplings, NaN for trials not run in this call (read back from a file) */
    double *ess, *resamplings;
    /** the constrained update's per trial (indexed as rho; NULL without constraints): the
     *  interior-point iterations of the update that made u_k and the rows u_k holds at a bound
     *  (input, rate, output; 0 at k = 0 and for an unconstrained case), NaN for trials not run
     *  in this call */
    double *qp_iterations, *active_u, *active_du, *active_z;
} eilc_results;

/** Has some case of cfg bounds on its update (ilc.constraints with the norm-optimal law)? Then
 *  the results hold the constrained update's figures and the traces file has their columns. */
bool eilc_config_has_constraints(const eilc_config *cfg);

/** Does cfg run a particle filter (the estimator section's or a case's)? Then the results hold
 *  its figures and the traces file has their columns. */
bool eilc_config_has_pf(const eilc_config *cfg);

/** Allocate (zeroed) for the runs [run0, run_end) of cfg's cases and iterations. */
eilc_status eilc_results_alloc(eilc_results *res, const eilc_config *cfg, long run0, long run_end);
void eilc_results_free(eilc_results *res);

/** Bytes eilc_results_alloc takes for runs_held runs of cfg (for the memory check). */
size_t eilc_results_bytes(const eilc_config *cfg, long runs_held);

/** Index of (case, run, iteration) in the result arrays; m is the run's number. */
static inline size_t eilc_results_index(const eilc_results *res, int c, long m, long k)
{
    return ((size_t)c * (size_t)res->runs + (size_t)(m - res->run0)) * (size_t)res->iterations +
           (size_t)k;
}

/** Index of (case, run) in res->done. */
static inline size_t eilc_results_run(const eilc_results *res, int c, long m)
{
    return (size_t)c * (size_t)res->runs + (size_t)(m - res->run0);
}

/** Number of (case, run) pairs of res not done. */
long eilc_results_missing(const eilc_results *res);

/** The next range of runs of case c that are not done, searching from run *m: true with the
 *  range first..last and *m past it; false when no run from *m on is missing. */
bool eilc_results_next_gap(const eilc_results *res, int c, long *m, long *first, long *last);

/** The longest line a results reader accepts, in bytes: a row is at most a quoted 200-byte case
 *  name (402 bytes), two integers and three %.17g numbers (about 520 bytes); a comment line may be
 *  longer (only its start is read). A line past it is refused, not read until memory runs out. */
#define EILC_CSV_LINE_MAX 4096

/** Write the header and one row per case x completed run x iteration, cases in the
 * configuration's order, then runs, then iterations: nothing else (a plain CSV; which runs are
 * missing and the file's digest are in its effective file, batch.h). Returns EILC_ERR_IO if a
 * write fails. */
eilc_status eilc_csv_write_results(FILE *f, const eilc_config *cfg, const eilc_results *res);

/** Which runs of res are missing, as the effective file's `# incomplete:` line says it after
 *  its colon: `M of T runs missing: case NAME runs a-b, c; case NAME2 run d;` (NAME as the CSV
 *  writes it, a range of one run as `run a`), no newline. Nothing when none is missing. */
void eilc_results_write_missing(FILE *f, const eilc_config *cfg, const eilc_results *res);

/** Write the K + 1 rows of one run (no header). */
void eilc_csv_write_run(FILE *f, const eilc_config *cfg, const eilc_results *res, int c, long m);

/** What eilc_csv_read_results found. */
typedef struct {
    long rows;         ///< data rows read
    long runs;         ///< complete runs newly marked done
    long partial_runs; ///< runs with some but not all iterations (ignored)
} eilc_csv_read_info;

#define EILC_CSV_STRICT_RANGE  1 ///< a run outside res's range is an error (else: skipped)
#define EILC_CSV_NO_DUPLICATES 2 ///< a run already done in res is an error (else: kept)
/** every row must be a row res holds already, bit for bit (a run res has done, the same three
 *  numbers): the file is checked against res and adds nothing to it; a row that is not is an
 *  error naming the line (a file that cannot be trusted may still be shown to hold nothing new) */
#define EILC_CSV_KNOWN_ONLY 4

/**
 * Read a results CSV (header EILC_CSV_HEADER; lines starting with '#' are comments) into res:
 * every run of a case of cfg with all its iterations is copied in and marked done; runs with
 * missing iterations are ignored (counted in info). The numbers read back exactly (%.17g).
 * Errors (EILC_ERR_CONFIG: a malformed row, an unknown case, an iteration out of range, a row
 * given twice; EILC_ERR_IO) name the file and line.
 */
eilc_status eilc_csv_read_results(const char *path, const eilc_config *cfg, eilc_results *res,
                                  int flags, eilc_csv_read_info *info, eilc_error *err);

/** Bytes eilc_csv_read_results takes while it reads into a table of runs_held runs of cfg
 *  (besides its line buffer, which grows to the longest line), for the memory check. */
size_t eilc_csv_read_bytes(const eilc_config *cfg, long runs_held);

/** One trial's signals as the traces file shows them (docs/definition.md §2 record): N samples of r
 *  and u, the true z, what the ILC saw and the estimator's covariance of it. */
typedef struct {
    long N;
    int nu, nz;
    double Ts;           ///< the sample time [s]: sample t is at time t Ts (the column time_s)
    const double *r;     ///< N nz
    const double *u;     ///< N nu, the input the trial was run with
    const double *z;     ///< N nz, the true controlled output
    const double *zhat;  ///< N nz, what the ILC saw
    const double *Sigma; ///< N nz x nz, Sigma_e(t); NULL without a covariance (written as 0)
    int pf;              ///< the particle filter's columns ess_mean,resamplings follow
    int has_stats;       ///< and this case's estimator fills them (else they are empty)
    double ess_mean;     ///< its mean effective sample size over the trial
    long resamplings;    ///< its resamplings in the trial
    /** the constrained update's columns qp_iterations,active_u,active_du,active_z follow: the
     *  update that made u (0 at k = 0 and for an unconstrained case) */
    int qp;
    long qp_iterations, active_u, active_du, active_z;
} eilc_trace;

/** The traces file's header: `case,iteration,t,time_s` (t the sample index, time_s = t Ts the
 *  time in seconds, as a log's t column), then `columns` (the plant's names of r, u, z, z_hat,
 *  var_z, e.g. ",r,u,z,z_hat,var_z"), then a newline. */
void eilc_trace_write_header(FILE *f, const char *columns);

/** One row per sample: case name, k, t, t Ts, r, u, z, z_hat and the diagonal of Sigma_e(t). */
void eilc_trace_write(FILE *f, const char *case_name, long k, const eilc_trace *tr);

#endif
