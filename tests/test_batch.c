/* The batch around the experiment, in process (journal.h):
 * - the journal written run by run, in any completion order, reads back to the same table, bit
 *   for bit (%.17g), with the header's hash and run range; a torn last line is ignored (its run
 *   is not done), and another configuration's journal is refused with both hashes named. */
#include "testutil.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "eilc/config.h"
#include "eilc/journal.h"
#include "eilc/results.h"

#define MSD EILC_SOURCE_DIR "/configs/mass_spring_damper.yaml"

/* A small LTI experiment: 2 cases (one name that needs quoting), 3 runs of N = 100, K = 2. */
static const char *const tiny[] = {
    "sampling.N=100", "ilc.iterations=2", "montecarlo.runs=3",
    "cases=[{name: kf, Wu: 0.01, lambda: 0.1}, "
    "{name: 'kf, \"identity\"', Wu: 0.01, lambda: 0.1, weighting: identity}]"};
#define NTINY ((int)(sizeof tiny / sizeof tiny[0]))

static void load(eilc_config *cfg, const char *const *extra, int nextra)
{
    const char *ov[16];
    int n = 0;
    for (int i = 0; i < NTINY; i++)
        ov[n++] = tiny[i];
    for (int i = 0; i < nextra; i++)
        ov[n++] = extra[i];
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_config_load(cfg, MSD, ov, n, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    eilc_error_free(&err);
}

/* Numbers that only %.17g brings back: thirds, tiny, huge and subnormal values. */
static double value(int c, long m, long k, int which)
{
    double x = (double)(1 + c * 100 + m * 10 + k) / 3.0;
    switch (which) {
    case 0:
        return k == 0 ? 100.0 : x; /* rho_0 is written as 100 */
    case 1:
        return x * 1e-300;
    default:
        return m == 1 ? 4.9406564584124654e-324 * (double)(k + 1) : x * 1e300;
    }
}

static void fill_run(eilc_results *res, int c, long m)
{
    for (long k = 0; k < res->iterations; k++) {
        size_t i = eilc_results_index(res, c, m, k);
        res->rho[i] = value(c, m, k, 0);
        res->rmse[i] = value(c, m, k, 1);
        res->rmse_est[i] = value(c, m, k, 2);
    }
    res->done[eilc_results_run(res, c, m)] = 1;
}

/* a and b hold the same runs with bit-identical numbers */
static void same_table(const eilc_results *a, const eilc_results *b)
{
    assert_int_equal(a->ncases, b->ncases);
    assert_int_equal(a->run0, b->run0);
    assert_int_equal(a->runs, b->runs);
    assert_int_equal(a->iterations, b->iterations);
    for (int c = 0; c < a->ncases; c++)
        for (long m = a->run0; m < a->run0 + a->runs; m++) {
            size_t r = eilc_results_run(a, c, m);
            if (a->done[r] != b->done[r])
                fail_msg("case %d run %ld: done %d vs %d", c, m, a->done[r], b->done[r]);
            if (!a->done[r])
                continue;
            size_t i = eilc_results_index(a, c, m, 0);
            size_t n = sizeof(double) * (size_t)a->iterations;
            if (memcmp(a->rho + i, b->rho + i, n) || memcmp(a->rmse + i, b->rmse + i, n) ||
                memcmp(a->rmse_est + i, b->rmse_est + i, n))
                fail_msg("case %d run %ld: the numbers differ", c, m);
        }
}

static char *path_in(const char *dir, const char *name)
{
    static char slots[8][4200];
    static int next;
    char *p = slots[next++ % 8];
    snprintf(p, 4200, "%s/%s", dir, name);
    return p;
}

/* What most tests start from: the tiny configuration, two empty tables of its runs, an error and
 * a fresh folder. */
typedef struct {
    eilc_config cfg;
    eilc_results a, b;
    eilc_error err;
    char dir[4096];
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    assert_non_null(fx);
    load(&fx->cfg, NULL, 0);
    assert_int_equal(eilc_results_alloc(&fx->a, &fx->cfg, 0, fx->cfg.runs), EILC_OK);
    assert_int_equal(eilc_results_alloc(&fx->b, &fx->cfg, 0, fx->cfg.runs), EILC_OK);
    snprintf(fx->dir, sizeof fx->dir, "%s", tu_temp_dir());
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    char out[256];
    tu_run(out, sizeof out, "rm -rf '%s'", fx->dir);
    eilc_results_free(&fx->a);
    eilc_results_free(&fx->b);
    eilc_config_free(&fx->cfg);
    eilc_error_free(&fx->err);
    free(fx);
    return 0;
}

/* ---- the journal ---------------------------------------------------------------------------- */

/* Runs completed in any order, some before the journal was started: the journal reads back to
 * the same table, and its header states the configuration's hash and the run range. */
/* Start a journal at dir/name for fx->cfg with the runs fx->a holds, then append the runs
 * order[0..n) in that order (filled first, as the experiment completes them). */
static const char *journal_of(fixture *fx, const char *name, const int (*order)[2], int n)
{
    const char *path = path_in(fx->dir, name);
    eilc_journal j;
    if (eilc_journal_create(&j, path, &fx->cfg, &fx->a, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    for (int i = 0; i < n; i++) {
        fill_run(&fx->a, order[i][0], order[i][1]);
        assert_int_equal(
            eilc_journal_append(&j, &fx->cfg, &fx->a, order[i][0], order[i][1], &fx->err),
            EILC_OK);
    }
    eilc_journal_close(&j);
    return path;
}

static void test_journal_round_trip(void **state)
{
    fixture *fx = *state;
    fill_run(&fx->a, 1, 1); /* done before the journal starts: written with its header */
    const int order[][2] = {{1, 2}, {0, 0}, {1, 0}, {0, 2}};
    const char *path = journal_of(fx, "out.csv.partial", order, 4);

    eilc_journal_header h;
    assert_true(eilc_journal_read_header(path, &h));
    assert_true(h.hash == eilc_config_hash(&fx->cfg));
    assert_int_equal(h.run0, 0);
    assert_int_equal(h.run_end, 3);
    eilc_csv_read_info info;
    if (eilc_journal_read(path, &fx->cfg, &fx->b, &info, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    assert_int_equal(info.runs, 5);
    assert_int_equal(info.rows, 5 * 3);
    assert_int_equal(info.partial_runs, 0);
    same_table(&fx->a, &fx->b);
    assert_int_equal(eilc_results_missing(&fx->b), 1); /* case 0 run 1 */
}

/* A last line cut in the middle of its last number (a crash mid-write): that run is not done;
 * the others read back exactly. */
static void test_journal_torn_last_line(void **state)
{
    fixture *fx = *state;
    const int order[][2] = {{0, 1}, {1, 2}};
    const char *path = journal_of(fx, "j.partial", order, 2);
    char *text = tu_read_file(path);
    assert_non_null(text);
    size_t len = strlen(text);
    free(text);
    assert_int_equal(truncate(path, (off_t)len - 5), 0); /* into the last rmse_est */

    eilc_csv_read_info info;
    if (eilc_journal_read(path, &fx->cfg, &fx->b, &info, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    assert_int_equal(info.runs, 1);
    assert_int_equal(info.partial_runs, 1);
    fx->a.done[eilc_results_run(&fx->a, 1, 2)] = 0; /* what survives */
    same_table(&fx->a, &fx->b);
}

/* Another configuration's journal (another seed) is refused, naming both hashes. */
static void test_journal_of_another_configuration(void **state)
{
    fixture *fx = *state;
    eilc_config other;
    const char *seed[] = {"montecarlo.seed=2"};
    load(&other, seed, 1);
    fill_run(&fx->a, 0, 0);
    const char *path = path_in(fx->dir, "j.partial");
    eilc_journal j;
    assert_int_equal(eilc_journal_create(&j, path, &other, &fx->a, &fx->err), EILC_OK);
    eilc_journal_close(&j);

    eilc_csv_read_info info;
    assert_int_equal(eilc_journal_read(path, &fx->cfg, &fx->b, &info, &fx->err),
                     EILC_ERR_CONFIG);
    char want[512];
    snprintf(want, sizeof want,
             "%s was written for another configuration (hash %016" PRIx64
             ", this one is %016" PRIx64 ")",
             path, eilc_config_hash(&other), eilc_config_hash(&fx->cfg));
    assert_string_equal(eilc_error_text(&fx->err), want);
    assert_int_equal(eilc_results_missing(&fx->b), fx->b.ncases * fx->b.runs);
    eilc_config_free(&other);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_journal_round_trip, setup, teardown),
        cmocka_unit_test_setup_teardown(test_journal_torn_last_line, setup, teardown),
        cmocka_unit_test_setup_teardown(test_journal_of_another_configuration, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
