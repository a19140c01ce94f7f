/*
 * The configuration's rows (src/schema/cfg_key.h, src/config/cfg_keys.h) against what the
 * loader does, generated from the rows themselves so that a key added is tested without touching
 * this file:
 *   - the keys each section reader accepts are the table's, in its order (the allowed-keys
 *     list of an unknown-key message, for every section and plant type);
 *   - a file that sets every key of a plant type loads, and eilc_config_origin() tells for
 *     every key where it was given, as a message about it would start;
 *   - every key that enters the hash changes eilc_config_hash() when it changes (a --set with
 *     another valid value made from the key's type), and the keys marked CFG_UNHASHED do not;
 *   - the key tables of docs/configuration.md (and the integrator's in docs/architecture.md)
 *     are exactly what eilc_config_write_keys() prints.
 */
#include "testutil.h"

#include "config/cfg_keys.h"
#include "config/config.h"
#include "plants/plant.h"
#include "schema/cfg_rows.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The pages that show the keys tables, relative to the source folder. */
#define CONFIG_DOC "docs/configuration.md"
#define ARCH_DOC "docs/architecture.md"

/* The sizes of the LTI system every key is given with: all different, so that a key sized by
 * the wrong dimension is rejected. */
static int dim_of(int d)
{
    static const int dims[CFG_NDIMS] = {4, 1, 2, 3, 5}; /* nx, nu, ny, nz, nw */
    return d == CFG_D_NV ? dims[CFG_D_NY] : dims[d];    /* kf: v is on y */
}

static const int plants[] = {EILC_PLANT_FLEXIBLE_JOINT, EILC_PLANT_LTI};

/* The rows of plant type p (cfg_keys.h): the plant-independent ones, its own, the
 * estimators'. */
typedef struct {
    const cfg_key *k[CFG_ROWS_MAX];
    cfg_row_origin from[CFG_ROWS_MAX];
    size_t n;
} rows_t;

static rows_t rows_of(int p)
{
    rows_t r;
    r.n = cfg_rows_of(p, r.k, r.from, CFG_ROWS_MAX);
    return r;
}

/* Has plant type p key k? */
static bool applies(const cfg_key *k, int p)
{
    const rows_t r = rows_of(p);
    for (size_t i = 0; i < r.n; i++)
        if (r.k[i] == k)
            return true;
    return false;
}

/* ------------------------------------------------------------------------------------------ */
/* Values made from a key's type                                                               */

/* A rows x cols matrix as YAML rows: 0.5 on the diagonal, off it 0 (symmetric) or 0.1; entry
 * (0, 0) is `first`. */
static void matrix_text(char *out, size_t cap, int rows, int cols, double first, bool symmetric)
{
    size_t o = (size_t)snprintf(out, cap, "[");
    for (int i = 0; i < rows; i++) {
        o += (size_t)snprintf(out + o, cap - o, "%s[", i ? ", " : "");
        for (int j = 0; j < cols; j++) {
            double v = i == j ? 0.5 : symmetric ? 0 : 0.1;
            o += (size_t)snprintf(out + o, cap - o, "%s%g", j ? ", " : "", i + j == 0 ? first : v);
        }
        o += (size_t)snprintf(out + o, cap - o, "]");
    }
    snprintf(out + o, cap - o, "]");
}

/* n numbers: `first`, then 0.5. */
static void list_text(char *out, size_t cap, int n, double first)
{
    size_t o = (size_t)snprintf(out, cap, "[");
    for (int i = 0; i < n; i++)
        o += (size_t)snprintf(out + o, cap - o, "%s%g", i ? ", " : "", i ? 0.5 : first);
    snprintf(out + o, cap - o, "]");
}

/*
 * Value `which` of key k for plant type p as YAML: 0 the one the every-key file uses, 1, 2, ...
 * other valid values. false when there is no such value. Enumerations use their last name in
 * the file (identity weighting works with every estimator), the estimator its default, a key
 * written only when set its default.
 */
