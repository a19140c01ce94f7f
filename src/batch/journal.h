/**
 * @file journal.h
 * @brief The journal OUT.csv.partial of a batch: the rows of every completed run, appended as the
 *        run completes, so that a crash or a kill loses only the runs in flight (`--resume` reads
 *        it back).
 *
 * Format: a first line `# eilc journal: config-hash HHHHHHHHHHHHHHHH, runs A:B` (the hash of
 * eilc_config_hash() in 16 hex digits, the runs A..B-1 of the batch), the results header
 * EILC_CSV_HEADER, then the K + 1 rows of each run (results.h, %.17g: they read back exactly) in
 * the order the runs completed. A last line without its newline, cut off by a crash or a full
 * disk in the middle of a write, is ignored when the journal is read back; so is a run with only
 * some of its rows.
 */
#ifndef EILC_JOURNAL_H
#define EILC_JOURNAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "config/config.h"
#include "eilc/error.h"
#include "experiment/results.h"

/** A journal open for appending. Zero-initialised: no journal (eilc_journal_close is safe). */
typedef struct {
    FILE *f;             ///< open for appending
    char *path;          ///< owned
    unsigned char *held; ///< [eilc_results_run()]: the run's rows are in the journal
    double last_sync;    ///< monotonic time of the last fdatasync [s]
} eilc_journal;

/** What the first line of a journal states. */
typedef struct {
    uint64_t hash; ///< config-hash of the configuration it was written for
    long run0;     ///< first run of the batch
    long run_end;  ///< one past its last run
} eilc_journal_header;

/**
 * Start the journal at path for res's runs: the header, then the rows of the runs res already
 * holds (done), all written under a temporary name and renamed, so that an existing journal is
 * replaced only by a complete new one. Then open for appending. EILC_ERR_IO / EILC_ERR_NOMEM with
 * the message in err.
 */
eilc_status eilc_journal_create(eilc_journal *j, const char *path, const eilc_config *cfg,
                                const eilc_results *res, eilc_error *err);

/**
 * Append the rows of run (c, m) of res, unless the journal holds them already (a run 0 that was
 * complete is computed again for its traces: its rows are written once). The rows go to the operating system
 * at once (fflush), so a crash of eilc loses only the runs in flight, and to the disk (fdatasync)
 * at most once a second, so a power loss loses at most the last second's runs — syncing every run
 * would cost ~10 ms each. EILC_ERR_IO "cannot write PATH: reason".
 */
eilc_status eilc_journal_append(eilc_journal *j, const eilc_config *cfg, const eilc_results *res,
                                int c, long m, eilc_error *err);

/** Close the journal (the file stays; safe on a zeroed or closed journal). */
void eilc_journal_close(eilc_journal *j);

/** Bytes a journal of runs_held runs of cfg holds while open (its record of the runs written
 *  and the stream's buffer), for the memory check. */
size_t eilc_journal_bytes(const eilc_config *cfg, long runs_held);

/** Read the first line of the journal at path; false if the file cannot be read or its first
 *  line is not a journal header. */
bool eilc_journal_read_header(const char *path, eilc_journal_header *h);

/**
 * Read the journal at path into res, if it was written for cfg: its header must state
 * eilc_config_hash(cfg), else EILC_ERR_CONFIG "PATH was written for another configuration (hash
 * H, this one is H')". Then every complete run of res's range is copied in and marked done, as
 * eilc_csv_read_results() with no flags does (runs res holds already keep their values).
 */
eilc_status eilc_journal_read(const char *path, const eilc_config *cfg, eilc_results *res,
                              eilc_csv_read_info *info, eilc_error *err);

#endif
