/*
 * The effective configuration (config.h): the configuration as YAML, as it is written next to
 * the results, and eilc_config_hash(), the FNV-1a hash of its canonical form (what determines
 * the results of a run).
 */
#include "config_internal.h"

#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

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

static void put_list(cfg_writer *w, const char *key, const double *v, int n)
{
    put(w, "  %s: [", key);
    for (int i = 0; i < n; i++)
        put(w, "%s%s", i ? ", " : "", cfg_num(v[i]));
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
            put(w, "%s%s", j ? ", " : "", cfg_num(v[(size_t)j * (size_t)rows + (size_t)i]));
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
        put(w, "%s%s: %s\n", indent, key, cfg_num(v));
}

static void put_case_body(cfg_writer *w, const eilc_case *k, const char *indent)
{
    put_weight(w, indent, "Wu", k->Wu, k->Wu_dim, k->Wu_mat);
    put(w, "%slambda: %s\n", indent, cfg_num(k->lambda));
    put_weight(w, indent, "We", k->We, k->We_dim, k->We_mat);
    put(w, "%sweighting: %s\n", indent, eilc_weighting_name(k->weighting));
    put(w, "%sscale_weights: %s\n", indent, k->scale_weights ? "true" : "false");
    put(w, "%ssolver: %s\n", indent, eilc_solver_name(k->solver));
}

static void put_joint(cfg_writer *w, const eilc_joint_params *j)
{
    put(w, "  Jm: %s\n  Ja: %s\n  k1: %s\n  k3: %s\n", cfg_num(j->Jm), cfg_num(j->Ja),
        cfg_num(j->k1), cfg_num(j->k3));
    put(w, "  d: %s\n  fv: %s\n  fc: %s\n  mu_k: %s\n", cfg_num(j->d), cfg_num(j->fv),
        cfg_num(j->fc), cfg_num(j->mu_k));
    put(w, "  alpha: %s\n  beta: %s\n", cfg_num(j->alpha), cfg_num(j->beta));
    put(w, "  arm_length: %s\n  gear_ratio: %s\n", cfg_num(j->arm_length), cfg_num(j->gear_ratio));
}

/* The ten matrices of an LTI system (Cy, Dyu, Dyr only when there is a y). */
static void put_lti(cfg_writer *w, const eilc_lti_matrices *m)
{
    eilc_lti_matrices t = *m;
    const int dims[NDIMS] = {m->nx, m->nu, m->ny, m->nz, m->nw};
    for (int k = 0; k < NMATS; k++) {
        const double *v = *cfg_lti_slot(&t, k);
        if (v)
            put_matrix(w, "  ", cfg_mat_spec[k].key, v, dims[cfg_mat_spec[k].rdim],
                       dims[cfg_mat_spec[k].cdim]);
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
        put(&w, "  process_noise_var: %s\n", cfg_num(c->process_noise_var));
        put_list(&w, "measurement_noise_var", c->measurement_noise_var, 2);
        put_list(&w, "x0", c->plant_x0, 4);
        put(&w, "model:\n");
        put_joint(&w, &c->model_joint);
        put(&w, "controller:\n  kp: %s\n", cfg_num(c->kp));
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

    put(&w, "sampling:\n  Ts: %s\n  N: %ld\n", cfg_num(c->Ts), c->N);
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
            put(&w, "  amplitude: %s\n", cfg_num(c->amplitude));
        put(&w, "  fir_length: %ld\n  fir_passes: %ld\n", c->fir_length, c->fir_passes);
    }

    put(&w, "estimator:\n  type: %s\n", eilc_estimator_name(c->estimator_type));
    if (!lti) {
        put(&w, "  Q: %s\n", cfg_num(c->est_Q));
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