static bool value_text(const cfg_key *k, int p, int which, char *out, size_t cap)
{
    const double number = which == 0 ? 0.5 : 0.25;
    if (which > 1 && k->type != CFG_ENUM && k->type != CFG_ESTIMATOR_TYPE)
        return false;
    switch (k->type) {
    case CFG_DOUBLE:
    case CFG_WEIGHT:
    case CFG_AMPLITUDE:
    case CFG_GAIN:
        snprintf(out, cap, "%g", number);
        return true;
    case CFG_BOUND: { /* a lower bound below the upper one */
        const size_t len = strlen(k->key);
        const bool lower = len > 4 && strcmp(k->key + len - 4, "_min") == 0;
        snprintf(out, cap, "%g", lower ? -number : number);
        return true;
    }
    case CFG_INTEGER:
    case CFG_SEED: /* lo + 2: N = 4 leaves fir_length = 3 or 4 valid */
        snprintf(out, cap, "%lld", k->lo + 2 + which);
        return true;
    case CFG_LIST:
        list_text(out, cap, k->len, number);
        return true;
    case CFG_BOOL:
        snprintf(out, cap, "%s", which == 0 ? "true" : "false");
        return true;
    case CFG_ENUM: {
        /* a key written only when set (CFG_IF_SET: estimator.smoother) is given at its
         * default, its first name, since its others need particular estimators */
        if (k->flags & CFG_IF_SET) {
            if ((size_t)which >= k->nnames)
                return false;
            snprintf(out, cap, "%s", k->names[which]);
            return true;
        }
        size_t i = which == 0 ? k->nnames - 1 : (size_t)which - 1;
        if (which > 0 && i >= k->nnames - 1)
            return false;
        snprintf(out, cap, "%s", k->names[i]);
        return true;
    }
    case CFG_NAME:
        snprintf(out, cap, "\"%s\"", which == 0 ? "a" : "b");
        return true;
    case CFG_PATH:
    case CFG_OPT_PATH:
        snprintf(out, cap, "%s.csv", which == 0 ? "a" : "b");
        return true;
    case CFG_PLANT_TYPE:
    case CFG_MODEL_TYPE: /* the only valid value */
        if (which > 0)
            return false;
        snprintf(out, cap, "%s", eilc_plant_type_name(p));
        return true;
    case CFG_ESTIMATOR_TYPE: {
        eilc_estimator_type t[EILC_ESTIMATOR_COUNT];
        int n = eilc_plant_estimators(p, t, EILC_ESTIMATOR_COUNT);
        if (which >= n)
            return false;
        snprintf(out, cap, "%s", eilc_estimator_name(t[which]));
        return true;
    }
    case CFG_MATRIX:
        matrix_text(out, cap, dim_of(k->rdim), dim_of(k->cdim), number, false);
        return true;
    case CFG_SYMMETRIC:
        matrix_text(out, cap, dim_of(k->rdim), dim_of(k->rdim), number, true);
        return true;
    case CFG_VECTOR:
        list_text(out, cap, dim_of(k->rdim), number);
        return true;
    case CFG_CASES: /* the file has one case with every key; another list has two */
        if (which != 1)
            return false;
        snprintf(out, cap, "[{name: a}, {name: b}]");
        return true;
    case CFG_LOG_COLUMNS: /* a mapping: eilc's column name to the file's */
        snprintf(out, cap, "%s", which == 0 ? "{t: time_s, qm: enc_rad}" : "{u: ilc_ff}");
        return true;
    case CFG_FILE:
    case CFG_NOTE:
    case CFG_SPLICE:
    case CFG_CASE_ESTIMATOR:
    case CFG_MAPPING: /* its keys are given and tested one by one */
    case CFG_CUSTOM:  /* plant.type plugin's: tests/plugins */
        break;
    }
    return false;
}

/* What a message shows for a value written as text: a flow list as "[list of N]", a flow
 * mapping as "{mapping}". */
static void shown_text(char *out, size_t cap, const char *text)
{
    if (text[0] == '{') {
        snprintf(out, cap, "{mapping}");
        return;
    }
    if (text[0] != '[') {
        snprintf(out, cap, "%s", text);
        return;
    }
    int depth = 0, items = 1;
    for (const char *s = text; *s; s++) {
        depth += *s == '[' ? 1 : *s == ']' ? -1 : 0;
        items += depth == 1 && *s == ',';
    }
    snprintf(out, cap, "[list of %d]", items);
}

/* ------------------------------------------------------------------------------------------ */
/* A file with every key                                                                       */

typedef struct {
    char path[PATH_CAP];
    int line, column; ///< of the value
    char shown[520];
} given;

