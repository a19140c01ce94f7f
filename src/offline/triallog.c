/* The log files of `eilc step`, `simulate` and `evaluate` (triallog.h): read with bounded lines
 * from a regular file (input.c), split as CSV (csv.c), checked as UTF-8 (utf8.c). */
#include "offline/triallog.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/csv.h"
#include "base/input.h"
#include "base/utf8.h"

void eilc_log_columns_add(eilc_log_column *cols, int *n, const char *prefix, int count,
                          bool numbered, bool required)
{
    for (int i = 0; i < count && *n < EILC_LOG_COLUMNS_MAX; i++) {
        eilc_log_column *c = &cols[(*n)++];
        if (count == 1 && !numbered)
            snprintf(c->name, sizeof c->name, "%s", prefix);
        else
            snprintf(c->name, sizeof c->name, "%s%d", prefix, i + 1);
        c->header = NULL;
        c->required = required;
        c->index = -1;
    }
}

void eilc_log_columns_add_list(eilc_log_column *cols, int *n, const char *list, bool required)
{
    const char *p = list;
    while (*p && *n < EILC_LOG_COLUMNS_MAX) {
        const char *q = strchr(p, ',');
        size_t len = q ? (size_t)(q - p) : strlen(p);
        eilc_log_column *c = &cols[(*n)++];
        snprintf(c->name, sizeof c->name, "%.*s", (int)len, p);
        c->header = NULL;
        c->required = required;
        c->index = -1;
        p += len + (q ? 1 : 0);
    }
}

void eilc_log_columns_list(char *buf, size_t cap, const eilc_log_column *cols, int ncols,
                           bool file_names)
{
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < ncols && o < cap; k++)
        o += (size_t)snprintf(buf + o, cap - o, "%s%s", k ? ", " : "",
                              file_names ? eilc_log_header_name(&cols[k]) : cols[k].name);
}

void eilc_log_write_header(FILE *f, const eilc_log_column *cols, int ncols)
{
    for (int j = 0; j < ncols; j++) {
        if (j)
            fputc(',', f);
        eilc_csv_write_field(f, eilc_log_header_name(&cols[j]));
    }
    fputc('\n', f);
}

/* The byte column (from 1) of the first byte of line that is not valid UTF-8, 0 if none. */
static long invalid_utf8_at(const char *line)
{
    for (const unsigned char *p = (const unsigned char *)line; *p;) {
        uint32_t c;
        size_t n = eilc_utf8_decode(p, &c);
        if (n == 0)
            return (long)(p - (const unsigned char *)line) + 1;
        p += n;
    }
    return 0;
}

/* What one read needs: the file, its line, the fields and where each begins. */
typedef struct {
    const char *path;
    FILE *f;
    char *line, *copy;
    char *fields[EILC_LOG_COLUMNS_MAX + 1];
    long col[EILC_LOG_COLUMNS_MAX + 1]; /* byte column of each field */
    long row;                           /* line number of the line read */
} reader;

/* The next line, checked as text; false at the end of the file (or an error: *st). */
static bool next_line(reader *rd, eilc_status *st, eilc_error *err)
{
    eilc_input_line_info li;
    *st = EILC_OK;
    if (!eilc_input_line(rd->f, rd->line, EILC_LOG_LINE_MAX + 2, &li))
        return false;
    rd->row++;
    if (li.nul)
        *st = eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld:%ld: a NUL byte: not a text file",
                             rd->path, rd->row, (long)(strlen(rd->line) + 1));
    else if (li.len > EILC_LOG_LINE_MAX + 1)
        *st = eilc_error_set(err, EILC_ERR_CONFIG,
                             "%s:%ld:1: the line is longer than %d bytes", rd->path, rd->row,
                             EILC_LOG_LINE_MAX);
    else if (!li.ended)
        *st = eilc_error_set(err, EILC_ERR_CONFIG,
                             "%s:%ld:%lld: the last row has no line end: a truncated file (a "
                             "writer cut short?)",
                             rd->path, rd->row, li.len + 1);
    if (*st != EILC_OK)
        return false;
    size_t len = strlen(rd->line);
    if (len > 0 && rd->line[len - 1] == '\r')
        rd->line[--len] = '\0';
    /* a UTF-8 byte order mark before the header (spreadsheets write one) is not a name */
    if (rd->row == 1 && (unsigned char)rd->line[0] == 0xEF &&
        (unsigned char)rd->line[1] == 0xBB && (unsigned char)rd->line[2] == 0xBF)
        memmove(rd->line, rd->line + 3, len - 2);
    long bad = invalid_utf8_at(rd->line);
    if (bad) {
        *st = eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld:%ld: not valid UTF-8 text", rd->path,
                             rd->row, bad);
        return false;
    }
    return true;
}

