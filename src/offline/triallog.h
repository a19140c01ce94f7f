/**
 * @file triallog.h
 * @brief The files of `eilc step`, `simulate` and `evaluate` (docs/definition.md §11.1,
 *        docs/real-systems.md): a header of column names, then one row of numbers per sample.
 *        The reader knows the columns it is asked for, nothing of what they mean.
 *
 * Rules (each a configuration error, EILC_ERR_CONFIG, "FILE:ROW:COLUMN: ..." with the row a
 * line number and the column a byte column, both from 1; a rule about the whole file names its
 * last line): the file is a regular file of valid UTF-8 text without NUL bytes, every line (the
 * last one too) ends with a line end (LF or CRLF), no line is blank (empty or only spaces and
 * tabs: also not at the end); the header names each column asked for at most once, and every
 * required one; a name not asked for is an error, or, with extra_ok (a machine's log), a column
 * that is ignored — its fields are not read; every row has as many fields as the header, each
 * field of a column asked for a finite number (strtod, the whole field but the spaces and tabs
 * around it); there are exactly N rows (when N is given); the time column t increases by Ts at
 * every row within EILC_LOG_TS_TOLERANCE Ts (t in seconds: the file's t / t_scale).
 */
#ifndef EILC_TRIALLOG_H
#define EILC_TRIALLOG_H

#include <stdbool.h>
#include <stdio.h>

#include "eilc/error.h"

/** The longest line read, without its line end (a row of 1 + 64 + 64 + 64 numbers of 25 bytes). */
#define EILC_LOG_LINE_MAX 8192
/** At most this many columns. */
#define EILC_LOG_COLUMNS_MAX 256
/** |t(i) - t(i-1) - Ts| may be at most this fraction of Ts (a timestamp jitter of 1 %). */
#define EILC_LOG_TS_TOLERANCE 0.01

/** One column asked for. */
typedef struct {
    char name[16];      ///< eilc's name for it (t, u1, qm, ...)
    const char *header; ///< its name in the file's header when another (log.columns), else NULL
    bool required;      ///< missing is an error (else: index -1)
    int index;          ///< filled: its position in the file, -1 when absent
} eilc_log_column;

/** The name of column c in a file's header: its header, or its name. */
static inline const char *eilc_log_header_name(const eilc_log_column *c)
{
    return c->header ? c->header : c->name;
}

/** How a machine's file is read beyond its columns (zeroed: every column of the file asked
 *  for, t in seconds). */
typedef struct {
    double t_scale;     ///< the file's t per second (log.time_unit): t [s] = t / t_scale (0: 1)
    bool extra_ok;      ///< a column not asked for is ignored, not an error
    char *ignored;      ///< with extra_ok, if set: the ignored columns' names, ", "-joined
    size_t ignored_cap; ///< bytes of ignored (a longer list is cut with "...")
} eilc_log_options;

/** How a log is read row by row (eilc_log_scan). */
typedef struct {
    long N;             ///< > 0: exactly N rows; <= 0: at least 2
    const char *N_from; ///< what gives N, for the messages: NULL for sampling.N, else what has
                        ///< N rows (evaluate: "the first truth file 'PATH'")
    double Ts;          ///< > 0: the sample-time rule; <= 0: t only increasing
    eilc_log_options opt; ///< the time unit and the columns not asked for
    /** After the header (cols[].index filled), before any row; may be NULL. A status other
     *  than EILC_OK ends the read with it. */
    eilc_status (*header)(void *ctx, const eilc_log_column *cols, int ncols, eilc_error *err);
    /** Row i (from 0): v[j] the value of cols[j] (absent columns 0), checked by the rules; the
     *  array is the reader's, valid during the call. A status other than EILC_OK ends the read
     *  with it. */
    eilc_status (*row)(void *ctx, long i, const double *v, eilc_error *err);
    void *ctx;
} eilc_log_reader;

/**
 * Read path row by row: the columns cols[0..ncols) in any order (cols[0] must be the time
 * "t"), each row handed to r->row as it is read, so that the memory does not grow with the
 * file. *rows: the rows read. Errors: EILC_ERR_CONFIG (a rule above), EILC_ERR_IO (cannot
 * open), EILC_ERR_NOMEM, or what a callback returned.
 */
eilc_status eilc_log_scan(const char *path, eilc_log_column *cols, int ncols,
                          const eilc_log_reader *r, long *rows, eilc_error *err);

/**
 * Read path whole (eilc_log_scan with N = sampling.N > 0: the rows are bounded by the
 * configuration), into *data (malloc'd, N x ncols, data[i ncols + j] the value of cols[j] at
 * row i as the file has it — t in the file's unit; absent columns 0), *rows = N. Ts and opt
 * (may be NULL) as in eilc_log_reader. Errors as eilc_log_scan; EILC_ERR_BUG for N <= 0. On an
 * error *data is NULL.
 */
eilc_status eilc_log_read(const char *path, eilc_log_column *cols, int ncols, long N, double Ts,
                          const eilc_log_options *opt, double **data, long *rows,
                          eilc_error *err);

/** Set cols[*n..] to "PREFIX" (count 1 and !numbered) or "PREFIX1".."PREFIXcount"; *n grows. */
void eilc_log_columns_add(eilc_log_column *cols, int *n, const char *prefix, int count,
                          bool numbered, bool required);

/** Add the comma-separated names of list (e.g. "qm,acc"). */
void eilc_log_columns_add_list(eilc_log_column *cols, int *n, const char *list, bool required);

/** The names of cols[0..ncols) joined by ", " into buf (cut at cap): eilc's names, or with
 *  file_names those of the file's header (eilc_log_header_name). For messages. */
void eilc_log_columns_list(char *buf, size_t cap, const eilc_log_column *cols, int ncols,
                           bool file_names);

/** Write the header "name,name,..." of cols[0..ncols) (each its eilc_log_header_name, a CSV
 *  field) and a newline. */
void eilc_log_write_header(FILE *f, const eilc_log_column *cols, int ncols);

#endif