typedef struct {
    char *text;
    given keys[160];
    int n;
    int lines;
} every_key_file;

static void add_line(every_key_file *f, FILE *out, const char *prefix, const char *path,
                     const char *value)
{
    f->lines++;
    fprintf(out, "%s%s\n", prefix, value);
    if (!path)
        return;
    given *g = &f->keys[f->n++];
    snprintf(g->path, sizeof g->path, "%s", path);
    g->line = f->lines;
    g->column = (int)strlen(prefix) + 1;
    shown_text(g->shown, sizeof g->shown, value);
}

static bool in_file(const cfg_key *k, int p, const char *csv)
{
    if (!applies(k, p) || k->type == CFG_NOTE)
        return false;
    if (k->estimators || k->type == CFG_CASE_ESTIMATOR) /* tests/test_pf.c, test_est_keys */
        return false;
    if (k->laws && !(k->laws & (1u << EILC_LAW_NORM_OPTIMAL)))
        return false; /* the other laws' keys: test_config's test_law_keys */
    if (k->type == CFG_FILE)
        return csv != NULL;
    return !(csv && (k->flags & CFG_STEP)); /* not with reference.file */
}

/* The keys of mapping row k (a CFG_MAPPING) under `lead KEY:` at path ("ilc.constraints",
 * "cases[0].constraints"), each on its own line indented by `indent`. */
static void add_mapping(every_key_file *f, FILE *out, const rows_t *rows, const cfg_key *k, int p,
                        const char *lead, const char *indent, const char *path)
{
    char prefix[96], kpath[PATH_CAP], value[512];
    snprintf(prefix, sizeof prefix, "%s%s:", lead, k->key);
    add_line(f, out, prefix, NULL, "");
    for (size_t j = 0; j < rows->n; j++) {
        const cfg_key *sk = rows->k[j];
        if (sk->section != k->sub)
            continue;
        assert_true(value_text(sk, p, 0, value, sizeof value));
        snprintf(prefix, sizeof prefix, "%s%s: ", indent, sk->key);
        snprintf(kpath, sizeof kpath, "%s.%s", path, sk->key);
        add_line(f, out, prefix, kpath, value);
    }
}

/* Every key of plant type p (reference.file = csv instead of the step when csv is given). */
static void make_file(every_key_file *fp, int p, const char *csv)
{
    every_key_file f;
    memset(&f, 0, sizeof f);
    size_t len;
    FILE *out = open_memstream(&f.text, &len);
    assert_non_null(out);
    const rows_t rows = rows_of(p);
    for (int s = 0; s < CFG_NSECTIONS; s++) {
        bool header = false;
        for (size_t i = 0; i < rows.n; i++) {
            const cfg_key *k = rows.k[i];
            if (k->section != (cfg_section)s || !in_file(k, p, csv))
                continue;
            char path[PATH_CAP], prefix[96], value[512];
            if (!header)
                add_line(&f, out, cfg_sections[s].name, NULL, ":");
            header = true;
            if (k->type == CFG_CASES) {
                /* one case with every key of a case; the list is given at its first "-" */
                snprintf(f.keys[f.n].path, sizeof f.keys[f.n].path, "cases");
                f.keys[f.n].line = f.lines + 1;
                f.keys[f.n].column = 3;
                snprintf(f.keys[f.n].shown, sizeof f.keys[f.n].shown, "[list of 1]");
                f.n++;
                const char *lead = "  - ";
                for (size_t j = 0; j < rows.n; j++) {
                    const cfg_key *ck = rows.k[j];
                    if (ck->section != CFG_S_CASE || !in_file(ck, p, csv))
                        continue;
                    snprintf(path, sizeof path, "cases[0].%s", ck->key);
                    if (ck->type == CFG_MAPPING) {
                        add_mapping(&f, out, &rows, ck, p, lead, "      ", path);
                    } else {
                        assert_true(value_text(ck, p, 0, value, sizeof value));
                        snprintf(prefix, sizeof prefix, "%s%s: ", lead, ck->key);
                        add_line(&f, out, prefix, path, value);
                    }
                    lead = "    ";
                }
                continue;
            }
            cfg_key_path(path, sizeof path, k);
            if (k->type == CFG_MAPPING) {
                add_mapping(&f, out, &rows, k, p, "  ", "    ", path);
                continue;
            }
            if (k->type == CFG_FILE)
                snprintf(value, sizeof value, "%s", csv ? csv : "");
            else
                assert_true(value_text(k, p, 0, value, sizeof value));
            snprintf(prefix, sizeof prefix, "  %s: ", k->key);
            add_line(&f, out, prefix, path, value);
        }
    }
    fclose(out);
    *fp = f;
}

