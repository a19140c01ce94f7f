/*
 * The configuration loader's toolbox (cfg_base.h): the message collector and its sorting, how
 * values are shown in messages, the scalar readers, key checking with near-miss suggestions,
 * and the record of where each key was given. Nothing here knows a key of the configuration,
 * nor a plant or an estimator.
 */
#include "schema/cfg_base.h"

#include "base/utf8.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ------------------------------------------------------------------------------------------ */
/* Messages                                                                                    */

/* A character YAML carries as it is in a double-quoted scalar or a comment: printable (what
 * libyaml's reader accepts) and not a line break (NEL, LS, PS; YAML 1.1 folds them) or a BOM. */
bool cfg_yaml_plain_char(uint32_t c)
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
        size_t n = eilc_utf8_decode(p, &c);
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

void cfg_show_value(char *buf, size_t cap, const yt_node *n)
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
        size_t len = eilc_utf8_decode((const unsigned char *)n->text + i, &c);
        if (len > 1 && cfg_yaml_plain_char(c) && o + len + 8 < cap) {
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

void cfg_report_mark(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                     ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(x, m, path, value, fmt, ap);
    va_end(ap);
}

/* A problem with a node's value, shown as written (flow: in flow style, for lists). */
static void vreport_node(cfg_ctx *x, const yt_node *n, const char *path, bool flow, const char *fmt,
                         va_list ap)
{
    char value[4 * VALUE_SHOWN + 16];
    if (flow)
        cfg_show_flow(value, sizeof value, n);
    else
        cfg_show_value(value, sizeof value, n);
    vreport(x, n->mark, path, value, fmt, ap);
}

void cfg_report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport_node(x, n, path, false, fmt, ap);
    va_end(ap);
}

/* Where key's value was written, for eilc_config_origin(): the start of a cfg_report_value()
 * message about it, "LOC: KEY: VALUE". One block per key (the key, then the text); the array
 * grows by doubling, so its capacity is implied by the count (8, then the powers of two). */
void cfg_record_origin(cfg_ctx *x, const char *key, const yt_node *n)
{
    char loc[1200], value[4 * VALUE_SHOWN + 16], text[1600];
    show_mark(loc, sizeof loc, n->mark);
    cfg_show_value(value, sizeof value, n);
    snprintf(text, sizeof text, "%s: %s: %s", loc, key, value);
    for (char *p = text; *p; p++) /* as vreport() writes the line */
        if ((unsigned char)*p < 0x20)
            *p = '?';
    const size_t count = (size_t)x->norigins;
    if (count == 0 || (count >= 8 && (count & (count - 1)) == 0)) {
        size_t cap = count < 8 ? 8 : 2 * count;
        struct eilc_config_origin *o = realloc(x->origins, cap * sizeof *o);
        if (!o) {
            x->nomem = true;
            return;
        }
        x->origins = o;
    }
    size_t klen = strlen(key) + 1, tlen = strlen(text) + 1;
    char *block = malloc(klen + tlen);
    if (!block) {
        x->nomem = true;
        return;
    }
    memcpy(block, key, klen);
    memcpy(block + klen, text, tlen);
    x->origins[count].key = block;
    x->origins[count].text = block + klen;
    x->norigins++;
}

void cfg_free_origins(struct eilc_config_origin *o, int n)
{
    for (int i = 0; o && i < n; i++)
        free(o[i].key); /* the text is in the same block */
    free(o);
}

/* A problem with a key itself: "LOC: PATH: message". */
void cfg_report_key(cfg_ctx *x, const yt_node *key, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(x, key->mark, path, NULL, fmt, ap);
    va_end(ap);
}

/* Shortest "%.Ng" that reads back to the same double (N = 15..17), in one of a ring of buffers
 * so that a put() may format several numbers. */
const char *cfg_num(double v)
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

/* A value in YAML flow style for messages, e.g. [[0], [1], [2]]; cut with "..." when long. */
typedef struct {
    char *buf;
    size_t cap, o;
    bool cut;
} flow_text;

