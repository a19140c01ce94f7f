/*
 * The experiment configuration (config.h): defaults of SPEC.md §1, the YAML schema, the
 * command-line overrides and the effective configuration written back.
 *
 * Loading runs in three steps, none of which computes anything (STYLE.md practice 6):
 *   1. parse the file into a tree with marks (yamltree.c);
 *   2. apply the `--set PATH=VALUE` overrides to the tree, in order;
 *   3. interpret the tree section by section against the schema tables below, collecting one
 *      message per violated rule (`file:line:column: key.path: value: what is allowed`).
 * Messages are sorted by position before they are returned, so they read in file order.
 */
#include "eilc/config.h"

#include "yamltree.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

enum {
    CASE_NAME_MAX = 200,       ///< bytes in a case name
    MAX_CASES = 10000,         ///< entries in `cases`
    MAX_FILE_BYTES = 16 << 20, ///< a configuration is a few hundred bytes
    MAX_PATH_SEGMENTS = 32,    ///< in an override path
    PATH_CAP = 320,            ///< a key path as printed (longer paths are truncated)
    VALUE_SHOWN = 80           ///< bytes of an offending value shown in a message
};

/* ------------------------------------------------------------------------------------------ */
/* Enumerations                                                                                */

static const char *const plant_types[] = {"flexible_joint"};
static const char *const estimator_types[] = {"ekf"};
static const char *const weightings[] = {"covariance", "identity"};
static const char *const solvers[] = {"lifted", "riccati"};

const char *eilc_solver_name(eilc_solver s)
{
    return (unsigned)s < sizeof solvers / sizeof solvers[0] ? solvers[s] : "unknown";
}

const char *eilc_weighting_name(eilc_weighting w)
{
    return (unsigned)w < sizeof weightings / sizeof weightings[0] ? weightings[w] : "unknown";
}

/* ------------------------------------------------------------------------------------------ */
/* Defaults and ownership                                                                      */

/* The ilc section's defaults (SPEC.md §3 and Table 1, Test 1). */
static eilc_case default_case(void)
{
    eilc_case k;
    k.name = NULL;
    k.Wu = 0.1;
    k.lambda = 1.0;
    k.weighting = EILC_WEIGHTING_COVARIANCE;
    k.scale_weights = true;
    k.solver = EILC_SOLVER_LIFTED;
    return k;
}

eilc_status eilc_config_defaults(eilc_config *c)
{
    memset(c, 0, sizeof *c);

    /* SPEC.md §1, "Default parameters" */
    c->plant_type = EILC_PLANT_FLEXIBLE_JOINT;
    c->joint.Jm = 5.0e-3;
    c->joint.Ja = 0.042;
    c->joint.k1 = 16.7;
    c->joint.k3 = 1.5e4;
    c->joint.d = 0.1;
    c->joint.fv = 6.0e-3;
    c->joint.fc = 0.01;
    c->joint.mu_k = 0.5;
    c->joint.alpha = 100.0;
    c->joint.beta = 10.0;
    c->joint.arm_length = 1.53;
    c->joint.gear_ratio = 220.0;
    c->process_noise_var = 1.0e-6;
    c->measurement_noise_var[0] = 1.0e-4;
    c->measurement_noise_var[1] = 1.0e-4;
    c->kp = 1.0;
    c->Ts = 1.0e-3;
    c->N = 1000;
    c->amplitude = 0.25;
    c->fir_length = 100;
    c->fir_passes = 4;
    c->estimator_type = EILC_ESTIMATOR_EKF;
    c->est_Q = 1.0e-6;
    c->est_R[0] = 1.0e-4;
    c->est_R[1] = 1.0e-4;
    for (int i = 0; i < 4; i++)
        c->est_P0[i] = 1.0e-4;
    /* plant_x0 and est_x0 are 0 (memset) */
    c->iterations = 100;
    c->ilc = default_case();
    c->runs = 100;
    c->seed = 1;

    c->source = strdup("");
    c->csv_path = strdup("results/default.csv");
    c->cases = calloc(1, sizeof *c->cases);
    if (!c->source || !c->csv_path || !c->cases) {
        eilc_config_free(c);
        return EILC_ERR_NOMEM;
    }
    c->ncases = 1;
    c->cases[0] = c->ilc;
    c->cases[0].name = strdup("default");
    if (!c->cases[0].name) {
        eilc_config_free(c);
        return EILC_ERR_NOMEM;
    }
    return EILC_OK;
}

void eilc_config_free(eilc_config *c)
{
    if (!c)
        return;
    if (c->cases)
        for (int i = 0; i < c->ncases; i++)
            free(c->cases[i].name);
    free(c->cases);
    free(c->ilc.name);
    free(c->source);
    free(c->csv_path);
    free(c->trajectories_path);
    memset(c, 0, sizeof *c);
}

/* ------------------------------------------------------------------------------------------ */
/* Messages                                                                                    */

typedef struct {
    char *text;
    int group; ///< 0: has a file position, 1: from an override or without position
    int line, column;
    size_t seq; ///< order of detection, to keep the sort stable
} cfg_message;

typedef struct {
    cfg_message *msgs;
    size_t n, cap;
    bool nomem;
} cfg_ctx;

/* The code point of the UTF-8 sequence at s (in *cp) and its length; 0 if the bytes there are
 * not a valid shortest-form sequence of a Unicode scalar value (stops at a NUL). */
static size_t utf8_decode(const unsigned char *s, uint32_t *cp)
{
    size_t n;
    uint32_t v, min;
    if (s[0] < 0x80) {
        *cp = s[0];
        return 1;
    } else if ((s[0] & 0xE0) == 0xC0) {
        n = 2, v = s[0] & 0x1Fu, min = 0x80;
    } else if ((s[0] & 0xF0) == 0xE0) {
        n = 3, v = s[0] & 0x0Fu, min = 0x800;
    } else if ((s[0] & 0xF8) == 0xF0) {
        n = 4, v = s[0] & 0x07u, min = 0x10000;
    } else {
        return 0;
    }
    for (size_t i = 1; i < n; i++) {
        if ((s[i] & 0xC0) != 0x80)
            return 0;
        v = v << 6 | (s[i] & 0x3Fu);
    }
    if (v < min || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF))
        return 0;
    *cp = v;
    return n;
}

/* A character YAML carries as it is in a double-quoted scalar or a comment: printable (what
 * libyaml's reader accepts) and not a line break (NEL, LS, PS; YAML 1.1 folds them) or a BOM. */
static bool yaml_plain_char(uint32_t c)
{
    if (c < 0x80)
        return c >= 0x20 && c != 0x7F;
    if (c < 0xA0 || c == 0x2028 || c == 0x2029 || c == 0xFEFF)
        return false;
    return c <= 0xD7FF || (c >= 0xE000 && c <= 0xFFFD) || c >= 0x10000;
}

/* Control characters and line breaks a case name may not hold: C0, DEL, C1 (NEL among them),
 * LS and PS; and bytes that are not UTF-8 (cannot come from YAML, checked all the same). */
static bool has_control_character(const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = utf8_decode(p, &c);
        if (n == 0 || c < 0x20 || c == 0x7F || (c >= 0x80 && c <= 0x9F) || c == 0x2028 ||
            c == 0x2029)
            return true;
        p += n;
    }
    return false;
}

static void show_mark(char *buf, size_t cap, yt_mark m)
{
    if (m.line > 0)
        snprintf(buf, cap, "%s:%d:%d", m.origin, m.line, m.column);
    else
        snprintf(buf, cap, "%s", m.origin);
}