static void load_ok(eilc_config *c, const char *path, const char *const *ov, int nov)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_config_load(c, path, ov, nov, &err);
    if (st != EILC_OK)
        fail_msg("loading %s failed:\n%s", path, eilc_error_text(&err));
    eilc_error_free(&err);
}

/* The every-key file of p, written; its path (valid until the next tu_write_temp calls). */
static const char *write_file(int p, const char *csv, every_key_file *f)
{
    make_file(f, p, csv);
    return tu_write_temp("every_key.yaml", f->text);
}

/* A CSV with N rows of nz numbers for the every-key file, the first number `first`. */
static const char *write_csv(int p, const char *name, double first)
{
    const int nz = p == EILC_PLANT_LTI ? dim_of(CFG_D_NZ) : 1;
    const long N = cfg_schema_find(CFG_S_SAMPLING, p, "N")->lo + 2;
    char text[1024];
    size_t o = 0;
    for (long t = 0; t < N; t++)
        for (int i = 0; i < nz; i++)
            o += (size_t)snprintf(text + o, sizeof text - o, "%g%s", t + i == 0 ? first : 0.5,
                                  i + 1 < nz ? "," : "\n");
    static char paths[2][4200];
    char *path = paths[first != 0.5];
    snprintf(path, sizeof paths[0], "%s", tu_write_temp(name, text));
    return path;
}

/* ------------------------------------------------------------------------------------------ */
/* Tests                                                                                       */

/* The rows of each plant type: a section's rows together, keys unique in a section, `after`
 * names a key of its section, every key documented (here or by a note), no section fuller than
 * the readers' arrays (CFG_SECTION_MAX), the plant's estimator.type defaulting to the first
 * estimator it offers, the estimators' own keys into their own settings only. */
static void test_table_is_consistent(void **state)
{
    (void)state;
    for (int p = 0; p < EILC_PLANT_COUNT; p++) {
        const rows_t r = rows_of(p);
        assert_true(r.n < CFG_ROWS_MAX);
        for (int s = 0; s <= CFG_NSECTIONS; s++) {
            size_t n = 0;
            for (size_t i = 0; i < r.n; i++)
                n += r.k[i]->section == (cfg_section)s;
            if (n >= CFG_SECTION_MAX)
                fail_msg("%s has %zu keys for %s; CFG_SECTION_MAX is %d", cfg_sections[s].name,
                         n, eilc_plant_type_name(p), CFG_SECTION_MAX);
        }
        for (size_t i = 0; i < r.n; i++) {
            const cfg_key *k = r.k[i];
            char path[PATH_CAP];
            cfg_key_path(path, sizeof path, k);
            if (k->type == CFG_SPLICE)
                fail_msg("%s: a splice left in the rows", path);
            if (i > 0 && r.k[i - 1]->section != k->section)
                for (size_t j = 0; j + 1 < i; j++)
                    if (r.k[j]->section == k->section)
                        fail_msg("%s (%s): its section's rows are not together", path,
                                 eilc_plant_type_name(p));
            for (size_t j = 0; j < i; j++)
                if (r.k[j]->section == k->section && k->key && r.k[j]->key &&
                    !strcmp(r.k[j]->key, k->key))
                    fail_msg("%s (%s): declared twice", path, eilc_plant_type_name(p));
            if (k->after && !cfg_schema_find(k->section, p, k->after))
                fail_msg("%s: written after %s, which is not a key of its section", path,
                         k->after);
            if (!(k->flags & CFG_GROUPED) && (!k->help || !k->help[0]))
                fail_msg("%s: no meaning for the keys table", path);
            if ((k->type == CFG_WEIGHT || k->type == CFG_AMPLITUDE || k->type == CFG_CASES ||
                 k->type == CFG_NOTE || k->type == CFG_NAME || k->type == CFG_CUSTOM) &&
                !k->allowed)
                fail_msg("%s: its type needs the allowed values written out", path);
            if (r.from[i] == CFG_ROW_ESTIMATOR &&
                (k->base != CFG_IN_EST_OWN || !k->estimators || k->section != CFG_S_ESTIMATOR))
                fail_msg("%s: an estimator's key must be of the estimator section, into its own "
                         "settings, with its type's bit",
                         path);
            if (k->type == CFG_ESTIMATOR_TYPE &&
                strcmp(k->def, eilc_estimator_name(cfg_default_estimator(p))) != 0)
                fail_msg("%s (%s): default %s, but the first estimator it offers is %s", path,
                         eilc_plant_type_name(p), k->def,
                         eilc_estimator_name(cfg_default_estimator(p)));
        }
    }
    /* an estimator's own keys fit its settings struct */
    for (int e = 0; e < EILC_ESTIMATOR_COUNT; e++) {
        const eilc_estimator_ops *ops = eilc_estimator_get((eilc_estimator_type)e)->ops;
        assert_true(ops->own_size <= EILC_EST_OWN_MAX);
        for (size_t i = 0; i < ops->nkeys; i++) {
            assert_true(ops->keys[i].offset < ops->own_size);
            assert_int_equal(ops->keys[i].estimators, 1u << e);
        }
    }
}

