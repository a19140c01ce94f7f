/**
 * @file atomic.h
 * @brief Output files written atomically: a temporary file in the same folder, checked writes,
 *        fsync, then a rename over the final name — a failed or interrupted write never leaves a
 *        partial file under the final name.
 */
#ifndef EILC_ATOMIC_H
#define EILC_ATOMIC_H

#include <stdio.h>

#include "eilc/error.h"

/** A file written under a temporary name and renamed into place on commit. */
typedef struct {
    char *path; ///< final path (owned)
    char *tmp;  ///< temporary path in the same folder (owned)
    FILE *f;    ///< open for writing while not committed
} eilc_atomic_file;

/** Create the temporary file next to path (mode 0666 & ~umask). EILC_ERR_IO with the reason in
 *  err on failure. */
eilc_status eilc_atomic_open(eilc_atomic_file *af, const char *path, eilc_error *err);

/** Flush, check for write errors, fsync, close and rename into place. On failure the
 *  temporary file is removed and path is untouched. */
eilc_status eilc_atomic_commit(eilc_atomic_file *af, eilc_error *err);

/** Close and remove the temporary file (safe to call after commit or on a zeroed struct). */
void eilc_atomic_abort(eilc_atomic_file *af);

#endif
