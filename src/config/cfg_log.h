/**
 * @file cfg_log.h
 * @brief The `log` section: the format of a machine's files that `eilc step` and `eilc
 *        simulate` read and write (docs/definition.md §11.1) — which column of the file holds
 *        each of eilc's columns, and the unit of the time column.
 */
#ifndef EILC_CFG_LOG_H
#define EILC_CFG_LOG_H

#include "base/yamltree.h"

/** One of eilc's log columns under another name in the machine's files. */
typedef struct {
    char *name;   ///< eilc's name: t, u, u1, qm, acc, y1, r, tau, ... (owned)
    char *column; ///< the name of the file's column (owned)
} eilc_log_rename;

/** The values of time_unit, in the order of eilc_log_time_unit_names. */
enum { EILC_LOG_SECONDS, EILC_LOG_MILLISECONDS, EILC_LOG_MICROSECONDS, EILC_LOG_NANOSECONDS,
       EILC_LOG_TIME_UNIT_COUNT };

extern const char *const eilc_log_time_unit_names[EILC_LOG_TIME_UNIT_COUNT];

/** The `log` section. Zeroed: eilc's names, t in seconds. */
typedef struct {
    int time_unit;            ///< an index of eilc_log_time_unit_names
    int ncolumns;             ///< renames
    eilc_log_rename *columns; ///< log.columns, in the order given (owned)
} eilc_log_format;

/** The most renames log.columns may hold (a log has at most this many columns). */
#define EILC_LOG_RENAMES_MAX 256
/** The longest column name of a file, in bytes. */
#define EILC_LOG_COLUMN_NAME_MAX 200
/** The longest of eilc's column names, in bytes (t, u12, a plugin's measurement). */
#define EILC_LOG_NAME_MAX 15

/** The file's time per second: t in the file = scale x t in seconds (1, 1000, 10^6, 10^9). */
double eilc_log_time_scale(int time_unit);

/** The file's column of eilc's column name, NULL when the format does not rename it. */
const char *eilc_log_column_of(const eilc_log_format *f, const char *name);

/** Free what the format owns; it is zeroed. Safe on a zeroed format. */
void eilc_log_format_free(eilc_log_format *f);

#endif
