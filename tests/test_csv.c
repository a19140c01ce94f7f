/*
 * Case names in eilc's CSV files (csv.h, results.h, journal.h; issue 15): every name the loader
 * accepts is written so that the readers read it back, and every name it refuses is refused.
 *
 * A case name is 1..200 bytes of UTF-8 without control characters (cfg_base.c): C0 (tab, CR,
 * LF among them), DEL, C1 (NEL among them), LS and PS are refused, and so are NUL and the empty
 * name. Everything else is a name: leading and trailing blanks, a leading '#', quotes, commas,
 * backslashes, semicolons, non-ASCII letters, a no-break space, a BOM. A name beginning with
 * '#' was written unquoted, and the readers (resume, merge) took its rows for comments: merge
 * refused two valid shards and resume computed the runs it had again.
 *
 * The names tested are every string of 1 to 3 characters over an alphabet of one character of
 * each class (3 615 names), and names of 200 bytes; each through
 *   - eilc_csv_write_field and eilc_csv_split (and the tests' own splitter, tu_split_csv);
 *   - the results CSV (eilc_csv_write_results, eilc_csv_read_results) and the journal
 *     (eilc_journal_create, eilc_journal_read), every number read back bit for bit;
 * and a few of them through the binary: two shards merged equal the unsharded file, and
 * --resume of a file missing one run computes that run only.
 */
#include "testutil.h"

#include "config/config.h"
#include "base/csv.h"
#include "eilc/error.h"
#include "batch/journal.h"
#include "experiment/results.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BIN EILC_BINARY

/* One character of each class a name may hold, as UTF-8. */
static const char *const alphabet[] = {
    "#",  " ",  "\"", ",",  "'", "\\", ";",  "=", "a",
    "0",  "-",  ":",  "\xc3\xa9" /* é */, "\xc2\xa0" /* no-break space */,
    "\xef\xbb\xbf" /* BOM */,
};
enum { NALPHA = sizeof alphabet / sizeof alphabet[0] };

/* Names that look like something else to a reader, besides the generated ones. */
static const char *const special[] = {
    "case,run,iteration,rho,rmse,rmse_est", "# incomplete: 1 of 2 runs missing: case x run 1;",
    "# eilc journal: config-hash 0000000000000000, runs 0:1", "\"#\"", "\"\"\"\"", "nan",
    "1e308", "-0.5", "default", "case1", "  #  ",
};
enum { NSPECIAL = sizeof special / sizeof special[0] };

typedef struct {
    char **name;
    size_t n;
} name_list;

/* Add s unless it is there (case names are unique). */
static void add_name(name_list *l, const char *s)
{
    for (size_t i = 0; i < l->n; i++)
        if (!strcmp(l->name[i], s))
            return;
    l->name = realloc(l->name, (l->n + 1) * sizeof *l->name);
    assert_non_null(l->name);
    l->name[l->n] = strdup(s);
    assert_non_null(l->name[l->n]);
    l->n++;
}

/* Every string of 1..3 characters of the alphabet, the special names and 200-byte ones. */
static name_list all_names(void)
{
    name_list l = {NULL, 0};
    char s[64];
    for (int a = 0; a < NALPHA; a++) {
        snprintf(s, sizeof s, "%s", alphabet[a]);
        add_name(&l, s);
        for (int b = 0; b < NALPHA; b++) {
            snprintf(s, sizeof s, "%s%s", alphabet[a], alphabet[b]);
            add_name(&l, s);
            for (int c = 0; c < NALPHA; c++) {
                snprintf(s, sizeof s, "%s%s%s", alphabet[a], alphabet[b], alphabet[c]);
                add_name(&l, s);
            }
        }
    }
    for (int i = 0; i < NSPECIAL; i++)
        add_name(&l, special[i]);
    char longest[201];
    memset(longest, '"', 200); /* 200 quotes: 402 bytes written */
    longest[200] = '\0';
    add_name(&l, longest);
    longest[0] = '#';
    memset(longest + 1, ',', 199);
    add_name(&l, longest);
    return l;
}

static void free_names(name_list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->name[i]);
    free(l->name);
}