/* A scalar as written (quoted ones in double quotes, escaped), or a collection's summary. */
static void show_value(char *buf, size_t cap, const yt_node *n)
{
    if (n->kind == YT_SEQUENCE) {
        snprintf(buf, cap, "[list of %zu]", n->n);
        return;
    }
    if (n->kind == YT_MAPPING) {
        snprintf(buf, cap, "{mapping}");
        return;
    }
    if (n->plain && n->len == 0) {
        snprintf(buf, cap, "null");
        return;
    }
    size_t o = 0;
    if (!n->plain && o + 1 < cap)
        buf[o++] = '"';
    for (size_t i = 0; i < n->len && o + 8 < cap; i++) {
        unsigned char ch = (unsigned char)n->text[i];
        if (i >= VALUE_SHOWN) {
            o += (size_t)snprintf(buf + o, cap - o, "...");
            break;
        }
        uint32_t c;
        size_t len = utf8_decode((const unsigned char *)n->text + i, &c);
        if (len > 1 && yaml_plain_char(c) && o + len + 8 < cap) {
            memcpy(buf + o, n->text + i, len); /* a printable non-ASCII character */
            o += len;
            i += len - 1;
        } else if (len > 1 && c <= 0xFF) { /* C1 controls, NEL */
            o += (size_t)snprintf(buf + o, cap - o, "\\x%02X", (unsigned)c);
            i += len - 1;
        } else if (len > 1 && c <= 0xFFFF) { /* LS, PS, BOM */
            o += (size_t)snprintf(buf + o, cap - o, "\\u%04X", (unsigned)c);
            i += len - 1;
        } else if (ch < 0x20 || ch == 0x7f || ch >= 0x80) {
            o += (size_t)snprintf(buf + o, cap - o, "\\x%02X", ch);
        } else if (!n->plain && (ch == '"' || ch == '\\')) {
            o += (size_t)snprintf(buf + o, cap - o, "\\%c", ch);
        } else {
            buf[o++] = (char)ch;
        }
    }
    if (!n->plain && o + 1 < cap)
        buf[o++] = '"';
    buf[o < cap ? o : cap - 1] = '\0';
}

/* Record "LOCATION: PATH: VALUE: message"; path and value may be NULL (left out). */
static void vreport(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                    va_list ap)
{
    char loc[1200], msg[1600], line[4500];
    show_mark(loc, sizeof loc, m);
    vsnprintf(msg, sizeof msg, fmt, ap);
    snprintf(line, sizeof line, "%s: %s%s%s%s%s", loc, path ? path : "", path ? ": " : "",
             value ? value : "", value ? ": " : "", msg);
    for (char *p = line; *p; p++) /* one line per problem, whatever an override contained */
        if ((unsigned char)*p < 0x20)
            *p = '?';
    if (x->n == x->cap) {
        size_t cap = x->cap ? 2 * x->cap : 16;
        cfg_message *msgs = realloc(x->msgs, cap * sizeof *msgs);
        if (!msgs) {
            x->nomem = true;
            return;
        }
        x->msgs = msgs;
        x->cap = cap;
    }
    char *text = strdup(line);
    if (!text) {
        x->nomem = true;
        return;
    }
    x->msgs[x->n] = (cfg_message){text, m.line > 0 ? 0 : 1, m.line, m.column, x->n};
    x->n++;
}

#if defined(__GNUC__)
#define CFG_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CFG_PRINTF(a, b)
#endif

static void report_mark(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                        ...) CFG_PRINTF(5, 6);
static void report_mark(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                        ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(x, m, path, value, fmt, ap);
    va_end(ap);
}

/* A problem with a node's value: "LOC: PATH: VALUE: message". */
static void report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
static void report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    char value[4 * VALUE_SHOWN + 16];
    show_value(value, sizeof value, n);
    va_list ap;
    va_start(ap, fmt);
    vreport(x, n->mark, path, value, fmt, ap);
    va_end(ap);
}

/* A problem with a key itself: "LOC: PATH: message". */
static void report_key(cfg_ctx *x, const yt_node *key, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
static void report_key(cfg_ctx *x, const yt_node *key, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(x, key->mark, path, NULL, fmt, ap);
    va_end(ap);
}

static int compare_messages(const void *pa, const void *pb)
{
    const cfg_message *a = pa, *b = pb;
    if (a->group != b->group)
        return a->group < b->group ? -1 : 1;
    if (a->line != b->line)
        return a->line < b->line ? -1 : 1;
    if (a->column != b->column)
        return a->column < b->column ? -1 : 1;
    return a->seq < b->seq ? -1 : a->seq > b->seq;
}

/* Hand the collected messages to err in position order; free them. Only whole lines go in:
 * when err's buffer cannot take the next one, the last line says how many were left out (and
 * names `origin`, the file, like every other line). */
static void flush_messages(cfg_ctx *x, eilc_error *err, const char *origin)
{
    if (x->n > 1)
        qsort(x->msgs, x->n, sizeof *x->msgs, compare_messages);
    char more[1400];
    size_t used = err ? strlen(err->msg) : 0, cap = err ? sizeof err->msg : 0;
    for (size_t i = 0; i < x->n; i++) {
        size_t len = strlen(x->msgs[i].text);
        snprintf(more, sizeof more, "%.1200s: ... and %zu more problems not shown", origin,
                 x->n - i);
        /* this line and room for the summary after it: "\n" + line + "\n" + summary + NUL */
        size_t need = (used ? 1 : 0) + len + (i + 1 < x->n ? 1 + strlen(more) : 0) + 1;
        if (err && used + need > cap) {
            eilc_error_set(err, EILC_ERR_CONFIG, "%s", more);
            for (size_t j = i; j < x->n; j++)
                free(x->msgs[j].text);
            break;
        }
        eilc_error_set(err, EILC_ERR_CONFIG, "%s", x->msgs[i].text);
        used += (used ? 1 : 0) + len;
        free(x->msgs[i].text);
    }
    free(x->msgs);
    x->msgs = NULL;
    x->n = x->cap = 0;
}

/* snprintf for text that may be cut short (key paths, shown values): truncation is fine. */
static void format_cut(char *out, size_t cap, const char *fmt, ...) CFG_PRINTF(3, 4);
static void format_cut(char *out, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(out, cap, fmt, ap);
    va_end(ap);
}

/* path + "." + key (or key alone at the top level), truncated to fit. */
static void child_path(char *out, const char *path, const char *key)
{
    if (path[0])
        format_cut(out, PATH_CAP, "%s.%.*s", path, 64, key);
    else
        format_cut(out, PATH_CAP, "%.*s", 64, key);
}

static void item_path(char *out, const char *path, size_t i)
{
    format_cut(out, PATH_CAP, "%s[%zu]", path, i);
}

/* ------------------------------------------------------------------------------------------ */
/* Scalars                                                                                     */

static int lower(int ch)
{
    return ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch;
}

static bool equal_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (lower((unsigned char)*a) != lower((unsigned char)*b))
            return false;
    return *a == *b;
}

static bool is_digit(char ch)
{
    return ch >= '0' && ch <= '9';
}

/* .nan, NaN, -.inf, +Infinity, ... in any case. */
static bool is_nonfinite_word(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    if (*s == '.')
        s++;
    return equal_nocase(s, "nan") || equal_nocase(s, "inf") || equal_nocase(s, "infinity");
}

/* [+-] digits [. digits] [e [+-] digits], with at least one mantissa digit. */
static bool is_decimal_number(const char *s)
{
    size_t digits = 0;
    if (*s == '+' || *s == '-')
        s++;
    for (; is_digit(*s); s++)
        digits++;
    if (*s == '.')
        for (s++; is_digit(*s); s++)
            digits++;
    if (digits == 0)
        return false;
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!is_digit(*s))
            return false;
        while (is_digit(*s))
            s++;
    }
    return *s == '\0';
}

static bool is_decimal_integer(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    if (!is_digit(*s))
        return false;
    while (is_digit(*s))
        s++;
    return *s == '\0';
}

static const char *kind_desc(const yt_node *n)
{
    if (n->kind == YT_SEQUENCE)
        return "a list";
    if (n->kind == YT_MAPPING)
        return "a mapping";
    if (yt_is_null(n))
        return "null";
    return n->plain ? "a scalar" : "a quoted string";
}

