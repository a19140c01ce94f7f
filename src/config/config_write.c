/*
 * What the configuration writes (config.h), each by iterating its rows (cfg_keys.h):
 *   - the effective configuration, the YAML written next to the results: every key of the plant
 *     type, defaults filled in, loadable again to the same configuration;
 *   - eilc_config_hash(), FNV-1a of its canonical form: the same text without the keys marked
 *     CFG_UNHASHED (montecarlo.runs, output.*), with the reference file's numbers instead of
 *     its path. A key in the rows is therefore written and hashed once it is read;
 *   - the keys table (eilc_config_write_keys), the configuration reference.
 */
#include "config/config_plant.h"
#include "config/cfg_keys.h"
#include "config/cfg_log_read.h"
#include "plants/plant.h"

#include <inttypes.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

/* The reference file's numbers, for the canonical text: their count and hash. */
static void put_file_data(cfg_writer *w, const eilc_data_file *f)
{
    uint64_t h = CFG_FNV_OFFSET;
    for (size_t i = 0; f->data && i < f->n; i++) {
        char buf[40];
        int len = snprintf(buf, sizeof buf, "%.17g\n", f->data[i]);
        h = cfg_fnv1a(h, buf, (size_t)len);
    }
    cfg_put(w, "  file-data: %zu numbers, fnv1a %016" PRIx64 "\n", f->data ? f->n : 0, h);
}

/* ------------------------------------------------------------------------------------------ */
/* The effective configuration                                                                 */

/* The view the writer reads c through (it writes nothing through it). */
static cfg_view view_of(const eilc_config *c, const eilc_case *kase,
                        const eilc_estimator_spec *est)
{
    return cfg_view_of((eilc_config *)c, (eilc_case *)kase, (eilc_estimator_spec *)est);
}

/* Is key k written for c (kase: the case of a case's key; est: the estimator spec of the
 * estimator section's keys)? canonical: the hashed text. */
static bool is_written(const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                       const eilc_estimator_spec *est, bool canonical)
{
    if (k->type == CFG_NOTE || k->type == CFG_MODEL_TYPE || k->type == CFG_SPLICE)
        return false;
    if (k->estimators && !(k->estimators & (1u << est->type)))
        return false; /* a key of another estimator (ukf, pf) */
    if (k->laws && !(k->laws & (1u << (kase ? kase : &c->ilc)->law)))
        return false; /* a key of another learning law */
    if ((canonical && (k->flags & CFG_UNHASHED)) ||
        ((k->flags & CFG_STEP) && c->reference_file.path))
        return false;
    const cfg_view v = view_of(c, kase, est);
    int rows, cols;
    switch (k->type) {
    case CFG_FILE:
        return c->reference_file.path != NULL;
    case CFG_MATRIX:
    case CFG_SYMMETRIC:
    case CFG_VECTOR: { /* NULL: not part of this system (no y with estimator.type none) */
        const void *p = cfg_key_ptr(k, &v);
        cfg_key_size(k, &v, &rows, &cols);
        return p && *(double *const *)p && rows > 0 && cols > 0;
    }
    case CFG_CASES:
        return c->ncases > 0;
    case CFG_ENUM: /* CFG_IF_SET: only when not at its default (estimator.smoother), or, in a
                    * case, when the section's is not (ilc.law: what the case would inherit) */
        if (!(k->flags & CFG_IF_SET) || !cfg_at_default(k, &v))
            return true;
        if (kase && k->base == CFG_IN_CASE) {
            const cfg_view section = view_of(c, NULL, est);
            return !cfg_at_default(k, &section);
        }
        return false;
    case CFG_DOUBLE: /* CFG_IF_SET: only when not 0, its default and "off" (ilc.weight_floor), or,
                      * in a case, when the section's is not */
        if (!(k->flags & CFG_IF_SET) || *(const double *)cfg_key_ptr(k, &v) != 0.0)
            return true;
        if (kase && k->base == CFG_IN_CASE) {
            const cfg_view section = view_of(c, NULL, est);
            return *(const double *)cfg_key_ptr(k, &section) != 0.0;
        }
        return false;
    case CFG_CASE_ESTIMATOR:
        return kase && kase->has_estimator;
    case CFG_BOUND:
        return ((const eilc_bound *)cfg_key_ptr(k, &v))->given;
    case CFG_MAPPING: /* a case's empty one only where it replaces the section's */
        return *(const bool *)cfg_key_ptr(k, &v) ||
               (kase && *(const bool *)((const char *)&c->ilc + k->offset));
    case CFG_LOG_COLUMNS:
        return c->log.ncolumns > 0;
    case CFG_CUSTOM: {
        const eilc_plant_class *cls = eilc_plant_class_of(c->plant_type);
        const eilc_plant_config pc = eilc_config_plant(c);
        return cls && cls->key_written && cls->key_written(&pc, k);
    }
    default:
        return true;
    }
}