/* Split the line into fields; their byte columns. Returns the count, -1 on a bad quote. */
static int split(reader *rd)
{
    strcpy(rd->copy, rd->line);
    int n = eilc_csv_split(rd->copy, rd->fields, EILC_LOG_COLUMNS_MAX + 1);
    for (int i = 0; i < n; i++)
        rd->col[i] = (long)(rd->fields[i] - rd->copy) + 1;
    return n;
}

/* Add name to the list of ignored columns (", "-joined, cut with "..."). */
static void note_ignored(const eilc_log_options *opt, const char *name)
{
    if (!opt->ignored || opt->ignored_cap < 8)
        return;
    size_t len = strlen(opt->ignored);
    if (len >= 3 && !strcmp(opt->ignored + len - 3, "..."))
        return;
    const size_t need = len + (len ? 2 : 0) + strlen(name) + 1;
    if (need + 5 > opt->ignored_cap)
        snprintf(opt->ignored + len, opt->ignored_cap - len, "%s...", len ? ", " : "");
    else
        snprintf(opt->ignored + len, opt->ignored_cap - len, "%s%s", len ? ", " : "", name);
}

static eilc_status read_header(reader *rd, eilc_log_column *cols, int ncols,
                               const eilc_log_options *opt, int *nfields, eilc_error *err)
{
    eilc_status st;
    if (!next_line(rd, &st, err))
        return st != EILC_OK ? st
                             : eilc_error_set(err, EILC_ERR_CONFIG,
                                              "%s:1:1: the file is empty (expected a header of "
                                              "column names, then one row per sample)",
                                              rd->path);
    const char *q = rd->line;
    while (*q == ' ' || *q == '\t')
        q++;
    if (*q == '\0')
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:1:1: a blank line where the header of column names belongs",
                              rd->path);
    int n = split(rd);
    if (n < 0)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:1:1: the header is not a CSV line (a quote not closed, or more "
                              "than %d columns)",
                              rd->path, EILC_LOG_COLUMNS_MAX);
    if (opt->ignored && opt->ignored_cap > 0)
        opt->ignored[0] = '\0';
    for (int i = 0; i < n; i++) {
        int j = 0;
        while (j < ncols && strcmp(eilc_log_header_name(&cols[j]), rd->fields[i]) != 0)
            j++;
        if (j == ncols && opt->extra_ok) { /* a column eilc does not use */
            note_ignored(opt, rd->fields[i]);
            continue;
        }
        if (j == ncols) {
            char allowed[EILC_LOG_COLUMNS_MAX * 8];
            eilc_log_columns_list(allowed, sizeof allowed, cols, ncols, true);
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:1:%ld: unknown column '%s' (the columns of this log: %s)",
                                  rd->path, rd->col[i], rd->fields[i], allowed);
        }
        if (cols[j].index >= 0)
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:1:%ld: column '%s' is given twice (first as column %d)",
                                  rd->path, rd->col[i], rd->fields[i], cols[j].index + 1);
        cols[j].index = i;
    }
    for (int j = 0; j < ncols; j++)
        if (cols[j].required && cols[j].index < 0 && cols[j].header)
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:1:1: the header has no column '%s' (log.columns.%s: the "
                                  "column of %s)",
                                  rd->path, cols[j].header, cols[j].name, cols[j].name);
        else if (cols[j].required && cols[j].index < 0)
            return eilc_error_set(err, EILC_ERR_CONFIG, "%s:1:1: the header has no column '%s'",
                                  rd->path, cols[j].name);
    *nfields = n;
    return EILC_OK;
}