/* A file with every key of each plant type loads, and every key's origin is where it was
 * written: "FILE:LINE:COL: key.path: VALUE", as a message about it starts; an override's is
 * "--set KEY=VALUE: key.path: VALUE". */
static void test_every_key_loads_with_its_origin(void **state)
{
    (void)state;
    for (size_t pi = 0; pi < sizeof plants / sizeof plants[0]; pi++)
        for (int with_file = 0; with_file < 2; with_file++) {
            const int p = plants[pi];
            const char *csv = with_file ? write_csv(p, "r.csv", 0.5) : NULL;
            every_key_file f;
            const char *path = write_file(p, csv, &f);
            eilc_config c;
            load_ok(&c, path, NULL, 0);
            for (int i = 0; i < f.n; i++) {
                char expect[4600];
                snprintf(expect, sizeof expect, "%s:%d:%d: %s: %s", path, f.keys[i].line,
                         f.keys[i].column, f.keys[i].path, f.keys[i].shown);
                const char *got = eilc_config_origin(&c, f.keys[i].path);
                if (!got || strcmp(got, expect) != 0)
                    fail_msg("origin of %s:\n  expected %s\n  got      %s\nin\n%s", f.keys[i].path,
                             expect, got ? got : "(none)", f.text);
            }
            assert_null(eilc_config_origin(&c, "no.such_key"));
            eilc_config_free(&c);

            const char *ov[] = {"ilc.lambda=2", "cases[0].Wu=[[0.5]]"};
            load_ok(&c, path, ov, 2);
            assert_string_equal(eilc_config_origin(&c, "ilc.lambda"),
                                "--set ilc.lambda=2: ilc.lambda: 2");
            assert_string_equal(eilc_config_origin(&c, "cases[0].Wu"),
                                "--set cases[0].Wu=[[0.5]]: cases[0].Wu: [list of 1]");
            eilc_config_free(&c);
            free(f.text);
        }
}

/* The keys a section accepts are the table's: the allowed-keys list of an unknown key, in
 * every section (an item of cases, the top level too) and for every plant type. */