/* Common gate for numbers, integers and booleans: a plain, non-null scalar. */
static bool plain_scalar(cfg_ctx *x, const yt_node *n, const char *path, const char *expected)
{
    if (n->kind != YT_SCALAR || !n->plain) {
        report_value(x, n, path, "expected %s, got %s", expected, kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        report_value(x, n, path, "a value is required (%s)", expected);
        return false;
    }
    return true;
}

typedef enum { R_ANY, R_POSITIVE, R_NONNEGATIVE, R_UNIT } cfg_range;

static bool read_double(cfg_ctx *x, const yt_node *n, const char *path, cfg_range range,
                        double *out)
{
    if (!plain_scalar(x, n, path, "a number"))
        return false;
    if (is_nonfinite_word(n->text)) {
        report_value(x, n, path, "not a finite number; NaN and infinity are not allowed");
        return false;
    }
    if (!is_decimal_number(n->text)) {
        report_value(x, n, path, "expected a number");
        return false;
    }
    errno = 0;
    double v = strtod(n->text, NULL);
    if (errno == ERANGE) {
        report_value(x, n, path,
                     "does not fit in a double (magnitude must be 0 or between 2.2e-308 and "
                     "1.8e308)");
        return false;
    }
    switch (range) {
    case R_POSITIVE:
        if (!(v > 0)) {
            report_value(x, n, path, "must be > 0");
            return false;
        }
        break;
    case R_NONNEGATIVE:
        if (!(v >= 0)) {
            report_value(x, n, path, "must be >= 0");
            return false;
        }
        break;
    case R_UNIT:
        if (!(v >= 0 && v <= 1)) {
            report_value(x, n, path, "must be in [0, 1]");
            return false;
        }
        break;
    case R_ANY:
        break;
    }
    *out = v;
    return true;
}

static bool read_integer(cfg_ctx *x, const yt_node *n, const char *path, long long lo, long long hi,
                         long long *out)
{
    if (!plain_scalar(x, n, path, "an integer"))
        return false;
    if (is_nonfinite_word(n->text)) {
        report_value(x, n, path, "not a finite number; expected an integer");
        return false;
    }
    if (!is_decimal_integer(n->text)) {
        report_value(x, n, path, "expected an integer");
        return false;
    }
    errno = 0;
    long long v = strtoll(n->text, NULL, 10);
    if (errno == ERANGE || v > hi) {
        report_value(x, n, path, "too large; must be <= %lld", hi);
        return false;
    }
    if (v < lo) {
        report_value(x, n, path, "must be >= %lld", lo);
        return false;
    }
    *out = v;
    return true;
}

static bool read_bool(cfg_ctx *x, const yt_node *n, const char *path, bool *out)
{
    static const char *const words[] = {"true", "false", "yes", "no", "on", "off"};
    const char *expected = "a boolean (true/false, yes/no, on/off)";
    if (!plain_scalar(x, n, path, expected))
        return false;
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (equal_nocase(n->text, words[i])) {
            *out = i % 2 == 0;
            return true;
        }
    report_value(x, n, path, "expected %s", expected);
    return false;
}

/* ------------------------------------------------------------------------------------------ */
/* Near misses                                                                                 */

/* Levenshtein distance of two short strings (longer than 63 bytes: "far"). */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    size_t row[64];
    for (size_t j = 0; j <= lb; j++)
        row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

/* The allowed word closest to `word`: equal but for case, or at most 2 edits (and fewer edits
 * than the longer of the two has characters, so "x" does not suggest "d"). */
static const char *near_miss(const char *word, const char *const *allowed, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (equal_nocase(word, allowed[i]))
            return allowed[i];
    const char *best = NULL;
    size_t best_d = 3;
    for (size_t i = 0; i < n; i++) {
        size_t d = edit_distance(word, allowed[i]);
        size_t la = strlen(word), lb = strlen(allowed[i]);
        if (d < best_d && d < (la > lb ? la : lb)) {
            best = allowed[i];
            best_d = d;
        }
    }
    return best;
}

static void join_words(char *out, size_t cap, const char *const *words, size_t n)
{
    size_t o = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n && o < cap; i++)
        o += (size_t)snprintf(out + o, cap - o, "%s%s", i ? ", " : "", words[i]);
}

static void did_you_mean(char *out, size_t cap, const char *word, const char *const *allowed,
                         size_t n)
{
    const char *guess = near_miss(word, allowed, n);
    if (guess)
        snprintf(out, cap, " (did you mean '%s'?)", guess);
    else
        out[0] = '\0';
}

