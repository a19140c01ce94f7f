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
 *
 * plant.type and estimator.type are read before the rest: they decide which keys plant, model
 * and estimator have. For plant.type lti the sizes nx, nu, ny, nz, nw come from the matrices
 * themselves (read_lti_system), and the covariances, weights, amplitude and reference file are
 * checked against them. Symmetric matrices are checked with LAPACK through linalg.h (dsyev
 * eigenvalues for semidefinite, dpotrf for definite).
 */
#include "eilc/config.h"

#include "eilc/dare.h"

#include "eilc/linalg.h"
#include "yamltree.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

enum {
    CASE_NAME_MAX = 200,       ///< bytes in a case name
    MAX_CASES = 10000,         ///< entries in `cases`
    MAX_FILE_BYTES = 16 << 20, ///< a configuration is a few hundred bytes
    MAX_PATH_SEGMENTS = 32,    ///< in an override path
    PATH_CAP = 320,            ///< a key path as printed (longer paths are truncated)
    VALUE_SHOWN = 80,          ///< bytes of an offending value shown in a message
    DIM_MAX = 64               ///< largest nx, nu, ny, nz, nw of an LTI plant
};

/* ------------------------------------------------------------------------------------------ */
/* Enumerations                                                                                */

static const char *const plant_types[] = {"flexible_joint", "lti"};
/* in the order of eilc_estimator_type */
static const char *const estimator_types[] = {"ekf",  "kf",     "stationary_kf",
                                              "none", "oracle", "motor_only"};
static const char *const weightings[] = {"covariance", "identity"};
static const char *const solvers[] = {"lifted", "riccati"};

/* The estimators of each plant type (SPEC.md §2 and issue 6). */
static const eilc_estimator_type joint_estimators[] = {EILC_ESTIMATOR_EKF, EILC_ESTIMATOR_ORACLE,
                                                       EILC_ESTIMATOR_MOTOR_ONLY};
static const eilc_estimator_type lti_estimators[] = {
    EILC_ESTIMATOR_KF, EILC_ESTIMATOR_STATIONARY_KF, EILC_ESTIMATOR_NONE};

const char *eilc_plant_type_name(eilc_plant_type t)
{
    return (unsigned)t < sizeof plant_types / sizeof plant_types[0] ? plant_types[t] : "unknown";
}

const char *eilc_estimator_name(eilc_estimator_type t)
{
    return (unsigned)t < sizeof estimator_types / sizeof estimator_types[0] ? estimator_types[t]
                                                                            : "unknown";
}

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
    /* sizes of u and z for the weights Wu, We and the amplitude (-1: unknown, the plant is
     * invalid), and where they come from, for messages ("plant.Bu is 2 x 1") */
    int nu, nz;
    char nu_src[96], nz_src[96];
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

static void show_flow(char *buf, size_t cap, const yt_node *n)
{
    flow_text f = {buf, cap < 2 * VALUE_SHOWN ? cap : 2 * VALUE_SHOWN, 0, false};
    buf[0] = '\0';
    flow_node(&f, n);
}

/* A matrix (column-major, rows x cols) as [[a, b], [c, d]] for messages. */
static void show_matrix(char *buf, size_t cap, const double *v, int rows, int cols)
{
    flow_text f = {buf, cap < 2 * VALUE_SHOWN ? cap : 2 * VALUE_SHOWN, 0, false};
    buf[0] = '\0';
    flow_put(&f, "[");
    for (int i = 0; i < rows; i++) {
        flow_put(&f, i ? ", [" : "[");
        for (int j = 0; j < cols; j++) {
            if (j)
                flow_put(&f, ", ");
            flow_put(&f, num(v[(size_t)j * (size_t)rows + (size_t)i]));
        }
        flow_put(&f, "]");
    }
    flow_put(&f, "]");
}