static void test_section_keys_are_the_schema(void **state)
{
    (void)state;
    for (size_t pi = 0; pi < sizeof plants / sizeof plants[0]; pi++) {
        const int p = plants[pi];
        every_key_file f;
        const char *path = write_file(p, NULL, &f);
        char saved[4200];
        snprintf(saved, sizeof saved, "%s", path);
        for (int s = -1; s < CFG_NALLSECTIONS; s++) {
            const char *names[CFG_NSECTIONS + CFG_SECTION_MAX];
            size_t n;
            char ov[128];
            if (s < 0) { /* the top level */
                for (n = 0; n < CFG_NSECTIONS; n++)
                    names[n] = cfg_sections[n].name;
                snprintf(ov, sizeof ov, "zz_unknown=1");
            } else if (s == CFG_S_CASES) {
                continue; /* a list: its items are CFG_S_CASE */
            } else {
                n = cfg_section_names((cfg_section)s, p, names, CFG_SECTION_MAX);
                if (n == 0)
                    continue; /* no keys for this plant type (lti: controller) */
                snprintf(ov, sizeof ov, "%s.zz_unknown=1",
                         s == CFG_S_CASE ? "cases[0]" : cfg_sections[s].name);
            }
            char want[1024];
            size_t o = 0;
            for (size_t i = 0; i < n; i++)
                o += (size_t)snprintf(want + o, sizeof want - o, "%s%s", i ? ", " : "", names[i]);
            eilc_config c;
            eilc_error err = EILC_ERROR_INIT;
            const char *ovs[] = {ov};
            assert_int_equal(eilc_config_load(&c, saved, ovs, 1, &err), EILC_ERR_CONFIG);
            const char *msg = eilc_error_text(&err), *list = strstr(msg, "allowed keys");
            if (!list || !(list = strstr(list, ": ")))
                fail_msg("--set %s: no allowed keys in\n%s", ov, msg);
            list += 2;
            size_t len = strcspn(list, "\n");
            if (len != strlen(want) || strncmp(list, want, len) != 0)
                fail_msg("--set %s (%s): the reader allows\n  %.*s\nthe schema has\n  %s", ov,
                         eilc_plant_type_name(p), (int)len, list, want);
            eilc_error_free(&err);
        }
        free(f.text);
    }
}

/* Every key that enters the hash changes it when its value changes; the others do not. The
 * other value is the first of the key's alternatives that loads (an estimator needs a model
 * it can filter; stationary_kf does). plant.type and model.type have no other valid value in
 * the same file: the two plant types' files hash differently. */
static void test_hash_covers_every_key(void **state)
{
    (void)state;
    uint64_t first[2];
    for (size_t pi = 0; pi < sizeof plants / sizeof plants[0]; pi++)
        for (int with_file = 0; with_file < 2; with_file++) {
            const int p = plants[pi];
            const char *csv = with_file ? write_csv(p, "r.csv", 0.5) : NULL;
            every_key_file f;
            char path[4200];
            snprintf(path, sizeof path, "%s", write_file(p, csv, &f));
            eilc_config base;
            load_ok(&base, path, NULL, 0);
            const uint64_t h = eilc_config_hash(&base);
            eilc_config_free(&base);
            if (!with_file)
                first[pi] = h;
            int tested = 0;
            const rows_t rows = rows_of(p);
            for (size_t i = 0; i < rows.n; i++) {
                const cfg_key *k = rows.k[i];
                /* with the file: reference.file (the rest is tested without; N must be the
                 * file's number of rows there) */
                /* ilc.law: another law refuses the file's norm-optimal keys; constraints.method
                 * clip the file's output bounds (test_ilc_keys hashes both) */
                if (!in_file(k, p, csv) || k->type == CFG_PLANT_TYPE || k->type == CFG_MODEL_TYPE ||
                    k->type == CFG_MAPPING || (k->key && !strcmp(k->key, "law")) ||
                    (k->key && !strcmp(k->key, "method")) || (csv && k->type != CFG_FILE))
                    continue;
                char key[PATH_CAP], ov[PATH_CAP + 4400], value[4300];
                if (k->section == CFG_S_CASE)
                    snprintf(key, sizeof key, "cases[0].%s", k->key);
                else
                    cfg_key_path(key, sizeof key, k);
                bool loaded = false;
                for (int which = 1; !loaded; which++) {
                    if (k->type == CFG_FILE) {
                        if (which > 1)
                            break;
                        snprintf(value, sizeof value, "%s", write_csv(p, "other.csv", 0.25));
                    } else if (!value_text(k, p, which, value, sizeof value)) {
                        break;
                    }
                    snprintf(ov, sizeof ov, "%s=%s", key, value);
                    const char *ovs[] = {ov};
                    eilc_config c;
                    eilc_error err = EILC_ERROR_INIT;
                    if (eilc_config_load(&c, path, ovs, 1, &err) != EILC_OK) {
                        eilc_error_free(&err);
                        continue;
                    }
                    loaded = true;
                    const bool hashed = !(k->flags & CFG_UNHASHED);
                    if (hashed && eilc_config_hash(&c) == h)
                        fail_msg("--set %s (%s) does not change the hash", ov,
                                 eilc_plant_type_name(p));
                    if (!hashed && eilc_config_hash(&c) != h)
                        fail_msg("--set %s (%s) changes the hash, but %s is not hashed", ov,
                                 eilc_plant_type_name(p), key);
                    eilc_config_free(&c);
                }
                if (!loaded)
                    fail_msg("%s (%s): no other value from its type loads", key,
                             eilc_plant_type_name(p));
                tested++;
            }
            assert_true(csv ? tested == 1 : tested > 10);
            free(f.text);
        }
    assert_true(first[0] != first[1]);
}

