/*
 * The experiment configuration (config.h): defaults of SPEC.md §1, the YAML schema, the
 * command-line overrides and loading; the messages and scalar readers the other parts share
 * (config_internal.h). The matrices, the LTI plant and the reference are read in config_lti.c;
 * the effective configuration is written back by config_write.c.
 *
 * Loading runs in three steps, none of which computes anything (STYLE.md practice 6):
 *   1. parse the file into a tree with marks (yamltree.c);
 *   2. apply the `--set PATH=VALUE` overrides to the tree, in order;
 *   3. interpret the tree section by section against the schema tables below, collecting one
 *      message per violated rule (`file:line:column: key.path: value: what is allowed`).
 * Messages are sorted by position before they are returned, so they read in file order.
 *
 * plant.type and estimator.type are read before the rest: they decide which keys plant, model
 * and estimator have. For plant.type lti the sizes nx, nu, ny, nz, nw come from the matrices
 * themselves (read_lti_system in config_lti.c), and the covariances, weights, amplitude and
 * reference file are checked against them. Symmetric matrices are checked with LAPACK through
 * linalg.h (dsyev eigenvalues for semidefinite, dpotrf for definite).
 */
#include "config_internal.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------------------------ */
/* Enumerations                                                                                */

const char *const cfg_plant_types[] = {"flexible_joint", "lti"};
/* in the order of eilc_estimator_type */
const char *const cfg_estimator_types[] = {"ekf",  "kf",     "stationary_kf",
                                           "none", "oracle", "motor_only"};
const size_t cfg_nestimator_types = sizeof cfg_estimator_types / sizeof cfg_estimator_types[0];
static const char *const weightings[] = {"covariance", "identity"};
static const char *const solvers[] = {"lifted", "riccati"};

/* The estimators of each plant type (SPEC.md §2 and issue 6). */
const eilc_estimator_type cfg_joint_estimators[] = {EILC_ESTIMATOR_EKF, EILC_ESTIMATOR_ORACLE,
                                                    EILC_ESTIMATOR_MOTOR_ONLY};
const eilc_estimator_type cfg_lti_estimators[] = {EILC_ESTIMATOR_KF, EILC_ESTIMATOR_STATIONARY_KF,
                                                  EILC_ESTIMATOR_NONE};

/* Does the estimator give the covariance that `weighting: covariance` uses? */
static bool estimator_has_covariance(eilc_estimator_type t)
{
    return t == EILC_ESTIMATOR_EKF || t == EILC_ESTIMATOR_KF || t == EILC_ESTIMATOR_STATIONARY_KF;
}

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
    memset(&k, 0, sizeof k);
    k.name = NULL;
    k.Wu = 0.1;
    k.Wu_dim = 0;
    k.We = 1.0;
    k.We_dim = 0;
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
    c->model_joint = c->joint;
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

static void free_lti(eilc_lti_matrices *m)
{
    free(m->A);
    free(m->Bu);
    free(m->Br);
    free(m->G);
    free(m->Cy);
    free(m->Dyu);
    free(m->Dyr);
    free(m->Cz);
    free(m->Dzu);
    free(m->Dzr);
    memset(m, 0, sizeof *m);
}

void eilc_config_free(eilc_config *c)
{
    if (!c)
        return;
    free_lti(&c->lti);
    free_lti(&c->lti_model);
    free(c->lti_process_cov);
    free(c->lti_meas_cov);
    free(c->lti_x0);
    free(c->amplitudes);
    free(c->reference_file);
    free(c->reference_data);
    free(c->lti_Q);
    free(c->lti_R);
    free(c->lti_P0);
    free(c->lti_xhat0);
    if (c->cases)
        for (int i = 0; i < c->ncases; i++)
            free(c->cases[i].name);
    free(c->cases);
    free(c->ilc.name);
    free(c->source);
    free(c->csv_path);
    free(c->trajectories_path);
    for (int i = 0; c->origins && i < c->norigins; i++) {
        free(c->origins[i].key);
        free(c->origins[i].text);
    }
    free(c->origins);
    memset(c, 0, sizeof *c);
}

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

