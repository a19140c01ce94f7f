/**
 * @file offline.h
 * @brief ILC on a real system (docs/real-systems.md): `eilc step` computes
 *        u_{k+1} from a logged trial, `eilc simulate` writes such a log of the configured plant,
 *        `eilc evaluate` computes the true rho_k of a sequence of truth files.
 *
 * step replays the configured estimator over the log through the plant interface (plant.h,
 * replay) and calls the same per-iteration update as `eilc run` (worker_errors, worker_learn),
 * so that a loop simulate -> step -> simulate ... writes the u_k of `eilc run` bit for bit.
 *
 * Delay d >= 0 (--delay): the machine applies the commanded input d samples late,
 * u_applied(t) = u_cmd(t - d) (0 for t < d). step replays with u_applied = the log's u shifted
 * by d, learns u_applied,next, and commands U_NEXT(t) = u_applied,next(t + d) for t + d < N and
 * u_applied,next(N - 1) after; simulate --delay d applies its input so.
 */
#ifndef EILC_OFFLINE_H
#define EILC_OFFLINE_H

#include <stdbool.h>

#include "eilc/error.h"
#include "experiment/experiment.h"

/** Told what a command finds on the way, one line (no newline): the columns of a log it
 *  ignores. */
typedef void (*eilc_note_fn)(void *ctx, const char *text);

/** What `eilc step` is asked. */
typedef struct {
    int c;                ///< the case
    const char *trial;    ///< the log of trial k
    const char *baseline; ///< the log of trial 0 (NULL: none), for rho_hat
    const char *out;      ///< U_NEXT.csv
    const char *report;   ///< STEP.yaml, or STEP.json: JSON by the extension (NULL: none)
    const char *trace;    ///< TRACE.csv: per sample z_hat, Sigma_e, the innovation (NULL: none)
    long delay;           ///< d >= 0
    long run, iteration;  ///< the estimator's own noise stream (seed, run, iteration)
    eilc_note_fn note;    ///< may be NULL
    void *note_ctx;
} eilc_step_settings;

/** The outputs of a command in place: its outputs are committed as a set (atomic.h,
 *  eilc_atomic_commit_set), so after a failure n is 0 unless a rename itself failed. */
typedef struct {
    int n;               ///< outputs renamed into place
    const char *path[3]; ///< their paths (the settings' strings)
    int no_locks;        ///< 0, or the errno of a file system without locks (written without)
} eilc_offline_written;

/** Which way the NIS points (docs/definition.md §11.5). */
typedef enum {
    EILC_NIS_CONSISTENT = 0, ///< neither too high nor too low
    EILC_NIS_HIGH = 1,       ///< too high: the model or its noise covariances too optimistic
    EILC_NIS_LOW = -1        ///< too low: the filter assumes more noise than there is
} eilc_nis_direction;

/** The most measurement channels the report gives the NIS of one by one. */
#define EILC_STEP_CHANNELS_MAX 64

/** One measurement channel's normalised innovation squared, NIS_i(t) = nu_i(t)^2 / S_ii(t). */
typedef struct {
    char name[16];               ///< the measurement's name (qm, acc, y1, ...)
    double mean;                 ///< its mean over the samples
    double outside, above, below;///< fractions outside the chi^2(1) bounds, above, below them
    bool consistent;             ///< mean within the channel interval, outside <= outside_max
    eilc_nis_direction direction;
} eilc_step_channel;

/** What `eilc step` found (the report's numbers). */
typedef struct {
    long N;
    double rmse_est;           ///< sqrt(mean_{t>=1} |r - z_hat|^2) of the trial
    bool has_baseline;
    double rmse_est_baseline;  ///< the same of the baseline
    double rho_est;            ///< 100 |r - z_hat|_k / |r - z_hat|_0 [%] (t >= 1)
    bool has_bound;
    double sigma_max;          ///< lambda / (lambda_min(T'WT + Wu) + lambda) of this step
    double du_norm;            ///< |u_{k+1} - u_k|_2 over every sample and component
    double u_norm;             ///< |u_k|_2
    bool has_nis;              ///< the estimator gives an innovation
    int nis_dof;               ///< ny
    double nis_mean;           ///< mean over t of NIS(t)
    double nis_lo, nis_hi;     ///< the 2.5 % and 97.5 % quantiles of chi^2(ny)
    double nis_outside;        ///< fraction of samples with NIS(t) outside [nis_lo, nis_hi]
    double mean_lo, mean_hi;   ///< 99 % interval of the mean NIS of a consistent filter:
                               ///< the 0.5 % and 99.5 % quantiles of chi^2(N ny) / N
    double outside_max;        ///< largest fraction outside a consistent filter gives (99.5 %)
    bool nis_consistent;       ///< mean within [mean_lo, mean_hi] and outside <= outside_max
    double nis_above, nis_below; ///< fractions of samples above nis_hi, below nis_lo
    eilc_nis_direction nis_direction;
    int nchannels;             ///< the channels (ny; 0 without an innovation)
    double ch_lo, ch_hi;       ///< the 2.5 % and 97.5 % quantiles of chi^2(1)
    double ch_mean_lo, ch_mean_hi; ///< the 0.5 % and 99.5 % quantiles of chi^2(n) / n
    eilc_step_channel channels[EILC_STEP_CHANNELS_MAX];
    bool has_tau;              ///< the log holds the plant input tau
    int ntau;                  ///< its components
    double tau_rms_difference; ///< sqrt(mean over t and components of (tau_log - tau_model)^2)
    double tau_max_difference; ///< max over t and components of |tau_log - tau_model|
    double tau_rms_logged;     ///< sqrt(mean of tau_log^2)
    eilc_offline_written written; ///< what is in place (also after a failure)
} eilc_step_result;

