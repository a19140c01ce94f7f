/*
 * The reference section (cfg_reference.h): the built-in filtered step (amplitude, a number or
 * one per component of z; fir_length and fir_passes) or r read from a CSV file
 * (reference.file), split by the one CSV splitter, eilc_csv_split (csv.h).
 */
#include "config/cfg_reference.h"

#include "config/cfg_keys.h"

#include "base/input.h"
#include "schema/cfg_matrix.h"
#include "base/csv.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* reference.amplitude: a number, or a list of nz numbers (one per component of z). */
static void read_amplitude(cfg_ctx *x, const yt_node *n, eilc_amplitude *a)
{
    if (n->kind != YT_SEQUENCE) {
        cfg_read_double(x, n, "reference.amplitude", R_ANY, &a->value);
        return;
    }
    char why[256];
    snprintf(why, sizeof why, "%s, so amplitude must be a number or a list of nz = %d numbers",
             x->nz_src, x->nz);
    double *v;
    int got;
    if (!cfg_read_vector(x, n, "reference.amplitude", x->nz, why, &v, &got))
        return;
    a->list = v;
    a->n = got;
    a->value = v[0];
}

static bool is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t')
            return false;
    return true;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    return s;
}

/* A field of the CSV for a message: at most 40 bytes, non-ASCII bytes as '?'. */
static void show_field(char *buf, size_t cap, const char *s)
{
    size_t o = 0;
    for (; *s && o + 4 < cap; s++) {
        if (o == 40) {
            snprintf(buf + o, cap - o, "...");
            return;
        }
        buf[o++] = (unsigned char)*s >= 0x80 ? '?' : *s;
    }
    buf[o] = '\0';
}

/* A line of the CSV split into fields (RFC 4180, eilc_csv_split): the fields, unquoted ones
 * trimmed of blanks; which were quoted (text, never a number: "3" is a quoted string); and the
 * line as it was, to show a quoted field as written. Buffers grow with the lines. */
typedef struct {
    char **field;
    bool *quoted;
    char *raw;
    size_t cap, rawcap;
} csv_row;

enum { SPLIT_MALFORMED = -1, SPLIT_NOMEM = -2, SPLIT_TOO_WIDE = -3 };

/* Split line[0..n) (NUL-terminated) into r; the number of fields or SPLIT_*. */
static int split_row(csv_row *r, char *line, size_t n)
{
    size_t commas = 0; /* at most commas + 1 fields */
    for (size_t i = 0; i < n; i++)
        commas += line[i] == ',';
    if (commas >= (size_t)INT_MAX)
        return SPLIT_TOO_WIDE;
    if (commas + 1 > r->cap) {
        size_t cap = 2 * (commas + 1);
        char **field = realloc(r->field, cap * sizeof *field);
        if (field)
            r->field = field;
        bool *quoted = realloc(r->quoted, cap * sizeof *quoted);
        if (quoted)
            r->quoted = quoted;
        if (!field || !quoted)
            return SPLIT_NOMEM;
        r->cap = cap;
    }
    if (n + 1 > r->rawcap) {
        char *raw = realloc(r->raw, n + 1);
        if (!raw)
            return SPLIT_NOMEM;
        r->raw = raw;
        r->rawcap = n + 1;
    }
    memcpy(r->raw, line, n + 1);
    int nf = eilc_csv_split(line, r->field, (int)(commas + 1));
    if (nf < 0)
        return SPLIT_MALFORMED;
    for (int i = 0; i < nf; i++) {
        /* a quoted field starts (in place) where its opening quote was */
        r->quoted[i] = r->raw[r->field[i] - line] == '"';
        if (!r->quoted[i])
            r->field[i] = trim(r->field[i]);
    }
    return nf;
}

/* Field i of nf for a message, as written: a quoted field with its quotes. */
static void show_column(char *buf, size_t cap, csv_row *r, const char *line, size_t n, int i,
                        int nf)
{
    if (!r->quoted[i]) {
        show_field(buf, cap, r->field[i]);
        return;
    }
    /* from the opening quote to the comma before the next field (the end of the line) */
    size_t start = (size_t)(r->field[i] - line);
    size_t end = i + 1 < nf ? (size_t)(r->field[i + 1] - line) - 1 : n;
    r->raw[end] = '\0';
    show_field(buf, cap, r->raw + start);
}

/* The longest line of reference.file, without its line end: a row of nz <= 64 numbers of 24
 * characters is 1.6 KB, a line of names not much more. */
enum { REF_LINE_MAX = 4096 };

typedef enum { LINE_OK, LINE_END, LINE_TOO_LONG, LINE_ERROR } line_status;

/* The next line of f into buf (REF_LINE_MAX + 2 bytes), its line end (LF or CRLF) removed and
 * NUL-terminated; *n its length, NUL bytes in it kept (the caller refuses them); *consumed
 * counts the bytes read. At most REF_LINE_MAX + 2 bytes of a line are read: LINE_TOO_LONG when
 * it is longer (the rest stays unread). LINE_END: the end of the file, no line. */
