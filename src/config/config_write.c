/*
 * What the configuration writes (config.h), each by iterating the schema (cfg_schema.h):
 *   - the effective configuration, the YAML written next to the results: every key that
 *     applies to the plant type, defaults filled in, loadable again to the same configuration;
 *   - eilc_config_hash(), FNV-1a of its canonical form: the same text without the keys marked
 *     CFG_UNHASHED (montecarlo.runs, output.*), with the reference file's numbers instead of
 *     its path. A key in the schema is therefore written and hashed once it is read;
 *   - the keys table (eilc_config_write_keys), docs/configuration.md.
 */
#include "config/cfg_plugin.h"
#include "config/cfg_schema.h"
#include "plants/plugin_load.h"

#include "base/utf8.h"

#include <inttypes.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

/* Where the text goes: a stream, or (hash != NULL) straight into an FNV-1a hash, so that the
 * hash needs no memory and cannot fail. */
typedef struct {
    FILE *out;
    uint64_t *hash;
    bool failed;
} cfg_writer;

static uint64_t fnv1a(uint64_t h, const char *text, size_t len);

static void put(cfg_writer *w, const char *fmt, ...) CFG_PRINTF(2, 3);
static void put(cfg_writer *w, const char *fmt, ...)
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
        *w->hash = fnv1a(*w->hash, piece, (size_t)n);
    } else if (vfprintf(w->out, fmt, ap) < 0) {
        w->failed = true;
    }
    va_end(ap);
}

/* ------------------------------------------------------------------------------------------ */
/* Values                                                                                      */

/* A YAML double-quoted string that reads back to the same bytes: characters YAML cannot carry
 * as they are (controls, line breaks such as NEL and U+2028, a BOM) as escapes. A byte that is
 * not UTF-8 (a path from the command line) cannot be written in YAML at all; it is written as
 * \xNN, which reads back as U+00NN, so that the file still loads. */
static void put_string(cfg_writer *w, const char *s)
{
    put(w, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = eilc_utf8_decode(p, &c);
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
        else if (cfg_yaml_plain_char(c))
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
        size_t n = eilc_utf8_decode(p, &c);
        if (n > 0 && cfg_yaml_plain_char(c))
            put(w, "%.*s", (int)n, (const char *)p);
        else
            put(w, "?");
        p += n > 0 ? n : 1;
    }
}

static void put_list(cfg_writer *w, const char *lead, const char *key, const double *v, int n)
{
    put(w, "%s%s: [", lead, key);
    for (int i = 0; i < n; i++)
        put(w, "%s%s", i ? ", " : "", cfg_num(v[i]));
    put(w, "]\n");
}

/* A rows x cols matrix (column-major) as a block list of flow rows under `key`. */
static void put_matrix(cfg_writer *w, const char *lead, const char *indent, const char *key,
                       const double *v, int rows, int cols)
{
    put(w, "%s%s:\n", lead, key);
    for (int i = 0; i < rows; i++) {
        put(w, "%s  - [", indent);
        for (int j = 0; j < cols; j++)
            put(w, "%s%s", j ? ", " : "", cfg_num(v[(size_t)j * (size_t)rows + (size_t)i]));
        put(w, "]\n");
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

/* The reference file's numbers, for the canonical text: their count and hash. */
static void put_file_data(cfg_writer *w, const eilc_config *c)
{
    const int nz = c->plant_type == EILC_PLANT_LTI      ? c->lti.nz
                   : c->plant_type == EILC_PLANT_PLUGIN ? cfg_plugin_dim(c, CFG_D_NZ)
                                                        : 1;
    const size_t n = c->reference_data ? (size_t)c->N * (size_t)nz : 0;
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < n; i++) {
        char buf[40];
        int len = snprintf(buf, sizeof buf, "%.17g\n", c->reference_data[i]);
        h = fnv1a(h, buf, (size_t)len);
    }
    put(w, "  file-data: %zu numbers, fnv1a %016" PRIx64 "\n", n, h);
}

/* A plugin's library file, for the canonical text: its size and hash (a rebuilt plugin is
 * another experiment). */
static void put_library_data(cfg_writer *w, const char *path)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    size_t n = 0;
    FILE *f = fopen(path, "rb");
    if (f) {
        char buf[4096];
        size_t got;
        while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
            h = fnv1a(h, buf, got);
            n += got;
        }
        fclose(f);
    }
    put(w, "  library-data: %zu bytes, fnv1a %016" PRIx64 "\n", n, h);
}

