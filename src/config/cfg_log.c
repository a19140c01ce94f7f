/* The `log` section (cfg_log.h, cfg_log_read.h): the time unit's scale, the renames read and
 * written. */
#include "config/cfg_log_read.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const eilc_log_time_unit_names[EILC_LOG_TIME_UNIT_COUNT] = {"s", "ms", "us", "ns"};

double eilc_log_time_scale(int time_unit)
{
    static const double scale[EILC_LOG_TIME_UNIT_COUNT] = {1.0, 1e3, 1e6, 1e9};
    return time_unit >= 0 && time_unit < EILC_LOG_TIME_UNIT_COUNT ? scale[time_unit] : 1.0;
}

const char *eilc_log_column_of(const eilc_log_format *f, const char *name)
{
    for (int i = 0; i < f->ncolumns; i++)
        if (!strcmp(f->columns[i].name, name))
            return f->columns[i].column;
    return NULL;
}

void eilc_log_format_free(eilc_log_format *f)
{
    for (int i = 0; i < f->ncolumns; i++) {
        free(f->columns[i].name);
        free(f->columns[i].column);
    }
    free(f->columns);
    memset(f, 0, sizeof *f);
}

/* eilc's names: t, u1, qm, tool_acc, ... */
static bool eilc_name(const char *s, size_t len)
{
    if (len == 0 || len > EILC_LOG_NAME_MAX || strlen(s) != len)
        return false;
    for (size_t i = 0; i < len; i++)
        if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
              (s[i] >= '0' && s[i] <= '9') || s[i] == '_'))
            return false;
    return true;
}

/* a header's field: no control character (C0, DEL; a C1 is two bytes of UTF-8, checked by the
 * log reader's UTF-8 rule), no NUL */
static bool column_name(const char *s, size_t len)
{
    if (len == 0 || len > EILC_LOG_COLUMN_NAME_MAX || strlen(s) != len)
        return false;
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)s[i] < 0x20 || s[i] == 0x7F)
            return false;
    return true;
}

void cfg_read_log_columns(cfg_ctx *x, const yt_node *map, eilc_log_format *f)
{
    if (!map || yt_is_null(map))
        return;
    if (map->kind != YT_MAPPING) {
        cfg_report_value(x, map, "log.columns",
                         "expected a mapping from eilc's column names to the file's, e.g. "
                         "{qm: enc_rad}, got %s",
                         cfg_kind_desc(map));
        return;
    }
    if (map->n > EILC_LOG_RENAMES_MAX) {
        cfg_report_value(x, map, "log.columns", "%zu columns; at most %d", map->n,
                         EILC_LOG_RENAMES_MAX);
        return;
    }
    if (map->n == 0)
        return;
    eilc_log_rename *r = calloc(map->n, sizeof *r);
    if (!r) {
        x->nomem = true;
        return;
    }
    int n = 0;
    for (size_t i = 0; i < map->n; i++) {
        const yt_node *k = map->pairs[i].key, *v = map->pairs[i].value;
        char path[PATH_CAP];
        if (k->kind != YT_SCALAR || !eilc_name(k->text, k->len)) {
            cfg_report_key(x, k, "log.columns",
                           "a key is one of eilc's column names (t, u, u1, qm, acc, y1, r, tau, "
                           "a plugin's measurement: letters, digits and '_', at most %d)",
                           EILC_LOG_NAME_MAX);
            continue;
        }
        cfg_child_path(path, "log.columns", k->text);
        bool twice = false;
        for (int j = 0; j < n && !twice; j++)
            twice = !strcmp(r[j].name, k->text);
        if (twice) {
            cfg_report_key(x, k, path, "given twice");
            continue;
        }
        cfg_record_origin(x, path, v);
        if (v->kind != YT_SCALAR || yt_is_null(v) || !column_name(v->text, v->len)) {
            cfg_report_value(x, v, path,
                             "expected the name of the file's column: a string of 1 to %d "
                             "bytes without control characters",
                             EILC_LOG_COLUMN_NAME_MAX);
            continue;
        }
        for (int j = 0; j < n; j++)
            if (!strcmp(r[j].column, v->text)) {
                cfg_report_value(x, v, path, "is also the column of log.columns.%s: a file's "
                                             "column holds one of eilc's",
                                 r[j].name);
            }
        r[n].name = strdup(k->text);
        r[n].column = strdup(v->text);
        if (!r[n].name || !r[n].column)
            x->nomem = true;
        n++;
    }
    /* what was read, also when a rule failed: freed with the configuration (which then does
     * not load) */
    for (int i = 0; i < f->ncolumns; i++) {
        free(f->columns[i].name);
        free(f->columns[i].column);
    }
    free(f->columns);
    f->columns = r;
    f->ncolumns = n;
}

void cfg_put_log_columns(cfg_writer *w, const eilc_log_format *f, const char *lead,
                         const char *indent)
{
    cfg_put(w, "%scolumns:\n", lead);
    for (int i = 0; i < f->ncolumns; i++) {
        cfg_put(w, "%s  %s: ", indent, f->columns[i].name);
        cfg_put_string(w, f->columns[i].column);
        cfg_put(w, "\n");
    }
}