static bool read_enum(cfg_ctx *x, const yt_node *n, const char *path, const char *const *names,
                      size_t nnames, int *out)
{
    char allowed[256];
    join_words(allowed, sizeof allowed, names, nnames);
    if (n->kind != YT_SCALAR) {
        report_value(x, n, path, "expected one of %s, got %s", allowed, kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        report_value(x, n, path, "a value is required; allowed values: %s", allowed);
        return false;
    }
    for (size_t i = 0; i < nnames; i++)
        if (n->len == strlen(names[i]) && strcmp(n->text, names[i]) == 0) {
            *out = (int)i;
            return true;
        }
    char hint[128];
    did_you_mean(hint, sizeof hint, n->text, names, nnames);
    report_value(x, n, path, "unknown value%s; allowed values: %s", hint, allowed);
    return false;
}

/* ------------------------------------------------------------------------------------------ */
/* The schema                                                                                  */

typedef enum {
    F_DOUBLE,  ///< double with a range
    F_INTEGER, ///< long in [lo, hi]
    F_SEED,    ///< uint64_t in [lo, hi]
    F_LIST,    ///< `len` doubles, each with a range
    F_BOOL,
    F_ENUM,    ///< one of `names`, stored in the enum type `target`
    F_NAME,    ///< case name: non-empty, <= CASE_NAME_MAX bytes, no control characters
    F_PATH,    ///< file path, required
    F_OPT_PATH ///< file path, null/~/empty for "not requested"
} cfg_type;

typedef enum { T_NONE, T_PLANT, T_ESTIMATOR, T_WEIGHTING, T_SOLVER } cfg_enum_target;

typedef struct {
    const char *key;
    cfg_type type;
    bool in_case; ///< offset is into an eilc_case (else into the eilc_config)
    size_t offset;
    cfg_range range;
    long long lo, hi;
    int len;
    const char *const *names;
    size_t nnames;
    cfg_enum_target target;
} cfg_field;

#define NAMES(a) a, sizeof a / sizeof a[0]
#define F_DBL(k, m, r)                                                                             \
    {                                                                                              \
        .key = k, .type = F_DOUBLE, .offset = offsetof(eilc_config, m), .range = r                 \
    }
#define F_INT(k, m, l, h)                                                                          \
    {                                                                                              \
        .key = k, .type = F_INTEGER, .offset = offsetof(eilc_config, m), .lo = l, .hi = h          \
    }
#define F_LST(k, m, n, r)                                                                          \
    {                                                                                              \
        .key = k, .type = F_LIST, .offset = offsetof(eilc_config, m), .len = n, .range = r         \
    }
#define F_ENM(k, m, t, nm)                                                                         \
    {                                                                                              \
        .key = k, .type = F_ENUM, .offset = offsetof(eilc_config, m), .names = NAMES(nm),          \
        .target = t                                                                                \
    }
#define C_DBL(k, m, r)                                                                             \
    {                                                                                              \
        .key = k, .type = F_DOUBLE, .in_case = true, .offset = offsetof(eilc_case, m), .range = r  \
    }
#define C_ENM(k, m, t, nm)                                                                         \
    {                                                                                              \
        .key = k, .type = F_ENUM, .in_case = true, .offset = offsetof(eilc_case, m),               \
        .names = NAMES(nm), .target = t                                                            \
    }
#define C_BOOL(k, m)                                                                               \
    {                                                                                              \
        .key = k, .type = F_BOOL, .in_case = true, .offset = offsetof(eilc_case, m)                \
    }

/* The keys of a case; the ilc section has the same ones but `name`, plus `iterations`. */
#define CASE_FIELDS                                                                                \
    C_DBL("Wu", Wu, R_NONNEGATIVE), C_DBL("lambda", lambda, R_NONNEGATIVE),                        \
        C_ENM("weighting", weighting, T_WEIGHTING, weightings),                                    \
        C_BOOL("scale_weights", scale_weights), C_ENM("solver", solver, T_SOLVER, solvers)

static const cfg_field plant_fields[] = {
    F_ENM("type", plant_type, T_PLANT, plant_types),
    F_DBL("Jm", joint.Jm, R_POSITIVE),
    F_DBL("Ja", joint.Ja, R_POSITIVE),
    F_DBL("k1", joint.k1, R_NONNEGATIVE),
    F_DBL("k3", joint.k3, R_NONNEGATIVE),
    F_DBL("d", joint.d, R_POSITIVE),
    F_DBL("fv", joint.fv, R_NONNEGATIVE),
    F_DBL("fc", joint.fc, R_NONNEGATIVE),
    F_DBL("mu_k", joint.mu_k, R_UNIT),
    F_DBL("alpha", joint.alpha, R_NONNEGATIVE),
    F_DBL("beta", joint.beta, R_NONNEGATIVE),
    F_DBL("arm_length", joint.arm_length, R_POSITIVE),
    F_DBL("gear_ratio", joint.gear_ratio, R_POSITIVE),
    F_DBL("process_noise_var", process_noise_var, R_NONNEGATIVE),
    F_LST("measurement_noise_var", measurement_noise_var, 2, R_NONNEGATIVE),
    F_LST("x0", plant_x0, 4, R_ANY),
};
static const cfg_field controller_fields[] = {F_DBL("kp", kp, R_NONNEGATIVE)};
static const cfg_field sampling_fields[] = {
    F_DBL("Ts", Ts, R_POSITIVE),
    F_INT("N", N, 2, 10000000),
};
static const cfg_field reference_fields[] = {
    F_DBL("amplitude", amplitude, R_ANY),
    F_INT("fir_length", fir_length, 1, 10000000), /* and <= N, checked after the section */
    F_INT("fir_passes", fir_passes, 0, 100),
};
static const cfg_field estimator_fields[] = {
    F_ENM("type", estimator_type, T_ESTIMATOR, estimator_types),
    F_DBL("Q", est_Q, R_NONNEGATIVE),
    F_LST("R", est_R, 2, R_POSITIVE),
    F_LST("P0", est_P0, 4, R_POSITIVE),
    F_LST("x0", est_x0, 4, R_ANY),
};
static const cfg_field ilc_fields[] = {F_INT("iterations", iterations, 0, 1000000), CASE_FIELDS};
static const cfg_field montecarlo_fields[] = {
    F_INT("runs", runs, 1, 1000000000),
    {.key = "seed",
     .type = F_SEED,
     .offset = offsetof(eilc_config, seed),
     .lo = 0,
     .hi = INT64_MAX},
};
static const cfg_field case_fields[] = {
    {.key = "name", .type = F_NAME, .in_case = true, .offset = offsetof(eilc_case, name)},
    CASE_FIELDS,
};
static const cfg_field output_fields[] = {
    {.key = "csv", .type = F_PATH, .offset = offsetof(eilc_config, csv_path)},
    {.key = "trajectories", .type = F_OPT_PATH, .offset = offsetof(eilc_config, trajectories_path)},
};

enum { MAX_FIELDS = 16 };

static const char *const sections[] = {"plant", "controller", "sampling", "reference", "estimator",
                                       "ilc",   "montecarlo", "cases",    "output"};
enum {
    S_PLANT,
    S_CONTROLLER,
    S_SAMPLING,
    S_REFERENCE,
    S_ESTIMATOR,
    S_ILC,
    S_MONTECARLO,
    S_CASES,
    S_OUTPUT,
    NSECTIONS
};

/* ------------------------------------------------------------------------------------------ */
/* Mappings: keys, duplicates, unknown keys                                                    */

/*
 * Check the keys of a mapping against `allowed`: every key a scalar, no key twice, no unknown
 * key (with a near-miss suggestion). values[i] is the value of allowed[i] (its first
 * occurrence) or NULL. `where` names the mapping in "allowed keys in WHERE".
 */
static void check_keys(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                       const char *const *allowed, size_t nallowed, const yt_node **values)
{
    for (size_t i = 0; i < nallowed; i++)
        values[i] = NULL;
    for (size_t j = 0; j < map->n; j++) {
        const yt_node *key = map->pairs[j].key;
        if (key->kind != YT_SCALAR) {
            report_value(x, key, path[0] ? path : "(top level)", "a key must be a scalar, got %s",
                         kind_desc(key));
            continue;
        }
        char kpath[PATH_CAP];
        child_path(kpath, path, key->text);

        const yt_node *first = NULL;
        for (size_t i = 0; i < j && !first; i++) {
            const yt_node *k = map->pairs[i].key;
            if (k->kind == YT_SCALAR && k->len == key->len &&
                memcmp(k->text, key->text, k->len) == 0)
                first = k;
        }
        if (first) {
            char at[1200];
            if (first->mark.line > 0 && first->mark.origin == key->mark.origin)
                snprintf(at, sizeof at, "line %d, column %d", first->mark.line, first->mark.column);
            else
                show_mark(at, sizeof at, first->mark);
            report_key(x, key, kpath,
                       "duplicate key (first defined at %s); each key may appear "
                       "only once",
                       at);
            continue;
        }

        size_t idx = nallowed;
        for (size_t i = 0; i < nallowed; i++)
            if (key->len == strlen(allowed[i]) && strcmp(key->text, allowed[i]) == 0)
                idx = i;
        if (idx < nallowed) {
            values[idx] = map->pairs[j].value;
            continue;
        }
        char list[512], hint[128];
        join_words(list, sizeof list, allowed, nallowed);
        if (strcmp(key->text, "<<") == 0) {
            report_key(x, key, kpath,
                       "merge keys (<<) are not supported; write the keys out; "
                       "allowed keys in %s: %s",
                       where, list);
            continue;
        }
        did_you_mean(hint, sizeof hint, key->text, allowed, nallowed);
        report_key(x, key, kpath, "unknown key%s; allowed keys in %s: %s", hint, where, list);
    }
}

/* What a section's interpretation found for each field: the value node and if it was valid. */
typedef struct {
    const yt_node *node;
    bool ok;
} cfg_found;

static void *field_ptr(const cfg_field *f, eilc_config *c, eilc_case *k)
{
    char *base = f->in_case ? (char *)k : (char *)c;
    return base + f->offset;
}

static void store_enum(const cfg_field *f, void *p, int v)
{
    switch (f->target) {
    case T_PLANT:
        *(eilc_plant_type *)p = (eilc_plant_type)v;
        break;
    case T_ESTIMATOR:
        *(eilc_estimator_type *)p = (eilc_estimator_type)v;
        break;
    case T_WEIGHTING:
        *(eilc_weighting *)p = (eilc_weighting)v;
        break;
    case T_SOLVER:
        *(eilc_solver *)p = (eilc_solver)v;
        break;
    case T_NONE:
        break;
    }
}

/* Strings: case names and file paths. On success *out is a new string (NULL: not requested). */
static bool read_string(cfg_ctx *x, const yt_node *n, const char *path, cfg_type type, char **out)
{
    *out = NULL;
    const char *what = type == F_NAME ? "a case name" : "a file path";
    if (n->kind != YT_SCALAR) {
        report_value(x, n, path, "expected %s (a string), got %s", what, kind_desc(n));
        return false;
    }
    if (type == F_OPT_PATH && (yt_is_null(n) || n->len == 0))
        return true;
    if (yt_is_null(n)) {
        report_value(x, n, path, "a value is required (%s)", what);
        return false;
    }
    if (n->len == 0) {
        report_value(x, n, path, "must not be empty");
        return false;
    }
    if (strlen(n->text) != n->len) {
        report_value(x, n, path, "must not contain a NUL character");
        return false;
    }
    if (type == F_NAME) {
        if (n->len > CASE_NAME_MAX) {
            report_value(x, n, path, "is %zu bytes long; a case name has at most %d bytes", n->len,
                         CASE_NAME_MAX);
            return false;
        }
        if (has_control_character(n->text)) {
            report_value(x, n, path,
                         "must not contain control characters (newline, tab, U+0080..U+009F, "
                         "line separators...)");
            return false;
        }
    }
    *out = strdup(n->text);
    if (!*out) {
        x->nomem = true;
        return false;
    }
    return true;
}

static bool read_field(cfg_ctx *x, const cfg_field *f, const yt_node *n, const char *path, void *p)
{
    switch (f->type) {
    case F_DOUBLE:
        return read_double(x, n, path, f->range, (double *)p);
    case F_INTEGER: {
        long long v;
        if (!read_integer(x, n, path, f->lo, f->hi, &v))
            return false;
        *(long *)p = (long)v;
        return true;
    }
    case F_SEED: {
        long long v;
        if (!read_integer(x, n, path, f->lo, f->hi, &v))
            return false;
        *(uint64_t *)p = (uint64_t)v;
        return true;
    }
    case F_LIST: {
        if (n->kind != YT_SEQUENCE) {
            report_value(x, n, path, "expected a list of %d numbers, got %s", f->len, kind_desc(n));
            return false;
        }
        if (n->n != (size_t)f->len) {
            report_value(x, n, path, "expected a list of %d numbers, got %zu", f->len, n->n);
            return false;
        }
        double v[8];
        bool ok = true;
        for (size_t i = 0; i < n->n; i++) {
            char ipath[PATH_CAP];
            item_path(ipath, path, i);
            ok = read_double(x, n->items[i], ipath, f->range, &v[i]) && ok;
        }
        if (ok)
            memcpy(p, v, n->n * sizeof v[0]);
        return ok;
    }
    case F_BOOL:
        return read_bool(x, n, path, (bool *)p);
    case F_ENUM: {
        int v;
        if (!read_enum(x, n, path, f->names, f->nnames, &v))
            return false;
        store_enum(f, p, v);
        return true;
    }
    case F_NAME:
    case F_PATH:
    case F_OPT_PATH: {
        char *s;
        if (!read_string(x, n, path, f->type, &s))
            return false;
        free(*(char **)p);
        *(char **)p = s;
        return true;
    }
    }
    return false;
}

/*
 * Interpret one section (a mapping of fields) into c and/or k. A null section is an empty one.
 * found[i] tells, for fields[i], the node it came from (NULL: default) and if it was valid.
 */
static void read_section(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                         const cfg_field *fields, size_t nfields, eilc_config *c, eilc_case *k,
                         cfg_found *found)
{
    for (size_t i = 0; i < nfields; i++)
        found[i] = (cfg_found){NULL, true};
    if (!map || yt_is_null(map))
        return;
    if (map->kind != YT_MAPPING) {
        const char *names[MAX_FIELDS] = {NULL};
        char list[512];
        for (size_t i = 0; i < nfields; i++)
            names[i] = fields[i].key;
        join_words(list, sizeof list, names, nfields);
        report_value(x, map, path, "expected a mapping with keys %s, got %s", list, kind_desc(map));
        return;
    }
    const char *names[MAX_FIELDS] = {NULL};
    const yt_node *values[MAX_FIELDS];
    for (size_t i = 0; i < nfields; i++)
        names[i] = fields[i].key;
    check_keys(x, map, path, where, names, nfields, values);
    for (size_t i = 0; i < nfields; i++) {
        if (!values[i])
            continue;
        char fpath[PATH_CAP];
        child_path(fpath, path, fields[i].key);
        found[i].node = values[i];
        found[i].ok = read_field(x, &fields[i], values[i], fpath, field_ptr(&fields[i], c, k));
    }
}

static size_t field_index(const cfg_field *fields, size_t n, const char *key)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(fields[i].key, key) == 0)
            return i;
    return n;
}