static void flow_put(flow_text *f, const char *s)
{
    if (f->cut)
        return;
    size_t len = strlen(s);
    if (f->o + len + 4 > f->cap) {
        snprintf(f->buf + f->o, f->cap - f->o, "...");
        f->cut = true;
        return;
    }
    memcpy(f->buf + f->o, s, len + 1);
    f->o += len;
}

static void flow_node(flow_text *f, const yt_node *n)
{
    if (n->kind == YT_SCALAR) {
        char v[4 * VALUE_SHOWN + 16];
        cfg_show_value(v, sizeof v, n);
        flow_put(f, v);
    } else if (n->kind == YT_MAPPING) {
        flow_put(f, "{mapping}");
    } else {
        flow_put(f, "[");
        for (size_t i = 0; i < n->n && !f->cut; i++) {
            if (i)
                flow_put(f, ", ");
            flow_node(f, n->items[i]);
        }
        flow_put(f, "]");
    }
}

void cfg_show_flow(char *buf, size_t cap, const yt_node *n)
{
    flow_text f = {buf, cap < 2 * VALUE_SHOWN ? cap : 2 * VALUE_SHOWN, 0, false};
    buf[0] = '\0';
    flow_node(&f, n);
}

/* A matrix (column-major, rows x cols) as [[a, b], [c, d]] for messages. */
void cfg_show_matrix(char *buf, size_t cap, const double *v, int rows, int cols)
{
    flow_text f = {buf, cap < 2 * VALUE_SHOWN ? cap : 2 * VALUE_SHOWN, 0, false};
    buf[0] = '\0';
    flow_put(&f, "[");
    for (int i = 0; i < rows; i++) {
        flow_put(&f, i ? ", [" : "[");
        for (int j = 0; j < cols; j++) {
            if (j)
                flow_put(&f, ", ");
            flow_put(&f, cfg_num(v[(size_t)j * (size_t)rows + (size_t)i]));
        }
        flow_put(&f, "]");
    }
    flow_put(&f, "]");
}

void cfg_report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport_node(x, n, path, true, fmt, ap);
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
void cfg_flush_messages(cfg_ctx *x, eilc_error *err, const char *origin)
{
    if (x->n > 1)
        qsort(x->msgs, x->n, sizeof *x->msgs, compare_messages);
    char more[1400];
    size_t used = err ? err->len : 0, cap = err ? EILC_ERROR_MSG_MAX : 0;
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

void cfg_drop_messages(cfg_ctx *x)
{
    for (size_t i = 0; i < x->n; i++)
        free(x->msgs[i].text);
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
void cfg_child_path(char *out, const char *path, const char *key)
{
    if (path[0])
        format_cut(out, PATH_CAP, "%s.%.*s", path, 64, key);
    else
        format_cut(out, PATH_CAP, "%.*s", 64, key);
}

void cfg_item_path(char *out, const char *path, size_t i)
{
    format_cut(out, PATH_CAP, "%s[%zu]", path, i);
}

/* ------------------------------------------------------------------------------------------ */
/* Scalars                                                                                     */

static int lower(int ch)
{
    return ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch;
}

bool cfg_equal_nocase(const char *a, const char *b)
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

/* Past [+-] digits, with at least one digit; NULL if there is none. */
static const char *signed_digits(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    if (!is_digit(*s))
        return NULL;
    while (is_digit(*s))
        s++;
    return s;
}

/* .nan, NaN, -.inf, +Infinity, ... in any case. */
bool cfg_is_nonfinite_word(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    if (*s == '.')
        s++;
    return cfg_equal_nocase(s, "nan") || cfg_equal_nocase(s, "inf") ||
           cfg_equal_nocase(s, "infinity");
}

/* [+-] digits [. digits] [e [+-] digits], with at least one mantissa digit. */
bool cfg_is_decimal_number(const char *s)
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
        s = signed_digits(s + 1);
        if (!s)
            return false;
    }
    return *s == '\0';
}

static bool is_decimal_integer(const char *s)
{
    const char *end = signed_digits(s);
    return end && *end == '\0';
}

