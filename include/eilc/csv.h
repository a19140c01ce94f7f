/**
 * @file csv.h
 * @brief Output files: the results CSV (RFC 4180 quoting, %.17g numbers) and atomic writes
 *        (temporary file in the same folder, checked writes, fsync, rename).
 */
#ifndef EILC_CSV_H
#define EILC_CSV_H

#include <stdio.h>

#include "eilc/config.h"
#include "eilc/error.h"
#include "eilc/experiment.h"

/** Header of the results CSV. */
#define EILC_CSV_HEADER "case,run,iteration,rho,rmse,rmse_est"

/** Write one field, quoted per RFC 4180 when it contains a comma, quote, CR or LF (or leading
 *  or trailing blanks). */
void eilc_csv_write_field(FILE *f, const char *s);

/** Write the header and one row per case x completed run x iteration, cases in the
 * configuration's order, then runs, then iterations. If runs are missing, a last line
 * `# incomplete: M of T runs missing: case NAME runs a-b, ...;` says which. Returns
 * EILC_ERR_IO if a write fails. */
eilc_status eilc_csv_write_results(FILE *f, const eilc_config *cfg, const eilc_results *res);

/** Write the K + 1 rows of one run (no header). */
void eilc_csv_write_run(FILE *f, const eilc_config *cfg, const eilc_results *res, int c, long m);

/** Number of (case, run) pairs of res not done. */
long eilc_results_missing(const eilc_results *res);

/** What eilc_csv_read_results found. */
typedef struct {
    long rows;         ///< data rows read
    long runs;         ///< complete runs newly marked done
    long partial_runs; ///< runs with some but not all iterations (ignored)
    int incomplete;    ///< the file carries the `# incomplete:` trailer
} eilc_csv_read_info;

#define EILC_CSV_STRICT_RANGE  1 ///< a run outside res's range is an error (else: skipped)
#define EILC_CSV_NO_DUPLICATES 2 ///< a run already done in res is an error (else: kept)

/**
 * Read a results CSV (header EILC_CSV_HEADER; lines starting with '#' are comments) into res:
 * every run of a case of cfg with all its iterations is copied in and marked done; runs with
 * missing iterations are ignored (counted in info). The numbers read back exactly (%.17g).
 * Errors (EILC_ERR_CONFIG: a malformed row, an unknown case, an iteration out of range, a row
 * given twice; EILC_ERR_IO) name the file and line.
 */
eilc_status eilc_csv_read_results(const char *path, const eilc_config *cfg, eilc_results *res,
                                  int flags, eilc_csv_read_info *info, eilc_error *err);

/** A file written under a temporary name and renamed into place on commit. */
typedef struct {
    char *path; ///< final path (owned)
    char *tmp;  ///< temporary path in the same folder (owned)
    FILE *f;    ///< open for writing while not committed
} eilc_atomic_file;

/** Create the temporary file next to path. EILC_ERR_IO with the reason in err on failure. */
eilc_status eilc_atomic_open(eilc_atomic_file *af, const char *path, eilc_error *err);

/** Flush, check for write errors, fsync, close and rename into place. On failure the
 *  temporary file is removed and path is untouched. */
eilc_status eilc_atomic_commit(eilc_atomic_file *af, eilc_error *err);

/** Close and remove the temporary file (safe to call after commit or on a zeroed struct). */
void eilc_atomic_abort(eilc_atomic_file *af);

#endif