/** The log's columns for cfg (t, u, the measurements, r optional); names for messages. The
 *  estimator of case c (its own, or the section's; c < 0: the section's) must be able to run on
 *  a log: EILC_ERR_CONFIG naming its estimator.type key otherwise. */
eilc_status eilc_offline_check(const eilc_prepared *p, int c, eilc_error *err);

/** Bytes `eilc step` needs for case c of cfg (report: with the dense matrices of the bound;
 *  trace: with the innovation covariances of every sample), for a check before any work. */
size_t eilc_offline_step_bytes(const eilc_config *cfg, int c, bool report, bool trace);

/**
 * The checks of `eilc step` before any work, on the configuration alone: --delay below
 * sampling.N, and the files (batch.h, eilc_batch_check_files, as for `eilc run`): U_NEXT, the
 * report and the trace are files eilc may replace (not a folder, a device, a FIFO, a dangling
 * link; a folder that exists and is writable), and none is an input — the configuration's files
 * (eilc_batch_config_inputs: the configuration, plant.library, reference.file), the trial, the
 * baseline — or another output. EILC_ERR_CONFIG with the message.
 */
eilc_status eilc_offline_step_check(const eilc_config *cfg, const eilc_step_settings *s,
                                    eilc_error *err);

/** `eilc step`: eilc_offline_check and eilc_offline_step_check, the outputs' locks, read the
 *  logs, replay, update, then U_NEXT, the report and the trace committed as a set
 *  (res->written).
 *  Errors: EILC_ERR_CONFIG for a bad log (FILE:ROW:COLUMN), a numerical status naming the
 *  sample for an estimator fault on the log or the number that is not finite, EILC_ERR_IO. */
eilc_status eilc_offline_step(const eilc_prepared *p, const eilc_step_settings *s,
                              eilc_step_result *res, eilc_error *err);

/** What `eilc simulate` is asked. */
typedef struct {
    const char *input; ///< U.csv (NULL: u = 0)
    const char *out;   ///< TRIAL.csv
    const char *truth; ///< TRUTH.csv (NULL: none)
    long run, iteration, delay;
    eilc_note_fn note; ///< may be NULL
    void *note_ctx;
} eilc_simulate_settings;

/** The checks of `eilc simulate` before any work (as eilc_offline_step_check): --delay, the
 *  log and the truth file possible outputs, neither an input (the configuration's files,
 *  --input) or the other. */
eilc_status eilc_offline_simulate_check(const eilc_config *cfg, const eilc_simulate_settings *s,
                                        eilc_error *err);

/** `eilc simulate`: the checks, the locks, the trial, then the log and the truth file committed
 *  as a set (*written). */
eilc_status eilc_offline_simulate(const eilc_prepared *p, const eilc_simulate_settings *s,
                                  eilc_offline_written *written, eilc_error *err);

/** `eilc evaluate`: for truth files 0..n-1 the true rho_k (docs/definition.md §4, relative to file 0) and
 *  rmse_k, written as CSV "k,rho,rmse" to out (a path, checked and written as every output;
 *  NULL: standard output). Each file is read row by row (memory O(1) in its length); every
 *  file after the first must have the first one's row count. The sums are those of `eilc run`
 *  where they stay in the range of normal doubles, else scaled (they neither overflow nor
 *  underflow); a rho_k or rmse_k that is still not finite is refused (EILC_STATUS_RANGE
 *  naming k and its file). A first file whose error is zero at every t >= 1: EILC_ERR_CONFIG. */
eilc_status eilc_offline_evaluate(const char *const *truth, int n, const char *out,
                                  eilc_offline_written *written, eilc_error *err);

/** The commands' front end: `step`, `simulate` or `evaluate` with their arguments (argv[0] is
 *  the command). Prints its messages on stderr (and evaluate's table on stdout); returns the
 *  status whose eilc_exit_status is the exit status. */
eilc_status eilc_offline_main(int argc, char **argv);

#endif
