/**
 * @file report.h
 * @brief What eilc shows the user besides its messages: the progress line of a batch, the
 *        summary table of a run and the table of `eilc analyze` (docs/usage.md "Command line",
 *        "Theory checks"). Written to the stream the caller gives.
 */
#ifndef EILC_REPORT_H
#define EILC_REPORT_H

#include <stdbool.h>
#include <stdio.h>

#include "config/config.h"
#include "eilc/error.h"
#include "experiment/experiment.h"
#include "experiment/results.h"

/** Seconds on a monotonic clock (for wall times and rates). */
double eilc_report_seconds(void);

/** The progress of a batch, in case-runs (a case's Monte Carlo run with all its iterations). */
typedef struct {
    FILE *out;      ///< where it goes; NULL: nothing is shown
    bool terminal;  ///< out is a terminal: one line redrawn in place; else a line every `every` s
    double every;   ///< seconds between two lines off a terminal
    double start;   ///< when the batch started (eilc_report_seconds)
    double last;    ///< when a line was last drawn or written
    bool drawn;     ///< a terminal's line is on the screen, without its newline
} eilc_progress;

/** Default seconds between two progress lines off a terminal (a log file, nohup, a batch job). */
#define EILC_PROGRESS_SECONDS 10.0

/** Start the clock; out is the stream to show it on (NULL: none), terminal says how, every is
 *  the interval off a terminal (> 0, else EILC_PROGRESS_SECONDS). */
void eilc_progress_start(eilc_progress *p, FILE *out, bool terminal, double every);

/** The experiment's progress callback (ctx: an eilc_progress): `case-runs D/T (P%)  R trials/s
 *  ETA E`. On a terminal it is redrawn in place at most 5 times a second and when the last
 *  case-run is done (then a newline); off a terminal it is a line of its own, `eilc: case-runs
 *  ...`, at the first call `every` seconds after the last line (none for the last case-run: the
 *  batch's closing line says it). */
void eilc_progress_show(void *ctx, long runs_done, long runs_todo, long trials_done);

/** End the line of a batch that stopped before its last run (nothing if none is drawn). */
void eilc_progress_abandon(const eilc_progress *p);

/** The run's summary: per case the runs completed and the mean rho over them at k = 1, 10 and
 *  K (each once when K < 10), then the wall time and the process's peak memory. */
void eilc_report_summary(FILE *out, const eilc_config *cfg, const eilc_results *res,
                         double seconds);

/**
 * `eilc analyze CONFIG`: the heading (plant, estimator, N and what is computed), then one row per
 * case from eilc_experiment_analyze(): sigma_max, lambda_min, the predicted rho_inf and the RMS of
 * e_inf and e_0 ("undefined (singular)" without a fixed point). Stops at the first case whose
 * analysis fails, returning its status with the message in err.
 */
eilc_status eilc_report_analyze(FILE *out, const char *config_path, const eilc_prepared *prep,
                                eilc_error *err);

/** `eilc analyze --frequency`: per case its law, weight, largest conv and where, and the band
 *  where delta_max < 1, after the view was written to path. */
void eilc_report_frequency(FILE *out, const eilc_config *cfg, const eilc_frequency_case *cases,
                           const eilc_frequency_summary *sum, int M, const char *path);

#endif