/* A space or a tab: what may stand around a number, and all a blank line holds. */
static bool is_blank(char c)
{
    return c == ' ' || c == '\t';
}

static bool blank_line(const char *line)
{
    while (is_blank(*line))
        line++;
    return *line == '\0';
}

/* One row into out[0..ncols): every field a finite number (spaces and tabs around it allowed);
 * t increasing by Ts. */
static eilc_status read_row(reader *rd, const eilc_log_column *cols, int ncols, int nfields,
                            double Ts, double t_scale, double t_prev, long i, double *out,
                            eilc_error *err)
{
    int n = split(rd);
    if (n != nfields)
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld:1: %s (the header has %d columns)",
                              rd->path, rd->row,
                              n < 0 ? "not a CSV row (a quote not closed)" : "a row of a "
                                                                             "different length",
                              nfields);
    for (int j = 0; j < ncols; j++) {
        if (cols[j].index < 0) {
            out[j] = 0.0;
            continue;
        }
        const char *s = rd->fields[cols[j].index];
        const long col = rd->col[cols[j].index];
        /* the blanks around a number, on both sides alike; strtod would skip other white space
         * in front (a form feed, a vertical tab), which is not a number's */
        const char *p = s;
        while (is_blank(*p))
            p++;
        char *end = (char *)p;
        double v = 0.0;
        if (*p && !isspace((unsigned char)*p)) {
            errno = 0;
            v = strtod(p, &end);
        }
        const char *rest = end;
        while (end != p && is_blank(*rest))
            rest++;
        if (end == p || *rest)
            return eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld:%ld: %s: '%s' is not a number",
                                  rd->path, rd->row, col, eilc_log_header_name(&cols[j]), s);
        if (!isfinite(v))
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:%ld:%ld: %s: '%s' is not finite (NaN or Inf, or beyond "
                                  "the range of a double)",
                                  rd->path, rd->row, col, eilc_log_header_name(&cols[j]), s);
        out[j] = v;
    }
    const long tcol = rd->col[cols[0].index];
    if (i > 0 && !(out[0] > t_prev))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:%ld: t = %.17g does not increase (the row before: %.17g)",
                              rd->path, rd->row, tcol, out[0], t_prev);
    /* the sample time in seconds: the file's difference divided by its unit's scale */
    const double dt = (out[0] - t_prev) / t_scale;
    if (i > 0 && Ts > 0.0 && fabs(dt - Ts) > EILC_LOG_TS_TOLERANCE * Ts)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:%ld: the sample time t - t_before = %.9g s differs from "
                              "sampling.Ts = %.9g s by more than %g %% (a sample missing, or "
                              "another sample rate%s?)",
                              rd->path, rd->row, tcol, dt, Ts, 100.0 * EILC_LOG_TS_TOLERANCE,
                              t_scale == 1.0 ? "" : ", or another log.time_unit");
    return EILC_OK;
}

/* The end of the file: the row count against N; line is the file's last line. */
static eilc_status check_count(const char *path, long line, long n, const eilc_log_reader *r,
                               eilc_error *err)
{
    const long N = r->N;
    if (n == 0 && N > 0 && !r->N_from)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:1: a header only, no rows of samples (expected sampling.N "
                              "= %ld of them)",
                              path, line, N);
    if (n == 0 && N > 0)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:1: a header only, no rows of samples (expected %ld, as %s "
                              "has)",
                              path, line, N, r->N_from);
    if (n == 0)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:1: a header only, no rows of samples (expected at least 2)",
                              path, line);
    if (N > 0 && n != N && !r->N_from)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:1: the file ends after %ld rows of samples, but sampling.N "
                              "= %ld",
                              path, line, n, N);
    if (N > 0 && n != N)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:%ld:1: the file ends after %ld rows of samples, but %s has %ld",
                              path, line, n, r->N_from, N);
    if (n < 2)
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld:1: one row of samples (at least 2)",
                              path, line);
    return EILC_OK;
}