/* A problem with a (list) value, shown in flow style: "LOC: PATH: [[0], [1]]: message". */
static void report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
static void report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
{
    char value[2 * VALUE_SHOWN + 16];
    show_flow(value, sizeof value, n);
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
/* Matrices                                                                                    */

/* A matrix as read: column-major rows x cols values (owned) and where it was written. */
typedef struct {
    const yt_node *node; ///< the value (NULL: not given)
    bool ok;             ///< read without a problem
    bool from_plant;     ///< model: not in the model section, the plant's value is used
    int rows, cols;
    double *v;
} cfg_mat;

static const char *rows_word(int n)
{
    return n == 1 ? "row" : "rows";
}

static const char *cols_word(int n)
{
    return n == 1 ? "column" : "columns";
}

static const char *entries_word(int n)
{
    return n == 1 ? "entry" : "entries";
}

/*
 * A matrix: a list of rows, each a list of numbers (a 1 x 1 matrix may also be a number).
 * Each dimension 1..DIM_MAX. On success m->v holds the values column-major (owned).
 */
static bool read_matrix(cfg_ctx *x, const yt_node *n, const char *path, cfg_mat *m)
{
    static const char what[] = "a matrix: a list of rows, each a list of numbers, e.g. [[1, 0], "
                               "[0, 1]]";
    m->rows = m->cols = 0;
    m->v = NULL;
    if (n->kind == YT_SCALAR) {
        if (yt_is_null(n)) {
            report_value(x, n, path, "a value is required (%s)", what);
            return false;
        }
        double v;
        if (!read_double(x, n, path, R_ANY, &v))
            return false;
        if (!(m->v = malloc(sizeof *m->v))) {
            x->nomem = true;
            return false;
        }
        m->v[0] = v;
        m->rows = m->cols = 1;
        return true;
    }
    if (n->kind == YT_MAPPING) {
        report_value(x, n, path, "expected %s, got a mapping", what);
        return false;
    }
    if (n->n == 0) {
        report_value(x, n, path, "empty matrix; expected %s (each dimension 1..%d)", what, DIM_MAX);
        return false;
    }
    bool flat = true;
    for (size_t i = 0; i < n->n; i++)
        flat = flat && n->items[i]->kind == YT_SCALAR;
    if (flat) {
        report_flow(x, n, path,
                    "expected a matrix (a list of rows), got a flat list; write [[a, b]] for a "
                    "row or [[a], [b]] for a column");
        return false;
    }
    if (n->n > DIM_MAX) {
        report_value(x, n, path, "has %zu rows; each dimension must be 1..%d", n->n, DIM_MAX);
        return false;
    }
    size_t cols = 0, first = 0;
    for (size_t i = 0; i < n->n && cols == 0; i++) {
        const yt_node *r = n->items[i];
        if (r->kind == YT_SEQUENCE && r->n > 0 && r->n <= DIM_MAX) {
            cols = r->n;
            first = i;
        }
    }
    double *v = cols ? calloc(n->n * cols, sizeof *v) : NULL;
    if (cols && !v) {
        x->nomem = true;
        return false;
    }
    bool ok = true;
    for (size_t i = 0; i < n->n; i++) {
        const yt_node *r = n->items[i];
        char rpath[PATH_CAP];
        item_path(rpath, path, i);
        if (r->kind != YT_SEQUENCE) {
            report_value(x, r, rpath, "expected a row (a list of numbers), got %s; a matrix is %s",
                         kind_desc(r), "a list of rows");
            ok = false;
            continue;
        }
        if (r->n == 0) {
            report_value(x, r, rpath, "empty row; each dimension must be 1..%d", DIM_MAX);
            ok = false;
            continue;
        }
        if (r->n > DIM_MAX) {
            report_value(x, r, rpath, "has %zu entries; each dimension must be 1..%d", r->n,
                         DIM_MAX);
            ok = false;
            continue;
        }
        if (r->n != cols) {
            report_flow(x, r, rpath,
                        "has %zu %s, but row %zu has %zu; every row of a matrix has the same "
                        "length",
                        r->n, entries_word((int)r->n), first, cols);
            ok = false;
            continue;
        }
        for (size_t j = 0; j < r->n; j++) {
            char ipath[PATH_CAP];
            item_path(ipath, rpath, j);
            ok = read_double(x, r->items[j], ipath, R_ANY, &v[j * n->n + i]) && ok;
        }
    }
    if (!ok) {
        free(v);
        return false;
    }
    m->v = v;
    m->rows = (int)n->n;
    m->cols = (int)cols;
    return true;
}

typedef enum { SYM_PSD, SYM_PD } cfg_definite;

/* Positive definite: Cholesky (LAPACK dpotrf) of a copy succeeds. *pivot: failing column. */
static bool is_positive_definite(cfg_ctx *x, int n, const double *a, int *pivot)
{
    double *t = malloc((size_t)n * (size_t)n * sizeof *t);
    if (!t) {
        x->nomem = true;
        return false;
    }
    memcpy(t, a, (size_t)n * (size_t)n * sizeof *t);
    int col = 0;
    eilc_status st = eilc_dpotrf('L', n, t, n, &col);
    free(t);
    if (pivot)
        *pivot = col;
    return st == EILC_OK;
}

/*
 * A symmetric n x n matrix: a list of rows, a flat list (the diagonal) or, for 1 x 1, a number.
 * dim: the required size (-1: unknown, any size); why: what requires it, e.g. "G is 2 x 3, so
 * Q must be nw x nw = 3 x 3". Checks symmetry (|a_ij - a_ji| <= 1e-12 max|a|; stored exactly
 * symmetric, the mean of the two), the diagonal and semi-/definiteness (eigenvalues >= -1e-12
 * max|a| from LAPACK dsyev; Cholesky by dpotrf). On success *out (owned) holds it, *nout n.
 */
static bool read_sym(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                     cfg_definite def, double **out, int *nout)
{
    *out = NULL;
    const cfg_range range = def == SYM_PD ? R_POSITIVE : R_NONNEGATIVE;
    const char *definite = def == SYM_PD ? "positive definite" : "positive semidefinite";
    if (yt_is_null(n)) {
        report_value(x, n, path,
                     "a value is required (a symmetric matrix as a list of rows, its diagonal as "
                     "a list of numbers, or a number for a 1 x 1)");
        return false;
    }
    if (n->kind == YT_SCALAR) {
        double v;
        if (!read_double(x, n, path, range, &v))
            return false;
        if (dim > 1) {
            report_value(x, n, path,
                         "is a number; %s: write the matrix (a list of rows) or its diagonal (a "
                         "list of %d numbers)",
                         why, dim);
            return false;
        }
        if (!(*out = malloc(sizeof **out))) {
            x->nomem = true;
            return false;
        }
        **out = v;
        *nout = 1;
        return true;
    }
    if (n->kind == YT_SEQUENCE && n->n > 0 && n->items[0]->kind == YT_SCALAR) {
        /* a flat list: the diagonal */
        if (n->n > DIM_MAX) {
            report_value(x, n, path, "has %zu entries; each dimension must be 1..%d", n->n,
                         DIM_MAX);
            return false;
        }
        if (dim >= 0 && n->n != (size_t)dim) {
            report_flow(x, n, path,
                        "is a diagonal of %zu %s; %s (or its diagonal, a list of %d %s)", n->n,
                        entries_word((int)n->n), why, dim, dim == 1 ? "number" : "numbers");
            return false;
        }
        size_t k = n->n;
        double *a = calloc(k * k, sizeof *a);
        if (!a) {
            x->nomem = true;
            return false;
        }
        bool ok = true;
        for (size_t i = 0; i < k; i++) {
            char ipath[PATH_CAP];
            item_path(ipath, path, i);
            ok = read_double(x, n->items[i], ipath, range, &a[i * k + i]) && ok;
        }
        if (!ok) {
            free(a);
            return false;
        }
        *out = a;
        *nout = (int)k;
        return true;
    }
    cfg_mat m;
    if (!read_matrix(x, n, path, &m))
        return false;
    if (m.rows != m.cols || (dim >= 0 && m.rows != dim)) {
        if (dim >= 0)
            report_flow(x, n, path, "is %d x %d; %s (or its diagonal, a list of %d %s)", m.rows,
                        m.cols, why, dim, dim == 1 ? "number" : "numbers");
        else
            report_flow(x, n, path, "is %d x %d; must be square", m.rows, m.cols);
        free(m.v);
        return false;
    }
    int k = m.rows;
    double *a = m.v, big = 0.0;
    bool ok = true;
    for (int i = 0; i < k; i++) {
        double d = a[(size_t)i * (size_t)k + (size_t)i];
        if (range == R_POSITIVE ? !(d > 0) : !(d >= 0)) {
            char ipath[PATH_CAP], jpath[PATH_CAP];
            item_path(ipath, path, (size_t)i);
            item_path(jpath, ipath, (size_t)i);
            report_value(x, n->items[i]->items[i], jpath,
                         "must be %s (a diagonal entry of a %s "
                         "matrix)",
                         range == R_POSITIVE ? "> 0" : ">= 0", definite);
            ok = false;
        }
    }
    for (size_t i = 0; i < (size_t)k * (size_t)k; i++)
        big = fabs(a[i]) > big ? fabs(a[i]) : big;
    for (int j = 0; ok && j < k; j++)
        for (int i = j + 1; ok && i < k; i++) {
            double *lo = &a[(size_t)j * (size_t)k + (size_t)i],
                   *up = &a[(size_t)i * (size_t)k + (size_t)j];
            if (fabs(*lo - *up) > 1e-12 * big) {
                report_flow(x, n, path,
                            "not symmetric: [%d][%d] = %s but [%d][%d] = %s (must be symmetric to "
                            "within 1e-12 of its largest entry)",
                            j, i, num(*up), i, j, num(*lo));
                ok = false;
            }
            *lo = *up = 0.5 * (*lo + *up);
        }
    if (ok && def == SYM_PSD && k > 1) {
        double *w = malloc((size_t)k * sizeof *w);
        eilc_status st = w ? eilc_sym_eigenvalues(k, a, w) : EILC_ERR_NOMEM;
        if (st == EILC_ERR_NOMEM) {
            x->nomem = true;
            ok = false;
        } else if (st != EILC_OK) {
            report_flow(x, n, path, "its eigenvalues could not be computed (LAPACK dsyev: %s)",
                        eilc_strerror(st));
            ok = false;
        } else if (w[0] < -1e-12 * big) {
            report_flow(x, n, path, "not %s: its smallest eigenvalue is %.3g", definite, w[0]);
            ok = false;
        }
        free(w);
    } else if (ok && def == SYM_PD) {
        int col = 0;
        if (!is_positive_definite(x, k, a, &col)) {
            if (!x->nomem)
                report_flow(x, n, path,
                            "not %s (its leading %d x %d block is not; Cholesky fails there)",
                            definite, col, col);
            ok = false;
        }
    }
    if (!ok) {
        free(a);
        return false;
    }
    *out = a;
    *nout = k;
    return true;
}

/* A vector of dim numbers (a number when dim is 1); why: what requires dim. */
static bool read_vector(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                        double **out, int *nout)
{
    *out = NULL;
    if (yt_is_null(n)) {
        report_value(x, n, path, "a value is required (a list of numbers)");
        return false;
    }
    if (n->kind == YT_SCALAR && dim <= 1) {
        double v;
        if (!read_double(x, n, path, R_ANY, &v))
            return false;
        if (!(*out = malloc(sizeof **out))) {
            x->nomem = true;
            return false;
        }
        **out = v;
        *nout = 1;
        return true;
    }
    if (n->kind != YT_SEQUENCE) {
        report_value(x, n, path, "expected a list of %s numbers, got %s",
                     dim >= 0 ? num(dim) : "nx", kind_desc(n));
        return false;
    }
    if (n->n == 0 || n->n > DIM_MAX) {
        report_value(x, n, path, "has %zu entries; each dimension must be 1..%d", n->n, DIM_MAX);
        return false;
    }
    if (dim >= 0 && n->n != (size_t)dim) {
        report_flow(x, n, path, "has %zu %s; %s", n->n, entries_word((int)n->n), why);
        return false;
    }
    double *v = calloc(n->n, sizeof *v);
    if (!v) {
        x->nomem = true;
        return false;
    }
    bool ok = true;
    for (size_t i = 0; i < n->n; i++) {
        char ipath[PATH_CAP];
        item_path(ipath, path, i);
        ok = read_double(x, n->items[i], ipath, R_ANY, &v[i]) && ok;
    }
    if (!ok) {
        free(v);
        return false;
    }
    *out = v;
    *nout = (int)n->n;
    return true;
}

/*
 * Wu or We of a case (u: Wu): a number (Wu >= 0, We > 0) or a symmetric matrix, nu x nu PSD
 * (Wu) or nz x nz PD (We), at most EILC_WEIGHT_DIM_MAX. A 1 x 1 matrix is stored as the number.
 */
static bool read_weight(cfg_ctx *x, const yt_node *n, const char *path, bool u, eilc_case *k)
{
    double *scalar = u ? &k->Wu : &k->We;
    int *dim = u ? &k->Wu_dim : &k->We_dim;
    double *mat = u ? k->Wu_mat : k->We_mat;
    const size_t matsize = sizeof k->Wu_mat;
    if (n->kind != YT_SEQUENCE) {
        double v;
        if (!read_double(x, n, path, u ? R_NONNEGATIVE : R_POSITIVE, &v))
            return false;
        *scalar = v;
        *dim = 0;
        memset(mat, 0, matsize);
        return true;
    }
    const int need = u ? x->nu : x->nz;
    const char *name = u ? "Wu" : "We", *dname = u ? "nu" : "nz";
    if (need > EILC_WEIGHT_DIM_MAX) {
        report_flow(x, n, path,
                    "a matrix %s needs %s <= %d, but %s = %d (%s); give a number (a multiple "
                    "of the identity)",
                    name, dname, EILC_WEIGHT_DIM_MAX, dname, need, u ? x->nu_src : x->nz_src);
        return false;
    }
    char why[256];
    snprintf(why, sizeof why, "%s, so %s must be a number or %s x %s = %d x %d",
             u ? x->nu_src : x->nz_src, name, dname, dname, need, need);
    double *a;
    int got;
    if (!read_sym(x, n, path, need, why, u ? SYM_PSD : SYM_PD, &a, &got))
        return false;
    if (got > EILC_WEIGHT_DIM_MAX) {
        report_flow(x, n, path, "is %d x %d; a matrix %s is at most %d x %d", got, got, name,
                    EILC_WEIGHT_DIM_MAX, EILC_WEIGHT_DIM_MAX);
        free(a);
        return false;
    }
    memset(mat, 0, matsize);
    if (got == 1) {
        *scalar = a[0];
        *dim = 0;
    } else {
        memcpy(mat, a, (size_t)got * (size_t)got * sizeof *a);
        *scalar = 0.0;
        *dim = got;
    }
    free(a);
    return true;
}

/* ------------------------------------------------------------------------------------------ */
/* The schema                                                                                  */

typedef enum {
    F_DOUBLE,  ///< double with a range
    F_INTEGER, ///< long in [lo, hi]
    F_SEED,    ///< uint64_t in [lo, hi]
    F_LIST,    ///< `len` doubles, each with a range
    F_BOOL,
    F_ENUM,     ///< one of `names`, stored in the enum type `target`
    F_NAME,     ///< case name: non-empty, <= CASE_NAME_MAX bytes, no control characters
    F_PATH,     ///< file path, required
    F_OPT_PATH, ///< file path, null/~/empty for "not requested"
    F_WEIGHT,   ///< Wu or We of a case: a number (with a range) or a symmetric matrix
    F_SKIP      ///< an allowed key whose value is read apart (plant.type, reference.file ...)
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
static const cfg_field plant_fields[] = {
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
    F_SKIPPED("amplitude"),                       /* a number or a list of nz: read_amplitude() */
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

enum { MAX_FIELDS = 16 };

static const char *const sections[] = {"plant",     "controller", "sampling", "reference",
                                       "estimator", "model",      "ilc",      "montecarlo",
                                       "cases",     "output"};
enum {
    S_PLANT,
    S_CONTROLLER,
    S_SAMPLING,
    S_REFERENCE,
    S_ESTIMATOR,
    S_MODEL,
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
/* What an unknown-key message adds for sections whose keys depend on plant.type. */
typedef struct {
    const char *type_note;    ///< e.g. "plant.type lti": "unknown key for plant.type lti; ..."
    const char *const *other; ///< keys that belong elsewhere (NULL: none)
    size_t nother;
    const char *other_note; ///< "is a key of plant.type lti", said of a key in `other`
} cfg_keyhint;

static void check_keys_hint(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                            const char *const *allowed, size_t nallowed, const yt_node **values,
                            const cfg_keyhint *h)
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
        char list[512], hint[128], note[256] = "", in[200];
        join_words(list, sizeof list, allowed, nallowed);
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
        did_you_mean(hint, sizeof hint, key->text, allowed, nallowed);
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
    check_keys_hint(x, map, path, where, allowed, nallowed, values, NULL);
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

static bool read_field(cfg_ctx *x, const cfg_field *f, const yt_node *n, const char *path, void *p,
                       eilc_case *k)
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
    case F_WEIGHT:
        return read_weight(x, n, path, f->range == R_NONNEGATIVE, k);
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
        join_words(list, sizeof list, names, nfields);
        report_value(x, map, path, "expected a mapping with keys %s, got %s", list, kind_desc(map));
        return;
    }
    const char *names[MAX_FIELDS] = {NULL};
    const yt_node *values[MAX_FIELDS];
    for (size_t i = 0; i < nfields; i++)
        names[i] = fields[i].key;
    check_keys_hint(x, map, path, where, names, nfields, values, hint);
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
    if (k->Wu_dim > 0 && is_positive_definite(x, k->Wu_dim, k->Wu_mat, NULL))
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
        show_matrix(mat, sizeof mat, k->Wu_mat, k->Wu_dim, k->Wu_dim);
        snprintf(value, sizeof value, "Wu = %s, lambda = %.17g", mat, k->lambda);
        report_mark(x, at ? at->mark : fallback, path, value,
                    "lambda must be > 0 or Wu positive definite (this Wu is only positive "
                    "semidefinite)%s",
                    from);
        return;
    }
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
/* The LTI plant and its model (issue 6; the system S of the paper's eq. (23)-(24), Fig. 1)    */

enum { M_A, M_BU, M_BR, M_G, M_CY, M_DYU, M_DYR, M_CZ, M_DZU, M_DZR, NMATS };
enum { D_NX, D_NU, D_NY, D_NZ, D_NW, NDIMS };

/* x(t+1) = A x + Bu u + Br r + G w,  y = Cy x + Dyu u + Dyr r + v,  z = Cz x + Dzu u + Dzr r */
static const struct {
    const char *key;
    int rdim, cdim;
} mat_spec[NMATS] = {{"A", D_NX, D_NX},   {"Bu", D_NX, D_NU}, {"Br", D_NX, D_NZ},
                     {"G", D_NX, D_NW},   {"Cy", D_NY, D_NX}, {"Dyu", D_NY, D_NU},
                     {"Dyr", D_NY, D_NZ}, {"Cz", D_NZ, D_NX}, {"Dzu", D_NZ, D_NU},
                     {"Dzr", D_NZ, D_NZ}};
static const char *const dim_names[NDIMS] = {"nx", "nu", "ny", "nz", "nw"};
/* The matrix whose rows (cols false) or columns give each dimension: nx = rows of A, nu =
 * columns of Bu, ny = rows of Cy, nz = rows of Cz, nw = columns of G. */
static const struct {
    int mat;
    bool cols;
} dim_def[NDIMS] = {{M_A, false}, {M_BU, true}, {M_CY, false}, {M_CZ, false}, {M_G, true}};

static const char *const lti_plant_keys[] = {"type",
                                             "A",
                                             "Bu",
                                             "Br",
                                             "G",
                                             "Cy",
                                             "Dyu",
                                             "Dyr",
                                             "Cz",
                                             "Dzu",
                                             "Dzr",
                                             "process_noise_cov",
                                             "measurement_noise_cov",
                                             "x0"};
enum { LP_TYPE, LP_MAT0, LP_WCOV = LP_MAT0 + NMATS, LP_VCOV, LP_X0, NLP };
static const char *const lti_model_keys[NMATS] = {"A",   "Bu",  "Br", "G",   "Cy",
                                                  "Dyu", "Dyr", "Cz", "Dzu", "Dzr"};
static const char *const lti_estimator_keys[] = {"type", "Q", "R", "P0", "x0"};
enum { LE_TYPE, LE_Q, LE_R, LE_P0, LE_X0, NLE };

/* One system (plant or model) while it is read. */
typedef struct {
    const char *sec;    ///< "plant" or "model"
    const yt_node *map; ///< the section's mapping (NULL: absent)
    cfg_mat m[NMATS];
    int dim[NDIMS]; ///< -1: unknown (a matrix is missing or invalid)
    bool bad;       ///< a problem was reported: the system is not built
} lti_sys;

static double **lti_slot(eilc_lti_matrices *s, int k)
{
    switch (k) {
    case M_A:
        return &s->A;
    case M_BU:
        return &s->Bu;
    case M_BR:
        return &s->Br;
    case M_G:
        return &s->G;
    case M_CY:
        return &s->Cy;
    case M_DYU:
        return &s->Dyu;
    case M_DYR:
        return &s->Dyr;
    case M_CZ:
        return &s->Cz;
    case M_DZU:
        return &s->Dzu;
    default:
        return &s->Dzr;
    }
}

static void lti_sys_free(lti_sys *s)
{
    for (int k = 0; k < NMATS; k++) {
        free(s->m[k].v);
        s->m[k].v = NULL;
    }
}

static double *copy_doubles(cfg_ctx *x, const double *v, size_t n)
{
    double *d = malloc((n ? n : 1) * sizeof *d);
    if (!d)
        x->nomem = true;
    else if (n)
        memcpy(d, v, n * sizeof *d);
    return d;
}

/* A matrix's name in messages: "Bu" in the plant's own, "plant.Bu" / "model.Bu" (full). */
static void mat_name(char *buf, size_t cap, const lti_sys *s, int k, bool full)
{
    if (full)
        snprintf(buf, cap, "%s.%s", s->m[k].from_plant || !s->map ? "plant" : s->sec,
                 mat_spec[k].key);
    else
        snprintf(buf, cap, "%s", mat_spec[k].key);
}

/* Where dimension d of s comes from: "A is 2 x 2", "G is omitted (the identity, nw = nx = 2)". */
static void dim_source(char *buf, size_t cap, const lti_sys *s, int d, bool full)
{
    char name[64];
    const cfg_mat *m = &s->m[dim_def[d].mat];
    mat_name(name, sizeof name, s, dim_def[d].mat, full);
    if (d == D_NW && !m->node)
        snprintf(buf, cap, "%s is omitted (the identity, nw = nx = %d)", name, s->dim[D_NX]);
    else if (d == D_NY && !m->node)
        snprintf(buf, cap, "%s is omitted (no y, ny = 0)", name);
    else
        snprintf(buf, cap, "%s is %d x %d", name, m->rows, m->cols);
}

/* Rows (cols false) or columns of matrix k against dimension d; false (reported) if not. */
static bool check_dim(cfg_ctx *x, lti_sys *s, int k, bool cols, int d)
{
    const cfg_mat *m = &s->m[k];
    const int have = cols ? m->cols : m->rows, need = s->dim[d];
    if (need < 0 || have == need)
        return true;
    const bool full = strcmp(s->sec, "plant") != 0;
    const char *key = mat_spec[k].key;
    char name[64], src[160], path[PATH_CAP], what[64];
    mat_name(name, sizeof name, s, k, full);
    dim_source(src, sizeof src, s, d, full);
    snprintf(path, sizeof path, "%s.%s", s->sec, key);
    snprintf(what, sizeof what, "%s = %d %s", dim_names[d], need,
             cols ? cols_word(need) : rows_word(need));
    const char *have_word = cols ? cols_word(have) : rows_word(have);
    if (!m->from_plant) {
        if (d == D_NY && need == 0)
            report_flow(x, m->node, path,
                        "%s without Cy: %s; give Cy (ny = rows of Cy) or leave %s out", key, src,
                        key);
        else
            report_flow(x, m->node, path, "has %d %s; %s, so %s must have %s", have, have_word, src,
                        name, what);
    } else {
        /* the model inherits the plant's matrix, which does not fit the model's own ones */
        const cfg_mat *cause = &s->m[dim_def[d].mat];
        yt_mark at = cause->node && !cause->from_plant ? cause->node->mark
                     : s->map                          ? s->map->mark
                                                       : m->node->mark;
        char shown[2 * VALUE_SHOWN + 16];
        show_flow(shown, sizeof shown, m->node);
        report_mark(x, at, path, shown,
                    "inherited from plant.%s, which has %d %s; %s, so the model's %s must have "
                    "%s: give model.%s",
                    key, have, have_word, src, key, what, key);
    }
    s->bad = true;
    return false;
}

/*
 * Read the matrices of one system: vals[k] is the value given for matrix k (NULL: omitted).
 * The model (p: the plant) takes what it omits from the plant. Sizes: nx = rows of A (square),
 * nu = columns of Bu, ny = rows of Cy (0 without Cy when need_cy is false), nz = rows of Cz,
 * nw = columns of G (nx without G); every matrix is checked against them, and the model's nu,
 * ny, nz against the plant's.
 */
static void read_lti_system(cfg_ctx *x, lti_sys *s, const yt_node *const *vals, const lti_sys *p,
                            bool need_cy)
{
    const bool model = p != NULL;
    for (int d = 0; d < NDIMS; d++)
        s->dim[d] = -1;
    for (int k = 0; k < NMATS; k++) {
        cfg_mat *m = &s->m[k];
        char path[PATH_CAP];
        snprintf(path, sizeof path, "%s.%s", s->sec, mat_spec[k].key);
        if (vals[k]) {
            m->node = vals[k];
            m->ok = read_matrix(x, vals[k], path, m);
            if (!m->ok)
                s->bad = true;
        } else if (model && p->m[k].node && !p->bad) {
            *m = p->m[k];
            m->from_plant = true;
            m->v = copy_doubles(x, p->m[k].v, (size_t)m->rows * (size_t)m->cols);
            if (!m->v)
                m->ok = false;
        }
    }
    if (model && p->bad) {
        s->bad = true; /* reported at the plant; the model cannot be checked against it */
        return;
    }
    if (!model) {
        static const struct {
            int k;
            const char *what;
        } required[] = {
            {M_A, "the nx x nx state matrix"},
            {M_BU, "the nx x nu input matrix"},
            {M_CZ, "the nz x nx matrix of the controlled output z"},
            {M_CY, "the ny x nx matrix of the measured output y; only estimator.type none "
                   "works without it"},
        };
        for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
            if ((required[i].k == M_CY && !need_cy) || s->m[required[i].k].node)
                continue;
            char path[PATH_CAP];
            snprintf(path, sizeof path, "plant.%s", mat_spec[required[i].k].key);
            report_mark(x, s->map->mark, path, NULL, "required for plant.type lti (%s)",
                        required[i].what);
            s->bad = true;
        }
    }

    /* the dimensions */
    cfg_mat *A = &s->m[M_A];
    if (A->node && A->ok) {
        if (A->rows != A->cols) {
            char path[PATH_CAP];
            snprintf(path, sizeof path, "%s.A", s->sec);
            report_flow(x, A->node, path, "is %d x %d; A must be square (nx x nx)", A->rows,
                        A->cols);
            s->bad = true;
        } else {
            s->dim[D_NX] = A->rows;
        }
    }
    for (int d = D_NU; d < NDIMS; d++) {
        const cfg_mat *m = &s->m[dim_def[d].mat];
        if (m->node) {
            if (m->ok)
                s->dim[d] = dim_def[d].cols ? m->cols : m->rows;
        } else if (d == D_NW) {
            s->dim[d] = s->dim[D_NX];
        } else if (d == D_NY && !need_cy) {
            s->dim[d] = 0;
        }
    }
    if (model) {
        static const int same[] = {D_NU, D_NY, D_NZ};
        for (size_t i = 0; i < sizeof same / sizeof same[0]; i++) {
            int d = same[i], k = dim_def[d].mat;
            if (s->dim[d] < 0 || p->dim[d] < 0 || s->dim[d] == p->dim[d])
                continue;
            char src[160], path[PATH_CAP];
            dim_source(src, sizeof src, p, d, true);
            snprintf(path, sizeof path, "model.%s", mat_spec[k].key);
            const bool cols = dim_def[d].cols;
            const char *node_text = s->m[k].node ? NULL : "(omitted)";
            if (node_text)
                report_mark(x, s->map ? s->map->mark : p->m[k].node->mark, path, node_text,
                            "%s is omitted in the model but %s; the model's nu, ny and nz are "
                            "the plant's",
                            mat_spec[k].key, src);
            else
                report_flow(x, s->m[k].node, path,
                            "has %d %s; %s, so the model's %s must have %s = %d %s too (the "
                            "model's nu, ny and nz are the plant's; only nx and nw may differ)",
                            cols ? s->m[k].cols : s->m[k].rows,
                            cols ? cols_word(s->m[k].cols) : rows_word(s->m[k].rows), src,
                            mat_spec[k].key, dim_names[d], p->dim[d],
                            cols ? cols_word(p->dim[d]) : rows_word(p->dim[d]));
            s->dim[d] = -1;
            s->bad = true;
        }
    }
    /* every matrix against them (A's own size is the square check above) */
    for (int k = 0; k < NMATS; k++) {
        const cfg_mat *m = &s->m[k];
        if (!m->node || !m->ok || k == M_A)
            continue;
        const int rd = mat_spec[k].rdim, cd = mat_spec[k].cdim;
        const bool rows_define = dim_def[rd].mat == k && !dim_def[rd].cols;
        const bool cols_define = dim_def[cd].mat == k && dim_def[cd].cols;
        if (!rows_define && !check_dim(x, s, k, false, rd))
            continue;
        if (!cols_define)
            check_dim(x, s, k, true, cd);
    }
}

/* Move the system's matrices into out: omitted Br and D matrices zero, an omitted G the
 * identity. False if the system had a problem (out is left empty). */
static bool build_lti(cfg_ctx *x, lti_sys *s, eilc_lti_matrices *out)
{
    if (s->bad)
        return false;
    for (int d = 0; d < NDIMS; d++)
        if (s->dim[d] < 0)
            return false;
    out->nx = s->dim[D_NX];
    out->nu = s->dim[D_NU];
    out->ny = s->dim[D_NY];
    out->nz = s->dim[D_NZ];
    out->nw = s->dim[D_NW];
    for (int k = 0; k < NMATS; k++) {
        const int r = s->dim[mat_spec[k].rdim], cc = s->dim[mat_spec[k].cdim];
        double **slot = lti_slot(out, k);
        if (r == 0 || cc == 0) {
            *slot = NULL; /* ny = 0: no Cy, Dyu, Dyr */
        } else if (s->m[k].node) {
            *slot = s->m[k].v;
            s->m[k].v = NULL;
        } else {
            *slot = calloc((size_t)r * (size_t)cc, sizeof **slot);
            if (!*slot) {
                x->nomem = true;
                return false;
            }
            if (k == M_G)
                for (int i = 0; i < r; i++)
                    (*slot)[(size_t)i * (size_t)r + (size_t)i] = 1.0;
        }
    }
    return true;
}

static double *identity(cfg_ctx *x, int n)
{
    double *a = calloc((size_t)n * (size_t)n, sizeof *a);
    if (!a)
        x->nomem = true;
    for (int i = 0; a && i < n; i++)
        a[(size_t)i * (size_t)n + (size_t)i] = 1.0;
    return a;
}

static double *zeros(cfg_ctx *x, size_t n)
{
    double *a = calloc(n ? n : 1, sizeof *a);
    if (!a)
        x->nomem = true;
    return a;
}

/*
 * plant.type lti: the plant, the model and the estimator (their sizes follow the model).
 * Defaults: plant noise covariances and x0 zero; estimator Q = plant.process_noise_cov,
 * R = plant.measurement_noise_cov, P0 = I, x0 = 0.
 */
/* estimator.type stationary_kf: the filter DARE of the model must have a stabilising solution
 * (solved here once, as the run will; a failure is a property of the configuration). */
static void check_stationary_filter(cfg_ctx *x, const yt_node *etype, const eilc_config *c)
{
    const eilc_lti_matrices *m = &c->lti_model;
    if (!c->lti_Q || !c->lti_R || !m->A || !m->Cy || !m->G)
        return;
    size_t nx = (size_t)m->nx, ny = (size_t)m->ny;
    double *P = malloc(sizeof(double) * (2 * nx * nx + nx * ny));
    static _Thread_local eilc_error err;
    if (!P) {
        x->nomem = true;
        return;
    }
    eilc_error_clear(&err);
    eilc_dare_info info;
    eilc_status st = eilc_dare_kf(m->nx, m->ny, m->nw, m->A, m->Cy, m->G, c->lti_Q, c->lti_R, P,
                                  P + nx * nx + nx * ny, P + nx * nx, &info, &err);
    free(P);
    if (st == EILC_ERR_NOMEM)
        x->nomem = true;
    else if (st != EILC_OK)
        report_value(x, etype, "estimator.type",
                     "the model has no stationary Kalman filter (%s); use estimator.type kf",
                     strncmp(err.msg, "eilc_dare_kf: ", 14) == 0 ? err.msg + 14 : err.msg);
}

static void read_lti(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const yt_node *etype,
                     bool etype_ok)
{
    const bool none = c->estimator_type == EILC_ESTIMATOR_NONE;
    lti_sys P, M;
    memset(&P, 0, sizeof P);
    memset(&M, 0, sizeof M);
    P.sec = "plant";
    P.map = sec[S_PLANT]; /* a mapping: plant.type lti was found in it */
    M.sec = "model";

    const char *joint_keys[MAX_FIELDS];
    const size_t njoint = sizeof plant_fields / sizeof plant_fields[0];
    for (size_t i = 0; i < njoint; i++)
        joint_keys[i] = plant_fields[i].key;
    const cfg_keyhint plant_hint = {"plant.type lti", joint_keys, njoint,
                                    "is a key of plant.type flexible_joint"};
    const cfg_keyhint model_hint = {"plant.type lti", lti_plant_keys, NLP,
                                    "is a key of plant only (the model is the system the "
                                    "estimator and the ILC assume; their noise is estimator.Q "
                                    "and estimator.R)"};
    const cfg_keyhint est_hint = {"plant.type lti", NULL, 0, NULL};

    const yt_node *pv[NLP], *mv[NMATS] = {NULL}, *ev[NLE] = {NULL};
    check_keys_hint(x, P.map, "plant", "plant", lti_plant_keys, NLP, pv, &plant_hint);
    const yt_node *msec = sec[S_MODEL];
    if (msec && !yt_is_null(msec)) {
        if (msec->kind != YT_MAPPING) {
            char list[256];
            join_words(list, sizeof list, lti_model_keys, NMATS);
            report_value(x, msec, "model", "expected a mapping with keys %s, got %s", list,
                         kind_desc(msec));
            M.bad = true;
        } else {
            M.map = msec;
            check_keys_hint(x, msec, "model", "model", lti_model_keys, NMATS, mv, &model_hint);
        }
    }
    const yt_node *esec = sec[S_ESTIMATOR];
    if (esec && !yt_is_null(esec)) {
        if (esec->kind != YT_MAPPING)
            report_value(x, esec, "estimator",
                         "expected a mapping with keys type, Q, R, P0, x0, "
                         "got %s",
                         kind_desc(esec));
        else
            check_keys_hint(x, esec, "estimator", "estimator", lti_estimator_keys, NLE, ev,
                            &est_hint);
    }

    read_lti_system(x, &P, pv + LP_MAT0, NULL, !none);
    const bool model_given_bad = M.bad;
    read_lti_system(x, &M, mv, &P, !none);
    M.bad = M.bad || model_given_bad;

    x->nu = P.bad ? -1 : P.dim[D_NU];
    x->nz = P.bad ? -1 : P.dim[D_NZ];
    dim_source(x->nu_src, sizeof x->nu_src, &P, D_NU, true);
    dim_source(x->nz_src, sizeof x->nz_src, &P, D_NZ, true);

    /* the plant's noise and initial state */
    char src[160], why[400];
    int got;
    const int nx = P.bad ? -1 : P.dim[D_NX], nw = P.bad ? -1 : P.dim[D_NW];
    const int nv = P.bad ? -1 : none ? P.dim[D_NZ] : P.dim[D_NY];
    if (pv[LP_WCOV]) {
        dim_source(src, sizeof src, &P, D_NW, false);
        snprintf(why, sizeof why, "%s, so process_noise_cov must be nw x nw = %d x %d", src, nw,
                 nw);
        read_sym(x, pv[LP_WCOV], "plant.process_noise_cov", nw, why, SYM_PSD, &c->lti_process_cov,
                 &got);
    } else if (nw > 0) {
        c->lti_process_cov = zeros(x, (size_t)nw * (size_t)nw);
    }
    if (pv[LP_VCOV]) {
        if (none) {
            dim_source(src, sizeof src, &P, D_NZ, false);
            snprintf(why, sizeof why,
                     "with estimator.type none the noise v is added to z, and %s, so "
                     "measurement_noise_cov must be nz x nz = %d x %d",
                     src, nv, nv);
        } else {
            dim_source(src, sizeof src, &P, D_NY, false);
            snprintf(why, sizeof why, "%s, so measurement_noise_cov must be ny x ny = %d x %d", src,
                     nv, nv);
        }
        read_sym(x, pv[LP_VCOV], "plant.measurement_noise_cov", nv, why, SYM_PSD, &c->lti_meas_cov,
                 &got);
    } else if (nv > 0) {
        c->lti_meas_cov = zeros(x, (size_t)nv * (size_t)nv);
    }
    if (pv[LP_X0]) {
        dim_source(src, sizeof src, &P, D_NX, false);
        snprintf(why, sizeof why, "%s, so x0 must have nx = %d %s", src, nx, entries_word(nx));
        read_vector(x, pv[LP_X0], "plant.x0", nx, why, &c->lti_x0, &got);
    } else if (nx > 0) {
        c->lti_x0 = zeros(x, (size_t)nx);
    }

    /* the estimator, sized by the model */
    const int nxm = M.bad ? -1 : M.dim[D_NX], nwm = M.bad ? -1 : M.dim[D_NW];
    const int nym = M.bad ? -1 : M.dim[D_NY];
    const char *ename = estimator_types[c->estimator_type];
    if (none) {
        for (int i = LE_Q; i < NLE; i++)
            if (ev[i]) {
                char path[PATH_CAP];
                snprintf(path, sizeof path, "estimator.%s", lti_estimator_keys[i]);
                report_flow(x, ev[i], path,
                            "not used with estimator.type none (z is measured directly, with "
                            "the noise plant.measurement_noise_cov); leave it out");
            }
    } else {
        if (ev[LE_Q]) {
            dim_source(src, sizeof src, &M, D_NW, true);
            snprintf(why, sizeof why, "%s, so estimator.Q must be nw x nw = %d x %d", src, nwm,
                     nwm);
            read_sym(x, ev[LE_Q], "estimator.Q", nwm, why, SYM_PSD, &c->lti_Q, &got);
        } else if (nwm >= 0 && nw >= 0) {
            if (nwm != nw)
                report_mark(x, M.map ? M.map->mark : P.map->mark, "estimator.Q", NULL,
                            "required: the model's nw = %d differs from the plant's nw = %d, so "
                            "Q cannot default to plant.process_noise_cov",
                            nwm, nw);
            else if (c->lti_process_cov)
                c->lti_Q = copy_doubles(x, c->lti_process_cov, (size_t)nw * (size_t)nw);
        }
        if (ev[LE_R]) {
            dim_source(src, sizeof src, &M, D_NY, true);
            snprintf(why, sizeof why, "%s, so estimator.R must be ny x ny = %d x %d", src, nym,
                     nym);
            read_sym(x, ev[LE_R], "estimator.R", nym, why, SYM_PD, &c->lti_R, &got);
        } else if (nym > 0 && c->lti_meas_cov) {
            c->lti_R = copy_doubles(x, c->lti_meas_cov, (size_t)nym * (size_t)nym);
            if (c->lti_R && etype_ok && !is_positive_definite(x, nym, c->lti_R, NULL) &&
                !x->nomem) {
                char value[2 * VALUE_SHOWN + 16];
                show_matrix(value, sizeof value, c->lti_R, nym, nym);
                const yt_node *at = pv[LP_VCOV] ? pv[LP_VCOV] : etype ? etype : P.map;
                report_mark(x, at->mark, "estimator.R", value,
                            "not given, so R is plant.measurement_noise_cov, which is not "
                            "positive definite; estimator.type %s needs R positive definite: "
                            "estimator.R must be given when the plant's measurement noise is "
                            "zero (or singular)",
                            ename);
            }
        }
        if (ev[LE_P0]) {
            dim_source(src, sizeof src, &M, D_NX, true);
            snprintf(why, sizeof why, "%s, so estimator.P0 must be nx x nx = %d x %d", src, nxm,
                     nxm);
            read_sym(x, ev[LE_P0], "estimator.P0", nxm, why, SYM_PD, &c->lti_P0, &got);
        } else if (nxm > 0) {
            c->lti_P0 = identity(x, nxm);
        }
        if (ev[LE_X0]) {
            dim_source(src, sizeof src, &M, D_NX, true);
            snprintf(why, sizeof why, "%s, so estimator.x0 must have nx = %d %s", src, nxm,
                     entries_word(nxm));
            read_vector(x, ev[LE_X0], "estimator.x0", nxm, why, &c->lti_xhat0, &got);
        } else if (nxm > 0) {
            c->lti_xhat0 = zeros(x, (size_t)nxm);
        }
    }

    /* last: the model copied the plant's matrices before the plant's are moved */
    build_lti(x, &P, &c->lti);
    build_lti(x, &M, &c->lti_model);
    lti_sys_free(&P);
    lti_sys_free(&M);
}

/* estimator.type: one of this plant type's estimators. */
static bool read_estimator_type(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    const bool lti = c->plant_type == EILC_PLANT_LTI;
    const eilc_estimator_type *allowed = lti ? lti_estimators : joint_estimators;
    const char *names[3], *pt = plant_types[c->plant_type];
    for (int i = 0; i < 3; i++)
        names[i] = estimator_types[allowed[i]];
    char list[128];
    join_words(list, sizeof list, names, 3);
    if (n->kind != YT_SCALAR) {
        report_value(x, n, "estimator.type", "expected one of %s, got %s", list, kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        report_value(x, n, "estimator.type",
                     "a value is required; allowed values: %s (for "
                     "plant.type %s)",
                     list, pt);
        return false;
    }
    for (int i = 0; i < 3; i++)
        if (n->len == strlen(names[i]) && strcmp(n->text, names[i]) == 0) {
            c->estimator_type = allowed[i];
            return true;
        }
    for (size_t i = 0; i < sizeof estimator_types / sizeof estimator_types[0]; i++)
        if (n->len == strlen(estimator_types[i]) && strcmp(n->text, estimator_types[i]) == 0) {
            report_value(x, n, "estimator.type",
                         "an estimator of plant.type %s; allowed values for plant.type %s: %s",
                         lti ? "flexible_joint" : "lti", pt, list);
            return false;
        }
    char hint[128];
    did_you_mean(hint, sizeof hint, n->text, names, 3);
    report_value(x, n, "estimator.type", "unknown value%s; allowed values: %s (for plant.type %s)",
                 hint, list, pt);
    return false;
}

/* `weighting: covariance` with an estimator that has no covariance. value: the weighting's
 * node, or NULL when it is the default (then reported at `at`). */
static void report_no_covariance(cfg_ctx *x, const yt_node *value, yt_mark at, const char *path,
                                 eilc_estimator_type t)
{
    if (value)
        report_value(x, value, path,
                     "estimator.type %s gives no covariance to weight with; use weighting: "
                     "identity",
                     estimator_types[t]);
    else
        report_mark(x, at, path, "covariance",
                    "estimator.type %s gives no covariance to weight with; use weighting: "
                    "identity (covariance is the default weighting)",
                    estimator_types[t]);
}

/* ------------------------------------------------------------------------------------------ */
/* The reference                                                                               */

/* reference.amplitude: a number, or a list of nz numbers (one per component of z). */
static void read_amplitude(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    if (n->kind != YT_SEQUENCE) {
        read_double(x, n, "reference.amplitude", R_ANY, &c->amplitude);
        return;
    }
    char why[256];
    snprintf(why, sizeof why, "%s, so amplitude must be a number or a list of nz = %d numbers",
             x->nz_src, x->nz);
    double *v;
    int got;
    if (!read_vector(x, n, "reference.amplitude", x->nz, why, &v, &got))
        return;
    c->amplitudes = v;
    c->namplitudes = got;
    c->amplitude = v[0];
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
static char *resolve_input(cfg_ctx *x, const char *config, const char *p)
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

/*
 * reference.file: r(t) for t = 0..N-1 from a CSV file, one row per sample, nz comma-separated
 * numbers a row, an optional first line of column names (a first line whose fields are not all
 * numbers). Problems are reported at the `file` key (at), naming the CSV's line and column.
 */
static void read_reference_csv(cfg_ctx *x, const yt_node *at, const char *path, long N, int nz,
                               double **out)
{
    const char *key = "reference.file";
    FILE *f = fopen(path, "rb");
    if (!f) {
        report_value(x, at, key, "cannot open %s: %s", path, strerror(errno));
        return;
    }
    double *v = NULL;
    size_t cap = 0;
    char *line = NULL;
    size_t lcap = 0;
    long lineno = 0, rows = 0, blank = 0;
    bool header = false, failed = false;
    ssize_t len;
    errno = 0;
    while (!failed && (len = getline(&line, &lcap, f)) >= 0) {
        lineno++;
        size_t n = (size_t)len;
        if (n > 0 && line[n - 1] == '\n')
            n--;
        if (n > 0 && line[n - 1] == '\r')
            n--;
        if (memchr(line, '\0', n)) {
            report_value(x, at, key, "%s:%ld: contains a NUL byte; not a CSV file of numbers", path,
                         lineno);
            failed = true;
            break;
        }
        line[n] = '\0';
        if (is_blank(line)) {
            if (!blank)
                blank = lineno;
            continue;
        }
        if (blank) {
            report_value(x, at, key,
                         "%s:%ld: empty line; every row holds nz = %d %s (only the end of the "
                         "file may have empty lines)",
                         path, blank, nz, nz == 1 ? "number" : "numbers");
            failed = true;
            break;
        }
        /* split at commas */
        char *fields[DIM_MAX + 1];
        int nf = 0;
        bool numeric = true;
        for (char *p = line;;) {
            char *comma = strchr(p, ',');
            if (comma)
                *comma = '\0';
            char *t = trim(p);
            if (nf <= DIM_MAX)
                fields[nf] = t;
            nf++;
            numeric = numeric && (is_decimal_number(t) || is_nonfinite_word(t));
            if (!comma)
                break;
            p = comma + 1;
        }
        if (lineno == 1 && !numeric) {
            header = true;
            if (nf != nz) {
                report_value(x, at, key,
                             "%s:1: the header line names %d %s; expected nz = %d (one column "
                             "per component of z)",
                             path, nf, nf == 1 ? "column" : "columns", nz);
                failed = true;
            }
            continue;
        }
        if (nf != nz) {
            report_value(x, at, key,
                         "%s:%ld: has %d %s; expected nz = %d (one number per component of z)",
                         path, lineno, nf, nf == 1 ? "column" : "columns", nz);
            failed = true;
            break;
        }
        if (rows == N) {
            report_value(x, at, key,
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
            const char *t = fields[i];
            char shown[64];
            show_field(shown, sizeof shown, t);
            if (is_nonfinite_word(t)) {
                report_value(x, at, key,
                             "%s:%ld: column %d: \"%s\": not a finite number; NaN and infinity "
                             "are not allowed",
                             path, lineno, i + 1, shown);
                failed = true;
            } else if (!is_decimal_number(t)) {
                report_value(x, at, key, "%s:%ld: column %d: \"%s\": not a number", path, lineno,
                             i + 1, shown);
                failed = true;
            } else {
                errno = 0;
                double d = strtod(t, NULL);
                if (errno == ERANGE) {
                    report_value(x, at, key, "%s:%ld: column %d: \"%s\": does not fit in a double",
                                 path, lineno, i + 1, shown);
                    failed = true;
                }
                v[(size_t)rows * (size_t)nz + (size_t)i] = d;
            }
        }
        rows++;
        errno = 0;
    }
    if (!failed && ferror(f)) {
        report_value(x, at, key, "cannot read %s: %s", path, strerror(errno ? errno : EIO));
        failed = true;
    } else if (!failed && rows < N) {
        report_value(x, at, key,
                     "%s: has %ld %s of samples%s; sampling.N = %ld, so the file must have "
                     "exactly %ld rows (one per sample)",
                     path, rows, rows == 1 ? "row" : "rows",
                     header ? " (after a first line of column names)" : "", N, N);
        failed = true;
    }
    free(line);
    fclose(f);
    if (failed)
        free(v);
    else
        *out = v;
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
    const size_t i_weighting = field_index(case_fields, nf, "weighting");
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
        type_ok = read_enum(x, ptype, "plant.type", NAMES(plant_types), &v);
        if (type_ok)
            c->plant_type = (eilc_plant_type)v;
    }
    const bool lti = c->plant_type == EILC_PLANT_LTI;
    c->estimator_type = lti ? EILC_ESTIMATOR_KF : EILC_ESTIMATOR_EKF;
    const yt_node *etype = find_key(sec[S_ESTIMATOR], "type");
    if (!type_ok)
        etype_ok = false; /* the plant's keys are unknown: plant, model, estimator not read */
    else if (etype)
        etype_ok = read_estimator_type(x, etype, c);

    x->nu = x->nz = -1;
    snprintf(x->nu_src, sizeof x->nu_src, "plant.type is invalid");
    snprintf(x->nz_src, sizeof x->nz_src, "plant.type is invalid");
    if (type_ok && !lti) {
        const char *lti_keys[NLP];
        for (int i = 0; i < NLP; i++)
            lti_keys[i] = lti_plant_keys[i];
        const char *plant_keys[MAX_FIELDS];
        for (size_t i = 0; i < NFIELDS(plant_fields); i++)
            plant_keys[i] = plant_fields[i].key;
        const cfg_keyhint plant_hint = {NULL, lti_keys, NLP, "is a key of plant.type lti"};
        const cfg_keyhint model_hint = {"plant.type flexible_joint", plant_keys,
                                        NFIELDS(plant_fields),
                                        "is a key of plant only (the model is the system the "
                                        "estimator and the ILC assume; their noise is "
                                        "estimator.Q and estimator.R)"};
        READ_HINT(S_PLANT, plant_fields, NULL, &plant_hint);
        /* model: what it leaves out is the plant's */
        c->model_joint = c->joint;
        READ_HINT(S_MODEL, joint_model_fields, NULL, &model_hint);
        x->nu = x->nz = 1;
        snprintf(x->nu_src, sizeof x->nu_src, "the flexible joint has one input (nu = 1)");
        snprintf(x->nz_src, sizeof x->nz_src, "the flexible joint has one output z (nz = 1)");
        READ(S_ESTIMATOR, estimator_fields, NULL);
        READ(S_CONTROLLER, controller_fields, NULL);
    } else if (type_ok) {
        read_lti(x, sec, c, etype, etype_ok);
        if (x->n == 0 && !x->nomem && etype && c->estimator_type == EILC_ESTIMATOR_STATIONARY_KF)
            check_stationary_filter(x, etype, c);
        const yt_node *ctl = sec[S_CONTROLLER];
        if (ctl && !yt_is_null(ctl) && !(ctl->kind == YT_MAPPING && ctl->n == 0))
            report_value(x, ctl, "controller",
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
        read_amplitude(x, amp, c);
    if (rfile) {
        /* r from a file: the built-in step's keys do not apply */
        const yt_node *other[] = {amp, fir_found.node, passes_found.node};
        const char *names[] = {"reference.amplitude", "reference.fir_length",
                               "reference.fir_passes"};
        for (int i = 0; i < 3; i++)
            if (other[i])
                report_value(x, other[i], names[i],
                             "not allowed together with reference.file (the file gives r "
                             "itself; amplitude, fir_length and fir_passes describe the built-in "
                             "filtered step)");
        char *written = NULL;
        if (read_string(x, rfile, "reference.file", F_PATH, &written)) {
            c->reference_file = resolve_input(x, file, written);
            free(written);
            if (c->reference_file && n_found.ok && x->nz > 0)
                read_reference_csv(x, rfile, c->reference_file, c->N, x->nz, &c->reference_data);
        }
    } else if (n_found.ok && fir_found.ok && c->fir_length > c->N) {
        /* SPEC.md §1: the moving average fits in one trial. */
        if (fir_found.node)
            report_value(x, fir_found.node, "reference.fir_length", "must be <= sampling.N (%ld)",
                         c->N);
        else
            report_value(x, n_found.node, "sampling.N",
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
            report_value(x, v, "model.type",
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

static void put_list(cfg_writer *w, const char *key, const double *v, int n)
{
    put(w, "  %s: [", key);
    for (int i = 0; i < n; i++)
        put(w, "%s%s", i ? ", " : "", num(v[i]));
    put(w, "]\n");
}

/* A rows x cols matrix (column-major) as a block list of flow rows under `key`. */
static void put_matrix(cfg_writer *w, const char *indent, const char *key, const double *v,
                       int rows, int cols)
{
    put(w, "%s%s:\n", indent, key);
    for (int i = 0; i < rows; i++) {
        put(w, "%s  - [", indent);
        for (int j = 0; j < cols; j++)
            put(w, "%s%s", j ? ", " : "", num(v[(size_t)j * (size_t)rows + (size_t)i]));
        put(w, "]\n");
    }
}

/* A weight: the number, or (dim > 0) the dim x dim matrix. */
static void put_weight(cfg_writer *w, const char *indent, const char *key, double v, int dim,
                       const double *mat)
{
    if (dim > 0)
        put_matrix(w, indent, key, mat, dim, dim);
    else
        put(w, "%s%s: %s\n", indent, key, num(v));
}

static void put_case_body(cfg_writer *w, const eilc_case *k, const char *indent)
{
    put_weight(w, indent, "Wu", k->Wu, k->Wu_dim, k->Wu_mat);
    put(w, "%slambda: %s\n", indent, num(k->lambda));
    put_weight(w, indent, "We", k->We, k->We_dim, k->We_mat);
    put(w, "%sweighting: %s\n", indent, eilc_weighting_name(k->weighting));
    put(w, "%sscale_weights: %s\n", indent, k->scale_weights ? "true" : "false");
    put(w, "%ssolver: %s\n", indent, eilc_solver_name(k->solver));
}

static void put_joint(cfg_writer *w, const eilc_joint_params *j)
{
    put(w, "  Jm: %s\n  Ja: %s\n  k1: %s\n  k3: %s\n", num(j->Jm), num(j->Ja), num(j->k1),
        num(j->k3));
    put(w, "  d: %s\n  fv: %s\n  fc: %s\n  mu_k: %s\n", num(j->d), num(j->fv), num(j->fc),
        num(j->mu_k));
    put(w, "  alpha: %s\n  beta: %s\n", num(j->alpha), num(j->beta));
    put(w, "  arm_length: %s\n  gear_ratio: %s\n", num(j->arm_length), num(j->gear_ratio));
}

/* The ten matrices of an LTI system (Cy, Dyu, Dyr only when there is a y). */
static void put_lti(cfg_writer *w, const eilc_lti_matrices *m)
{
    eilc_lti_matrices t = *m;
    const int dims[NDIMS] = {m->nx, m->nu, m->ny, m->nz, m->nw};
    for (int k = 0; k < NMATS; k++) {
        const double *v = *lti_slot(&t, k);
        if (v)
            put_matrix(w, "  ", mat_spec[k].key, v, dims[mat_spec[k].rdim], dims[mat_spec[k].cdim]);
    }
}

/* FNV-1a 64 of text, continuing from h. */
static uint64_t fnv1a(uint64_t h, const char *text, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        h ^= (unsigned char)text[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

/* The configuration as YAML. canonical: only what determines the results of a run (no comment
 * lines, no montecarlo.runs, no output section, the reference file's numbers instead of its
 * path), the text eilc_config_hash() hashes. */
static void write_yaml(cfg_writer *wp, const eilc_config *c, bool canonical)
{
    cfg_writer w = *wp;
    const bool lti = c->plant_type == EILC_PLANT_LTI;
    const bool none = c->estimator_type == EILC_ESTIMATOR_NONE;

    put(&w, "plant:\n  type: %s\n", eilc_plant_type_name(c->plant_type));
    if (!lti) {
        put_joint(&w, &c->joint);
        put(&w, "  process_noise_var: %s\n", num(c->process_noise_var));
        put_list(&w, "measurement_noise_var", c->measurement_noise_var, 2);
        put_list(&w, "x0", c->plant_x0, 4);
        put(&w, "model:\n");
        put_joint(&w, &c->model_joint);
        put(&w, "controller:\n  kp: %s\n", num(c->kp));
    } else {
        const eilc_lti_matrices *p = &c->lti;
        const int nv = none ? p->nz : p->ny;
        put_lti(&w, p);
        if (c->lti_process_cov)
            put_matrix(&w, "  ", "process_noise_cov", c->lti_process_cov, p->nw, p->nw);
        if (c->lti_meas_cov && nv > 0)
            put_matrix(&w, "  ", "measurement_noise_cov", c->lti_meas_cov, nv, nv);
        if (c->lti_x0)
            put_list(&w, "x0", c->lti_x0, p->nx);
        put(&w, "model:\n");
        put_lti(&w, &c->lti_model);
    }

    put(&w, "sampling:\n  Ts: %s\n  N: %ld\n", num(c->Ts), c->N);
    put(&w, "reference:\n");
    if (c->reference_file && canonical) {
        /* the numbers, not where they were read from */
        const int nz = lti ? c->lti.nz : 1;
        const size_t n = c->reference_data ? (size_t)c->N * (size_t)nz : 0;
        uint64_t h = 0xcbf29ce484222325ULL;
        for (size_t i = 0; i < n; i++) {
            char buf[40];
            int len = snprintf(buf, sizeof buf, "%.17g\n", c->reference_data[i]);
            h = fnv1a(h, buf, (size_t)len);
        }
        put(&w, "  file-data: %zu numbers, fnv1a %016" PRIx64 "\n", n, h);
    } else if (c->reference_file) {
        put(&w, "  file: ");
        put_string(&w, c->reference_file);
        put(&w, "\n");
    } else {
        if (c->namplitudes > 0)
            put_list(&w, "amplitude", c->amplitudes, c->namplitudes);
        else
            put(&w, "  amplitude: %s\n", num(c->amplitude));
        put(&w, "  fir_length: %ld\n  fir_passes: %ld\n", c->fir_length, c->fir_passes);
    }

    put(&w, "estimator:\n  type: %s\n", eilc_estimator_name(c->estimator_type));
    if (!lti) {
        put(&w, "  Q: %s\n", num(c->est_Q));
        put_list(&w, "R", c->est_R, 2);
        put_list(&w, "P0", c->est_P0, 4);
        put_list(&w, "x0", c->est_x0, 4);
    } else if (!none) {
        const eilc_lti_matrices *m = &c->lti_model;
        if (c->lti_Q)
            put_matrix(&w, "  ", "Q", c->lti_Q, m->nw, m->nw);
        if (c->lti_R)
            put_matrix(&w, "  ", "R", c->lti_R, m->ny, m->ny);
        if (c->lti_P0)
            put_matrix(&w, "  ", "P0", c->lti_P0, m->nx, m->nx);
        if (c->lti_xhat0)
            put_list(&w, "x0", c->lti_xhat0, m->nx);
    }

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
    uint64_t h = text ? fnv1a(0xcbf29ce484222325ULL, text, len) : 0xcbf29ce484222325ULL;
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