static void put_cases(cfg_writer *w, const eilc_config *c, bool canonical);
static void put_key(cfg_writer *w, const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                    const eilc_estimator_spec *est, const char *lead, const char *indent,
                    bool canonical);

/* A case's own estimator: its type and the keys of that type (and its smoother), from the
 * case's spec */
static void put_case_estimator(cfg_writer *w, const eilc_config *c, const eilc_case *kase,
                               const char *lead, const char *indent, bool canonical)
{
    const eilc_estimator_spec *spec = &kase->estimator;
    char inner[32];
    snprintf(inner, sizeof inner, "%s  ", indent);
    cfg_put(w, "%sestimator:\n", lead);
    cfg_put(w, "%stype: %s\n", inner, eilc_estimator_name((eilc_estimator_type)spec->type));
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t n = cfg_section_keys(CFG_S_ESTIMATOR, c->plant_type, keys, CFG_SECTION_MAX);
    for (size_t i = 0; i < n; i++) {
        const cfg_key *k = keys[i];
        if ((k->flags & CFG_PER_CASE) ? is_written(k, c, NULL, spec, canonical)
                                      : k->estimators && (k->estimators & (1u << spec->type)))
            put_key(w, k, c, NULL, spec, inner, inner, canonical);
    }
}

/* A mapping's keys (row k, a CFG_MAPPING) under `lead KEY:`, or `lead KEY: {}` when it holds
 * none (a case's, replacing the section's). */
static void put_mapping(cfg_writer *w, const cfg_key *k, const eilc_config *c,
                        const eilc_case *kase, const char *lead, const char *indent,
                        bool canonical)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t n = cfg_section_keys(k->sub, c->plant_type, keys, CFG_SECTION_MAX);
    const cfg_view v = view_of(c, kase, NULL);
    if (!*(const bool *)cfg_key_ptr(k, &v)) {
        cfg_put(w, "%s%s: {}\n", lead, k->key);
        return;
    }
    char inner[32];
    snprintf(inner, sizeof inner, "%s  ", indent);
    cfg_put(w, "%s%s:\n", lead, k->key);
    for (size_t i = 0; i < n; i++)
        if (is_written(keys[i], c, kase, &c->estimator, canonical))
            put_key(w, keys[i], c, kase, &c->estimator, inner, inner, canonical);
}

/* Key k's line(s): lead before the key, indent for the lines under it. */
static void put_key(cfg_writer *w, const cfg_key *k, const eilc_config *c, const eilc_case *kase,
                    const eilc_estimator_spec *est, const char *lead, const char *indent,
                    bool canonical)
{
    const cfg_view v = view_of(c, kase, est);
    if (cfg_put_value(w, k, &v, lead, indent))
        return;
    switch (k->type) {
    case CFG_FILE:
        if (canonical) { /* the numbers, not where they were read from */
            put_file_data(w, &c->reference_file);
        } else {
            cfg_put(w, "%s%s: ", lead, k->key);
            cfg_put_string(w, c->reference_file.path);
            cfg_put(w, "\n");
        }
        break;
    case CFG_CASES:
        put_cases(w, c, canonical);
        break;
    case CFG_CASE_ESTIMATOR:
        put_case_estimator(w, c, kase, lead, indent, canonical);
        break;
    case CFG_MAPPING:
        put_mapping(w, k, c, kase, lead, indent, canonical);
        break;
    case CFG_LOG_COLUMNS:
        cfg_put_log_columns(w, &c->log, lead, indent);
        break;
    case CFG_CUSTOM: {
        const eilc_plant_class *cls = eilc_plant_class_of(c->plant_type);
        const eilc_plant_config pc = eilc_config_plant(c);
        if (cls && cls->put_key)
            cls->put_key(w, &pc, k, lead, indent, canonical);
        break;
    }
    default:
        break;
    }
}

/* The keys of section s in the file's order: the rows', a key marked `after` right after that
 * key. Every key written gets lead first (the first key of a case: "  - "), then indent.
 * Returns the number written. */
