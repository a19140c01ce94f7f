/**
 * @file experiment.h
 * @brief The experiment: cases x Monte Carlo runs x ILC iterations (docs/definition.md §2-§5).
 *
 * For each case and run: u_0 = 0; for k = 0..K run trial k with u_k on the noise stream
 * (seed, run, k), record rho_k, rmse_k and rmse_est_k, and (k < K) linearise along the estimated
 * trajectory and compute u_{k+1} with the case's solver. The (case, run) pairs are jobs handed to
 * worker threads; each worker has one workspace, allocated before its first job and reused for
 * every job and iteration it runs. The plant and its estimator are reached only through the
 * plant interface (plant.h).
 */
#ifndef EILC_EXPERIMENT_H
#define EILC_EXPERIMENT_H

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>

#include "config/config.h"
#include "eilc/error.h"
#include "experiment/results.h"
#include "ilc/frequency.h"

/**
 * What is the same for a whole experiment, computed once before any run and shared read-only
 * by every worker: the reference, the plant's setup (its noise factors), the estimator's
 * (e.g. the stationary filter's DARE). Opaque; made by eilc_experiment_prepare().
 */
typedef struct eilc_prepared eilc_prepared;

/**
 * Prepare cfg for runs (cfg must outlive the result). A property of the configuration that
 * only this step finds (a model without a stationary Kalman filter ...) is EILC_ERR_CONFIG
 * with a message located at the key that caused it ("FILE:LINE:COL: estimator.type: ...");
 * otherwise EILC_ERR_NOMEM or a numerical status.
 */
eilc_status eilc_experiment_prepare(const eilc_config *cfg, eilc_prepared **out, eilc_error *err);
void eilc_experiment_prepared_free(eilc_prepared *p);

/** The reference r of cfg, N x nz (r(t)_i at t nz + i), into r (caller's memory): from
 *  reference.file, or the FIR-filtered step of docs/definition.md §1 per component.
 *  EILC_ERR_NOMEM. */
eilc_status eilc_experiment_reference(const eilc_config *cfg, int nz, double *r);

/** The configuration p was prepared from. */
const eilc_config *eilc_prepared_config(const eilc_prepared *p);

/** Options of a run; zero-initialised means: one job, no traces, no interruption, no
 *  callbacks. */
typedef struct {
    int jobs;           ///< worker threads (0 or 1: one)
    int blas_threads;   ///< OpenBLAS threads per worker (0: 1). Multi-threaded BLAS rounds
                        ///< differently: results are bit-identical for every jobs and split of
                        ///< the runs at a fixed blas_threads, not across blas_threads.
    /** If set: called with the traces of run 0 after each of its trials, for every case (run 0
     *  is recomputed when it is done already). Called from the worker's thread without the
     *  results lock: cases in any order when jobs > 1, a case's iterations in order. A non-OK
     *  return (with err filled) stops the experiment. */
    eilc_status (*on_trace)(void *ctx, int c, long k, const eilc_trace *tr, eilc_error *err);
    volatile sig_atomic_t *stop; ///< if set and non-zero, stop after the current trial
    /** After each completed run, with the results lock held (runs complete in any order when
     *  jobs > 1); a non-OK return (with err filled) stops the experiment. */
    eilc_status (*on_run)(void *ctx, const eilc_results *res, int c, long m, eilc_error *err);
    /** After each completed run, lock held: runs and trials done in this call, and to do. */
    void (*progress)(void *ctx, long runs_done, long runs_todo, long trials_done);
    /** If set (--keep-going): a (case, run) that meets a numerical fault (a status, not an
     *  error: eilc_experiment_is_fault) is told here — its iteration k (the trial k, or the
     *  update after it), the status and the message ("case 'NAME', run m, iteration k, ...") —
     *  and stays not done, while the other runs go on. Called with the results lock held; a
     *  non-OK return (with err filled) stops the experiment. NULL: the first fault stops it. */
    eilc_status (*on_fault)(void *ctx, int c, long m, long k, eilc_status st, const char *msg,
                            eilc_error *err);
    void *ctx; ///< passed to on_run, progress and on_fault
} eilc_experiment_opts;

/** Is st a numerical fault of a run (EILC_STATUS_*: a divergence, a matrix not positive
 *  definite, ...; not an interruption, not an error such as EILC_ERR_NOMEM or EILC_ERR_IO)? */
bool eilc_experiment_is_fault(eilc_status st);

/** The columns of the traces file after `case,iteration,t`: `,r,u,z,z_hat,var_z` for scalar u
 *  and z (z is the arm angle for the joint), the same names numbered per component
 *  (`,r1,r2,u1,...,var_z2`) for an LTI plant with nu or nz > 1. var_z is the estimator's variance
 *  of z (the diagonal of Sigma_e; 0 with estimator none). */
void eilc_experiment_trace_columns(const eilc_config *cfg, char *buf, size_t cap);

/** Bytes of what every worker shares, made by eilc_experiment_prepare (the reference, the
 *  cases' weights, the plant's setup); the prepare step's check of the first trial runs in one
 *  worker's workspace, freed before the run. */
size_t eilc_experiment_shared_bytes(const eilc_config *cfg);

/** Bytes of working memory one worker (thread) needs for cfg, summed from what each module it
 *  allocates reports (for a check before the run; one per --jobs). */