/* s as a YAML double-quoted scalar: quotes and backslashes escaped, non-ASCII as written. */
static void put_yaml_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* Write dir/names.yaml: a short experiment (N = 50, K = 2) with one case per name; its path
 * in a static buffer. */
static const char *write_cases(const char *dir, const char *const *names, size_t n)
{
    static char path[4200];
    snprintf(path, sizeof path, "%s/names.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("sampling: {N: 50}\nreference: {fir_length: 10}\nilc: {iterations: 2}\ncases:\n", f);
    for (size_t i = 0; i < n; i++) {
        fputs("  - name: ", f);
        put_yaml_string(f, names[i]);
        fputc('\n', f);
    }
    assert_int_equal(fclose(f), 0);
    return path;
}

/* The configuration of write_cases, loaded; the loader must accept every name. */
static void load_cases(eilc_config *c, const char *const *names, size_t n)
{
    const char *path = write_cases(tu_temp_dir(), names, n);
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_config_load(c, path, NULL, 0, &err);
    if (st != EILC_OK)
        fail_msg("the loader refused the names: %s", eilc_error_text(&err));
    assert_int_equal((size_t)c->ncases, n);
    for (size_t i = 0; i < n; i++)
        assert_string_equal(c->cases[i].name, names[i]);
    eilc_error_free(&err);
}

/* Results for runs [run0, run_end) of c with distinct values, every run done. */
static void fill_results(eilc_results *r, const eilc_config *c, long run0, long run_end)
{
    assert_int_equal(eilc_results_alloc(r, c, run0, run_end), EILC_OK);
    uint64_t seed = 0x9e3779b97f4a7c15u;
    for (int i = 0; i < r->ncases; i++)
        for (long m = run0; m < run_end; m++) {
            for (long k = 0; k < r->iterations; k++) {
                size_t j = eilc_results_index(r, i, m, k);
                r->rho[j] = k == 0 ? 100 : 100 * (1 + tu_uniform(&seed)) / 2;
                r->rmse[j] = 1 + tu_uniform(&seed);
                r->rmse_est[j] = 1e-300 * (1 + tu_uniform(&seed));
            }
            r->done[eilc_results_run(r, i, m)] = 1;
        }
}

/* b holds what a holds, bit for bit. */
static void assert_same_results(const eilc_results *a, const eilc_results *b)
{
    size_t n = (size_t)a->ncases * (size_t)a->runs;
    assert_memory_equal(a->done, b->done, n);
    n *= (size_t)a->iterations;
    assert_memory_equal(a->rho, b->rho, n * sizeof(double));
    assert_memory_equal(a->rmse, b->rmse, n * sizeof(double));
    assert_memory_equal(a->rmse_est, b->rmse_est, n * sizeof(double));
}

/* ------------------------------------------------------------------------------------------ */
/* Tests                                                                                       */

/* The names the loader refuses, one of each class: they never reach a CSV file. */
static void test_refused_names(void **state)
{
    (void)state;
    static const char *const refused[] = {
        "\"\"",       "\"a\\tb\"",   "\"\\t\"",     "\"a\\rb\"", "\"a\\nb\"", "\"\\x7f\"",
        "\"\\x01\"",  "\"\\u0085\"", "\"\\u0080\"", "\"\\u009f\"", "\"\\u2028\"", "\"\\u2029\"",
        "\"a\\0b\"",  "null",        "[a]",
    };
    for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "cases: [{name: %s}]\n", refused[i]);
        const char *path = tu_write_temp("refused.yaml", text);
        eilc_config c;
        eilc_error err = EILC_ERROR_INIT;
        if (eilc_config_load(&c, path, NULL, 0, &err) != EILC_ERR_CONFIG)
            fail_msg("the loader accepted the case name %s", refused[i]);
        if (!strstr(eilc_error_text(&err), "cases[0].name"))
            fail_msg("name %s: %s", refused[i], eilc_error_text(&err));
        eilc_error_free(&err);
    }
    /* 201 bytes */
    char text[512] = "cases: [{name: ";
    size_t o = strlen(text);
    memset(text + o, 'x', 201);
    snprintf(text + o + 201, sizeof text - o - 201, "}]\n");
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_config_load(&c, tu_write_temp("long.yaml", text), NULL, 0, &err),
                     EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "is 201 bytes long; a case name has at most 200"));
    eilc_error_free(&err);
}