const char *cfg_kind_desc(const yt_node *n)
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
        cfg_report_value(x, n, path, "expected %s, got %s", expected, cfg_kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        cfg_report_value(x, n, path, "a value is required (%s)", expected);
        return false;
    }
    return true;
}

/* A plain scalar written as a finite number (integer: a decimal integer). */
static bool number_text(cfg_ctx *x, const yt_node *n, const char *path, bool integer)
{
    const char *expected = integer ? "an integer" : "a number";
    if (!plain_scalar(x, n, path, expected))
        return false;
    if (cfg_is_nonfinite_word(n->text)) {
        cfg_report_value(x, n, path,
                         integer ? "not a finite number; expected an integer"
                                 : "not a finite number; NaN and infinity are not allowed");
        return false;
    }
    if (!(integer ? is_decimal_integer(n->text) : cfg_is_decimal_number(n->text))) {
        cfg_report_value(x, n, path, "expected %s", expected);
        return false;
    }
    return true;
}

bool cfg_read_double(cfg_ctx *x, const yt_node *n, const char *path, cfg_range range, double *out)
{
    if (!number_text(x, n, path, false))
        return false;
    errno = 0;
    double v = strtod(n->text, NULL);
    if (errno == ERANGE) {
        cfg_report_value(x, n, path,
                         "does not fit in a double (magnitude must be 0 or between 2.2e-308 and "
                         "1.8e308)");
        return false;
    }
    switch (range) {
    case R_POSITIVE:
        if (!(v > 0)) {
            cfg_report_value(x, n, path, "must be > 0");
            return false;
        }
        break;
    case R_NONNEGATIVE:
        if (!(v >= 0)) {
            cfg_report_value(x, n, path, "must be >= 0");
            return false;
        }
        break;
    case R_UNIT:
        if (!(v >= 0 && v <= 1)) {
            cfg_report_value(x, n, path, "must be in [0, 1]");
            return false;
        }
        break;
    case R_ANY:
        break;
    }
    *out = v;
    return true;
}

bool cfg_read_integer(cfg_ctx *x, const yt_node *n, const char *path, long long lo, long long hi,
                      long long *out)
{
    if (!number_text(x, n, path, true))
        return false;
    errno = 0;
    long long v = strtoll(n->text, NULL, 10);
    if (errno == ERANGE || v > hi) {
        cfg_report_value(x, n, path, "too large; must be <= %lld", hi);
        return false;
    }
    if (v < lo) {
        cfg_report_value(x, n, path, "must be >= %lld", lo);
        return false;
    }
    *out = v;
    return true;
}

bool cfg_read_bool(cfg_ctx *x, const yt_node *n, const char *path, bool *out)
{
    static const char *const words[] = {"true", "false", "yes", "no", "on", "off"};
    const char *expected = "a boolean (true/false, yes/no, on/off)";
    if (!plain_scalar(x, n, path, expected))
        return false;
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (cfg_equal_nocase(n->text, words[i])) {
            *out = i % 2 == 0;
            return true;
        }
    cfg_report_value(x, n, path, "expected %s", expected);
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
        if (cfg_equal_nocase(word, allowed[i]))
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

void cfg_join_words(char *out, size_t cap, const char *const *words, size_t n)
{
    size_t o = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n && o < cap; i++)
        o += (size_t)snprintf(out + o, cap - o, "%s%s", i ? ", " : "", words[i]);
}

void cfg_did_you_mean(char *out, size_t cap, const char *word, const char *const *allowed, size_t n)
{
    const char *guess = near_miss(word, allowed, n);
    if (guess)
        snprintf(out, cap, " (did you mean '%s'?)", guess);
    else
        out[0] = '\0';
}