/* ------------------------------------------------------------------------------------------ */
/* Cross-field rules                                                                           */

/* SPEC.md §3: Wu + lambda > 0 makes H positive definite. */
static void check_weights(cfg_ctx *x, const eilc_case *k, const char *path, const yt_node *wu,
                          const yt_node *lambda, const yt_node *where, yt_mark fallback,
                          bool inherited)
{
    if (k->Wu + k->lambda > 0)
        return;
    const yt_node *at = lambda ? lambda : wu ? wu : where;
    const char *from = "";
    if (inherited)
        from = !wu && !lambda ? "; both are inherited from ilc"
               : !wu          ? "; Wu is inherited from ilc"
               : !lambda      ? "; lambda is inherited from ilc"
                              : "";
    char value[96];
    snprintf(value, sizeof value, "Wu = %.17g, lambda = %.17g", k->Wu, k->lambda);
    report_mark(x, at ? at->mark : fallback, path, value,
                "Wu + lambda must be > 0 (at least one of them positive)%s", from);
}

/* A valid case name not used by an earlier case. */
static void check_case_names(cfg_ctx *x, const eilc_config *c, const yt_node *const *name_nodes,
                             yt_node *const *case_nodes)
{
    for (int i = 1; i < c->ncases; i++)
        for (int j = 0; j < i; j++) {
            if (strcmp(c->cases[i].name, c->cases[j].name) != 0)
                continue;
            char path[PATH_CAP], also[64] = "";
            snprintf(path, sizeof path, "cases[%d].name", i);
            const yt_node *prev = name_nodes[j] ? name_nodes[j] : case_nodes[j];
            if (prev->mark.line > 0)
                snprintf(also, sizeof also, " at line %d", prev->mark.line);
            const yt_node *at = name_nodes[i] ? name_nodes[i] : case_nodes[i];
            char value[CASE_NAME_MAX + 16];
            snprintf(value, sizeof value, "%s", c->cases[i].name);
            report_mark(x, at->mark, path, value,
                        "duplicate case name (cases[%d]%s has the same name); names must be unique",
                        j, also);
            break;
        }
}

/* ------------------------------------------------------------------------------------------ */
/* The cases list                                                                              */

static void read_cases(cfg_ctx *x, const yt_node *list, eilc_config *c, bool ilc_wu_ok,
                       bool ilc_lambda_ok)
{
    if (yt_is_null(list) || list->kind != YT_SEQUENCE) {
        report_value(x, list, "cases",
                     "expected a list of cases (mappings with keys name, Wu, lambda, weighting, "
                     "scale_weights, solver), got %s; leave `cases` out for one case from the "
                     "ilc section",
                     kind_desc(list));
        return;
    }
    if (list->n == 0) {
        report_value(x, list, "cases",
                     "must contain at least one case; leave `cases` out for one case from the "
                     "ilc section");
        return;
    }
    if (list->n > MAX_CASES) {
        report_value(x, list, "cases", "at most %d cases are allowed", MAX_CASES);
        return;
    }
    size_t n = list->n;
    eilc_case *cases = calloc(n, sizeof *cases);
    const yt_node **name_nodes = calloc(n, sizeof *name_nodes);
    if (!cases || !name_nodes) {
        free(cases);
        free(name_nodes);
        x->nomem = true;
        return;
    }
    /* Free what the defaults put there; from here c->cases is the new list. */
    for (int i = 0; i < c->ncases; i++)
        free(c->cases[i].name);
    free(c->cases);
    c->cases = cases;
    c->ncases = (int)n;

    const size_t nf = sizeof case_fields / sizeof case_fields[0];
    const size_t i_name = field_index(case_fields, nf, "name");
    const size_t i_wu = field_index(case_fields, nf, "Wu");
    const size_t i_lambda = field_index(case_fields, nf, "lambda");
    bool names_ok = true;
    for (size_t i = 0; i < n; i++) {
        const yt_node *item = list->items[i];
        char path[PATH_CAP];
        item_path(path, "cases", i);
        cases[i] = c->ilc; /* inheritance: what the case leaves out comes from ilc */
        cases[i].name = NULL;
        cfg_found found[MAX_FIELDS];
        if (item->kind != YT_MAPPING) {
            report_value(x, item, path,
                         "expected a mapping with keys name, Wu, lambda, weighting, "
                         "scale_weights, solver, got %s",
                         kind_desc(item));
            for (size_t f = 0; f < nf; f++)
                found[f] = (cfg_found){NULL, false};
        } else {
            read_section(x, item, path, "a case", case_fields, nf, c, &cases[i], found);
        }
        name_nodes[i] = found[i_name].node;
        if (!cases[i].name) {
            if (found[i_name].node)
                names_ok = false; /* an invalid name was reported */
            char name[32];
            snprintf(name, sizeof name, "case%zu", i + 1);
            cases[i].name = strdup(name);
            if (!cases[i].name) {
                x->nomem = true;
                break;
            }
        }
        bool wu_ok = found[i_wu].node ? found[i_wu].ok : ilc_wu_ok;
        bool lambda_ok = found[i_lambda].node ? found[i_lambda].ok : ilc_lambda_ok;
        if (item->kind == YT_MAPPING && wu_ok && lambda_ok)
            check_weights(x, &cases[i], path, found[i_wu].node, found[i_lambda].node, item,
                          item->mark, true);
    }
    if (!x->nomem && names_ok)
        check_case_names(x, c, name_nodes, list->items);
    free(name_nodes);
}