/* Each name as the first, a middle and the last field of a line: the line does not begin with
 * '#', and eilc_csv_split and the tests' own splitter give the name back. */
static void test_field_round_trip(void **state)
{
    (void)state;
    name_list l = all_names();
    for (size_t i = 0; i < l.n; i++) {
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        assert_non_null(f);
        eilc_csv_write_field(f, l.name[i]);
        fputc(',', f);
        eilc_csv_write_field(f, l.name[i]);
        fputs(",3,", f);
        eilc_csv_write_field(f, l.name[i]);
        assert_int_equal(fclose(f), 0);
        if (text[0] == '#')
            fail_msg("name [%s] is written as a comment line: %s", l.name[i], text);
        char *copy = strdup(text);
        char *fld[8];
        assert_int_equal(eilc_csv_split(text, fld, 8), 4);
        assert_int_equal(tu_split_csv(copy, fld + 4, 4), 4);
        for (int j = 0; j < 8; j++)
            if (j % 4 != 2 && strcmp(fld[j], l.name[i]) != 0)
                fail_msg("name [%s] read back as [%s] (field %d)", l.name[i], fld[j], j % 4);
        free(copy);
        free(text);
    }
    free_names(&l);
}

/* Every name through the results CSV and the journal that resume and merge read. */
static void test_results_round_trip(void **state)
{
    (void)state;
    name_list l = all_names();
    eilc_config c;
    load_cases(&c, (const char *const *)l.name, l.n);
    eilc_results res;
    fill_results(&res, &c, 3, 5);
    const char *dir = tu_temp_dir();
    char path[4200];

    /* OUT.csv */
    snprintf(path, sizeof path, "%s/out.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(eilc_csv_write_results(f, &c, &res), EILC_OK);
    assert_int_equal(fclose(f), 0);
    eilc_results back;
    assert_int_equal(eilc_results_alloc(&back, &c, 3, 5), EILC_OK);
    eilc_csv_read_info info;
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_csv_read_results(path, &c, &back,
                                           EILC_CSV_STRICT_RANGE | EILC_CSV_NO_DUPLICATES, &info,
                                           &err);
    if (st != EILC_OK)
        fail_msg("reading the results back: %s", eilc_error_text(&err));
    assert_int_equal(info.runs, 2 * c.ncases);
    assert_int_equal(info.rows, 2 * 3 * c.ncases);
    assert_int_equal(info.partial_runs, 0);
    assert_same_results(&res, &back);
    /* a plain CSV: the header and the rows, no line a comment (a name that begins with '#'
     * is quoted) */
    char *text = tu_read_file(path);
    assert_non_null(text);
    long lines = 0;
    for (const char *q = text; *q; q = strchr(q, '\n') + 1) {
        assert_true(q[0] != '#');
        lines++;
    }
    assert_int_equal(lines, 1 + info.rows);
    free(text);
    eilc_results_free(&back);

    /* with runs missing: still the header and the rows only (the effective file says which
     * runs are missing); the reader reads every row */
    for (int i = 0; i < c.ncases; i += 2)
        res.done[eilc_results_run(&res, i, 4)] = 0;
    f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(eilc_csv_write_results(f, &c, &res), EILC_OK);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(eilc_results_alloc(&back, &c, 3, 5), EILC_OK);
    assert_int_equal(eilc_csv_read_results(path, &c, &back, 0, &info, &err), EILC_OK);
    assert_int_equal(info.runs, 2 * c.ncases - (c.ncases + 1) / 2);
    assert_memory_equal(back.done, res.done, (size_t)c.ncases * 2);
    eilc_results_free(&back);
    for (int i = 0; i < c.ncases; i++)
        res.done[eilc_results_run(&res, i, 4)] = 1;

    /* the journal OUT.csv.partial */
    snprintf(path, sizeof path, "%s/out.csv.partial", dir);
    eilc_journal j;
    assert_int_equal(eilc_journal_create(&j, path, &c, &res, &err), EILC_OK);
    eilc_journal_close(&j);
    assert_int_equal(eilc_results_alloc(&back, &c, 3, 5), EILC_OK);
    st = eilc_journal_read(path, &c, &back, &info, &err);
    if (st != EILC_OK)
        fail_msg("reading the journal back: %s", eilc_error_text(&err));
    assert_int_equal(info.runs, 2 * c.ncases);
    assert_same_results(&res, &back);
    eilc_results_free(&back);

    eilc_error_free(&err);
    eilc_results_free(&res);
    eilc_config_free(&c);
    free_names(&l);
}

/* The lines of path without those of case `name` run `run`; the count removed. */
static int drop_run(const char *path, const char *name, const char *run)
{
    char *text = tu_read_file(path);
    assert_non_null(text);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    int dropped = 0;
    for (char *line = text, *next; *line; line = next) {
        next = strchr(line, '\n');
        next = next ? next + 1 : line + strlen(line);
        char buf[1024], *fld[8];
        snprintf(buf, sizeof buf, "%.*s", (int)(next - line), line);
        if (tu_split_csv(buf, fld, 8) == 6 && !strcmp(fld[0], name) && !strcmp(fld[1], run)) {
            dropped++;
            continue;
        }
        fwrite(line, 1, (size_t)(next - line), f);
    }
    assert_int_equal(fclose(f), 0);
    free(text);
    return dropped;
}

/* Through the binary, with the names the issue and the readers care about: two shards merge to
 * the unsharded file, and --resume of a file missing one run keeps the other 13. */
static void test_merge_and_resume(void **state)
{
    (void)state;
    static const char *const names[] = {"#1", "# incomplete: 1 of 2 runs missing", " lead",
                                        "trail ", "a,b", "q\"uote", "#"};
    const size_t n = sizeof names / sizeof names[0];
    char dir[2048];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    write_cases(dir, names, n);
    char out[8192];
    int st = tu_run(out, sizeof out,
                    "cd '%s' && '%s' run names.yaml --runs 2 -q -o full.csv && "
                    "'%s' run names.yaml --runs 0:1 -q -o s0.csv && "
                    "'%s' run names.yaml --runs 1:2 -q -o s1.csv && "
                    "'%s' merge -q -o merged.csv s0.csv s1.csv && cmp full.csv merged.csv",
                    dir, BIN, BIN, BIN, BIN);
    if (st != 0)
        fail_msg("shards and merge (exit %d): %s", st, out);

    /* resume: r.csv is full.csv without run 1 of the last case */
    st = tu_run(out, sizeof out,
                "cd '%s' && cp full.csv r.csv && cp full.effective.yaml r.effective.yaml", dir);
    assert_int_equal(st, 0);
    char r[4300];
    snprintf(r, sizeof r, "%s/r.csv", dir);
    assert_int_equal(drop_run(r, names[n - 1], "1"), 3);
    /* what an interrupted run leaves: the effective file describes the CSV as it is */
    char reff[4300];
    snprintf(reff, sizeof reff, "%s/r.effective.yaml", dir);
    assert_int_equal(tu_restate_csv(r, reff, "# incomplete: 1 of 14 runs missing"), 0);
    st = tu_run(out, sizeof out, "cd '%s' && '%s' run names.yaml --runs 2 --resume -o r.csv", dir,
                BIN);
    if (st != 0)
        fail_msg("resume (exit %d): %s", st, out);
    if (!strstr(out, "--resume: 13 of 14 case-runs already complete"))
        fail_msg("resume did not keep the 13 complete runs: %s", out);
    st = tu_run(out, sizeof out, "cd '%s' && cmp full.csv r.csv", dir);
    if (st != 0)
        fail_msg("the resumed file differs: %s", out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refused_names),
        cmocka_unit_test(test_field_round_trip),
        cmocka_unit_test(test_results_round_trip),
        cmocka_unit_test(test_merge_and_resume),
    };
    return cmocka_run_group_tests_name("csv", tests, NULL, NULL);
}