/* ------------------------------------------------------------------------------------------ */
/* The effective configuration                                                                 */

/* Rows and columns of the matrix (or vector: columns 1) key k holds in c. */
static void key_size(const cfg_key *k, const eilc_config *c, int *rows, int *cols)
{
    *rows = cfg_key_dim(k, c, k->rdim);
    *cols = k->type == CFG_MATRIX      ? cfg_key_dim(k, c, k->cdim)
            : k->type == CFG_SYMMETRIC ? *rows
                                       : 1;
}

/* Is key k written for c (kase: the case of a case's key)? canonical: the hashed text. */
static bool is_written(const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                       bool canonical)
{
    if (!cfg_key_applies(k, c->plant_type) || k->type == CFG_NOTE || k->type == CFG_MODEL_TYPE)
        return false;
    if (k->estimators && !(k->estimators & (1u << c->estimator_type)))
        return false; /* a key of another estimator (ukf, pf) */
    if ((canonical && (k->flags & CFG_UNHASHED)) || ((k->flags & CFG_STEP) && c->reference_file))
        return false;
    int rows, cols;
    switch (k->type) {
    case CFG_FILE:
        return c->reference_file != NULL;
    case CFG_MATRIX:
    case CFG_SYMMETRIC:
    case CFG_VECTOR: /* NULL: not part of this system (no y with estimator.type none) */
        key_size(k, c, &rows, &cols);
        return *(double *const *)cfg_key_cptr(k, c, kase) && rows > 0 && cols > 0;
    case CFG_CASES:
        return c->ncases > 0;
    case CFG_ENUM: /* CFG_IF_SET: only when not at its default (estimator.smoother) */
        return !(k->flags & CFG_IF_SET) || k->target != T_SMOOTHER ||
               strcmp(eilc_smoother_name(*(const eilc_smoother *)cfg_key_cptr(k, c, kase)),
                      k->def) != 0;
    case CFG_CASE_ESTIMATOR:
        return kase && kase->has_estimator;
    case CFG_PLUGIN_LIB:
        return c->plugin_library != NULL;
    case CFG_PARAMS:
        return c->plugin && c->plugin->d->np > 0 && *(double *const *)cfg_key_cptr(k, c, kase);
    default:
        return true;
    }
}

static void put_cases(cfg_writer *w, const eilc_config *c, bool canonical);
static void put_key(cfg_writer *w, const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                    const char *lead, const char *indent, bool canonical);

/* A case's own estimator: its type and the keys of that type, from the case */
static void put_case_estimator(cfg_writer *w, const eilc_config *c, const eilc_case *kase,
                               const char *lead, const char *indent, bool canonical)
{
    eilc_config own = *c; /* the estimator section's rows read the case's values */
    own.estimator_type = kase->estimator_type;
    own.est_params = kase->est_params;
    char inner[32];
    snprintf(inner, sizeof inner, "%s  ", indent);
    put(w, "%sestimator:\n", lead);
    put(w, "%stype: %s\n", inner, eilc_estimator_name(kase->estimator_type));
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section != CFG_S_ESTIMATOR)
            continue;
        if (k->flags & CFG_PER_CASE ? is_written(k, &own, NULL, canonical)
                                    : k->estimators &&
                                          (k->estimators & (1u << kase->estimator_type)) &&
                                          cfg_key_applies(k, c->plant_type))
            put_key(w, k, &own, NULL, inner, inner, canonical);
    }
}

