/*
 * What the rows of the schema drive (cfg_rows.h): reading a section's keys into the structs a
 * view points to, the defaults (each written once, as text, in its row, and read as its type,
 * so that the keys table shows exactly the value a run uses), freeing what a key owns, writing
 * a key's value, and the cells of the keys table.
 */
#include "schema/cfg_rows.h"

#include "base/utf8.h"
#include "schema/cfg_matrix.h"

#include <errno.h>
#include <math.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* An enumeration is stored as its index in an enum-typed field: both are int-sized. */
_Static_assert(sizeof(cfg_section) == sizeof(int), "enumerations are stored as int");

/* ------------------------------------------------------------------------------------------ */
/* Sections, paths and views                                                                   */

const cfg_section_info cfg_sections[CFG_NALLSECTIONS] = {
    [CFG_S_PLANT] = {"plant", "plant", 0},
    [CFG_S_CONTROLLER] = {"controller", "controller", 2},
    [CFG_S_SAMPLING] = {"sampling", "sampling", 3},
    [CFG_S_REFERENCE] = {"reference", "reference", 4},
    [CFG_S_ESTIMATOR] = {"estimator", "estimator", 5},
    [CFG_S_MODEL] = {"model", "model", 1},
    [CFG_S_ILC] = {"ilc", "ilc", 6},
    [CFG_S_MONTECARLO] = {"montecarlo", "montecarlo", 7},
    [CFG_S_CASES] = {"cases", "cases", 8},
    [CFG_S_OUTPUT] = {"output", "output", 9},
    [CFG_S_LOG] = {"log", "log", 10},
    [CFG_S_CASE] = {"cases[]", "a case", 8},
    [CFG_S_CONSTRAINTS] = {"ilc.constraints", "constraints", 6},
    [CFG_S_QFILTER] = {"ilc.q_filter", "q_filter", 6},
};

const char *const cfg_dim_names[CFG_NDIMS] = {"nx", "nu", "ny", "nz", "nw"};

void *cfg_key_ptr(const cfg_key *k, const cfg_view *v)
{
    char *base = (unsigned)k->base < CFG_NBASES ? v->base[k->base] : NULL;
    return base ? base + k->offset : NULL;
}

void cfg_key_path(char *out, size_t cap, const cfg_key *k)
{
    const char *sec = cfg_sections[k->section].name;
    if (k->type == CFG_NOTE)
        snprintf(out, cap, "%s", k->key);
    else if (!k->key)
        snprintf(out, cap, "%s", sec);
    else
        snprintf(out, cap, "%s.%s", sec, k->key);
}

void cfg_key_size(const cfg_key *k, const cfg_view *v, int *rows, int *cols)
{
    *rows = v->dim ? v->dim(v->ctx, k, k->rdim) : 0;
    *cols = k->type == CFG_MATRIX      ? (v->dim ? v->dim(v->ctx, k, k->cdim) : 0)
            : k->type == CFG_SYMMETRIC ? *rows
                                       : 1;
}

/* ------------------------------------------------------------------------------------------ */
/* Reading a section                                                                           */

/* Where a number (or list) of row k is: the value at p, or for CFG_INDIRECT the storage p
 * points to (NULL when it was not made). */
static double *number_at(const cfg_key *k, void *p)
{
    return (k->flags & CFG_INDIRECT) ? *(double **)p : (double *)p;
}

/*
 * Wu or We of a case (k->rdim CFG_D_NU: Wu): a number (Wu >= 0, We > 0: k->range) or a
 * symmetric matrix, nu x nu PSD (Wu) or nz x nz PD (We), at most EILC_WEIGHT_DIM_MAX. A 1 x 1
 * matrix is stored as the number.
 */
