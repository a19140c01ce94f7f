/**
 * @file experiment.h
 * @brief The experiment: cases x Monte Carlo runs x ILC iterations (SPEC.md §2-§5).
 *
 * For each case and run: u_0 = 0; for k = 0..K run trial k with u_k on the noise stream
 * (seed, run, k), record rho_k, rmse_k and rmse_est_k, and (k < K) linearise along the estimated
 * trajectory and compute u_{k+1} with the case's solver. Each (case, run) uses one workspace,
 * allocated before its first trial and reused for every iteration.
 */
#ifndef EILC_EXPERIMENT_H
#define EILC_EXPERIMENT_H

#include <signal.h>
#include <stdio.h>

#include "eilc/config.h"
#include "eilc/error.h"

/** Results: rho, rmse, rmse_est for every case, run and iteration. */
typedef struct {
    int ncases;
    long runs;           ///< runs per case
    long iterations;     ///< K + 1 rows per run (k = 0..K)
    double *rho;         ///< [(c * runs + m) * iterations + k], percent
    double *rmse;        ///< true error, rad
    double *rmse_est;    ///< estimated error, rad
    unsigned char *done; ///< [c * runs + m]: 1 when all iterations of that run completed
} eilc_results;

eilc_status eilc_results_alloc(eilc_results *res, const eilc_config *cfg);
void eilc_results_free(eilc_results *res);

/** Index of (case, run, iteration) in the result arrays. */
static inline size_t eilc_results_index(const eilc_results *res, int c, long m, long k)
{
    return ((size_t)c * (size_t)res->runs + (size_t)m) * (size_t)res->iterations + (size_t)k;
}

/** Options of a run; zero-initialised means: no trajectories, no interruption, no progress. */
typedef struct {
    FILE *trajectories; ///< if set: per-sample traces of run 0 of every case are written here
    volatile sig_atomic_t *stop; ///< if set and non-zero, stop after the current trial
    void (*progress)(void *ctx, long runs_done, long runs_total); ///< after each run
    void *progress_ctx;
} eilc_experiment_opts;

/** Bytes of working memory one (case, run) worker needs (for a check before the run). */
size_t eilc_experiment_worker_bytes(const eilc_config *cfg);

/**
 * Run the whole experiment into res (allocated with eilc_results_alloc). On a numerical fault
 * returns its status with "case 'NAME', run m, iteration k, t = ..." and the cause in err; the
 * runs completed before it are in res (done flags), so the caller can still write them.
 */
eilc_status eilc_experiment_run(const eilc_config *cfg, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err);

#endif