/* Key k's line(s): lead before the key, indent for the lines under it. */
static void put_key(cfg_writer *w, const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                    const char *lead, const char *indent, bool canonical)
{
    const void *p = cfg_key_cptr(k, c, kase);
    int rows, cols;
    switch (k->type) {
    case CFG_DOUBLE:
        put(w, "%s%s: %s\n", lead, k->key, cfg_num(*(const double *)p));
        break;
    case CFG_INTEGER:
        put(w, "%s%s: %ld\n", lead, k->key, *(const long *)p);
        break;
    case CFG_SEED:
        put(w, "%s%s: %" PRIu64 "\n", lead, k->key, *(const uint64_t *)p);
        break;
    case CFG_LIST:
        put_list(w, lead, k->key, (const double *)p, k->len);
        break;
    case CFG_BOOL:
        put(w, "%s%s: %s\n", lead, k->key, *(const bool *)p ? "true" : "false");
        break;
    case CFG_ENUM:
        put(w, "%s%s: %s\n", lead, k->key,
            k->target == T_WEIGHTING    ? eilc_weighting_name(*(const eilc_weighting *)p)
            : k->target == T_SMOOTHER  ? eilc_smoother_name(*(const eilc_smoother *)p)
            : k->target == T_SOLVER    ? eilc_solver_name(*(const eilc_solver *)p)
            : k->target == T_INJECTION ? eilc_injection_names[*(const eilc_injection *)p]
                                       : eilc_resampling_name(*(const eilc_resampling *)p));
        break;
    case CFG_NAME:
    case CFG_PATH:
    case CFG_OPT_PATH: {
        const char *s = *(const char *const *)p;
        put(w, "%s%s: ", lead, k->key);
        if (s || k->type != CFG_OPT_PATH)
            put_string(w, s ? s : "");
        else
            put(w, "null");
        put(w, "\n");
        break;
    }
    case CFG_WEIGHT: {
        /* the number, or the matrix (Wu or We of the case) */
        const bool u = k->offset == offsetof(eilc_case, Wu);
        const eilc_case *kc = kase ? kase : &c->ilc;
        const int dim = u ? kc->Wu_dim : kc->We_dim;
        if (dim > 0)
            put_matrix(w, lead, indent, k->key, u ? kc->Wu_mat : kc->We_mat, dim, dim);
        else
            put(w, "%s%s: %s\n", lead, k->key, cfg_num(*(const double *)p));
        break;
    }
    case CFG_PLANT_TYPE:
        put(w, "%s%s: %s\n", lead, k->key, eilc_plant_type_name(*(const eilc_plant_type *)p));
        break;
    case CFG_ESTIMATOR_TYPE:
        put(w, "%s%s: %s\n", lead, k->key, eilc_estimator_name(*(const eilc_estimator_type *)p));
        break;
    case CFG_AMPLITUDE:
        if (c->namplitudes > 0)
            put_list(w, lead, k->key, c->amplitudes, c->namplitudes);
        else
            put(w, "%s%s: %s\n", lead, k->key, cfg_num(*(const double *)p));
        break;
    case CFG_FILE:
        if (canonical) { /* the numbers, not where they were read from */
            put_file_data(w, c);
        } else {
            put(w, "%s%s: ", lead, k->key);
            put_string(w, c->reference_file);
            put(w, "\n");
        }
        break;
    case CFG_MATRIX:
    case CFG_SYMMETRIC:
        key_size(k, c, &rows, &cols);
        put_matrix(w, lead, indent, k->key, *(double *const *)p, rows, cols);
        break;
    case CFG_VECTOR:
        key_size(k, c, &rows, &cols);
        put_list(w, lead, k->key, *(double *const *)p, rows);
        break;
    case CFG_CASES:
        put_cases(w, c, canonical);
        break;
    case CFG_CASE_ESTIMATOR:
        put_case_estimator(w, c, kase, lead, indent, canonical);
        break;
    case CFG_PLUGIN_LIB:
        put(w, "%s%s: ", lead, k->key);
        put_string(w, c->plugin_library);
        put(w, "\n");
        if (canonical) /* what the library is, not only where */
            put_library_data(w, c->plugin_library);
        break;
    case CFG_PARAMS: {
        const eilc_plugin *d = c->plugin->d;
        const double *v = *(const double *const *)p;
        put(w, "%s%s:\n", lead, k->key);
        for (int i = 0; i < d->np; i++)
            put(w, "%s  %s: %s\n", indent, d->params[i].name, cfg_num(v[i]));
        break;
    }
    case CFG_MODEL_TYPE:
    case CFG_NOTE:
        break;
    }
}

/* The keys of section s in the file's order: the table's, a key marked `after` right after
 * that key. Every key written gets lead first (the first key of a case: "  - "), then indent.
 * Returns the number written. */
