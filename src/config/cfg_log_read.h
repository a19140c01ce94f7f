/**
 * @file cfg_log_read.h
 * @brief The loader's reader and writer of log.columns (private to the loader): a mapping from
 *        eilc's column names to the file's.
 */
#ifndef EILC_CFG_LOG_READ_H
#define EILC_CFG_LOG_READ_H

#include "config/cfg_log.h"
#include "schema/cfg_base.h"
#include "schema/cfg_rows.h"

/**
 * Read log.columns (map: its value, NULL if absent) into f: a mapping of at most
 * EILC_LOG_RENAMES_MAX entries, each key one of eilc's names (a non-empty string of at most
 * EILC_LOG_NAME_MAX bytes of letters, digits and '_'), each value a column name (1 to
 * EILC_LOG_COLUMN_NAME_MAX bytes, no control character), no two values alike. Whether a key
 * is a column of this configuration's log is known only with the plant (its measurement names):
 * eilc step and simulate check it (offline.c), at the key's origin `log.columns.NAME`.
 */
void cfg_read_log_columns(cfg_ctx *x, const yt_node *map, eilc_log_format *f);

/** log.columns as YAML: `LEADcolumns:` and one `INDENT  NAME: "COLUMN"` line each. */
void cfg_put_log_columns(cfg_writer *w, const eilc_log_format *f, const char *lead,
                         const char *indent);

#endif