eilc_status eilc_log_scan(const char *path, eilc_log_column *cols, int ncols,
                          const eilc_log_reader *r, long *rows, eilc_error *err)
{
    *rows = 0;
    reader rd = {.path = path};
    const char *kind;
    long long bytes;
    switch (eilc_input_open(path, EILC_INPUT_ANY_SIZE, &rd.f, &kind, &bytes)) {
    case EILC_INPUT_OK:
        break;
    case EILC_INPUT_NOT_REGULAR:
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s: it is %s, not a regular file", path,
                              kind);
    default:
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s: cannot open: %s", path,
                              strerror(errno));
    }
    eilc_status st = EILC_OK;
    rd.line = malloc(EILC_LOG_LINE_MAX + 2);
    rd.copy = malloc(EILC_LOG_LINE_MAX + 2);
    double *v = malloc(sizeof(double) * (size_t)(ncols > 0 ? ncols : 1));
    int nfields = 0;
    if (!rd.line || !rd.copy || !v)
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory reading %s", path);
    if (st == EILC_OK)
        st = read_header(&rd, cols, ncols, &r->opt, &nfields, err);
    if (st == EILC_OK && r->header)
        st = r->header(r->ctx, cols, ncols, err);
    long n = 0;
    double t_prev = 0.0;
    while (st == EILC_OK && next_line(&rd, &st, err)) {
        if (blank_line(rd.line)) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld:1: a blank line (every line after the header is a row of "
                                "samples: remove the blank lines, also those at the end)",
                                path, rd.row);
            break;
        }
        if (r->N > 0 && n == r->N) {
            st = r->N_from ? eilc_error_set(err, EILC_ERR_CONFIG,
                                            "%s:%ld:1: more rows of samples than the %ld of %s",
                                            path, rd.row, r->N, r->N_from)
                           : eilc_error_set(err, EILC_ERR_CONFIG,
                                            "%s:%ld:1: more than sampling.N = %ld rows of samples",
                                            path, rd.row, r->N);
            break;
        }
        st = read_row(&rd, cols, ncols, nfields, r->Ts, r->opt.t_scale > 0 ? r->opt.t_scale : 1.0,
                      t_prev, n, v, err);
        if (st == EILC_OK)
            st = r->row(r->ctx, n, v, err);
        t_prev = v[0];
        n++;
    }
    if (st == EILC_OK)
        st = check_count(path, rd.row, n, r, err);
    fclose(rd.f);
    free(rd.line);
    free(rd.copy);
    free(v);
    if (st == EILC_OK)
        *rows = n;
    return st;
}

/* eilc_log_read: each row into its place in the table. */
typedef struct {
    double *data;
    int ncols;
} table;

static eilc_status keep_row(void *ctx, long i, const double *v, eilc_error *err)
{
    (void)err;
    const table *t = ctx;
    memcpy(t->data + (size_t)i * (size_t)t->ncols, v, sizeof(double) * (size_t)t->ncols);
    return EILC_OK;
}

eilc_status eilc_log_read(const char *path, eilc_log_column *cols, int ncols, long N, double Ts,
                          const eilc_log_options *opt, double **data, long *rows,
                          eilc_error *err)
{
    *data = NULL;
    *rows = 0;
    if (N <= 0)
        return eilc_error_set(err, EILC_ERR_BUG, "%s: a log read whole needs its row count", path);
    table t = {malloc(sizeof(double) * (size_t)N * (size_t)ncols), ncols};
    if (!t.data)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory reading %s (%ld rows)", path,
                              N);
    eilc_log_reader r = {.N = N, .Ts = Ts, .row = keep_row, .ctx = &t};
    if (opt)
        r.opt = *opt;
    eilc_status st = eilc_log_scan(path, cols, ncols, &r, rows, err);
    if (st != EILC_OK) {
        free(t.data);
        return st;
    }
    *data = t.data;
    return EILC_OK;
}