/* A problem with a node's value: "LOC: PATH: VALUE: message". */
void cfg_report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    char value[4 * VALUE_SHOWN + 16];
    show_value(value, sizeof value, n);
    va_list ap;
    va_start(ap, fmt);
    vreport(x, n->mark, path, value, fmt, ap);
    va_end(ap);
}

/* Remember where key's value was written ("LOC: PATH: VALUE"), for eilc_config_origin(). */
static void record_origin(cfg_ctx *x, eilc_config *c, const char *key, const yt_node *n)
{
    char loc[1200], value[4 * VALUE_SHOWN + 16], text[1600];
    show_mark(loc, sizeof loc, n->mark);
    show_value(value, sizeof value, n);
    snprintf(text, sizeof text, "%s: %s: %s", loc, key, value);
    struct eilc_config_origin *o = realloc(c->origins, (size_t)(c->norigins + 1) * sizeof *o);
    if (!o) {
        x->nomem = true;
        return;
    }
    c->origins = o;
    o[c->norigins].key = strdup(key);
    o[c->norigins].text = strdup(text);
    if (!o[c->norigins].key || !o[c->norigins].text) {
        free(o[c->norigins].key);
        free(o[c->norigins].text);
        x->nomem = true;
        return;
    }
    c->norigins++;
}

