/*
 * The experiment configuration (config.h): loading and the defaults — the top of the loader.
 * Its layers, each calling only those below it:
 *   toolbox      schema/cfg_base (messages, scalars, keys), schema/cfg_matrix (matrices),
 *                schema/cfg_rows (what a row drives: reading, defaults, frees, writing);
 *   plant types  each plant's class (plants/NAME/): its rows and its reader;
 *   keys         cfg_keys: the plant-independent rows, and a configuration's rows with the plant
 *                type's and the estimators' spliced in; the view of a configuration;
 *   sections     cfg_types (plant.type, estimator.type), cfg_reference, cfg_cases,
 *                cfg_estimators, cfg_override (--set);
 *   top          config_load.c (this file), config_write.c (effective YAML, hash, keys table),
 *                config_free.c (freeing, where keys came from);
 * the files are opened by input.c (regular files of a bounded size), below the loader.
 *
 * Loading runs in three steps, none of which computes anything (STYLE.md practice 6; what must
 * be computed to be checked, such as the stationary filter's DARE, is the prepare step's, which
 * reports it at its key through eilc_config_origin):
 *   1. parse the file into a tree with marks (yamltree.c);
 *   2. apply the `--set PATH=VALUE` overrides to the tree, in order;
 *   3. interpret the tree section by section, collecting one message per violated rule
 *      (`file:line:column: key.path: value: what is allowed`).
 * Messages are sorted by position before they are returned, so they read in file order; those
 * without a position (overrides) keep the order in which they were found, which is the order
 * of the sections below.
 *
 * plant.type and estimator.type are read before the rest: they decide which keys plant, model
 * and estimator have.
 */
#include "config/config_plant.h"
#include "config/config.h"

#include "base/input.h"
#include "config/cfg_cases.h"
#include "config/cfg_estimators.h"
#include "config/cfg_keys.h"
#include "config/cfg_log_read.h"
#include "config/config_free.h"
#include "config/cfg_override.h"
#include "config/cfg_reference.h"
#include "config/cfg_types.h"
#include "plants/plant.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------------------------ */
/* Defaults                                                                                    */

/* Every row of origin `from` (CFG_ROW_PLANT: the plant type's; else the others) at its default
 * in c, then the rows that inherit. EILC_ERR_BUG if a default does not read as its type. */
static eilc_status store_defaults(eilc_config *c, bool plant_rows)
{
    const cfg_key *rows[CFG_ROWS_MAX];
    cfg_row_origin from[CFG_ROWS_MAX];
    const size_t n = cfg_rows_of(c->plant_type, rows, from, CFG_ROWS_MAX);
    const cfg_view v = cfg_view_of(c, NULL, NULL);
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < n; i++) {
            const cfg_key *k = rows[i];
            if ((from[i] == CFG_ROW_PLANT) != plant_rows || from[i] == CFG_ROW_ESTIMATOR ||
                k->section == CFG_S_CASE || k->type == CFG_NOTE || k->type == CFG_MODEL_TYPE ||
                k->type == CFG_ESTIMATOR_TYPE)
                continue; /* the cases are copies of the ilc section's values; the estimator's
                             spec has its own */
            void *p = cfg_key_ptr(k, &v);
            if (pass == 0 && p && !cfg_store_default(k, p))
                return EILC_ERR_BUG;
            if (pass == 1 && (k->flags & CFG_INHERITS))
                cfg_inherit(k, v.base[k->base]);
        }
    return EILC_OK;
}

/* The plant type's settings of type p at their defaults, in place of those c has (and the
 * filter's block), with the type's default estimator. */
static eilc_status set_plant_type(eilc_config *c, int p)
{
    cfg_free_plant(c);
    const eilc_plant_class *cls = eilc_plant_class_of(p);
    if (!cls)
        return EILC_ERR_BUG;
    c->plant_type = p;
    if (!(c->plant = calloc(1, cls->settings_size ? cls->settings_size : 1)))
        return EILC_ERR_NOMEM;
    const eilc_plant_config pc = eilc_config_plant(c);
    eilc_status st = cls->init ? cls->init(&pc) : EILC_OK;
    if (st == EILC_OK)
        st = store_defaults(c, true);
    if (st == EILC_OK)
        st = eilc_estimator_spec_init(&c->estimator, cfg_default_estimator(p));
    return st;
}