static bool read_weight(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                        eilc_weight *wt)
{
    const bool u = k->rdim == CFG_D_NU;
    if (n->kind != YT_SEQUENCE) {
        double v;
        if (!cfg_read_double(x, n, path, k->range, &v))
            return false;
        wt->value = v;
        wt->dim = 0;
        memset(wt->mat, 0, sizeof wt->mat);
        return true;
    }
    const int need = u ? x->nu : x->nz;
    const char *name = k->key, *dname = cfg_dim_names[k->rdim];
    if (need > EILC_WEIGHT_DIM_MAX) {
        cfg_report_flow(x, n, path,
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
    if (!cfg_read_sym(x, n, path, need, why, k->range == R_POSITIVE ? CFG_PD : CFG_PSD, &a, &got))
        return false;
    if (got > EILC_WEIGHT_DIM_MAX) {
        cfg_report_flow(x, n, path, "is %d x %d; a matrix %s is at most %d x %d", got, got, name,
                        EILC_WEIGHT_DIM_MAX, EILC_WEIGHT_DIM_MAX);
        free(a);
        return false;
    }
    memset(wt->mat, 0, sizeof wt->mat);
    if (got == 1) {
        wt->value = a[0];
        wt->dim = 0;
    } else {
        memcpy(wt->mat, a, (size_t)got * (size_t)got * sizeof *a);
        wt->value = 0.0;
        wt->dim = got;
    }
    free(a);
    return true;
}

/* The size of dimension d (CFG_D_NU or CFG_D_NZ) as the plant's reader found it (-1: not
 * known) and where it comes from. */
static int dim_size(const cfg_ctx *x, int d, const char **src)
{
    *src = d == CFG_D_NU ? x->nu_src : x->nz_src;
    return d == CFG_D_NU ? x->nu : x->nz;
}

/*
 * A gain of a learning law (CFG_GAIN): a number (that multiple of the identity) or an
 * rdim x cdim matrix (kp, kd: nu x nz; beta: nu x nu), at most EILC_LAW_DIM_MAX on a side; every
 * entry finite. A 1 x 1 matrix is stored as the number.
 */
static bool read_gain(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                      eilc_law_gain *g)
{
    if (n->kind != YT_SEQUENCE) {
        double v;
        if (!cfg_read_double(x, n, path, k->range, &v))
            return false;
        *g = eilc_law_gain_scalar(v);
        return true;
    }
    const char *rsrc, *csrc;
    const int rows = dim_size(x, k->rdim, &rsrc), cols = dim_size(x, k->cdim, &csrc);
    const char *rn = cfg_dim_names[k->rdim], *cn = cfg_dim_names[k->cdim];
    if (rows > EILC_LAW_DIM_MAX || cols > EILC_LAW_DIM_MAX) {
        cfg_report_flow(x, n, path,
                        "a matrix %s is at most %d x %d, but it would be %s x %s = %d x %d (%s); "
                        "give a number (a multiple of the identity)",
                        k->key, EILC_LAW_DIM_MAX, EILC_LAW_DIM_MAX, rn, cn, rows, cols,
                        rows > EILC_LAW_DIM_MAX ? rsrc : csrc);
        return false;
    }
    cfg_mat m = {.node = n};
    if (!cfg_read_matrix(x, n, path, &m))
        return false;
    bool ok = true;
    if ((rows >= 0 && m.rows != rows) || (cols >= 0 && m.cols != cols)) {
        cfg_report_flow(x, n, path, "is %d x %d, but %s must be a number or %s x %s = %d x %d (%s%s%s)",
                        m.rows, m.cols, k->key, rn, cn, rows, cols, rsrc,
                        k->rdim != k->cdim ? "; " : "", k->rdim != k->cdim ? csrc : "");
        ok = false;
    } else if (m.rows > EILC_LAW_DIM_MAX || m.cols > EILC_LAW_DIM_MAX) {
        cfg_report_flow(x, n, path, "is %d x %d; a matrix %s is at most %d x %d", m.rows, m.cols,
                        k->key, EILC_LAW_DIM_MAX, EILC_LAW_DIM_MAX);
        ok = false;
    }
    if (ok && m.rows * m.cols == 1) {
        *g = eilc_law_gain_scalar(m.v[0]);
    } else if (ok) {
        memset(g, 0, sizeof *g);
        g->rows = m.rows;
        g->cols = m.cols;
        memcpy(g->M, m.v, sizeof(double) * (size_t)m.rows * (size_t)m.cols);
    }
    free(m.v);
    return ok;
}

/*
 * A bound of the update (CFG_BOUND): a number for every component, or a list of rdim numbers
 * (nu for the input and its rate, nz for the output); each finite and in the row's range.
 */
static bool read_bound(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                       eilc_bound *b)
{
    if (n->kind != YT_SEQUENCE) {
        double v;
        if (!cfg_read_double(x, n, path, k->range, &v))
            return false;
        *b = (eilc_bound){.given = true, .n = 0, .v = {v}};
        return true;
    }
    const char *src;
    const int need = dim_size(x, k->rdim, &src);
    const char *dn = cfg_dim_names[k->rdim];
    if (n->n == 0 || n->n > EILC_BOUND_DIM_MAX || (need >= 0 && n->n != (size_t)need)) {
        if (need >= 0)
            cfg_report_flow(x, n, path, "has %zu %s, but %s must be a number or a list of %s = %d "
                            "(%s)", n->n, cfg_entries_word((int)n->n), k->key, dn, need, src);
        else
            cfg_report_flow(x, n, path, "has %zu %s; expected a number or a list of %s numbers",
                            n->n, cfg_entries_word((int)n->n), dn);
        return false;
    }
    eilc_bound r = {.given = true, .n = (int)n->n};
    bool ok = true;
    for (size_t i = 0; i < n->n; i++) {
        char ipath[PATH_CAP];
        cfg_item_path(ipath, path, i);
        ok = cfg_read_double(x, n->items[i], ipath, k->range, &r.v[i]) && ok;
    }
    if (ok)
        *b = r;
    return ok;
}

/* One key of a type up to CFG_WEIGHT, read and stored at p. */
static bool read_key(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path, void *p)
{
    switch (k->type) {
    case CFG_DOUBLE: {
        double *d = number_at(k, p);
        return d && cfg_read_double(x, n, path, k->range, d);
    }
    case CFG_INTEGER: {
        long long v;
        if (!cfg_read_integer(x, n, path, k->lo, k->hi, &v))
            return false;
        *(long *)p = (long)v;
        return true;
    }
    case CFG_SEED: {
        long long v;
        if (!cfg_read_integer(x, n, path, k->lo, k->hi, &v))
            return false;
        *(uint64_t *)p = (uint64_t)v;
        return true;
    }
    case CFG_LIST: {
        if (n->kind != YT_SEQUENCE) {
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %s", k->len,
                             cfg_kind_desc(n));
            return false;
        }
        if (n->n != (size_t)k->len) {
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %zu", k->len, n->n);
            return false;
        }
        double v[8];
        bool ok = k->len <= 8;
        for (size_t i = 0; ok && i < n->n; i++) {
            char ipath[PATH_CAP];
            cfg_item_path(ipath, path, i);
            ok = cfg_read_double(x, n->items[i], ipath, k->range, &v[i]) && ok;
        }
        double *d = number_at(k, p);
        if (!ok || !d)
            return false;
        for (int i = 0; i < k->len; i++)
            d[(k->flags & CFG_DIAGONAL) ? (size_t)i * (size_t)k->len + (size_t)i : (size_t)i] =
                v[i];
        return true;
    }
    case CFG_BOOL:
        return cfg_read_bool(x, n, path, (bool *)p);
    case CFG_ENUM:
        return cfg_read_enum(x, n, path, k->names, k->nnames, (int *)p);
    case CFG_NAME:
    case CFG_PATH:
    case CFG_OPT_PATH: {
        char *s;
        cfg_string_kind kind = k->type == CFG_NAME   ? CFG_STR_NAME
                               : k->type == CFG_PATH ? CFG_STR_PATH
                                                     : CFG_STR_OPT_PATH;
        if (!cfg_read_string(x, n, path, kind, &s))
            return false;
        free(*(char **)p);
        *(char **)p = s;
        return true;
    }
    case CFG_GAIN:
        return read_gain(x, k, n, path, (eilc_law_gain *)p);
    case CFG_BOUND:
        return read_bound(x, k, n, path, (eilc_bound *)p);
    case CFG_WEIGHT:
        return read_weight(x, k, n, path, (eilc_weight *)p);
    default: /* read by the section's own reader */
        return true;
    }
}

/* A key of another learning law than `law`, the one of its section or case. */
static void report_other_law(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                             int law)
{
    const char *names[EILC_LAW_COUNT];
    size_t nn = 0;
    for (int l = 0; l < EILC_LAW_COUNT; l++)
        if (k->laws & (1u << l))
            names[nn++] = eilc_law_name((eilc_law_type)l);
    char list[128];
    cfg_join_words(list, sizeof list, names, nn);
    cfg_report_flow(x, n, path,
                    "a key of law %s, not used with law %s; leave it out or set law: %s", list,
                    eilc_law_name((eilc_law_type)law), names[0]);
}

void cfg_read_section(cfg_ctx *x, const yt_node *map, cfg_section s, const cfg_key *const *keys,
                      size_t n, const char *path, const cfg_view *v, const cfg_keyhint *h,
                      cfg_other_estimator_fn other, cfg_values *out)
{
    const char *names[CFG_SECTION_MAX];
    if (n > CFG_SECTION_MAX)
        n = CFG_SECTION_MAX;
    out->n = n;
    for (size_t i = 0; i < n; i++) {
        out->v[i] = (cfg_value){keys[i], NULL, true};
        names[i] = keys[i]->key;
    }
    if (!map || yt_is_null(map))
        return;
    if (map->kind != YT_MAPPING) {
        char list[512];
        cfg_join_words(list, sizeof list, names, n);
        cfg_report_value(x, map, path, "expected a mapping with keys %s, got %s", list,
                         cfg_kind_desc(map));
        return;
    }
    const yt_node *values[CFG_SECTION_MAX];
    cfg_check_keys(x, map, path, cfg_sections[s].where, names, n, values, h);
    for (size_t i = 0; i < n; i++) {
        if (!values[i])
            continue;
        const cfg_key *k = keys[i];
        char kpath[PATH_CAP];
        cfg_child_path(kpath, path, k->key);
        out->v[i].node = values[i];
        /* the types were read (and recorded) before the sections */
        if (k->type != CFG_PLANT_TYPE && k->type != CFG_ESTIMATOR_TYPE)
            cfg_record_origin(x, kpath, values[i]);
        if (k->laws && v->law >= 0 && !(k->laws & (1u << v->law))) {
            report_other_law(x, k, values[i], kpath, v->law);
            out->v[i].ok = false;
            continue;
        }
        if (k->type > CFG_WEIGHT)
            continue; /* its section's reader reads it */
        const bool own = !k->estimators || (k->estimators & (1u << v->estimator));
        /* a key of another estimator type is still checked as its type, into scratch (its
         * type's settings are not in the view) */
        union {
            max_align_t align;
            unsigned char bytes[256];
        } scratch;
        memset(&scratch, 0, sizeof scratch);
        void *p = own ? cfg_key_ptr(k, v)
                      : k->offset < sizeof scratch.bytes - sizeof(double) * 8
                            ? scratch.bytes + k->offset
                            : NULL;
        if (p)
            out->v[i].ok = read_key(x, k, values[i], kpath, p);
        if (!own && other)
            other(x, k, values[i], kpath, v->estimator);
    }
}

const cfg_value *cfg_value_of(const cfg_values *v, const char *key)
{
    for (size_t i = 0; i < v->n; i++)
        if (v->v[i].key->key && strcmp(v->v[i].key->key, key) == 0)
            return &v->v[i];
    return NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Defaults and what a key owns                                                                */

/* A default as written in the table: the whole text is one number. */
static bool parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && errno == 0;
}

/* "[a, b, ...]" with n numbers, stored at stride `stride` (the diagonal: n + 1). */
static bool parse_list(const char *s, double *v, int n, size_t stride)
{
    if (*s++ != '[')
        return false;
    for (int i = 0; i < n; i++) {
        char *end;
        v[(size_t)i * stride] = strtod(s, &end);
        if (end == s || *end != (i + 1 < n ? ',' : ']'))
            return false;
        s = end + 1;
    }
    return *s == '\0';
}

/* The index of name in k's names, or -1. */
static int name_index(const cfg_key *k, const char *name)
{
    for (size_t i = 0; name && i < k->nnames; i++)
        if (strcmp(name, k->names[i]) == 0)
            return (int)i;
    return -1;
}

bool cfg_store_default(const cfg_key *k, void *p)
{
    if (k->flags & CFG_INHERITS) /* filled once the keys it inherits are */
        return true;
    switch (k->type) {
    case CFG_DOUBLE: {
        double *d = number_at(k, p);
        if (d && (k->flags & CFG_REQUIRED)) { /* NaN until given */
            *d = NAN;
            return true;
        }
        return d && parse_double(k->def, d);
    }
    case CFG_AMPLITUDE: /* the number (every component) */
        return parse_double(k->def, &((eilc_amplitude *)p)->value);
    case CFG_WEIGHT: /* a number: the multiple of the identity */
        return parse_double(k->def, &((eilc_weight *)p)->value);
    case CFG_GAIN: { /* a number: the multiple of the identity; NaN until a required one is given */
        eilc_law_gain *g = p;
        double v = NAN;
        if (!(k->flags & CFG_REQUIRED) && !parse_double(k->def, &v))
            return false;
        *g = eilc_law_gain_scalar(v);
        return true;
    }
    case CFG_BOUND: /* absent */
        memset(p, 0, sizeof(eilc_bound));
        return true;
    case CFG_INTEGER:
    case CFG_SEED: {
        char *end;
        errno = 0;
        long long v = strtoll(k->def, &end, 10);
        if (end == k->def || *end != '\0' || errno != 0 || v < k->lo || v > k->hi)
            return false;
        if (k->type == CFG_SEED)
            *(uint64_t *)p = (uint64_t)v;
        else
            *(long *)p = (long)v;
        return true;
    }
    case CFG_LIST: {
        double *d = number_at(k, p);
        return d && parse_list(k->def, d, k->len,
                               (k->flags & CFG_DIAGONAL) ? (size_t)k->len + 1 : 1);
    }
    case CFG_BOOL:
        *(bool *)p = strcmp(k->def, "true") == 0;
        return *(bool *)p || strcmp(k->def, "false") == 0;
    case CFG_ENUM:
    case CFG_PLANT_TYPE:
    case CFG_ESTIMATOR_TYPE: {
        int i = name_index(k, k->def);
        if (i < 0)
            return false;
        *(int *)p = i;
        return true;
    }
    default: /* matrices: their readers fill them; a file, cases, names and paths: their owners */
        return true;
    }
}

void cfg_inherit(const cfg_key *k, void *base)
{
    if (k->flags & CFG_INHERITS)
        *(double *)((char *)base + k->offset) = *(const double *)((const char *)base + k->from);
}

void cfg_free_value(const cfg_key *k, void *p)
{
    if (!p)
        return;
    switch (k->type) {
    case CFG_DOUBLE:
    case CFG_LIST:
        if (k->flags & CFG_INDIRECT) {
            free(*(double **)p);
            *(double **)p = NULL;
        }
        break;
    case CFG_NAME:
    case CFG_PATH:
    case CFG_OPT_PATH:
        free(*(char **)p);
        *(char **)p = NULL;
        break;
    case CFG_MATRIX:
    case CFG_SYMMETRIC:
    case CFG_VECTOR:
        free(*(double **)p);
        *(double **)p = NULL;
        break;
    case CFG_AMPLITUDE: {
        eilc_amplitude *a = p;
        free(a->list);
        a->list = NULL;
        a->n = 0;
        break;
    }
    case CFG_FILE: {
        eilc_data_file *f = p;
        free(f->path);
        free(f->data);
        memset(f, 0, sizeof *f);
        break;
    }
    default:
        break;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Writing                                                                                     */

uint64_t cfg_fnv1a(uint64_t h, const char *text, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        h ^= (unsigned char)text[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

void cfg_put(cfg_writer *w, const char *fmt, ...)
{
    if (w->failed)
        return;
    va_list ap;
    va_start(ap, fmt);
    if (w->hash) {
        /* every piece is short: a key, its indentation, a number, a character of a string */
        char piece[4096];
        int n = vsnprintf(piece, sizeof piece, fmt, ap);
        if (n < 0 || (size_t)n >= sizeof piece) {
            fprintf(stderr, "eilc: internal error: a piece of %d bytes in the canonical "
                            "configuration\n", n);
            abort();
        }
        *w->hash = cfg_fnv1a(*w->hash, piece, (size_t)n);
    } else if (vfprintf(w->out, fmt, ap) < 0) {
        w->failed = true;
    }
    va_end(ap);
}

/* Characters YAML cannot carry as they are (controls, line breaks such as NEL and U+2028, a
 * BOM) as escapes. A byte that is not UTF-8 (a path from the command line) cannot be written
 * in YAML at all; it is written as \xNN, which reads back as U+00NN, so that the file still
 * loads. */
void cfg_put_string(cfg_writer *w, const char *s)
{
    cfg_put(w, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = eilc_utf8_decode(p, &c);
        if (n == 0) {
            cfg_put(w, "\\x%02X", *p);
            p++;
            continue;
        }
        if (c == '"' || c == '\\')
            cfg_put(w, "\\%c", (char)c);
        else if (c == '\n')
            cfg_put(w, "\\n");
        else if (c == '\t')
            cfg_put(w, "\\t");
        else if (cfg_yaml_plain_char(c))
            cfg_put(w, "%.*s", (int)n, (const char *)p);
        else if (c <= 0xFF)
            cfg_put(w, "\\x%02X", (unsigned)c);
        else if (c <= 0xFFFF)
            cfg_put(w, "\\u%04X", (unsigned)c);
        else
            cfg_put(w, "\\U%08X", (unsigned)c);
        p += n;
    }
    cfg_put(w, "\"");
}

void cfg_put_comment_text(cfg_writer *w, const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = eilc_utf8_decode(p, &c);
        if (n > 0 && cfg_yaml_plain_char(c))
            cfg_put(w, "%.*s", (int)n, (const char *)p);
        else
            cfg_put(w, "?");
        p += n > 0 ? n : 1;
    }
}

void cfg_put_list(cfg_writer *w, const char *lead, const char *key, const double *v, int n)
{
    cfg_put(w, "%s%s: [", lead, key);
    for (int i = 0; i < n; i++)
        cfg_put(w, "%s%s", i ? ", " : "", cfg_num(v[i]));
    cfg_put(w, "]\n");
}

void cfg_put_matrix(cfg_writer *w, const char *lead, const char *indent, const char *key,
                    const double *v, int rows, int cols)
{
    cfg_put(w, "%s%s:\n", lead, key);
    for (int i = 0; i < rows; i++) {
        cfg_put(w, "%s  - [", indent);
        for (int j = 0; j < cols; j++)
            cfg_put(w, "%s%s", j ? ", " : "", cfg_num(v[(size_t)j * (size_t)rows + (size_t)i]));
        cfg_put(w, "]\n");
    }
}

bool cfg_at_default(const cfg_key *k, const cfg_view *v)
{
    const void *p = cfg_key_ptr(k, v);
    if (!p || k->type != CFG_ENUM)
        return false;
    return *(const int *)p == name_index(k, k->def);
}

/* The name of an enumeration's value at p; a value out of range is a bug, written as such
 * (and the writer fails) rather than as another value's name. */
static const char *enum_name(cfg_writer *w, const cfg_key *k, const void *p)
{
    const int i = *(const int *)p;
    if (i >= 0 && (size_t)i < k->nnames)
        return k->names[i];
    w->failed = true;
    return "(invalid)";
}

/* `KEY: number`, or (rows > 0) the rows x cols matrix v, or the list of `rows` entries of v. */
static void put_number_or(cfg_writer *w, const cfg_key *k, const char *lead, const char *indent,
                          double number, const double *v, int rows, int cols, bool list)
{
    if (rows > 0 && list)
        cfg_put_list(w, lead, k->key, v, rows);
    else if (rows > 0)
        cfg_put_matrix(w, lead, indent, k->key, v, rows, cols);
    else
        cfg_put(w, "%s%s: %s\n", lead, k->key, cfg_num(number));
}

bool cfg_put_value(cfg_writer *w, const cfg_key *k, const cfg_view *v, const char *lead,
                   const char *indent)
{
    const void *p = cfg_key_ptr(k, v);
    if (!p)
        return false;
    int rows, cols;
    switch (k->type) {
    case CFG_DOUBLE:
        cfg_put(w, "%s%s: %s\n", lead, k->key, cfg_num(*number_at(k, (void *)p)));
        return true;
    case CFG_INTEGER:
        cfg_put(w, "%s%s: %ld\n", lead, k->key, *(const long *)p);
        return true;
    case CFG_SEED:
        cfg_put(w, "%s%s: %" PRIu64 "\n", lead, k->key, *(const uint64_t *)p);
        return true;
    case CFG_LIST: {
        const double *d = number_at(k, (void *)p);
        double list[8];
        for (int i = 0; i < k->len && i < 8; i++)
            list[i] = d[(k->flags & CFG_DIAGONAL) ? (size_t)i * (size_t)k->len + (size_t)i
                                                  : (size_t)i];
        cfg_put_list(w, lead, k->key, list, k->len);
        return true;
    }
    case CFG_BOOL:
        cfg_put(w, "%s%s: %s\n", lead, k->key, *(const bool *)p ? "true" : "false");
        return true;
    case CFG_ENUM:
    case CFG_PLANT_TYPE:
    case CFG_ESTIMATOR_TYPE:
        cfg_put(w, "%s%s: %s\n", lead, k->key, enum_name(w, k, p));
        return true;
    case CFG_NAME:
    case CFG_PATH:
    case CFG_OPT_PATH: {
        const char *s = *(const char *const *)p;
        cfg_put(w, "%s%s: ", lead, k->key);
        if (s || k->type != CFG_OPT_PATH)
            cfg_put_string(w, s ? s : "");
        else
            cfg_put(w, "null");
        cfg_put(w, "\n");
        return true;
    }
    case CFG_WEIGHT: {
        const eilc_weight *wt = p;
        put_number_or(w, k, lead, indent, wt->value, wt->mat, wt->dim, wt->dim, false);
        return true;
    }
    case CFG_GAIN: {
        const eilc_law_gain *g = p;
        put_number_or(w, k, lead, indent, g->value, g->M, g->rows, g->cols, false);
        return true;
    }
    case CFG_BOUND: {
        const eilc_bound *b = p;
        put_number_or(w, k, lead, indent, b->v[0], b->v, b->n, 1, true);
        return true;
    }
    case CFG_AMPLITUDE: {
        const eilc_amplitude *a = p;
        put_number_or(w, k, lead, indent, a->value, a->list, a->n, 1, true);
        return true;
    }
    case CFG_MATRIX:
    case CFG_SYMMETRIC:
        cfg_key_size(k, v, &rows, &cols);
        cfg_put_matrix(w, lead, indent, k->key, *(double *const *)p, rows, cols);
        return true;
    case CFG_VECTOR:
        cfg_key_size(k, v, &rows, &cols);
        cfg_put_list(w, lead, k->key, *(double *const *)p, rows);
        return true;
    default:
        return false;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* The keys table                                                                              */

static const char *range_text(cfg_range r)
{
    switch (r) {
    case R_POSITIVE:
        return "> 0";
    case R_NONNEGATIVE:
        return "≥ 0";
    case R_UNIT:
        return "[0, 1]";
    case R_ANY:
        break;
    }
    return "any number";
}

/* An integer bound as the keys tables of docs/configuration.md write it: 10⁷ for a power of ten from 1000, 2⁶³−1. */
static void put_bound(cfg_writer *w, long long v)
{
    static const char *const sup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
    if (v == INT64_MAX) {
        cfg_put(w, "2⁶³−1");
        return;
    }
    int e = 0;
    long long t = v;
    while (t >= 10 && t % 10 == 0) {
        t /= 10;
        e++;
    }
    if (t != 1 || e < 3) {
        cfg_put(w, "%lld", v);
        return;
    }
    char digits[16];
    snprintf(digits, sizeof digits, "%d", e);
    cfg_put(w, "10");
    for (const char *d = digits; *d; d++)
        cfg_put(w, "%s", sup[*d - '0']);
}

/* `a`, `b`, `c` */
static void put_names(cfg_writer *w, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++)
        cfg_put(w, "%s`%s`", i ? ", " : "", names[i]);
}

void cfg_put_allowed(cfg_writer *w, const cfg_key *k)
{
    if (k->allowed) {
        cfg_put(w, "%s", k->allowed);
        return;
    }
    switch (k->type) {
    case CFG_DOUBLE:
        cfg_put(w, "%s", range_text(k->range));
        break;
    case CFG_INTEGER:
    case CFG_SEED:
        cfg_put(w, "integer ");
        put_bound(w, k->lo);
        cfg_put(w, " … ");
        put_bound(w, k->hi);
        break;
    case CFG_LIST:
        cfg_put(w, "%d values%s%s", k->len, k->range == R_ANY ? "" : " ",
                k->range == R_ANY ? "" : range_text(k->range));
        break;
    case CFG_BOOL:
        cfg_put(w, "boolean");
        break;
    case CFG_ENUM:
    case CFG_PLANT_TYPE:
        put_names(w, k->names, k->nnames);
        break;
    case CFG_PATH:
    case CFG_FILE:
        cfg_put(w, "path");
        break;
    case CFG_OPT_PATH:
        cfg_put(w, "path or null");
        break;
    case CFG_MATRIX:
        cfg_put(w, "%s×%s matrix", cfg_dim_names[k->rdim], cfg_dim_names[k->cdim]);
        break;
    case CFG_SYMMETRIC:
        cfg_put(w, "%s×%s symmetric %s matrix, or its diagonal", cfg_dim_names[k->rdim],
                cfg_dim_names[k->rdim], k->range == R_POSITIVE ? "PD" : "PSD");
        break;
    case CFG_VECTOR:
        cfg_put(w, "%s values", cfg_dim_names[k->rdim]);
        break;
    default: /* the row gives the text, or its owner (the estimators of a plant type) */
        break;
    }
}

void cfg_put_default(cfg_writer *w, const cfg_key *k)
{
    if (k->type == CFG_ENUM || k->type == CFG_PLANT_TYPE || k->type == CFG_ESTIMATOR_TYPE)
        cfg_put(w, "`%s`", k->def ? k->def : "");
    else
        cfg_put(w, "%s", k->def ? k->def : "");
}

void cfg_put_unit(cfg_writer *w, const cfg_key *k)
{
    cfg_put(w, "%s", k->unit ? k->unit : "");
}

void cfg_put_help(cfg_writer *w, const cfg_key *k)
{
    cfg_put(w, "%s", k->help ? k->help : "");
}

void cfg_put_cell(cfg_writer *w, const cfg_key *k, void (*text)(cfg_writer *, const cfg_key *))
{
    char *cell = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&cell, &len);
    if (!f) {
        w->failed = true;
        return;
    }
    cfg_writer cw = {f, NULL, false};
    text(&cw, k);
    fclose(f);
    if (cw.failed || !cell)
        w->failed = true;
    else
        cfg_put(w, len ? " %s |" : " |", cell);
    free(cell);
}