/* The table of one section of docs/configuration.md (## TITLE): its first Markdown table,
 * whole. */
static char *doc_table(const char *doc, const char *title)
{
    const char *sec = strstr(doc, title);
    if (!sec)
        fail_msg(CONFIG_DOC " has no section %s", title);
    const char *end = strstr(sec + 1, "\n## ");
    const char *t = strstr(sec, "\n| key |");
    if (!t || (end && t > end))
        fail_msg(CONFIG_DOC ": no key table in %s", title);
    t++;
    const char *e = t;
    while (*e == '|') {
        e = strchr(e, '\n');
        e = e ? e + 1 : t + strlen(t);
    }
    char *table = malloc((size_t)(e - t) + 1);
    memcpy(table, t, (size_t)(e - t));
    table[e - t] = '\0';
    return table;
}

/* The tables of docs/configuration.md are what eilc_config_write_keys() prints: the first under
 * "Configuration reference", the LTI keys (from the line that introduces them) under "Linear
 * plants", the plugin keys under "Plugin plants"; the integrator's are in docs/architecture.md
 * (the example of a plant module). */
static void test_doc_tables_are_the_schema(void **state)
{
    (void)state;
    char *doc = tu_read_file(EILC_SOURCE_DIR "/" CONFIG_DOC);
    assert_non_null(doc);
    char *arch = tu_read_file(EILC_SOURCE_DIR "/" ARCH_DOC);
    assert_non_null(arch);
    char *keys = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&keys, &len);
    assert_non_null(f);
    assert_int_equal(eilc_config_write_keys(f), EILC_OK);
    fclose(f);
    char *split = strstr(keys, "\n\n");
    assert_non_null(split);
    split[1] = '\0'; /* keys: the first table; split + 2: the line and the LTI table */
    char *lti = split + 2;
    /* the plugin keys: the last part, from the line that introduces them, under "Plugin
     * plants" */
    char *psplit = strstr(lti, "\n\nWith `plant.type: plugin`");
    assert_non_null(psplit);
    psplit[1] = '\0';
    char *plugin = psplit + 2;
    /* the integrator's: the last part */
    char *isplit = strstr(plugin, "\n\nWith `plant.type: integrator`");
    assert_non_null(isplit);
    isplit[1] = '\0';
    const char *integrator = isplit + 2;
    if (!strstr(arch, integrator))
        fail_msg(ARCH_DOC " does not show the integrator's keys as "
                 "eilc_config_write_keys() prints them:\n%s",
                 integrator);
    const char *psec = strstr(doc, "\n## Plugin plants");
    assert_non_null(psec);
    const char *pat = strstr(psec, plugin), *pend = strstr(psec + 1, "\n## ");
    if (!pat || (pend && pat > pend))
        fail_msg(CONFIG_DOC "'s Plugin plants section does not show the plugin keys as "
                 "eilc_config_write_keys() prints them:\n%s",
                 plugin);
    char *first = doc_table(doc, "\n## Configuration reference");
    if (strcmp(first, keys) != 0)
        fail_msg(CONFIG_DOC "'s configuration table differs from eilc_config_write_keys():\n%s",
                 keys);
    const char *sec = strstr(doc, "\n## Linear plants");
    assert_non_null(sec);
    const char *at = strstr(sec, lti);
    const char *end = strstr(sec + 1, "\n## ");
    if (!at || (end && at > end))
        fail_msg(CONFIG_DOC "'s Linear plants section does not show the LTI keys as "
                 "eilc_config_write_keys() prints them:\n%s",
                 lti);
    free(first);
    free(keys);
    free(arch);
    free(doc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_is_consistent),
        cmocka_unit_test(test_every_key_loads_with_its_origin),
        cmocka_unit_test(test_section_keys_are_the_schema),
        cmocka_unit_test(test_hash_covers_every_key),
        cmocka_unit_test(test_doc_tables_are_the_schema),
    };
    return cmocka_run_group_tests_name("schema", tests, NULL, NULL);
}