static int put_keys(cfg_writer *w, const eilc_config *c, const eilc_case *kase, cfg_section s,
                    const char *first_lead, const char *indent, bool canonical)
{
    int n = 0;
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section != s || k->after)
            continue;
        /* k itself, then the keys of its section written after it (a section's rows stand
         * together) */
        for (size_t j = i; j < cfg_nschema && cfg_schema[j].section == s; j++) {
            const cfg_key *a = &cfg_schema[j];
            if (j > i && !(a->after && k->key && !strcmp(a->after, k->key)))
                continue;
            if (!is_written(a, c, kase, canonical))
                continue;
            if (n == 0 && s < CFG_NSECTIONS)
                put(w, "%s:\n", cfg_sections[s].name);
            put_key(w, a, c, kase, n == 0 ? first_lead : indent, indent, canonical);
            n++;
        }
    }
    return n;
}

static void put_cases(cfg_writer *w, const eilc_config *c, bool canonical)
{
    for (int i = 0; i < c->ncases; i++)
        put_keys(w, c, &c->cases[i], CFG_S_CASE, "  - ", "    ", canonical);
}

/* The configuration as YAML, the sections in their write order. canonical: only what
 * determines the results of a run, the text eilc_config_hash() hashes. */
static void write_yaml(cfg_writer *w, const eilc_config *c, bool canonical)
{
    for (int rank = 0; rank < CFG_NSECTIONS; rank++)
        for (int s = 0; s < CFG_NSECTIONS; s++)
            if (cfg_sections[s].write_rank == rank)
                put_keys(w, c, NULL, (cfg_section)s, "  ", "  ", canonical);
}

uint64_t eilc_config_hash(const eilc_config *c)
{
    /* FNV-1a, 64 bit, of the canonical text, fed as it is written */
    uint64_t h = 0xcbf29ce484222325ULL;
    cfg_writer w = {NULL, &h, false};
    write_yaml(&w, c, true);
    return h;
}

eilc_status eilc_config_write_effective(const eilc_config *c, FILE *out)
{
    cfg_writer w = {out, NULL, false};
    put(&w, "# eilc %s effective configuration\n# source: ", EILC_VERSION);
    put_comment_text(&w, c->source ? c->source : "");
    put(&w, "\n# config-hash: %016" PRIx64 "\n", eilc_config_hash(c));
    write_yaml(&w, c, false);

    if (w.failed || fflush(out) != 0 || ferror(out))
        return EILC_ERR_IO;
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* The keys table                                                                              */

/* The plant type a key is documented for: the first that has it. */
static eilc_plant_type key_plant(const cfg_key *k)
{
    for (int p = 0; p < EILC_PLANT_COUNT; p++)
        if (cfg_key_applies(k, (eilc_plant_type)p))
            return (eilc_plant_type)p;
    return EILC_PLANT_FLEXIBLE_JOINT;
}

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

/* An integer bound as docs/configuration.md writes it: 10⁷ for a power of ten from 1000, 2⁶³−1. */
static void put_bound(cfg_writer *w, long long v)
{
    static const char *const sup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
    if (v == INT64_MAX) {
        put(w, "2⁶³−1");
        return;
    }
    int e = 0;
    long long t = v;
    while (t >= 10 && t % 10 == 0) {
        t /= 10;
        e++;
    }
    if (t != 1 || e < 3) {
        put(w, "%lld", v);
        return;
    }
    char digits[16];
    snprintf(digits, sizeof digits, "%d", e);
    put(w, "10");
    for (const char *d = digits; *d; d++)
        put(w, "%s", sup[*d - '0']);
}

/* `a`, `b`, `c` */
static void put_names(cfg_writer *w, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++)
        put(w, "%s`%s`", i ? ", " : "", names[i]);
}

/* What the key allows, from its type and range (or as the table says, for the keys whose rule
 * names other keys). */