size_t eilc_experiment_worker_bytes(const eilc_config *cfg);

/**
 * Compute every run of res that is not done (res->done[...] == 0), for all cases: runs are
 * independent jobs handed to opts->jobs worker threads, each with its own workspace; every
 * noise sample depends only on (seed, run, iteration), so the numbers do not depend on the
 * number of jobs (at a fixed opts->blas_threads). Run 0 is recomputed when traces are
 * requested (opts->on_trace). On a numerical fault returns its status with "case 'NAME', run m, iteration k, t =
 * ..." and the cause in err; the runs completed before it are marked done in res, so the caller can
 * still write them. With opts->on_fault, a fault leaves its run out and the others go on: the
 * first fault's status is returned at the end, with "F of T runs met a numerical fault ..." in
 * err.
 */
eilc_status eilc_experiment_run(const eilc_prepared *p, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err);

/** What `eilc analyze` predicts for one case (paper Theorems 1, 3, 4 and the fixed point of
 *  (9)/(27)), from one noise-free trial with u = 0 and the lifted matrices along it. */
typedef struct {
    double sigma_max;    ///< sigma_max(lambda H^-1) = lambda / lambda_min(H): the convergence bound
    double lambda_min;   ///< smallest eigenvalue of T'WT + Wu, at least lambda_min(Wu) (theory:
                         ///< T'WT is PSD) where rounding hides it
    int has_fixed_point; ///< 0 when T'WT + Wu is singular (Wu = 0 and T rank deficient) or
                         ///< too ill-conditioned to solve (ill_conditioned)
    int ill_conditioned; ///< T'WT + Wu is invertible but its condition exceeds 1/EILC_RCOND_MIN
    double condition;    ///< condition estimate of T'WT + Wu (1-norm, dpocon); 0 if not computed
    double rms_e0;       ///< RMS of the true error at k = 0 (t = 1..N-1)
    double rms_einf;     ///< RMS of the predicted asymptotic error e_inf (t = 1..N-1)
    double rho_inf;      ///< 100 |e_inf| / |e_0| [%], the predicted final rho
    /** the case's law is not the bare norm-optimal update (pd, gradient, or a Q filter):
     *  sigma_max is then the largest singular value of the lifted iteration u_{k+1} = M u_k + b
     *  (M x = Qf[law(x, -T x)]; without a Q filter restricted to the inputs that reach z(t),
     *  t >= 1), lambda_min is not computed, the fixed point solves (I - M) u_inf = b when
     *  sigma_max < 1 (condition at most (1 + sigma) / (1 - sigma)) */
    int generic;
    long reached; ///< generic: the inputs M is restricted to (those that reach z(t), t >= 1)
    double twt_max; ///< gradient: lambda_max(T'WT), whose inverse is the steepest safe step beta
    /** the case has bounds: what the constrained update after the noise-free trial did (its
     *  rows at a bound, their first t, the iterations); sigma_max and the fixed point are the
     *  unconstrained law's */
    int constrained;
    eilc_qp_info qp;
} eilc_analysis;

/** Bytes of working memory eilc_experiment_analyze needs for cfg (dense N nu x N nu matrices:
 *  the worker's lifted Hessian, a copy for its eigenvalues, (U T)'; for a check before it). */
size_t eilc_experiment_analyze_bytes(const eilc_config *cfg);

/**
 * Analyse case c: run trial 0 without noise, linearise along it (the joint: the first
 * iteration's linearisation; an LTI plant: its model), form H = T'WT + Wu + lambda I, and
 * compute sigma_max = lambda / lambda_min(H) (Theorem 4: < 1 when Wu > 0 or T has full rank),
 * u_inf = (T'WT + Wu)^-1 T'W e_0 and e_inf = e_0 - T u_inf (for the joint, the first-order
 * prediction of the linearisation). O(N^3): dense eigenvalues of H.
 */
eilc_status eilc_experiment_analyze(const eilc_prepared *p, int c, eilc_analysis *out,
                                    eilc_error *err);

/** The frequency view of every case's learning law (ilc/frequency.h) on a linear plant with
 *  nu = nz = 1, M frequencies: the model's response and, per case, Q, L, conv, e_inf and
 *  delta_max. The error weight w of a case is the one its update uses at the end of the
 *  noise-free trial, W(N-1) (worker_weights): We with identity weights; with covariance weights
 *  Sigma_e(N-1)^-1, the filter's stationary value for a long trial, divided by Sigma_e(0)^-1
 *  when they are scaled. points: ncases x M (case-major), summary:
 *  ncases, both the caller's; cases (ncases, the caller's) are filled with what the CSV writer
 *  needs. EILC_ERR_CONFIG (a located message) for another plant. */
eilc_status eilc_experiment_frequency(const eilc_prepared *p, int M, eilc_frequency_case *cases,
                                      eilc_frequency_point *points,
                                      eilc_frequency_summary *summary, eilc_error *err);

/** Can cfg's plant have a frequency view (linear, nu = nz = 1)? EILC_ERR_CONFIG (located at
 *  plant.type) when not: checked before any work. */
eilc_status eilc_experiment_frequency_check(const eilc_config *cfg, eilc_error *err);

#endif