/* ------------------------------------------------------------------------------------------ */
/* The whole document                                                                          */

/* results/<basename without .yaml/.yml>.csv */
static char *default_csv_path(const char *file)
{
    const char *base = strrchr(file, '/');
    base = base ? base + 1 : file;
    size_t len = strlen(base);
    if (len > 5 && equal_nocase(base + len - 5, ".yaml"))
        len -= 5;
    else if (len > 4 && equal_nocase(base + len - 4, ".yml"))
        len -= 4;
    if (len == 0) {
        base = "default";
        len = strlen(base);
    }
    size_t cap = len + sizeof "results/.csv";
    char *s = malloc(cap);
    if (s)
        snprintf(s, cap, "results/%.*s.csv", (int)len, base);
    return s;
}

static void interpret(cfg_ctx *x, const yt_node *root, eilc_config *c, const char *file)
{
    const yt_node *sec[NSECTIONS];
    check_keys(x, root, "", "the top level", sections, NSECTIONS, sec);

    /* f[i]: what the section just read found for its i-th field */
    cfg_found f[MAX_FIELDS];
#define NFIELDS(a) (sizeof a / sizeof a[0])
#define READ(s, fields, k)                                                                         \
    read_section(x, sec[s], sections[s], sections[s], fields, NFIELDS(fields), c, k, f)
#define FOUND(fields, key) f[field_index(fields, NFIELDS(fields), key)]
    READ(S_PLANT, plant_fields, NULL);
    READ(S_CONTROLLER, controller_fields, NULL);

    READ(S_SAMPLING, sampling_fields, NULL);
    cfg_found n_found = FOUND(sampling_fields, "N");
    READ(S_REFERENCE, reference_fields, NULL);
    cfg_found fir_found = FOUND(reference_fields, "fir_length");
    /* SPEC.md §1: the moving average fits in one trial. */
    if (n_found.ok && fir_found.ok && c->fir_length > c->N) {
        if (fir_found.node)
            report_value(x, fir_found.node, "reference.fir_length", "must be <= sampling.N (%ld)",
                         c->N);
        else
            report_value(x, n_found.node, "sampling.N",
                         "must be >= reference.fir_length (%ld, the default)", c->fir_length);
    }

    READ(S_ESTIMATOR, estimator_fields, NULL);

    READ(S_ILC, ilc_fields, &c->ilc);
    cfg_found wu = FOUND(ilc_fields, "Wu");
    cfg_found lambda = FOUND(ilc_fields, "lambda");

    READ(S_MONTECARLO, montecarlo_fields, NULL);

    if (sec[S_CASES]) {
        read_cases(x, sec[S_CASES], c, wu.ok, lambda.ok);
    } else {
        /* One case "default" with the ilc section's values. */
        char *name = c->cases[0].name;
        c->cases[0] = c->ilc;
        c->cases[0].name = name;
        if (wu.ok && lambda.ok)
            check_weights(x, &c->ilc, "ilc", wu.node, lambda.node, sec[S_ILC], root->mark, false);
    }

    READ(S_OUTPUT, output_fields, NULL);
    if (!FOUND(output_fields, "csv").node && file) {
        /* results/<name of the configuration>.csv */
        char *csv = default_csv_path(file);
        if (!csv) {
            x->nomem = true;
        } else {
            free(c->csv_path);
            c->csv_path = csv;
        }
    }
#undef FOUND
#undef READ
#undef NFIELDS
}

/* ------------------------------------------------------------------------------------------ */
/* Overrides                                                                                   */

typedef struct {
    const char *name; ///< key segment (not NUL-terminated: namelen), or NULL for an index
    size_t namelen;
    long index; ///< 0-based list index
} cfg_segment;

/* Split "a.b[2].c" into segments; false (and a message) if malformed. */
static bool parse_path(cfg_ctx *x, yt_mark at, const char *path, size_t len, cfg_segment *seg,
                       size_t *nseg)
{
    size_t i = 0, n = 0;
    while (i < len) {
        if (n == MAX_PATH_SEGMENTS) {
            report_mark(x, at, NULL, NULL, "key path has more than %d parts", MAX_PATH_SEGMENTS);
            return false;
        }
        if (path[i] == '[') {
            size_t j = i + 1;
            long v = 0;
            while (j < len && is_digit(path[j]) && v < 100000000)
                v = 10 * v + (path[j++] - '0');
            if (j == i + 1 || j >= len || path[j] != ']' || n == 0) {
                report_mark(x, at, NULL, NULL,
                            "malformed key path '%.*s': expected KEY or KEY[INDEX] parts "
                            "separated by '.', e.g. cases[1].Wu",
                            (int)len, path);
                return false;
            }
            seg[n++] = (cfg_segment){NULL, 0, v};
            i = j + 1;
        } else {
            size_t j = i;
            while (j < len && path[j] != '.' && path[j] != '[' && path[j] != ']')
                j++;
            if (j == i) {
                report_mark(x, at, NULL, NULL,
                            "malformed key path '%.*s': empty key (expected KEY or KEY[INDEX] "
                            "parts separated by '.', e.g. cases[1].Wu)",
                            (int)len, path);
                return false;
            }
            seg[n++] = (cfg_segment){path + i, j - i, 0};
            i = j;
        }
        if (i < len && path[i] == '.') {
            i++;
            if (i == len || path[i] == '[' || path[i] == '.') {
                report_mark(x, at, NULL, NULL,
                            "malformed key path '%.*s': expected a key after '.'", (int)len, path);
                return false;
            }
        } else if (i < len && path[i] != '[') {
            report_mark(x, at, NULL, NULL, "malformed key path '%.*s': unexpected '%c'", (int)len,
                        path, path[i]);
            return false;
        }
    }
    *nseg = n;
    return true;
}

static void segment_path(char *out, const cfg_segment *seg, size_t upto)
{
    size_t o = 0;
    out[0] = '\0';
    for (size_t i = 0; i <= upto && o < PATH_CAP; i++) {
        if (seg[i].name)
            o += (size_t)snprintf(out + o, PATH_CAP - o, "%s%.*s", i ? "." : "",
                                  (int)seg[i].namelen, seg[i].name);
        else
            o += (size_t)snprintf(out + o, PATH_CAP - o, "[%ld]", seg[i].index);
    }
}