eilc_status eilc_config_defaults(eilc_config *c)
{
    memset(c, 0, sizeof *c);
    eilc_status st = set_plant_type(c, 0);
    if (st == EILC_OK)
        st = store_defaults(c, false);
    /* output.csv: results/default.csv without a file; one case "default", the ilc section's */
    if (st == EILC_OK) {
        c->csv_path = cfg_default_csv_path(NULL);
        c->cases = calloc(1, sizeof *c->cases);
        if (!c->csv_path || !c->cases)
            st = EILC_ERR_NOMEM;
    }
    if (st == EILC_OK) {
        c->ncases = 1;
        c->cases[0] = c->ilc;
        c->cases[0].name = strdup("default");
        if (!c->cases[0].name || !(c->source = strdup("")))
            st = EILC_ERR_NOMEM;
    }
    if (st != EILC_OK)
        eilc_config_free(c);
    return st;
}

/* ------------------------------------------------------------------------------------------ */
/* The whole document                                                                          */

/* The loader's section reader for the plant type's reader (plant.h): every key of section s. */
static void read_plant_section(const cfg_reading *r, cfg_section s, const cfg_keyhint *h,
                               cfg_values *out)
{
    cfg_read_config_section(r->x, r->sec[s], s, (eilc_config *)r->ctx, NULL,
                            cfg_sections[s].name, h, out);
}

static void section_unused(const cfg_reading *r, cfg_section s)
{
    const yt_node *n = r->sec[s];
    if (n && !yt_is_null(n) && !(n->kind == YT_MAPPING && n->n == 0))
        cfg_report_value(r->x, n, cfg_sections[s].name,
                         "not used with plant.type %s (it has no keys there); leave the section "
                         "out",
                         eilc_plant_type_name(((const eilc_config *)r->ctx)->plant_type));
}

static size_t keys_of(const char *plant, cfg_section s, const char **out, size_t max)
{
    const int p = cfg_plant_index(plant);
    return p < 0 ? 0 : cfg_section_names(s, p, out, max);
}

