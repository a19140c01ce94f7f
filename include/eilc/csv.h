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

/** Write the header and one row per case x completed run x iteration (runs not done are
 *  skipped). Returns EILC_ERR_IO if a write fails. */
eilc_status eilc_csv_write_results(FILE *f, const eilc_config *cfg, const eilc_results *res);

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