/* Parse VALUE as YAML; an empty VALUE is null. NULL (and a message) if malformed. */
static yt_node *parse_override_value(cfg_ctx *x, yt_mark at, const char *path, const char *value)
{
    yt_node *v = NULL;
    yt_error e;
    yt_result r = yt_parse(value, strlen(value), at.origin, false, &v, &e);
    if (r == YT_EMPTY)
        v = yt_new_scalar("", 0, true, at);
    else if (r == YT_NOMEM)
        v = NULL;
    else if (r != YT_OK) {
        report_mark(x, at, path, NULL, "malformed YAML value '%s': %s", value, e.msg);
        return NULL;
    }
    if (!v)
        x->nomem = true;
    return v;
}

/*
 * Apply one `PATH=VALUE` to the tree: walk PATH from the root, creating missing mappings,
 * and put VALUE's tree at its end. origin is "--set PATH=VALUE" (owned by the caller, kept
 * alive as long as the tree).
 */
static void apply_override(cfg_ctx *x, yt_node *root, const char *text, const char *origin)
{
    yt_mark at = {origin, 0, 0};
    const char *eq = strchr(text, '=');
    if (!eq) {
        report_mark(x, at, NULL, NULL,
                    "expected KEY.PATH=VALUE (e.g. ilc.lambda=1 or cases[1].Wu=0.5)");
        return;
    }
    size_t plen = (size_t)(eq - text);
    if (plen == 0) {
        report_mark(x, at, NULL, NULL, "empty key path before '='");
        return;
    }
    cfg_segment seg[MAX_PATH_SEGMENTS];
    size_t nseg;
    if (!parse_path(x, at, text, plen, seg, &nseg))
        return;
    char full[PATH_CAP];
    segment_path(full, seg, nseg - 1);
    yt_node *value = parse_override_value(x, at, full, eq + 1);
    if (!value)
        return;

    yt_node **slot = NULL; /* where the current node is held */
    yt_node *cur = root;
    for (size_t s = 0; s < nseg; s++) {
        char here[PATH_CAP], before[PATH_CAP];
        segment_path(here, seg, s);
        if (s > 0)
            segment_path(before, seg, s - 1);
        else
            snprintf(before, sizeof before, "(top level)");
        bool last = s + 1 == nseg;
        char shown[4 * VALUE_SHOWN + 16];
        show_value(shown, sizeof shown, cur);

        if (seg[s].name) {
            if (slot && yt_is_null(cur)) {
                /* `controller:` with nothing under it: becomes a mapping */
                yt_node *m = yt_new_collection(YT_MAPPING, cur->mark);
                if (!m)
                    goto nomem;
                yt_free(cur);
                *slot = cur = m;
            }
            if (cur->kind != YT_MAPPING) {
                report_mark(x, at, before, shown, "is %s, so it has no key '%.*s'",
                            cur->kind == YT_SEQUENCE ? "a list (use [INDEX] to pick an item)"
                                                     : "a scalar",
                            (int)seg[s].namelen, seg[s].name);
                goto fail;
            }
            yt_pair *pair = NULL;
            for (size_t i = 0; i < cur->n && !pair; i++) {
                const yt_node *k = cur->pairs[i].key;
                if (k->kind == YT_SCALAR && k->len == seg[s].namelen &&
                    memcmp(k->text, seg[s].name, k->len) == 0)
                    pair = &cur->pairs[i];
            }
            if (!pair) {
                if (!last && !seg[s + 1].name) {
                    report_mark(x, at, here, NULL,
                                "not in the configuration, so it has no item [%ld]",
                                seg[s + 1].index);
                    goto fail;
                }
                yt_node *k = yt_new_scalar(seg[s].name, seg[s].namelen, true, at);
                yt_node *v = last ? value : yt_new_collection(YT_MAPPING, at);
                if (!k || !v || !yt_append_pair(cur, k, v)) {
                    yt_free(k);
                    if (v != value)
                        yt_free(v);
                    goto nomem;
                }
                if (last)
                    return; /* value now in the tree */
                pair = &cur->pairs[cur->n - 1];
            }
            slot = &pair->value;
        } else {
            if (cur->kind != YT_SEQUENCE) {
                report_mark(x, at, before, shown, "is %s, not a list; cannot take item [%ld]",
                            yt_is_null(cur)           ? "null"
                            : cur->kind == YT_MAPPING ? "a mapping"
                                                      : "a scalar",
                            seg[s].index);
                goto fail;
            }
            if ((size_t)seg[s].index >= cur->n) {
                report_mark(x, at, here, NULL,
                            "index out of range: %s has %zu item%s (indices start at 0)", before,
                            cur->n, cur->n == 1 ? "" : "s");
                goto fail;
            }
            slot = &cur->items[seg[s].index];
        }
        if (last) {
            yt_free(*slot);
            *slot = value;
            return;
        }
        cur = *slot;
    }
    return;
nomem:
    x->nomem = true;
fail:
    yt_free(value);
}

/* ------------------------------------------------------------------------------------------ */
/* Loading                                                                                     */