const char *eilc_config_origin(const eilc_config *c, const char *key)
{
    for (int i = 0; i < c->norigins; i++)
        if (strcmp(c->origins[i].key, key) == 0)
            return c->origins[i].text;
    return NULL;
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
        show_value(v, sizeof v, n);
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

/* A problem with a (list) value, shown in flow style: "LOC: PATH: [[0], [1]]: message". */
void cfg_report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    char value[2 * VALUE_SHOWN + 16];
    cfg_show_flow(value, sizeof value, n);
    va_list ap;
    va_start(ap, fmt);
    vreport(x, n->mark, path, value, fmt, ap);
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
bool cfg_is_nonfinite_word(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    if (*s == '.')
        s++;
    return equal_nocase(s, "nan") || equal_nocase(s, "inf") || equal_nocase(s, "infinity");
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

bool cfg_read_double(cfg_ctx *x, const yt_node *n, const char *path, cfg_range range, double *out)
{
    if (!plain_scalar(x, n, path, "a number"))
        return false;
    if (cfg_is_nonfinite_word(n->text)) {
        cfg_report_value(x, n, path, "not a finite number; NaN and infinity are not allowed");
        return false;
    }
    if (!cfg_is_decimal_number(n->text)) {
        cfg_report_value(x, n, path, "expected a number");
        return false;
    }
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

static bool read_integer(cfg_ctx *x, const yt_node *n, const char *path, long long lo, long long hi,
                         long long *out)
{
    if (!plain_scalar(x, n, path, "an integer"))
        return false;
    if (cfg_is_nonfinite_word(n->text)) {
        cfg_report_value(x, n, path, "not a finite number; expected an integer");
        return false;
    }
    if (!is_decimal_integer(n->text)) {
        cfg_report_value(x, n, path, "expected an integer");
        return false;
    }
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

static bool read_enum(cfg_ctx *x, const yt_node *n, const char *path, const char *const *names,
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
/* The schema                                                                                  */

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
#define C_WGT(k, m, r)                                                                             \
    {                                                                                              \
        .key = k, .type = F_WEIGHT, .in_case = true, .offset = offsetof(eilc_case, m), .range = r  \
    }
#define F_SKIPPED(k)                                                                               \
    {                                                                                              \
        .key = k, .type = F_SKIP                                                                   \
    }
#define C_BOOL(k, m)                                                                               \
    {                                                                                              \
        .key = k, .type = F_BOOL, .in_case = true, .offset = offsetof(eilc_case, m)                \
    }

/* The keys of a case; the ilc section has the same ones but `name`, plus `iterations`. */
#define CASE_FIELDS                                                                                \
    C_WGT("Wu", Wu, R_NONNEGATIVE), C_DBL("lambda", lambda, R_NONNEGATIVE),                        \
        C_ENM("weighting", weighting, T_WEIGHTING, weightings),                                    \
        C_BOOL("scale_weights", scale_weights), C_ENM("solver", solver, T_SOLVER, solvers),        \
        C_WGT("We", We, R_POSITIVE)

/* plant.type flexible_joint (the type itself is read first, see interpret()) */
const cfg_field cfg_plant_fields[] = {
    F_SKIPPED("type"),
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
const size_t cfg_nplant_fields = sizeof cfg_plant_fields / sizeof cfg_plant_fields[0];
/* model: for the joint, the parameters the EKF and the ILC assume (same ranges as plant's) */
static const cfg_field joint_model_fields[] = {
    F_DBL("Jm", model_joint.Jm, R_POSITIVE),
    F_DBL("Ja", model_joint.Ja, R_POSITIVE),
    F_DBL("k1", model_joint.k1, R_NONNEGATIVE),
    F_DBL("k3", model_joint.k3, R_NONNEGATIVE),
    F_DBL("d", model_joint.d, R_POSITIVE),
    F_DBL("fv", model_joint.fv, R_NONNEGATIVE),
    F_DBL("fc", model_joint.fc, R_NONNEGATIVE),
    F_DBL("mu_k", model_joint.mu_k, R_UNIT),
    F_DBL("alpha", model_joint.alpha, R_NONNEGATIVE),
    F_DBL("beta", model_joint.beta, R_NONNEGATIVE),
    F_DBL("arm_length", model_joint.arm_length, R_POSITIVE),
    F_DBL("gear_ratio", model_joint.gear_ratio, R_POSITIVE),
};
static const cfg_field controller_fields[] = {F_DBL("kp", kp, R_NONNEGATIVE)};
static const cfg_field sampling_fields[] = {
    F_DBL("Ts", Ts, R_POSITIVE),
    F_INT("N", N, 2, 10000000),
};
static const cfg_field reference_fields[] = {
    F_SKIPPED("amplitude"), /* a number or a list of nz: cfg_read_amplitude() */
    F_INT("fir_length", fir_length, 1, 10000000), /* and <= N, checked after the section */
    F_INT("fir_passes", fir_passes, 0, 100), F_SKIPPED("file"), /* read_reference_file() */
};
/* estimator for plant.type flexible_joint (the type is read first) */
static const cfg_field estimator_fields[] = {
    F_SKIPPED("type"),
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

static const char *const sections[] = {"plant",     "controller", "sampling", "reference",
                                       "estimator", "model",      "ilc",      "montecarlo",
                                       "cases",     "output"};

/* ------------------------------------------------------------------------------------------ */
/* Mappings: keys, duplicates, unknown keys                                                    */

/*
 * Check the keys of a mapping against `allowed`: every key a scalar, no key twice, no unknown
 * key (with a near-miss suggestion). values[i] is the value of allowed[i] (its first
 * occurrence) or NULL. `where` names the mapping in "allowed keys in WHERE".
 */
void cfg_check_keys_hint(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                         const char *const *allowed, size_t nallowed, const yt_node **values,
                         const cfg_keyhint *h)
{
    for (size_t i = 0; i < nallowed; i++)
        values[i] = NULL;
    for (size_t j = 0; j < map->n; j++) {
        const yt_node *key = map->pairs[j].key;
        if (key->kind != YT_SCALAR) {
            cfg_report_value(x, key, path[0] ? path : "(top level)",
                             "a key must be a scalar, got %s", cfg_kind_desc(key));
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
        char list[512], hint[128], note[256] = "", in[200];
        cfg_join_words(list, sizeof list, allowed, nallowed);
        if (h && h->type_note)
            snprintf(in, sizeof in, "for %s", h->type_note);
        else
            snprintf(in, sizeof in, "in %s", where);
        if (strcmp(key->text, "<<") == 0) {
            report_key(x, key, kpath,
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
            report_key(x, key, kpath, "unknown key for %s%s; allowed keys: %s%s", h->type_note,
                       hint, list, note);
        else
            report_key(x, key, kpath, "unknown key%s; allowed keys in %s: %s%s", hint, where, list,
                       note);
    }
}

static void check_keys(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                       const char *const *allowed, size_t nallowed, const yt_node **values)
{
    cfg_check_keys_hint(x, map, path, where, allowed, nallowed, values, NULL);
}

/* The value of `key` in a mapping (its first occurrence), NULL if absent or not a mapping. */
static const yt_node *find_key(const yt_node *map, const char *key)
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
        cfg_report_value(x, n, path, "expected %s (a string), got %s", what, cfg_kind_desc(n));
        return false;
    }
    if (type == F_OPT_PATH && (yt_is_null(n) || n->len == 0))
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
    if (type == F_NAME) {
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

static bool read_field(cfg_ctx *x, const cfg_field *f, const yt_node *n, const char *path, void *p,
                       eilc_case *k)
{
    switch (f->type) {
    case F_DOUBLE:
        return cfg_read_double(x, n, path, f->range, (double *)p);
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
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %s", f->len,
                             cfg_kind_desc(n));
            return false;
        }
        if (n->n != (size_t)f->len) {
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %zu", f->len, n->n);
            return false;
        }
        double v[8];
        bool ok = true;
        for (size_t i = 0; i < n->n; i++) {
            char ipath[PATH_CAP];
            cfg_item_path(ipath, path, i);
            ok = cfg_read_double(x, n->items[i], ipath, f->range, &v[i]) && ok;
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
    case F_WEIGHT:
        return cfg_read_weight(x, n, path, f->range == R_NONNEGATIVE, k);
    case F_SKIP:
        return true;
    }
    return false;
}

/*
 * Interpret one section (a mapping of fields) into c and/or k. A null section is an empty one.
 * found[i] tells, for fields[i], the node it came from (NULL: default) and if it was valid.
 */
static void read_section_hint(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                              const cfg_field *fields, size_t nfields, eilc_config *c, eilc_case *k,
                              cfg_found *found, const cfg_keyhint *hint)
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
        cfg_join_words(list, sizeof list, names, nfields);
        cfg_report_value(x, map, path, "expected a mapping with keys %s, got %s", list,
                         cfg_kind_desc(map));
        return;
    }
    const char *names[MAX_FIELDS] = {NULL};
    const yt_node *values[MAX_FIELDS];
    for (size_t i = 0; i < nfields; i++)
        names[i] = fields[i].key;
    cfg_check_keys_hint(x, map, path, where, names, nfields, values, hint);
    for (size_t i = 0; i < nfields; i++) {
        if (!values[i])
            continue;
        char fpath[PATH_CAP];
        child_path(fpath, path, fields[i].key);
        found[i].node = values[i];
        found[i].ok = read_field(x, &fields[i], values[i], fpath, field_ptr(&fields[i], c, k), k);
    }
}

static void read_section(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                         const cfg_field *fields, size_t nfields, eilc_config *c, eilc_case *k,
                         cfg_found *found)
{
    read_section_hint(x, map, path, where, fields, nfields, c, k, found, NULL);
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
    /* with a matrix Wu: lambda > 0 or Wu positive definite */
    if (k->lambda > 0 || (k->Wu_dim == 0 && k->Wu > 0))
        return;
    if (k->Wu_dim > 0 && cfg_is_positive_definite(x, k->Wu_dim, k->Wu_mat, NULL))
        return;
    if (x->nomem)
        return;
    const yt_node *at = lambda ? lambda : wu ? wu : where;
    const char *from = "";
    if (inherited)
        from = !wu && !lambda ? "; both are inherited from ilc"
               : !wu          ? "; Wu is inherited from ilc"
               : !lambda      ? "; lambda is inherited from ilc"
                              : "";
    if (k->Wu_dim > 0) {
        char mat[2 * VALUE_SHOWN + 16], value[4 * VALUE_SHOWN];
        cfg_show_matrix(mat, sizeof mat, k->Wu_mat, k->Wu_dim, k->Wu_dim);
        snprintf(value, sizeof value, "Wu = %s, lambda = %.17g", mat, k->lambda);
        cfg_report_mark(x, at ? at->mark : fallback, path, value,
                        "lambda must be > 0 or Wu positive definite (this Wu is only positive "
                        "semidefinite)%s",
                        from);
        return;
    }
    char value[96];
    snprintf(value, sizeof value, "Wu = %.17g, lambda = %.17g", k->Wu, k->lambda);
    cfg_report_mark(x, at ? at->mark : fallback, path, value,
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
            cfg_report_mark(
                x, at->mark, path, value,
                "duplicate case name (cases[%d]%s has the same name); names must be unique", j,
                also);
            break;
        }
}

/* `weighting: covariance` with an estimator that has no covariance. value: the weighting's
 * node, or NULL when it is the default (then reported at `at`). */
static void report_no_covariance(cfg_ctx *x, const yt_node *value, yt_mark at, const char *path,
                                 eilc_estimator_type t)
{
    if (value)
        cfg_report_value(x, value, path,
                         "estimator.type %s gives no covariance to weight with; use weighting: "
                         "identity",
                         cfg_estimator_types[t]);
    else
        cfg_report_mark(x, at, path, "covariance",
                        "estimator.type %s gives no covariance to weight with; use weighting: "
                        "identity (covariance is the default weighting)",
                        cfg_estimator_types[t]);
}

/* ------------------------------------------------------------------------------------------ */
/* The cases list                                                                              */

/* The cases; *inherits: some case takes its weighting from ilc. check_cov: report a case's
 * `weighting: covariance` (the estimator gives no covariance). */
static void read_cases(cfg_ctx *x, const yt_node *list, eilc_config *c, bool ilc_wu_ok,
                       bool ilc_lambda_ok, bool check_cov, bool *inherits)
{
    *inherits = false;
    if (yt_is_null(list) || list->kind != YT_SEQUENCE) {
        cfg_report_value(
            x, list, "cases",
            "expected a list of cases (mappings with keys name, Wu, lambda, weighting, "
            "scale_weights, solver), got %s; leave `cases` out for one case from the "
            "ilc section",
            cfg_kind_desc(list));
        return;
    }
    if (list->n == 0) {
        cfg_report_value(x, list, "cases",
                         "must contain at least one case; leave `cases` out for one case from the "
                         "ilc section");
        return;
    }
    if (list->n > MAX_CASES) {
        cfg_report_value(x, list, "cases", "at most %d cases are allowed", MAX_CASES);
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
    const size_t i_weighting = field_index(case_fields, nf, "weighting");
    bool names_ok = true;
    for (size_t i = 0; i < n; i++) {
        const yt_node *item = list->items[i];
        char path[PATH_CAP];
        cfg_item_path(path, "cases", i);
        cases[i] = c->ilc; /* inheritance: what the case leaves out comes from ilc */
        cases[i].name = NULL;
        cfg_found found[MAX_FIELDS];
        if (item->kind != YT_MAPPING) {
            cfg_report_value(x, item, path,
                             "expected a mapping with keys name, Wu, lambda, weighting, "
                             "scale_weights, solver, got %s",
                             cfg_kind_desc(item));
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
        if (item->kind == YT_MAPPING) {
            const cfg_found *w = &found[i_weighting];
            if (!w->node) {
                *inherits = true;
            } else if (check_cov && w->ok && cases[i].weighting == EILC_WEIGHTING_COVARIANCE) {
                char wpath[PATH_CAP];
                child_path(wpath, path, "weighting");
                report_no_covariance(x, w->node, w->node->mark, wpath, c->estimator_type);
            }
        }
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
#define READ_HINT(s, fields, k, h)                                                                 \
    read_section_hint(x, sec[s], sections[s], sections[s], fields, NFIELDS(fields), c, k, f, h)
#define READ(s, fields, k) READ_HINT(s, fields, k, NULL)
#define FOUND(fields, key) f[field_index(fields, NFIELDS(fields), key)]

    /* plant.type and estimator.type first: they decide the keys of plant, model, estimator */
    bool type_ok = true, etype_ok = true;
    const yt_node *ptype = find_key(sec[S_PLANT], "type");
    if (ptype) {
        int v;
        type_ok = read_enum(x, ptype, "plant.type", NAMES(cfg_plant_types), &v);
        if (type_ok)
            c->plant_type = (eilc_plant_type)v;
    }
    const bool lti = c->plant_type == EILC_PLANT_LTI;
    c->estimator_type = lti ? EILC_ESTIMATOR_KF : EILC_ESTIMATOR_EKF;
    const yt_node *etype = find_key(sec[S_ESTIMATOR], "type");
    if (!type_ok)
        etype_ok = false; /* the plant's keys are unknown: plant, model, estimator not read */
    else if (etype)
        etype_ok = cfg_read_estimator_type(x, etype, c);
    if (etype && etype_ok)
        record_origin(x, c, "estimator.type", etype);

    x->nu = x->nz = -1;
    snprintf(x->nu_src, sizeof x->nu_src, "plant.type is invalid");
    snprintf(x->nz_src, sizeof x->nz_src, "plant.type is invalid");
    if (type_ok && !lti) {
        const char *lti_keys[NLP];
        for (int i = 0; i < NLP; i++)
            lti_keys[i] = cfg_lti_plant_keys[i];
        const char *plant_keys[MAX_FIELDS];
        for (size_t i = 0; i < NFIELDS(cfg_plant_fields); i++)
            plant_keys[i] = cfg_plant_fields[i].key;
        const cfg_keyhint plant_hint = {NULL, lti_keys, NLP, "is a key of plant.type lti"};
        const cfg_keyhint model_hint = {"plant.type flexible_joint", plant_keys,
                                        NFIELDS(cfg_plant_fields),
                                        "is a key of plant only (the model is the system the "
                                        "estimator and the ILC assume; their noise is "
                                        "estimator.Q and estimator.R)"};
        READ_HINT(S_PLANT, cfg_plant_fields, NULL, &plant_hint);
        /* model: what it leaves out is the plant's */
        c->model_joint = c->joint;
        READ_HINT(S_MODEL, joint_model_fields, NULL, &model_hint);
        x->nu = x->nz = 1;
        snprintf(x->nu_src, sizeof x->nu_src, "the flexible joint has one input (nu = 1)");
        snprintf(x->nz_src, sizeof x->nz_src, "the flexible joint has one output z (nz = 1)");
        READ(S_ESTIMATOR, estimator_fields, NULL);
        READ(S_CONTROLLER, controller_fields, NULL);
    } else if (type_ok) {
        cfg_read_lti(x, sec, c, etype, etype_ok);
        if (x->n == 0 && !x->nomem && etype && c->estimator_type == EILC_ESTIMATOR_STATIONARY_KF)
            cfg_check_stationary_filter(x, etype, c);
        const yt_node *ctl = sec[S_CONTROLLER];
        if (ctl && !yt_is_null(ctl) && !(ctl->kind == YT_MAPPING && ctl->n == 0))
            cfg_report_value(x, ctl, "controller",
                             "not used with plant.type lti: the system S includes any controller "
                             "(write the closed loop in plant.A, Bu, ...); leave the section out");
    }

    READ(S_SAMPLING, sampling_fields, NULL);
    cfg_found n_found = FOUND(sampling_fields, "N");
    READ(S_REFERENCE, reference_fields, NULL);
    cfg_found fir_found = FOUND(reference_fields, "fir_length");
    cfg_found passes_found = FOUND(reference_fields, "fir_passes");
    const yt_node *amp = FOUND(reference_fields, "amplitude").node;
    const yt_node *rfile = FOUND(reference_fields, "file").node;
    if (amp)
        cfg_read_amplitude(x, amp, c);
    if (rfile) {
        /* r from a file: the built-in step's keys do not apply */
        const yt_node *other[] = {amp, fir_found.node, passes_found.node};
        const char *names[] = {"reference.amplitude", "reference.fir_length",
                               "reference.fir_passes"};
        for (int i = 0; i < 3; i++)
            if (other[i])
                cfg_report_value(
                    x, other[i], names[i],
                    "not allowed together with reference.file (the file gives r "
                    "itself; amplitude, fir_length and fir_passes describe the built-in "
                    "filtered step)");
        char *written = NULL;
        if (read_string(x, rfile, "reference.file", F_PATH, &written)) {
            c->reference_file = cfg_resolve_input(x, file, written);
            free(written);
            if (c->reference_file && n_found.ok && x->nz > 0)
                cfg_read_reference_csv(x, rfile, c->reference_file, c->N, x->nz,
                                       &c->reference_data);
        }
    } else if (n_found.ok && fir_found.ok && c->fir_length > c->N) {
        /* SPEC.md §1: the moving average fits in one trial. */
        if (fir_found.node)
            cfg_report_value(x, fir_found.node, "reference.fir_length",
                             "must be <= sampling.N (%ld)", c->N);
        else
            cfg_report_value(x, n_found.node, "sampling.N",
                             "must be >= reference.fir_length (%ld, the default)", c->fir_length);
    }

    READ(S_ILC, ilc_fields, &c->ilc);
    cfg_found wu = FOUND(ilc_fields, "Wu");
    cfg_found lambda = FOUND(ilc_fields, "lambda");
    cfg_found weighting = FOUND(ilc_fields, "weighting");

    READ(S_MONTECARLO, montecarlo_fields, NULL);

    /* oracle, motor_only and none give no covariance for `weighting: covariance` */
    const bool check_cov = etype_ok && !estimator_has_covariance(c->estimator_type);
    bool inherits = false;
    if (sec[S_CASES]) {
        read_cases(x, sec[S_CASES], c, wu.ok, lambda.ok, check_cov, &inherits);
    } else {
        /* One case "default" with the ilc section's values. */
        char *name = c->cases[0].name;
        c->cases[0] = c->ilc;
        c->cases[0].name = name;
        if (wu.ok && lambda.ok)
            check_weights(x, &c->ilc, "ilc", wu.node, lambda.node, sec[S_ILC], root->mark, false);
        inherits = true;
    }
    if (check_cov && inherits && weighting.ok && c->ilc.weighting == EILC_WEIGHTING_COVARIANCE)
        report_no_covariance(x, weighting.node, etype ? etype->mark : root->mark, "ilc.weighting",
                             c->estimator_type);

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
#undef READ_HINT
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
            cfg_report_mark(x, at, NULL, NULL, "key path has more than %d parts",
                            MAX_PATH_SEGMENTS);
            return false;
        }
        if (path[i] == '[') {
            size_t j = i + 1;
            long v = 0;
            while (j < len && is_digit(path[j]) && v < 100000000)
                v = 10 * v + (path[j++] - '0');
            if (j == i + 1 || j >= len || path[j] != ']' || n == 0) {
                cfg_report_mark(x, at, NULL, NULL,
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
                cfg_report_mark(x, at, NULL, NULL,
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
                cfg_report_mark(x, at, NULL, NULL,
                                "malformed key path '%.*s': expected a key after '.'", (int)len,
                                path);
                return false;
            }
        } else if (i < len && path[i] != '[') {
            cfg_report_mark(x, at, NULL, NULL, "malformed key path '%.*s': unexpected '%c'",
                            (int)len, path, path[i]);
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
        cfg_report_mark(x, at, path, NULL, "malformed YAML value '%s': %s", value, e.msg);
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
        cfg_report_mark(x, at, NULL, NULL,
                        "expected KEY.PATH=VALUE (e.g. ilc.lambda=1 or cases[1].Wu=0.5)");
        return;
    }
    size_t plen = (size_t)(eq - text);
    if (plen == 0) {
        cfg_report_mark(x, at, NULL, NULL, "empty key path before '='");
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
                cfg_report_mark(x, at, before, shown, "is %s, so it has no key '%.*s'",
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
                    cfg_report_mark(x, at, here, NULL,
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
                cfg_report_mark(x, at, before, shown, "is %s, not a list; cannot take item [%ld]",
                                yt_is_null(cur)           ? "null"
                                : cur->kind == YT_MAPPING ? "a mapping"
                                                          : "a scalar",
                                seg[s].index);
                goto fail;
            }
            if ((size_t)seg[s].index >= cur->n) {
                cfg_report_mark(x, at, here, NULL,
                                "index out of range: %s has %zu item%s (indices start at 0)",
                                before, cur->n, cur->n == 1 ? "" : "s");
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
        cfg_report_mark(x, at, NULL, NULL, "cannot open the configuration file: %s",
                        strerror(errno));
        return NULL;
    }
    size_t n = 0, cap = 4096;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            if (cap > MAX_FILE_BYTES) {
                cfg_report_mark(x, at, NULL, NULL, "larger than %d MiB; not a configuration file",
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
        cfg_report_mark(x, at, NULL, NULL, "cannot read the configuration file: %s", strerror(e));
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
        cfg_report_mark(x, e.mark, NULL, NULL,
                        "empty configuration (no YAML content); write {} to use every default");
        return NULL;
    case YT_SYNTAX:
        cfg_report_mark(x, e.mark, NULL, NULL, "YAML syntax error: %s", e.msg);
        return NULL;
    case YT_MULTIPLE:
    case YT_LIMIT:
        cfg_report_mark(x, e.mark, NULL, NULL, "%s", e.msg);
        return NULL;
    }
    if (yt_is_null(root)) {
        cfg_report_mark(
            x, root->mark, NULL, NULL,
            "empty configuration (the document is null); write {} to use every default");
        yt_free(root);
        return NULL;
    }
    if (root->kind != YT_MAPPING) {
        char list[256];
        cfg_join_words(list, sizeof list, sections, NSECTIONS);
        cfg_report_value(x, root, "(top level)",
                         "the configuration must be a mapping of sections (%s), got %s", list,
                         cfg_kind_desc(root));
        yt_free(root);
        return NULL;
    }
    return root;
}

/* `model.type`, when given, must name the plant's type (the model is the same kind of system);
 * it is redundant then and is removed before the interpretation. */
static void drop_model_type(cfg_ctx *x, yt_node *root)
{
    if (root->kind != YT_MAPPING)
        return;
    yt_node *model = NULL;
    const yt_node *plant = NULL;
    for (size_t i = 0; i < root->n; i++) {
        const yt_node *k = root->pairs[i].key;
        if (k->kind == YT_SCALAR && !strcmp(k->text, "model"))
            model = root->pairs[i].value;
        if (k->kind == YT_SCALAR && !strcmp(k->text, "plant"))
            plant = root->pairs[i].value;
    }
    if (!model || model->kind != YT_MAPPING)
        return;
    const yt_node *ptype = plant && plant->kind == YT_MAPPING ? find_key(plant, "type") : NULL;
    const char *want =
        ptype && ptype->kind == YT_SCALAR && !yt_is_null(ptype) ? ptype->text : "flexible_joint";
    for (size_t i = 0; i < model->n; i++) {
        yt_node *k = model->pairs[i].key, *v = model->pairs[i].value;
        if (k->kind != YT_SCALAR || strcmp(k->text, "type") != 0)
            continue;
        if (v->kind != YT_SCALAR || strcmp(v->text, want) != 0)
            cfg_report_value(x, v, "model.type",
                             "must be plant.type (%s) or left out: the model is the same kind of "
                             "system as the plant",
                             want);
        yt_free(k);
        yt_free(v);
        memmove(&model->pairs[i], &model->pairs[i + 1],
                (model->n - i - 1) * sizeof model->pairs[0]);
        model->n--;
        break; /* a second `type` is left to the key checks (reported there) */
    }
}

eilc_status eilc_config_load(eilc_config *c, const char *path, const char *const *overrides,
                             int noverrides, eilc_error *err)
{
    cfg_ctx x;
    memset(&x, 0, sizeof x);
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
        drop_model_type(&x, root);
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