static void interpret(cfg_ctx *x, const yt_node *root, eilc_config *c, const char *file)
{
    const char *names[CFG_NSECTIONS];
    for (int s = 0; s < CFG_NSECTIONS; s++)
        names[s] = cfg_sections[s].name;
    const yt_node *sec[CFG_NSECTIONS];
    cfg_check_keys(x, root, "", "the top level", names, CFG_NSECTIONS, sec, NULL);

    /* plant.type and estimator.type first: they decide the keys of plant, model, estimator */
    bool type_ok = true, etype_ok = true;
    const yt_node *ptype = cfg_find_key(sec[CFG_S_PLANT], "type");
    int p = c->plant_type;
    if (ptype)
        type_ok = cfg_read_plant_type(x, ptype, &p);
    if (type_ok && p != c->plant_type && set_plant_type(c, p) != EILC_OK) {
        x->nomem = true;
        return;
    }
    const yt_node *etype = cfg_find_key(sec[CFG_S_ESTIMATOR], "type");
    if (!type_ok) {
        etype_ok = false; /* the plant's keys are unknown: plant, model, estimator not read */
    } else if (etype) {
        etype_ok = cfg_read_estimator_type(x, etype, c);
        /* the type's own keys at their defaults */
        if (etype_ok &&
            eilc_estimator_spec_init(&c->estimator, (eilc_estimator_type)c->estimator.type) !=
                EILC_OK) {
            x->nomem = true;
            return;
        }
    }

    x->nu = x->nz = -1;
    snprintf(x->nu_src, sizeof x->nu_src, "plant.type is invalid");
    snprintf(x->nz_src, sizeof x->nz_src, "plant.type is invalid");
    if (type_ok) {
        const eilc_plant_config pc = eilc_config_plant(c);
        const cfg_reading r = {.x = x,
                               .sec = sec,
                               .file = file,
                               .pc = &pc,
                               .etype = etype,
                               .etype_ok = etype_ok,
                               .section = read_plant_section,
                               .keys_of = keys_of,
                               .unused = section_unused,
                               .ctx = c};
        eilc_plant_class_of(c->plant_type)->read(&r);
    }
    if (type_ok && etype_ok)
        cfg_check_estimator_params(x, sec[CFG_S_ESTIMATOR], etype, c);

    cfg_values sampling, ilc, v;
    cfg_read_config_section(x, sec[CFG_S_SAMPLING], CFG_S_SAMPLING, c, NULL, "sampling", NULL,
                            &sampling);
    cfg_read_reference(x, sec[CFG_S_REFERENCE], c, file, cfg_value_of(&sampling, "N"));
    cfg_read_config_section(x, sec[CFG_S_ILC], CFG_S_ILC, c, NULL, "ilc", NULL, &ilc);
    cfg_read_config_section(x, sec[CFG_S_MONTECARLO], CFG_S_MONTECARLO, c, NULL, "montecarlo",
                            NULL, &v);
    cfg_read_cases(x, sec[CFG_S_CASES], sec[CFG_S_ILC], &ilc, c, etype, etype_ok, root->mark);
    cfg_values lg;
    cfg_read_config_section(x, sec[CFG_S_LOG], CFG_S_LOG, c, NULL, "log", NULL, &lg);
    cfg_read_log_columns(x, cfg_value_of(&lg, "columns")->node, &c->log);
    cfg_read_config_section(x, sec[CFG_S_OUTPUT], CFG_S_OUTPUT, c, NULL, "output", NULL, &v);
    if (!cfg_value_of(&v, "csv")->node && file) {
        /* results/<name of the configuration>.csv */
        char *csv = cfg_default_csv_path(file);
        if (!csv) {
            x->nomem = true;
        } else {
            free(c->csv_path);
            c->csv_path = csv;
        }
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Loading                                                                                     */

/* The whole file in a NUL-terminated buffer; NULL (and a message) on failure. Only a regular
 * file of at most MAX_FILE_BYTES is read (input.h): a FIFO would block, /dev/zero never
 * end; the limit holds while reading too, for a file that grows. */
static char *read_whole_file(cfg_ctx *x, const char *path, size_t *len)
{
    yt_mark at = {path, 0, 0};
    FILE *f;
    const char *kind;
    long long size;
    switch (eilc_input_open(path, MAX_FILE_BYTES, &f, &kind, &size)) {
    case EILC_INPUT_OK:
        break;
    case EILC_INPUT_CANNOT_OPEN:
        cfg_report_mark(x, at, NULL, NULL, "cannot open the configuration file: %s",
                        strerror(errno));
        return NULL;
    case EILC_INPUT_NOT_REGULAR:
        cfg_report_mark(x, at, NULL, NULL,
                        "cannot read the configuration file: it is %s, not a regular file", kind);
        return NULL;
    case EILC_INPUT_TOO_LARGE:
        cfg_report_mark(x, at, NULL, NULL,
                        "is %lld bytes, larger than %d MiB; not a configuration file", size,
                        MAX_FILE_BYTES >> 20);
        return NULL;
    }
    /* one byte past the limit is read, to tell a file of the limit from a larger one */
    const size_t most = (size_t)MAX_FILE_BYTES + 1;
    size_t n = 0, cap = 4096;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            size_t ncap = 2 * cap < most + 1 ? 2 * cap : most + 1;
            char *b = realloc(buf, ncap);
            if (!b) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (n >= most) {
            cfg_report_mark(x, at, NULL, NULL, "larger than %d MiB; not a configuration file",
                            MAX_FILE_BYTES >> 20);
            free(buf);
            fclose(f);
            return NULL;
        }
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
        const char *names[CFG_NSECTIONS];
        for (int i = 0; i < CFG_NSECTIONS; i++)
            names[i] = cfg_sections[i].name;
        char list[256];
        cfg_join_words(list, sizeof list, names, CFG_NSECTIONS);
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
    const yt_node *ptype = plant && plant->kind == YT_MAPPING ? cfg_find_key(plant, "type") : NULL;
    const char *want = ptype && ptype->kind == YT_SCALAR && !yt_is_null(ptype)
                           ? ptype->text
                           : eilc_plant_type_name((eilc_plant_type)0); /* the default */
    for (size_t i = 0; i < model->n; i++) {
        yt_node *k = model->pairs[i].key, *v = model->pairs[i].value;
        if (k->kind != YT_SCALAR || strcmp(k->text, "type") != 0)
            continue;
        cfg_record_origin(x, "model.type", v);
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
            cfg_apply_override(&x, root, overrides[i], origins[i]);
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

    if (x.nomem || x.n > 0)
        cfg_free_origins(x.origins, x.norigins);
    else {
        c->origins = x.origins;
        c->norigins = x.norigins;
    }
    if (x.nomem) {
        cfg_drop_messages(&x);
        eilc_config_free(c);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory while reading the configuration");
    }
    if (x.n > 0) {
        cfg_flush_messages(&x, err, path ? path : no_file);
        eilc_config_free(c);
        return EILC_ERR_CONFIG;
    }
    return EILC_OK;
}