static line_status read_line(FILE *f, char *buf, size_t *n, long long *consumed)
{
    size_t len = 0;
    int ch;
    while ((ch = getc_unlocked(f)) != EOF) { /* the stream is this thread's alone */
        ++*consumed;
        if (ch == '\n')
            break;
        if (len == REF_LINE_MAX + 1) /* room for a CR before the LF */
            return LINE_TOO_LONG;
        buf[len++] = (char)ch;
    }
    if (ch == EOF && ferror(f))
        return LINE_ERROR;
    if (ch == EOF && len == 0)
        return LINE_END;
    if (len > 0 && buf[len - 1] == '\r')
        len--;
    if (len > REF_LINE_MAX)
        return LINE_TOO_LONG;
    buf[len] = '\0';
    *n = len;
    return LINE_OK;
}

/*
 * reference.file: r(t) for t = 0..N-1 from a CSV file (RFC 4180), one row per sample, nz
 * numbers a row, an optional first line of column names (a first line whose fields are not all
 * numbers; a quoted field is a name, never a number). Problems are reported at the `file` key
 * (at), naming the CSV's line and column. Only a regular file is read (input.h), a line of at
 * most REF_LINE_MAX bytes, a file of at most what N such lines and a line of names take: /dev/zero
 * or a file without a line end is refused for what it is, not read until memory runs out.
 */
static void read_reference_csv(cfg_ctx *x, const yt_node *at, const char *path, long N, int nz,
                               double **out)
{
    const char *key = "reference.file";
    const long long max_bytes = ((long long)N + 1) * (REF_LINE_MAX + 2);
    FILE *f;
    const char *kind;
    long long size;
    switch (eilc_input_open(path, max_bytes, &f, &kind, &size)) {
    case EILC_INPUT_OK:
        break;
    case EILC_INPUT_CANNOT_OPEN:
        cfg_report_value(x, at, key, "cannot open %s: %s", path, strerror(errno));
        return;
    case EILC_INPUT_NOT_REGULAR:
        cfg_report_value(x, at, key, "%s: is %s, not a regular file (a CSV file of samples)", path,
                         kind);
        return;
    case EILC_INPUT_TOO_LARGE:
        cfg_report_value(x, at, key,
                         "%s: is %lld bytes; a reference of sampling.N = %ld rows has at most "
                         "%lld (a line of names and N lines of at most %d bytes)",
                         path, size, N, max_bytes, REF_LINE_MAX);
        return;
    }
    double *v = NULL;
    size_t cap = 0;
    char line[REF_LINE_MAX + 2];
    long lineno = 0, rows = 0, blank = 0;
    long long consumed = 0;
    bool header = false, failed = false;
    csv_row row = {NULL, NULL, NULL, 0, 0};
    line_status ls;
    size_t n;
    while (!failed && (ls = read_line(f, line, &n, &consumed)) != LINE_END) {
        lineno++;
        if (ls == LINE_ERROR) {
            cfg_report_value(x, at, key, "cannot read %s: %s", path, strerror(errno));
            failed = true;
            break;
        }
        if (ls == LINE_TOO_LONG) {
            cfg_report_value(x, at, key,
                             "%s:%ld: longer than %d bytes (a line end missing?); a row holds nz "
                             "= %d %s",
                             path, lineno, REF_LINE_MAX, nz, nz == 1 ? "number" : "numbers");
            failed = true;
            break;
        }
        if (consumed > max_bytes) { /* empty lines at the end, or a file that grows */
            cfg_report_value(x, at, key,
                             "%s: more than %lld bytes; a reference of sampling.N = %ld rows has "
                             "at most that (a line of names and N lines of at most %d bytes)",
                             path, max_bytes, N, REF_LINE_MAX);
            failed = true;
            break;
        }
        if (memchr(line, '\0', n)) {
            cfg_report_value(x, at, key, "%s:%ld: contains a NUL byte; not a CSV file of numbers",
                             path, lineno);
            failed = true;
            break;
        }
        if (is_blank(line)) {
            if (!blank)
                blank = lineno;
            continue;
        }
        if (blank) {
            cfg_report_value(x, at, key,
                             "%s:%ld: empty line; every row holds nz = %d %s (only the end of the "
                             "file may have empty lines)",
                             path, blank, nz, nz == 1 ? "number" : "numbers");
            failed = true;
            break;
        }
        int nf = split_row(&row, line, n);
        if (nf == SPLIT_NOMEM) {
            x->nomem = true;
            failed = true;
            break;
        }
        if (nf == SPLIT_MALFORMED || nf == SPLIT_TOO_WIDE) {
            cfg_report_value(x, at, key,
                             nf == SPLIT_MALFORMED
                                 ? "%s:%ld: a quoted field is not closed, or text follows its "
                                   "closing quote (RFC 4180); not a row of numbers"
                                 : "%s:%ld: far too many columns; not a row of numbers",
                             path, lineno);
            failed = true;
            break;
        }
        bool numeric = true;
        for (int i = 0; i < nf; i++)
            numeric = numeric && !row.quoted[i] &&
                      (cfg_is_decimal_number(row.field[i]) || cfg_is_nonfinite_word(row.field[i]));
        if (lineno == 1 && !numeric) {
            header = true;
            if (nf != nz) {
                cfg_report_value(x, at, key,
                                 "%s:1: the header line names %d %s; expected nz = %d (one column "
                                 "per component of z)",
                                 path, nf, nf == 1 ? "column" : "columns", nz);
                failed = true;
            }
            continue;
        }
        if (nf != nz) {
            cfg_report_value(x, at, key,
                             "%s:%ld: has %d %s; expected nz = %d (one number per component of z)",
                             path, lineno, nf, nf == 1 ? "column" : "columns", nz);
            failed = true;
            break;
        }
        if (rows == N) {
            cfg_report_value(
                x, at, key,
                "%s:%ld: more than sampling.N = %ld rows of samples; the file must have "
                "exactly one row per sample",
                path, lineno, N);
            failed = true;
            break;
        }
        size_t need = (size_t)(rows + 1) * (size_t)nz;
        if (need > cap) {
            size_t ncap = cap ? 2 * cap : 1024;
            if (ncap > (size_t)N * (size_t)nz)
                ncap = (size_t)N * (size_t)nz;
            double *nv = realloc(v, ncap * sizeof *v);
            if (!nv) {
                x->nomem = true;
                failed = true;
                break;
            }
            v = nv;
            cap = ncap;
        }
        for (int i = 0; i < nf && !failed; i++) {
            const char *t = row.field[i];
            char shown[64];
            show_column(shown, sizeof shown, &row, line, n, i, nf);
            if (!row.quoted[i] && cfg_is_nonfinite_word(t)) {
                cfg_report_value(x, at, key,
                                 "%s:%ld: column %d: \"%s\": not a finite number; NaN and infinity "
                                 "are not allowed",
                                 path, lineno, i + 1, shown);
                failed = true;
            } else if (row.quoted[i] || !cfg_is_decimal_number(t)) {
                cfg_report_value(x, at, key, "%s:%ld: column %d: \"%s\": not a number", path,
                                 lineno, i + 1, shown);
                failed = true;
            } else {
                errno = 0;
                double d = strtod(t, NULL);
                if (errno == ERANGE) {
                    cfg_report_value(x, at, key,
                                     "%s:%ld: column %d: \"%s\": does not fit in a double", path,
                                     lineno, i + 1, shown);
                    failed = true;
                }
                v[(size_t)rows * (size_t)nz + (size_t)i] = d;
            }
        }
        rows++;
    }
    if (!failed && rows < N) {
        cfg_report_value(x, at, key,
                         "%s: has %ld %s of samples%s; sampling.N = %ld, so the file must have "
                         "exactly %ld rows (one per sample)",
                         path, rows, rows == 1 ? "row" : "rows",
                         header ? " (after a first line of column names)" : "", N, N);
        failed = true;
    }
    free(row.field);
    free(row.quoted);
    free(row.raw);
    fclose(f);
    if (failed)
        free(v);
    else
        *out = v;
}