/* The whole file in a NUL-terminated buffer; NULL (and a message) on failure. */
static char *read_whole_file(cfg_ctx *x, const char *path, size_t *len)
{
    yt_mark at = {path, 0, 0};
    FILE *f = fopen(path, "rb");
    if (!f) {
        report_mark(x, at, NULL, NULL, "cannot open the configuration file: %s", strerror(errno));
        return NULL;
    }
    size_t n = 0, cap = 4096;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            if (cap > MAX_FILE_BYTES) {
                report_mark(x, at, NULL, NULL, "larger than %d MiB; not a configuration file",
                            MAX_FILE_BYTES >> 20);
                free(buf);
                fclose(f);
                return NULL;
            }
            char *b = realloc(buf, 2 * cap);
            if (!b) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (!buf) {
        fclose(f);
        x->nomem = true;
        return NULL;
    }
    if (ferror(f)) {
        int e = errno;
        report_mark(x, at, NULL, NULL, "cannot read the configuration file: %s", strerror(e));
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* Parse the file; NULL (and a message) if it is not a one-document YAML mapping. */
static yt_node *load_tree(cfg_ctx *x, const char *path)
{
    size_t len = 0;
    char *text = read_whole_file(x, path, &len);
    if (!text)
        return NULL;
    yt_node *root = NULL;
    yt_error e;
    yt_result r = yt_parse(text, len, path, true, &root, &e);
    free(text);
    switch (r) {
    case YT_OK:
        break;
    case YT_NOMEM:
        x->nomem = true;
        return NULL;
    case YT_EMPTY:
        report_mark(x, e.mark, NULL, NULL,
                    "empty configuration (no YAML content); write {} to use every default");
        return NULL;
    case YT_SYNTAX:
        report_mark(x, e.mark, NULL, NULL, "YAML syntax error: %s", e.msg);
        return NULL;
    case YT_MULTIPLE:
    case YT_LIMIT:
        report_mark(x, e.mark, NULL, NULL, "%s", e.msg);
        return NULL;
    }
    if (yt_is_null(root)) {
        report_mark(x, root->mark, NULL, NULL,
                    "empty configuration (the document is null); write {} to use every default");
        yt_free(root);
        return NULL;
    }
    if (root->kind != YT_MAPPING) {
        char list[256];
        join_words(list, sizeof list, sections, NSECTIONS);
        report_value(x, root, "(top level)",
                     "the configuration must be a mapping of sections (%s), got %s", list,
                     kind_desc(root));
        yt_free(root);
        return NULL;
    }
    return root;
}

eilc_status eilc_config_load(eilc_config *c, const char *path, const char *const *overrides,
                             int noverrides, eilc_error *err)
{
    cfg_ctx x = {NULL, 0, 0, false};
    eilc_status st = eilc_config_defaults(c);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "out of memory while reading the configuration");

    static const char no_file[] = "(no configuration file)";
    yt_node *root =
        path ? load_tree(&x, path) : yt_new_collection(YT_MAPPING, (yt_mark){no_file, 0, 0});
    if (!root && !path)
        x.nomem = true;

    char **origins = NULL;
    if (root && noverrides > 0) {
        origins = calloc((size_t)noverrides, sizeof *origins);
        if (!origins)
            x.nomem = true;
        for (int i = 0; origins && i < noverrides && !x.nomem; i++) {
            size_t len = strlen(overrides[i]) + sizeof "--set ";
            origins[i] = malloc(len);
            if (!origins[i]) {
                x.nomem = true;
                break;
            }
            snprintf(origins[i], len, "--set %s", overrides[i]);
            apply_override(&x, root, overrides[i], origins[i]);
        }
    }
    if (root && !x.nomem) {
        interpret(&x, root, c, path);
        if (path && !x.nomem) {
            free(c->source);
            if (!(c->source = strdup(path)))
                x.nomem = true;
        }
    }
    /* The messages hold copies of the origins: tree and origins can go now. */
    yt_free(root);
    if (origins)
        for (int i = 0; i < noverrides; i++)
            free(origins[i]);
    free(origins);

    if (x.nomem) {
        for (size_t i = 0; i < x.n; i++)
            free(x.msgs[i].text);
        free(x.msgs);
        eilc_config_free(c);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory while reading the configuration");
    }
    if (x.n > 0) {
        flush_messages(&x, err, path ? path : no_file);
        eilc_config_free(c);
        return EILC_ERR_CONFIG;
    }
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* The effective configuration                                                                 */

typedef struct {
    FILE *out;
    bool failed;
} cfg_writer;

static void put(cfg_writer *w, const char *fmt, ...) CFG_PRINTF(2, 3);
static void put(cfg_writer *w, const char *fmt, ...)
{
    if (w->failed)
        return;
    va_list ap;
    va_start(ap, fmt);
    if (vfprintf(w->out, fmt, ap) < 0)
        w->failed = true;
    va_end(ap);
}

/* A YAML double-quoted string that reads back to the same bytes: characters YAML cannot carry
 * as they are (controls, line breaks such as NEL and U+2028, a BOM) as escapes. A byte that is
 * not UTF-8 (a path from the command line) cannot be written in YAML at all; it is written as
 * \xNN, which reads back as U+00NN, so that the file still loads. */
static void put_string(cfg_writer *w, const char *s)
{
    put(w, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = utf8_decode(p, &c);
        if (n == 0) {
            put(w, "\\x%02X", *p);
            p++;
            continue;
        }
        if (c == '"' || c == '\\')
            put(w, "\\%c", (char)c);
        else if (c == '\n')
            put(w, "\\n");
        else if (c == '\t')
            put(w, "\\t");
        else if (yaml_plain_char(c))
            put(w, "%.*s", (int)n, (const char *)p);
        else if (c <= 0xFF)
            put(w, "\\x%02X", (unsigned)c);
        else if (c <= 0xFFFF)
            put(w, "\\u%04X", (unsigned)c);
        else
            put(w, "\\U%08X", (unsigned)c);
        p += n;
    }
    put(w, "\"");
}

/* Text in a comment: what YAML cannot carry there as it is becomes '?' (informative only). */
static void put_comment_text(cfg_writer *w, const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = utf8_decode(p, &c);
        if (n > 0 && yaml_plain_char(c))
            put(w, "%.*s", (int)n, (const char *)p);
        else
            put(w, "?");
        p += n > 0 ? n : 1;
    }
}

/* Shortest "%.Ng" that reads back to the same double (N = 15..17), in one of a ring of buffers
 * so that a put() may format several numbers. */
static const char *num(double v)
{
    static char ring[16][32];
    static unsigned next;
    char *buf = ring[next++ % 16];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    return buf;
}

static void put_list(cfg_writer *w, const char *key, const double *v, int n)
{
    put(w, "  %s: [", key);
    for (int i = 0; i < n; i++)
        put(w, "%s%s", i ? ", " : "", num(v[i]));
    put(w, "]\n");
}

static void put_case_body(cfg_writer *w, const eilc_case *k, const char *indent)
{
    put(w, "%sWu: %s\n", indent, num(k->Wu));
    put(w, "%slambda: %s\n", indent, num(k->lambda));
    put(w, "%sweighting: %s\n", indent, eilc_weighting_name(k->weighting));
    put(w, "%sscale_weights: %s\n", indent, k->scale_weights ? "true" : "false");
    put(w, "%ssolver: %s\n", indent, eilc_solver_name(k->solver));
}

/* The configuration as YAML. canonical: only what determines the results of a run (no comment
 * lines, no montecarlo.runs, no output section), the text eilc_config_hash() hashes. */
static void write_yaml(cfg_writer *wp, const eilc_config *c, bool canonical)
{
    cfg_writer w = *wp;
    const eilc_joint_params *j = &c->joint;

    put(&w, "plant:\n  type: %s\n", plant_types[c->plant_type]);
    put(&w, "  Jm: %s\n  Ja: %s\n  k1: %s\n  k3: %s\n", num(j->Jm), num(j->Ja), num(j->k1),
        num(j->k3));
    put(&w, "  d: %s\n  fv: %s\n  fc: %s\n  mu_k: %s\n", num(j->d), num(j->fv), num(j->fc),
        num(j->mu_k));
    put(&w, "  alpha: %s\n  beta: %s\n", num(j->alpha), num(j->beta));
    put(&w, "  arm_length: %s\n  gear_ratio: %s\n", num(j->arm_length), num(j->gear_ratio));
    put(&w, "  process_noise_var: %s\n", num(c->process_noise_var));
    put_list(&w, "measurement_noise_var", c->measurement_noise_var, 2);
    put_list(&w, "x0", c->plant_x0, 4);

    put(&w, "controller:\n  kp: %s\n", num(c->kp));
    put(&w, "sampling:\n  Ts: %s\n  N: %ld\n", num(c->Ts), c->N);
    put(&w, "reference:\n  amplitude: %s\n  fir_length: %ld\n  fir_passes: %ld\n",
        num(c->amplitude), c->fir_length, c->fir_passes);

    put(&w, "estimator:\n  type: %s\n  Q: %s\n", estimator_types[c->estimator_type], num(c->est_Q));
    put_list(&w, "R", c->est_R, 2);
    put_list(&w, "P0", c->est_P0, 4);
    put_list(&w, "x0", c->est_x0, 4);

    put(&w, "ilc:\n  iterations: %ld\n", c->iterations);
    put_case_body(&w, &c->ilc, "  ");

    if (canonical)
        put(&w, "montecarlo:\n  seed: %" PRIu64 "\n", c->seed);
    else
        put(&w, "montecarlo:\n  runs: %ld\n  seed: %" PRIu64 "\n", c->runs, c->seed);

    if (c->ncases > 0) {
        put(&w, "cases:\n");
        for (int i = 0; i < c->ncases; i++) {
            put(&w, "  - name: ");
            put_string(&w, c->cases[i].name ? c->cases[i].name : "");
            put(&w, "\n");
            put_case_body(&w, &c->cases[i], "    ");
        }
    }

    if (canonical) {
        *wp = w;
        return;
    }
    put(&w, "output:\n  csv: ");
    put_string(&w, c->csv_path ? c->csv_path : "");
    put(&w, "\n  trajectories: ");
    if (c->trajectories_path)
        put_string(&w, c->trajectories_path);
    else
        put(&w, "null");
    put(&w, "\n");
    *wp = w;
}

uint64_t eilc_config_hash(const eilc_config *c)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        return 0;
    cfg_writer w = {f, false};
    write_yaml(&w, c, true);
    fclose(f);
    /* FNV-1a, 64 bit */
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; text && i < len; i++) {
        h ^= (unsigned char)text[i];
        h *= 0x100000001b3ULL;
    }
    free(text);
    return h;
}

eilc_status eilc_config_write_effective(const eilc_config *c, FILE *out)
{
    cfg_writer w = {out, false};
    put(&w, "# eilc %s effective configuration\n# source: ", EILC_VERSION);
    put_comment_text(&w, c->source ? c->source : "");
    put(&w, "\n# config-hash: %016" PRIx64 "\n", eilc_config_hash(c));
    write_yaml(&w, c, false);

    if (w.failed || fflush(out) != 0 || ferror(out))
        return EILC_ERR_IO;
    return EILC_OK;
}