static int put_keys(cfg_writer *w, const eilc_config *c, const eilc_case *kase, cfg_section s,
                    const char *first_lead, const char *indent, bool canonical)
{
    const cfg_key *rows[CFG_ROWS_MAX];
    const size_t nrows = cfg_rows_of(c->plant_type, rows, NULL, CFG_ROWS_MAX);
    int n = 0;
    for (size_t i = 0; i < nrows; i++) {
        const cfg_key *k = rows[i];
        if (k->section != s || k->after)
            continue;
        /* k itself, then the keys of its section written after it (a section's rows stand
         * together) */
        for (size_t j = i; j < nrows && rows[j]->section == s; j++) {
            const cfg_key *a = rows[j];
            if (j > i && !(a->after && k->key && !strcmp(a->after, k->key)))
                continue;
            if (!is_written(a, c, kase, &c->estimator, canonical))
                continue;
            if (n == 0 && s < CFG_NSECTIONS)
                cfg_put(w, "%s:\n", cfg_sections[s].name);
            put_key(w, a, c, kase, &c->estimator, n == 0 ? first_lead : indent, indent,
                    canonical);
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
    uint64_t h = CFG_FNV_OFFSET;
    cfg_writer w = {NULL, &h, false};
    write_yaml(&w, c, true);
    return h;
}

eilc_status eilc_config_write_effective(const eilc_config *c, FILE *out)
{
    cfg_writer w = {out, NULL, false};
    cfg_put(&w, "# eilc %s effective configuration\n# source: ", EILC_VERSION);
    cfg_put_comment_text(&w, c->source ? c->source : "");
    cfg_put(&w, "\n# config-hash: %016" PRIx64 "\n", eilc_config_hash(c));
    write_yaml(&w, c, false);

    if (w.failed || fflush(out) != 0 || ferror(out))
        return EILC_ERR_IO;
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* The keys table                                                                              */

/* The allowed cell of plant type p's row k: its estimators for estimator.type. */
static void put_allowed_cell(cfg_writer *w, int p, const cfg_key *k)
{
    if (k->type != CFG_ESTIMATOR_TYPE) {
        cfg_put_cell(w, k, cfg_put_allowed);
        return;
    }
    eilc_estimator_type t[EILC_ESTIMATOR_COUNT];
    const int n = eilc_plant_estimators(p, t, EILC_ESTIMATOR_COUNT);
    cfg_put(w, " ");
    for (int i = 0; i < n; i++)
        cfg_put(w, "%s`%s`", i ? ", " : "", eilc_estimator_name(t[i]));
    cfg_put(w, " |");
}

/* The rows of plant type p not marked CFG_GROUPED: all of them (own_only false), or those of
 * its class only. */
static void put_table(cfg_writer *w, int p, bool own_only)
{
    const cfg_key *rows[CFG_ROWS_MAX];
    cfg_row_origin from[CFG_ROWS_MAX];
    const size_t n = cfg_rows_of(p, rows, from, CFG_ROWS_MAX);
    cfg_put(w, "| key | default | unit | allowed | meaning |\n|---|---|---|---|---|\n");
    for (size_t i = 0; i < n; i++) {
        const cfg_key *k = rows[i];
        if ((k->flags & CFG_GROUPED) || (own_only && from[i] != CFG_ROW_PLANT))
            continue;
        char path[PATH_CAP];
        cfg_key_path(path, sizeof path, k);
        cfg_put(w, k->type == CFG_NOTE ? "| %s |" : "| `%s` |", path);
        cfg_put_cell(w, k, cfg_put_default);
        cfg_put_cell(w, k, cfg_put_unit);
        put_allowed_cell(w, p, k);
        cfg_put_cell(w, k, cfg_put_help);
        cfg_put(w, "\n");
    }
}

eilc_status eilc_config_write_keys(FILE *out)
{
    cfg_writer w = {out, NULL, false};
    put_table(&w, 0, false);
    for (int p = 1; p < EILC_PLANT_COUNT; p++) {
        cfg_put(&w,
                "\nWith `plant.type: %s` these keys replace the joint's plant, controller, "
                "estimator and model keys:\n\n",
                eilc_plant_type_name(p));
        put_table(&w, p, true);
    }
    if (w.failed || fflush(out) != 0 || ferror(out))
        return EILC_ERR_IO;
    return EILC_OK;
}