static void put_allowed(cfg_writer *w, const cfg_key *k)
{
    if (k->allowed) {
        put(w, "%s", k->allowed);
        return;
    }
    const char *names[EILC_ESTIMATOR_COUNT + EILC_PLANT_COUNT];
    switch (k->type) {
    case CFG_DOUBLE:
        put(w, "%s", range_text(k->range));
        break;
    case CFG_INTEGER:
    case CFG_SEED:
        put(w, "integer ");
        put_bound(w, k->lo);
        put(w, " … ");
        put_bound(w, k->hi);
        break;
    case CFG_LIST:
        put(w, "%d values%s%s", k->len, k->range == R_ANY ? "" : " ",
            k->range == R_ANY ? "" : range_text(k->range));
        break;
    case CFG_BOOL:
        put(w, "boolean");
        break;
    case CFG_ENUM:
        put_names(w, k->names, k->nnames);
        break;
    case CFG_PLANT_TYPE:
        put_names(w, names, cfg_plant_names(names));
        break;
    case CFG_ESTIMATOR_TYPE: {
        eilc_estimator_type t[EILC_ESTIMATOR_COUNT];
        int n = eilc_estimators_of(key_plant(k), t, EILC_ESTIMATOR_COUNT);
        for (int i = 0; i < n; i++)
            names[i] = eilc_estimator_name(t[i]);
        put_names(w, names, (size_t)n);
        break;
    }
    case CFG_PATH:
    case CFG_FILE:
        put(w, "path");
        break;
    case CFG_OPT_PATH:
        put(w, "path or null");
        break;
    case CFG_MATRIX:
        put(w, "%s×%s matrix", cfg_dim_names[k->rdim], cfg_dim_names[k->cdim]);
        break;
    case CFG_SYMMETRIC:
        put(w, "%s×%s symmetric %s matrix, or its diagonal", cfg_dim_names[k->rdim],
            cfg_dim_names[k->rdim], k->range == R_POSITIVE ? "PD" : "PSD");
        break;
    case CFG_VECTOR:
        put(w, "%s values", cfg_dim_names[k->rdim]);
        break;
    default: /* the table gives the text */
        break;
    }
}

static void put_default(cfg_writer *w, const cfg_key *k)
{
    if (k->type == CFG_PLANT_TYPE)
        put(w, "`%s`", eilc_plant_type_name((eilc_plant_type)0));
    else if (k->type == CFG_ESTIMATOR_TYPE)
        put(w, "`%s`", eilc_estimator_name(cfg_default_estimator(key_plant(k))));
    else if (k->type == CFG_ENUM)
        put(w, "`%s`", k->def);
    else
        put(w, "%s", k->def ? k->def : "");
}

static void put_unit(cfg_writer *w, const cfg_key *k)
{
    put(w, "%s", k->unit ? k->unit : "");
}

static void put_help(cfg_writer *w, const cfg_key *k)
{
    put(w, "%s", k->help ? k->help : "");
}

/* " TEXT |", or " |" for an empty cell, as docs/configuration.md writes them. */
static void put_cell(cfg_writer *w, const cfg_key *k, void (*text)(cfg_writer *, const cfg_key *))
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
        put(w, len ? " %s |" : " |", cell);
    free(cell);
}

/* The rows of the keys documented for plant type p but not for `but` (-1: none). */
static void put_table(cfg_writer *w, eilc_plant_type p, int but)
{
    put(w, "| key | default | unit | allowed | meaning |\n|---|---|---|---|---|\n");
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if ((k->flags & CFG_GROUPED) || !cfg_key_applies(k, p) ||
            (but >= 0 && cfg_key_applies(k, (eilc_plant_type)but)))
            continue;
        char path[PATH_CAP];
        cfg_key_path(path, sizeof path, k);
        put(w, k->type == CFG_NOTE ? "| %s |" : "| `%s` |", path);
        put_cell(w, k, put_default);
        put_cell(w, k, put_unit);
        put_cell(w, k, put_allowed);
        put_cell(w, k, put_help);
        put(w, "\n");
    }
}

eilc_status eilc_config_write_keys(FILE *out)
{
    cfg_writer w = {out, NULL, false};
    put_table(&w, EILC_PLANT_FLEXIBLE_JOINT, -1);
    put(&w, "\nWith `plant.type: lti` these keys replace the joint's plant, controller, estimator "
            "and model keys:\n\n");
    put_table(&w, EILC_PLANT_LTI, EILC_PLANT_FLEXIBLE_JOINT);
    put(&w, "\nWith `plant.type: plugin` these keys replace the joint's plant, controller, "
            "estimator and model keys:\n\n");
    put_table(&w, EILC_PLANT_PLUGIN, EILC_PLANT_FLEXIBLE_JOINT);
    if (w.failed || fflush(out) != 0 || ferror(out))
        return EILC_ERR_IO;
    return EILC_OK;
}