bool cfg_read_enum(cfg_ctx *x, const yt_node *n, const char *path, const char *const *names,
                   size_t nnames, int *out)
{
    char allowed[256];
    cfg_join_words(allowed, sizeof allowed, names, nnames);
    if (n->kind != YT_SCALAR) {
        cfg_report_value(x, n, path, "expected one of %s, got %s", allowed, cfg_kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        cfg_report_value(x, n, path, "a value is required; allowed values: %s", allowed);
        return false;
    }
    for (size_t i = 0; i < nnames; i++)
        if (n->len == strlen(names[i]) && strcmp(n->text, names[i]) == 0) {
            *out = (int)i;
            return true;
        }
    char hint[128];
    cfg_did_you_mean(hint, sizeof hint, n->text, names, nnames);
    cfg_report_value(x, n, path, "unknown value%s; allowed values: %s", hint, allowed);
    return false;
}

/* ------------------------------------------------------------------------------------------ */
/* Mappings: keys, duplicates, unknown keys                                                    */

/* A scalar key and its position in its mapping, to be sorted. */
typedef struct {
    const yt_node *key;
    size_t pos;
} key_position;

/* By text, then by position (qsort is not stable). */
static int compare_key_positions(const void *pa, const void *pb)
{
    const key_position *a = pa, *b = pb;
    const size_t n = a->key->len < b->key->len ? a->key->len : b->key->len;
    int c = memcmp(a->key->text, b->key->text, n);
    if (c == 0)
        c = (a->key->len > b->key->len) - (a->key->len < b->key->len);
    return c ? c : (a->pos > b->pos) - (a->pos < b->pos);
}

/*
 * first[j] = the position of the first key of `map` equal to key j if that is an earlier one,
 * else j. Sorting makes this O(n log n): a mapping of 10^5 keys took a minute pairwise. Returns
 * false (first unset) when out of memory.
 */
static bool find_first_keys(const yt_node *map, size_t *first)
{
    key_position *order = malloc((map->n + 1) * sizeof *order);
    if (!order)
        return false;
    size_t m = 0;
    for (size_t j = 0; j < map->n; j++) {
        first[j] = j;
        if (map->pairs[j].key->kind == YT_SCALAR)
            order[m++] = (key_position){map->pairs[j].key, j};
    }
    qsort(order, m, sizeof *order, compare_key_positions);
    for (size_t i = 1; i < m; i++) {
        const yt_node *a = order[i - 1].key, *b = order[i].key;
        if (a->len == b->len && memcmp(a->text, b->text, a->len) == 0)
            first[order[i].pos] = first[order[i - 1].pos];
    }
    free(order);
    return true;
}

/*
 * Check the keys of a mapping against `allowed`: every key a scalar, no key twice, no unknown
 * key (with a near-miss suggestion). values[i] is the value of allowed[i] (its first
 * occurrence) or NULL. `where` names the mapping in "allowed keys in WHERE".
 */
void cfg_check_keys(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                    const char *const *allowed, size_t nallowed, const yt_node **values,
                    const cfg_keyhint *h)
{
    for (size_t i = 0; i < nallowed; i++)
        values[i] = NULL;
    size_t *first_of = malloc((map->n + 1) * sizeof *first_of);
    if (!first_of || !find_first_keys(map, first_of)) {
        free(first_of);
        x->nomem = true;
        return;
    }
    for (size_t j = 0; j < map->n; j++) {
        const yt_node *key = map->pairs[j].key;
        if (key->kind != YT_SCALAR) {
            cfg_report_value(x, key, path[0] ? path : "(top level)",
                             "a key must be a scalar, got %s", cfg_kind_desc(key));
            continue;
        }
        char kpath[PATH_CAP];
        cfg_child_path(kpath, path, key->text);

        if (first_of[j] != j) {
            const yt_node *first = map->pairs[first_of[j]].key;
            char at[1200];
            if (first->mark.line > 0 && first->mark.origin == key->mark.origin)
                snprintf(at, sizeof at, "line %d, column %d", first->mark.line, first->mark.column);
            else
                show_mark(at, sizeof at, first->mark);
            cfg_report_key(x, key, kpath,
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
        char list[512], hint[128], note[256] = "", in[200];
        cfg_join_words(list, sizeof list, allowed, nallowed);
        if (h && h->type_note)
            snprintf(in, sizeof in, "for %s", h->type_note);
        else
            snprintf(in, sizeof in, "in %s", where);
        if (strcmp(key->text, "<<") == 0) {
            cfg_report_key(x, key, kpath,
                           "merge keys (<<) are not supported; write the keys out; "
                           "allowed keys %s: %s",
                           in, list);
            continue;
        }
        for (size_t i = 0; h && h->other && i < h->nother; i++)
            if (key->len == strlen(h->other[i]) && strcmp(key->text, h->other[i]) == 0)
                format_cut(note, sizeof note, "; %s %s", h->other[i], h->other_note);
        cfg_did_you_mean(hint, sizeof hint, key->text, allowed, nallowed);
        if (h && h->type_note)
            cfg_report_key(x, key, kpath, "unknown key for %s%s; allowed keys: %s%s", h->type_note,
                           hint, list, note);
        else
            cfg_report_key(x, key, kpath, "unknown key%s; allowed keys in %s: %s%s", hint, where,
                           list, note);
    }
    free(first_of);
}

/* The value of `key` in a mapping (its first occurrence), NULL if absent or not a mapping. */
const yt_node *cfg_find_key(const yt_node *map, const char *key)
{
    if (!map || map->kind != YT_MAPPING)
        return NULL;
    for (size_t i = 0; i < map->n; i++) {
        const yt_node *k = map->pairs[i].key;
        if (k->kind == YT_SCALAR && k->len == strlen(key) && strcmp(k->text, key) == 0)
            return map->pairs[i].value;
    }
    return NULL;
}

/* Strings: case names and file paths. On success *out is a new string (NULL: not requested). */
bool cfg_read_string(cfg_ctx *x, const yt_node *n, const char *path, cfg_string_kind kind,
                     char **out)
{
    *out = NULL;
    const char *what = kind == CFG_STR_NAME ? "a case name" : "a file path";
    if (n->kind != YT_SCALAR) {
        cfg_report_value(x, n, path, "expected %s (a string), got %s", what, cfg_kind_desc(n));
        return false;
    }
    if (kind == CFG_STR_OPT_PATH && (yt_is_null(n) || n->len == 0))
        return true;
    if (yt_is_null(n)) {
        cfg_report_value(x, n, path, "a value is required (%s)", what);
        return false;
    }
    if (n->len == 0) {
        cfg_report_value(x, n, path, "must not be empty");
        return false;
    }
    if (strlen(n->text) != n->len) {
        cfg_report_value(x, n, path, "must not contain a NUL character");
        return false;
    }
    if (kind == CFG_STR_NAME) {
        if (n->len > CASE_NAME_MAX) {
            cfg_report_value(x, n, path, "is %zu bytes long; a case name has at most %d bytes",
                             n->len, CASE_NAME_MAX);
            return false;
        }
        if (has_control_character(n->text)) {
            cfg_report_value(x, n, path,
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

/* The working directory (malloc'd), NULL if it cannot be had. */
static char *current_dir(void)
{
    for (size_t cap = 256; cap <= 65536; cap *= 2) {
        char *buf = malloc(cap);
        if (!buf)
            return NULL;
        if (getcwd(buf, cap))
            return buf;
        free(buf);
        if (errno != ERANGE)
            return NULL;
    }
    return NULL;
}

/* An input file named in the configuration: relative to the configuration file's folder (the
 * working directory without a file), made absolute so that the effective configuration, written
 * elsewhere, names the same file. NULL when out of memory. */
char *cfg_resolve_input(cfg_ctx *x, const char *config, const char *p)
{
    size_t dirlen = 0;
    if (p[0] != '/' && config) {
        const char *slash = strrchr(config, '/');
        if (slash)
            dirlen = (size_t)(slash - config) + 1;
    }
    const bool absolute = p[0] == '/' || (dirlen > 0 && config[0] == '/');
    char *cwd = absolute ? NULL : current_dir();
    size_t len = (cwd ? strlen(cwd) + 1 : 0) + dirlen + strlen(p) + 1;
    char *out = malloc(len);
    if (!out)
        x->nomem = true;
    else
        snprintf(out, len, "%s%s%.*s%s", cwd ? cwd : "", cwd ? "/" : "", (int)dirlen,
                 dirlen ? config : "", p);
    free(cwd);
    return out;
}