void cfg_read_reference(cfg_ctx *x, const yt_node *map, eilc_config *c, const char *file,
                        const cfg_value *n)
{
    cfg_values v;
    cfg_read_config_section(x, map, CFG_S_REFERENCE, c, NULL, "reference", NULL, &v);
    const cfg_value *fir = cfg_value_of(&v, "fir_length");
    const yt_node *amp = cfg_value_of(&v, "amplitude")->node;
    const yt_node *rfile = cfg_value_of(&v, "file")->node;
    if (amp)
        read_amplitude(x, amp, &c->amplitude);
    if (rfile) {
        /* r from a file: the built-in step's keys do not apply */
        for (size_t i = 0; i < v.n; i++)
            if (v.v[i].node && (v.v[i].key->flags & CFG_STEP)) {
                char path[PATH_CAP];
                cfg_key_path(path, sizeof path, v.v[i].key);
                cfg_report_value(x, v.v[i].node, path,
                                 "not allowed together with reference.file (the file gives r "
                                 "itself; amplitude, fir_length and fir_passes describe the "
                                 "built-in filtered step)");
            }
        char *written = NULL;
        if (cfg_read_string(x, rfile, "reference.file", CFG_STR_PATH, &written)) {
            eilc_data_file *f = &c->reference_file;
            f->path = cfg_resolve_input(x, file, written);
            free(written);
            if (f->path && n->ok && x->nz > 0) {
                read_reference_csv(x, rfile, f->path, c->N, x->nz, &f->data);
                f->n = f->data ? (size_t)c->N * (size_t)x->nz : 0;
            }
        }
    } else if (n->ok && fir->ok && c->fir_length > c->N) {
        /* docs/definition.md §1: the moving average fits in one trial. */
        if (fir->node)
            cfg_report_value(x, fir->node, "reference.fir_length", "must be <= sampling.N (%ld)",
                             c->N);
        else
            cfg_report_value(x, n->node, "sampling.N",
                             "must be >= reference.fir_length (%ld, the default)", c->fir_length);
    }
}
