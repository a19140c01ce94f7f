/* The batch around the experiment, in process (journal.h, batch.h):
 * - the journal written run by run, in any completion order, reads back to the same table, bit
 *   for bit (%.17g), with the header's hash and run range; a torn last line is ignored (its run
 *   is not done), and another configuration's journal is refused with both hashes named;
 * - the results file is in the stable order (cases, runs, iterations) whatever the order in
 *   which the runs completed, with the `# incomplete:` trailer when runs are missing; a shard's
 *   effective file says which runs it holds; the traces are committed only when complete;
 * - a batch resumed from a journal and an incomplete OUT.csv computes only the missing runs and
 *   ends with the table and the file of an uninterrupted batch, byte for byte; --resume refuses
 *   another configuration's journal or OUT.csv, with the message, writing nothing;
 * - a batch resumed with traces computes a complete run 0 again: its journal holds it once and
 *   reads back (it used to hold it twice, and the next --resume was refused);
 * - the memory check: the sum of what each part allocates, compared with an injected figure,
 *   refused with the bytes named;
 * - the traces of run 0 joined in case order when the cases complete out of order;
 * - shards merged (in any order) into the unsharded file, byte for byte; merge refuses a gap
 *   (naming it), an overlap, an incomplete shard, another configuration, a hand-edited hash and
 *   a shard without its configuration, writing nothing;
 * - the outputs (issue 15): a second batch on the output of an open one is refused, naming this
 *   process; no output may be another output or an input, also by another spelling of a path
 *   not there yet; a FIFO is no output; what a dead writer left under temporary names of an
 *   output is removed, and nothing else; the outputs are written as a pair, and say so. */
#include "testutil.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/atomic.h"

#include "batch/batch.h"
#include "config/config.h"
#include "experiment/experiment.h"
#include "batch/journal.h"
#include "batch/merge.h"
#include "experiment/results.h"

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
    /* (1, 1) and (0, 0) come again (a run 0 recomputed for its traces): written once */
    const int order[][2] = {{1, 2}, {0, 0}, {1, 0}, {1, 1}, {0, 2}, {0, 0}};
    const char *path = journal_of(fx, "out.csv.partial", order, 6);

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

/* ---- the outputs ------------------------------------------------------------------------------ */

static void set_output(eilc_config *cfg, const char *path)
{
    free(cfg->csv_path);
    cfg->csv_path = strdup(path);
    assert_non_null(cfg->csv_path);
}

/* The (case, run, iteration) of every row of a results file, in file order, must be cases in
 * the configuration's order, then runs, then iterations, over the runs res holds; returns the
 * text after the last row. */
static const char *expect_stable_order(const char *text, const eilc_config *cfg,
                                       const eilc_results *res)
{
    const char *p = strchr(text, '\n');
    assert_non_null(p);
    p++;
    for (int c = 0; c < res->ncases; c++)
        for (long m = res->run0; m < res->run0 + res->runs; m++) {
            if (!res->done[eilc_results_run(res, c, m)])
                continue;
            for (long k = 0; k < res->iterations; k++) {
                char line[1024], *f[8];
                size_t len = strcspn(p, "\n");
                snprintf(line, sizeof line, "%.*s", (int)len, p);
                if (tu_split_csv(line, f, 8) != 6)
                    fail_msg("not a row: '%s'", line);
                if (strcmp(f[0], cfg->cases[c].name) || atol(f[1]) != m || atol(f[2]) != k)
                    fail_msg("row '%.*s', expected case '%s' run %ld iteration %ld", (int)len, p,
                             cfg->cases[c].name, m, k);
                p += len + 1;
            }
        }
    return p;
}

/* Runs completed in a scrambled order (through the journal) give the file of the table filled in
 * order, byte for byte; the rows are in the stable order; a missing run is named in the
 * trailer. */
static void test_output_order_does_not_depend_on_completion(void **state)
{
    fixture *fx = *state;
    const int order[][2] = {{1, 2}, {0, 1}, {1, 0}, {0, 2}, {0, 0}};
    const char *journal = journal_of(fx, "j.partial", order, 5);
    eilc_csv_read_info info;
    assert_int_equal(eilc_journal_read(journal, &fx->cfg, &fx->b, &info, &fx->err), EILC_OK);
    for (int c = 0; c < 2; c++) /* the same runs, in order */
        for (long m = 0; m < 3; m++)
            if (!(c == 1 && m == 1))
                fill_run(&fx->b, c, m);
    set_output(&fx->cfg, path_in(fx->dir, "a.csv"));
    assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &fx->a, path_in(fx->dir, "a.eff.yaml"),
                                              NULL, false, NULL, &fx->err),
                     EILC_OK);
    set_output(&fx->cfg, path_in(fx->dir, "b.csv"));
    assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &fx->b, path_in(fx->dir, "b.eff.yaml"),
                                              NULL, false, NULL, &fx->err),
                     EILC_OK);
    char *a = tu_read_file(path_in(fx->dir, "a.csv")), *b = tu_read_file(path_in(fx->dir, "b.csv"));
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    assert_memory_equal(a, EILC_CSV_HEADER "\n", strlen(EILC_CSV_HEADER) + 1);
    /* a plain CSV: the rows, then nothing */
    assert_string_equal(expect_stable_order(a, &fx->cfg, &fx->a), "");
    /* the effective file ends with what the CSV is: its digest (sha256sum's, computed apart
     * from eilc), its size and the run missing */
    char want[512], sum[256];
    assert_int_equal(tu_run(sum, sizeof sum, "sha256sum < '%s' | cut -d' ' -f1",
                            path_in(fx->dir, "a.csv")),
                     0);
    sum[strcspn(sum, "\n")] = '\0';
    assert_int_equal(strlen(sum), 64);
    snprintf(want, sizeof want,
             "\n# csv-sha256: %s\n# csv-bytes: %zu\n"
             "# incomplete: 1 of 6 runs missing: case \"kf, \"\"identity\"\"\" run 1;\n",
             sum, strlen(a));
    char *eff = tu_read_file(path_in(fx->dir, "a.eff.yaml"));
    assert_non_null(eff);
    assert_true(strlen(eff) > strlen(want));
    assert_string_equal(eff + strlen(eff) - strlen(want), want);
    eilc_batch_stated es;
    assert_true(eilc_batch_read_stated(path_in(fx->dir, "a.eff.yaml"), &es));
    assert_true(es.has_digest);
    assert_int_equal(es.complete, 0);
    assert_true(es.hash == eilc_config_hash(&fx->cfg));
    assert_int_equal(eilc_batch_check_pair(path_in(fx->dir, "a.csv"), path_in(fx->dir, "a.eff.yaml"),
                                           &es, &fx->err),
                     EILC_OK);
    free(eff);
    free(a);
    free(b);
}

/* A shard's effective file ends with the runs it holds; the traces are committed only when the
 * batch is complete, and never left under a temporary name. */
static void test_outputs_of_a_shard(void **state)
{
    fixture *fx = *state;
    eilc_results shard;
    assert_int_equal(eilc_results_alloc(&shard, &fx->cfg, 1, 3), EILC_OK);
    for (int c = 0; c < 2; c++)
        for (long m = 1; m < 3; m++)
            fill_run(&shard, c, m);
    set_output(&fx->cfg, path_in(fx->dir, "s.csv"));
    for (int complete = 0; complete < 2; complete++) {
        eilc_atomic_file traj;
        assert_int_equal(eilc_atomic_open(&traj, path_in(fx->dir, "t.csv"), &fx->err), EILC_OK);
        fputs("case,iteration,t,time_s,r,u,z,z_hat,var_z\n", traj.f);
        assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &shard, path_in(fx->dir, "s.eff.yaml"),
                                                  &traj, complete, NULL, &fx->err),
                         EILC_OK);
        assert_null(traj.f);
        assert_int_equal(access(path_in(fx->dir, "t.csv"), F_OK), complete ? 0 : -1);
    }
    char out[4096];
    assert_int_equal(tu_run(out, sizeof out, "ls -A '%s'", fx->dir), 0);
    assert_null(strstr(out, ".tmp.")); /* no temporary file left */
    char *eff = tu_read_file(path_in(fx->dir, "s.eff.yaml"));
    assert_non_null(eff);
    char want[4400];
    /* the shard's line, then the CSV's digest, its size, complete (4 case-runs) */
    snprintf(want, sizeof want,
             "\n# %s holds runs 1..2 of this configuration (--runs 1:3)\n# csv-sha256: ",
             path_in(fx->dir, "s.csv"));
    const char *shard_line = strstr(eff, want);
    assert_non_null(shard_line);
    assert_non_null(strstr(shard_line, "\n# csv-bytes: "));
    const char *end = "\n# complete: 4 runs\n";
    assert_string_equal(eff + strlen(eff) - strlen(end), end);
    assert_true(eilc_batch_stated_hash(path_in(fx->dir, "s.eff.yaml")) ==
                eilc_config_hash(&fx->cfg));
    char *csv = tu_read_file(path_in(fx->dir, "s.csv"));
    assert_non_null(csv);
    assert_string_equal(expect_stable_order(csv, &fx->cfg, &shard), "");
    free(csv);
    free(eff);
    eilc_results_free(&shard);
}

/* ---- a batch: run, resume ----------------------------------------------------------------------- */

typedef struct {
    char text[4096];
} notes;

static void take_note(void *ctx, const char *text)
{
    notes *n = ctx;
    size_t used = strlen(n->text);
    snprintf(n->text + used, sizeof n->text - used, "%s\n", text);
}

/* Open a batch of fx->cfg on dir/name (asserting success) with the given settings. */
static eilc_batch *open_batch(fixture *fx, eilc_prepared *prep, const char *name,
                              eilc_batch_settings *set)
{
    set_output(&fx->cfg, path_in(fx->dir, name));
    eilc_batch *b = NULL;
    eilc_error_clear(&fx->err);
    if (eilc_batch_open(&b, prep, set, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    return b;
}

static void run_and_finish(fixture *fx, eilc_batch *b)
{
    if (eilc_batch_run(b, NULL, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    if (eilc_batch_finish(b, true, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
}

/* Copy run (c, m) from src into dst and mark it done. */
static void copy_run(eilc_results *dst, const eilc_results *src, int c, long m)
{
    size_t i = eilc_results_index(src, c, m, 0), n = sizeof(double) * (size_t)src->iterations;
    memcpy(dst->rho + i, src->rho + i, n);
    memcpy(dst->rmse + i, src->rmse + i, n);
    memcpy(dst->rmse_est + i, src->rmse_est + i, n);
    dst->done[eilc_results_run(dst, c, m)] = 1;
}

/* An interrupted batch: two runs in an incomplete OUT.csv, two more in its journal, the second
 * of which torn in its last row. --resume keeps the three complete runs, computes the other
 * three and writes the uninterrupted file, byte for byte; the journal is then removed. */
static void test_resume_equals_uninterrupted(void **state)
{
    fixture *fx = *state;
    eilc_prepared *prep;
    assert_int_equal(eilc_experiment_prepare(&fx->cfg, &prep, &fx->err), EILC_OK);
    eilc_batch_settings set = {.jobs = 2};
    eilc_batch *full = open_batch(fx, prep, "full.csv", &set);
    run_and_finish(fx, full);
    const eilc_results *want = eilc_batch_results(full);
    assert_int_equal(eilc_results_missing(want), 0);
    assert_int_equal(eilc_batch_summarize(full).computed, 6);
    assert_int_equal(eilc_batch_summarize(full).trials, 6 * 3);

    /* what the interrupted batch left: part.csv (+ effective) and its journal */
    copy_run(&fx->a, want, 0, 0);
    copy_run(&fx->a, want, 1, 2);
    set_output(&fx->cfg, path_in(fx->dir, "part.csv"));
    assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &fx->a,
                                              path_in(fx->dir, "part.effective.yaml"), NULL,
                                              false, NULL, &fx->err),
                     EILC_OK);
    memset(fx->a.done, 0, 6);
    eilc_journal j;
    assert_int_equal(
        eilc_journal_create(&j, path_in(fx->dir, "part.csv.partial"), &fx->cfg, &fx->a, &fx->err),
        EILC_OK);
    copy_run(&fx->a, want, 0, 1);
    assert_int_equal(eilc_journal_append(&j, &fx->cfg, &fx->a, 0, 1, &fx->err), EILC_OK);
    copy_run(&fx->a, want, 1, 1);
    assert_int_equal(eilc_journal_append(&j, &fx->cfg, &fx->a, 1, 1, &fx->err), EILC_OK);
    eilc_journal_close(&j);
    char *text = tu_read_file(path_in(fx->dir, "part.csv.partial"));
    assert_int_equal(truncate(path_in(fx->dir, "part.csv.partial"), (off_t)strlen(text) - 3), 0);
    free(text);

    notes said = {""};
    eilc_batch_settings again = {.jobs = 2, .resume = true, .note = take_note, .note_ctx = &said};
    eilc_batch *b = open_batch(fx, prep, "part.csv", &again);
    assert_string_equal(said.text, "--resume: 3 of 6 case-runs already complete\n");
    assert_int_equal(eilc_results_missing(eilc_batch_results(b)), 3);
    run_and_finish(fx, b);
    same_table(want, eilc_batch_results(b));
    eilc_batch_summary sum = eilc_batch_summarize(b);
    assert_int_equal(sum.computed, 3);
    assert_int_equal(sum.missing, 0);
    assert_false(sum.journal_kept);
    char *x = tu_read_file(path_in(fx->dir, "full.csv")), *y = tu_read_file(path_in(fx->dir, "part.csv"));
    assert_non_null(x);
    assert_non_null(y);
    assert_string_equal(x, y);
    free(x);
    free(y);
    assert_int_equal(access(path_in(fx->dir, "part.csv.partial"), F_OK), -1);

    /* resuming the complete file computes nothing */
    eilc_batch_free(b);
    said.text[0] = '\0';
    eilc_batch *done = open_batch(fx, prep, "part.csv", &again);
    assert_string_equal(said.text, "--resume: 6 of 6 case-runs already complete\n");
    run_and_finish(fx, done);
    assert_int_equal(eilc_batch_summarize(done).computed, 0);
    eilc_batch_free(done);
    eilc_batch_free(full);
    eilc_experiment_prepared_free(prep);
}

/* A resumed batch with traces: run 0, complete in OUT.csv, is computed again for its traces. The
 * journal (what a crash would leave) holds it once and reads back to the complete table; the
 * file and the traces are those of an uninterrupted batch. */
static void test_resume_with_traces_journals_run_0_once(void **state)
{
    fixture *fx = *state;
    eilc_prepared *prep;
    assert_int_equal(eilc_experiment_prepare(&fx->cfg, &prep, &fx->err), EILC_OK);
    fx->cfg.trajectories_path = strdup(path_in(fx->dir, "full.traj.csv"));
    eilc_batch_settings set = {.jobs = 2};
    eilc_batch *full = open_batch(fx, prep, "full.csv", &set);
    run_and_finish(fx, full);
    copy_run(&fx->a, eilc_batch_results(full), 0, 0);
    copy_run(&fx->a, eilc_batch_results(full), 1, 0);
    set_output(&fx->cfg, path_in(fx->dir, "r.csv"));
    assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &fx->a,
                                              path_in(fx->dir, "r.effective.yaml"), NULL, false, NULL,
                                              &fx->err),
                     EILC_OK);

    free(fx->cfg.trajectories_path);
    fx->cfg.trajectories_path = strdup(path_in(fx->dir, "r.traj.csv"));
    set.resume = true;
    eilc_batch *b = open_batch(fx, prep, "r.csv", &set);
    if (eilc_batch_run(b, NULL, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    const char *journal = eilc_batch_files(b)->journal;
    char *text = tu_read_file(journal);
    assert_non_null(text);
    const char *first = strstr(text, "\nkf,0,0,");
    assert_non_null(first);
    assert_null(strstr(first + 1, "\nkf,0,0,"));
    free(text);
    eilc_csv_read_info info;
    if (eilc_journal_read(journal, &fx->cfg, &fx->b, &info, &fx->err) != EILC_OK)
        fail_msg("the journal does not read back: %s", eilc_error_text(&fx->err));
    same_table(eilc_batch_results(full), &fx->b);
    if (eilc_batch_finish(b, true, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    const char *pairs[][2] = {{"full.csv", "r.csv"}, {"full.traj.csv", "r.traj.csv"}};
    for (int i = 0; i < 2; i++) {
        char *x = tu_read_file(path_in(fx->dir, pairs[i][0]));
        char *y = tu_read_file(path_in(fx->dir, pairs[i][1]));
        assert_non_null(x);
        assert_non_null(y);
        assert_string_equal(x, y);
        free(x);
        free(y);
    }
    eilc_batch_free(b);
    eilc_batch_free(full);
    eilc_experiment_prepared_free(prep);
}

/* --resume on another configuration's journal, or on an OUT.csv whose effective file states
 * another hash: refused (a configuration error) with the message; nothing is written. */
static void test_resume_refuses_another_configuration(void **state)
{
    fixture *fx = *state;
    eilc_config other;
    const char *seed[] = {"montecarlo.seed=2"};
    load(&other, seed, 1);
    const uint64_t h = eilc_config_hash(&fx->cfg), ho = eilc_config_hash(&other);
    eilc_prepared *prep;
    assert_int_equal(eilc_experiment_prepare(&fx->cfg, &prep, &fx->err), EILC_OK);
    fill_run(&fx->a, 0, 0);
    eilc_journal j;
    assert_int_equal(
        eilc_journal_create(&j, path_in(fx->dir, "x.csv.partial"), &other, &fx->a, &fx->err),
        EILC_OK);
    eilc_journal_close(&j);
    set_output(&other, path_in(fx->dir, "y.csv"));
    assert_int_equal(eilc_batch_write_outputs(&other, &fx->a, path_in(fx->dir, "y.effective.yaml"),
                                              NULL, false, NULL, &fx->err),
                     EILC_OK);
    char before[4096], after[4096];
    tu_run(before, sizeof before, "cd '%s' && ls -l --time-style=full-iso", fx->dir);

    eilc_batch_settings set = {.jobs = 1, .resume = true};
    const char *names[] = {"x.csv", "y.csv"};
    for (int i = 0; i < 2; i++) {
        set_output(&fx->cfg, path_in(fx->dir, names[i]));
        eilc_batch *b = (eilc_batch *)&set; /* any non-NULL pointer: a failed open resets it */
        eilc_error_clear(&fx->err);
        assert_int_equal(eilc_batch_open(&b, prep, &set, &fx->err), EILC_ERR_CONFIG);
        assert_null(b);
        char want[16384];
        if (i == 0)
            snprintf(want, sizeof want,
                     "cannot resume: %s was written for another configuration (hash %016" PRIx64
                     ", this one is %016" PRIx64 ")",
                     path_in(fx->dir, "x.csv.partial"), ho, h);
        else { /* the key that makes it another (the seed), and how to continue it */
            char csv[512], eff[512], copy[512];
            snprintf(csv, sizeof csv, "%s", path_in(fx->dir, "y.csv"));
            snprintf(eff, sizeof eff, "%s", path_in(fx->dir, "y.effective.yaml"));
            snprintf(copy, sizeof copy, "%s", path_in(fx->dir, "y.resume.yaml"));
            snprintf(want, sizeof want,
                     "cannot resume: %s belongs to another configuration (%s: hash %016" PRIx64
                     ", this one is %016" PRIx64 "); the keys that differ:\n"
                     "  montecarlo.seed: 2 in %s, 1 now\n"
                     "to continue %s with the configuration it was computed with, run a copy of "
                     "its effective file: cp %s %s && eilc run %s -o %s --resume\n"
                     "or choose another -o, or run without --resume to replace it",
                     csv, eff, ho, h, eff, csv, eff, copy, copy, csv);
        }
        assert_string_equal(eilc_error_text(&fx->err), want);
    }
    tu_run(after, sizeof after, "cd '%s' && ls -l --time-style=full-iso", fx->dir);
    assert_string_equal(before, after);
    eilc_experiment_prepared_free(prep);
    eilc_config_free(&other);
}

/* ---- the checks before any work ------------------------------------------------------------------ */

/* What each part allocates, summed; refused above the available figure with the bytes named,
 * accepted at it; an unknown figure (0) is not checked. */
static void test_memory_check(void **state)
{
    fixture *fx = *state;
    eilc_batch_paths p;
    assert_int_equal(eilc_batch_paths_init(&p, path_in(fx->dir, "m.csv"), &fx->err), EILC_OK);
    assert_string_equal(p.effective, path_in(fx->dir, "m.effective.yaml"));
    assert_string_equal(p.journal, path_in(fx->dir, "m.csv.partial"));
    const eilc_config *cfg = &fx->cfg;
    for (int resume = 0; resume < 2; resume++) {
        eilc_batch_settings s = {.run_begin = 1, .jobs = 8, .resume = resume};
        eilc_batch_memory m;
        eilc_batch_memory_need(cfg, &s, &m);
        assert_int_equal(m.jobs, 2 * 2); /* 2 cases x runs 1..2: at most 4 workers */
        assert_int_equal(m.per_worker, eilc_experiment_worker_bytes(cfg));
        assert_int_equal(m.workers, 4 * m.per_worker);
        assert_int_equal(m.results, eilc_results_bytes(cfg, 2));
        assert_int_equal(m.resume, resume ? eilc_csv_read_bytes(cfg, 2) : 0);
        assert_int_equal(m.journal, eilc_journal_bytes(cfg, 2));
        assert_int_equal(m.journal, 2 * 2 + BUFSIZ); /* a byte per (case, run), the stream */
        assert_int_equal(m.files, 2 * BUFSIZ);
        assert_int_equal(m.shared, eilc_experiment_shared_bytes(cfg));
        assert_true(m.shared >= sizeof(double) * (size_t)cfg->N); /* the reference at least */
        assert_int_equal(m.total,
                         m.workers + m.shared + m.results + m.resume + m.journal + m.files);

        /* the memory budget: the smaller of MemAvailable and the cgroup's room */
        snprintf(s.budget.memory_from, sizeof s.budget.memory_from, "the test's figure");
        s.budget.memory = m.total;
        assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_OK);
        s.budget.memory = 0;
        assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_OK);
        s.budget.memory = m.total - 1;
        eilc_error_clear(&fx->err);
        assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_ERR_CONFIG);
        char want[1024];
        snprintf(want, sizeof want,
                 "sampling.N = 100 with 4 parallel runs needs %zu bytes of working memory (%zu "
                 "per run: the lifted matrices are N x N per run; %zu for the results table, the "
                 "journal and the files), but only %zu bytes are available (the test's figure); "
                 "use a shorter trial, fewer --jobs, or 'solver: riccati' (O(N) memory)",
                 m.total, m.per_worker, m.total - m.workers, m.total - 1);
        assert_string_equal(eilc_error_text(&fx->err), want);
        s.budget.memory = 0;

        /* the address space: the same, and what is reserved: an OpenBLAS buffer per worker, and
         * each worker thread's stack and malloc arena */
        const size_t stack = eilc_sysmem_thread_stack();
        assert_true(stack >= 4096);
        assert_int_equal(m.reserved, 4 * (EILC_OPENBLAS_BUFFER_BYTES + stack +
                                          EILC_MALLOC_ARENA_BYTES));
        assert_int_equal(m.address_space, m.total + m.reserved);
        snprintf(s.budget.address_from, sizeof s.budget.address_from, "the test's limit");
        s.budget.address_space = m.address_space;
        assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_OK);
        s.budget.address_space = m.address_space - 1;
        eilc_error_clear(&fx->err);
        assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_ERR_CONFIG);
        snprintf(want, sizeof want,
                 "sampling.N = 100 with 4 parallel runs and 1 BLAS threads needs %zu bytes of "
                 "address space (%zu of working memory, %zu per run; %zu reserved: OpenBLAS's "
                 "buffer of %zu bytes for every thread that calls it, each thread's stack and "
                 "malloc arena), but the test's limit leaves %zu; raise the limit, or use fewer "
                 "--jobs or a shorter trial",
                 m.address_space, m.total, m.per_worker, m.reserved,
                 (size_t)EILC_OPENBLAS_BUFFER_BYTES, m.address_space - 1);
        assert_string_equal(eilc_error_text(&fx->err), want);
    }
    /* one worker runs in the calling thread: no thread of its own; T BLAS threads: T - 1 more
     * buffers and stacks */
    {
        eilc_batch_settings s = {.jobs = 1};
        eilc_batch_memory m;
        eilc_batch_memory_need(cfg, &s, &m);
        assert_int_equal(m.reserved, EILC_OPENBLAS_BUFFER_BYTES);
        fx->cfg.blas_threads = 3;
        eilc_batch_memory_need(cfg, &s, &m);
        assert_int_equal(m.reserved, EILC_OPENBLAS_BUFFER_BYTES +
                                         2 * (EILC_OPENBLAS_BUFFER_BYTES +
                                              eilc_sysmem_thread_stack()));
        fx->cfg.blas_threads = 1;
    }
    /* with traces: a stream per case and the trajectories file, and the copy buffer */
    fx->cfg.trajectories_path = strdup(path_in(fx->dir, "t.csv"));
    eilc_batch_settings s = {.jobs = 1};
    eilc_batch_memory m;
    eilc_batch_memory_need(cfg, &s, &m);
    assert_int_equal(m.files, 2 * BUFSIZ + eilc_batch_traces_bytes(cfg));
    assert_int_equal(eilc_batch_traces_bytes(cfg), 3 * BUFSIZ + 65536);
    /* a shard after the last run is refused first */
    s.run_begin = 3;
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_ERR_USAGE);
    assert_string_equal(eilc_error_text(&fx->err),
                        "--runs 3:...: the shard starts at or after montecarlo.runs = 3, so it "
                        "holds no run");
    /* --of: a shard of the batch's runs, not past them */
    s.run_begin = 1;
    s.run_end = 4;
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check(cfg, &p, &s, &fx->err), EILC_ERR_USAGE);
    assert_string_equal(eilc_error_text(&fx->err),
                        "--runs 1:4: the shard ends after the batch's last run (montecarlo.runs "
                        "= 3)");
    s.run_end = 2;
    eilc_batch_memory_need(cfg, &s, &m);
    assert_int_equal(m.results, eilc_results_bytes(cfg, 1)); /* runs 1..1 */
    eilc_batch_paths_free(&p);
}

/* ---- the traces --------------------------------------------------------------------------------- */

/* Cases whose trials complete out of order (case 1 first, interleaved with case 0) are joined in
 * case order, each case's iterations in order. */
static void test_traces_joined_in_case_order(void **state)
{
    fixture *fx = *state;
    double r[3] = {1, 2, 3}, u[3] = {0.5, 0.25, 1.0 / 3.0}, z[3] = {0.1, 0.2, 0.3},
           zh[3] = {0.11, 0.21, 0.31}, S[3] = {1e-4, 2e-4, 3e-4};
    eilc_trace tr = {.N = 3, .nu = 1, .nz = 1, .Ts = 0.25, .r = r, .u = u, .z = z, .zhat = zh,
                     .Sigma = S};
    eilc_batch_traces t;
    assert_int_equal(eilc_batch_traces_open(&t, &fx->cfg, &fx->err), EILC_OK);
    const int order[][2] = {{1, 0}, {0, 0}, {1, 1}, {1, 2}, {0, 1}, {0, 2}}; /* (case, k) */
    for (int i = 0; i < 6; i++)
        assert_int_equal(eilc_batch_traces_write(&t, order[i][0], order[i][1], &tr, &fx->err),
                         EILC_OK);
    char *joined = NULL, *want = NULL;
    size_t nj = 0, nw = 0;
    FILE *f = open_memstream(&joined, &nj), *g = open_memstream(&want, &nw);
    assert_non_null(f);
    assert_non_null(g);
    assert_int_equal(eilc_batch_traces_join(&t, f, &fx->err), EILC_OK);
    for (int c = 0; c < 2; c++)
        for (long k = 0; k < 3; k++)
            eilc_trace_write(g, fx->cfg.cases[c].name, k, &tr);
    fclose(f);
    fclose(g);
    assert_string_equal(joined, want);
    assert_memory_equal(joined, "kf,0,0,0,1,0.5,", 15);
    assert_non_null(strstr(joined, "\nkf,0,2,0.5,3,")); /* time_s = t Ts */
    free(joined);
    free(want);
    eilc_batch_traces_close(&t);
    assert_null(t.files);
}

/* ---- merge ------------------------------------------------------------------------------------ */

/* A shard --runs A:B of the tiny experiment, computed, at dir/name. */
static void run_shard(fixture *fx, long a, long b, const char *name)
{
    char runs[64];
    snprintf(runs, sizeof runs, "montecarlo.runs=%ld", b);
    const char *ov[] = {runs};
    eilc_config cfg;
    load(&cfg, ov, 1);
    set_output(&cfg, path_in(fx->dir, name));
    eilc_prepared *prep;
    assert_int_equal(eilc_experiment_prepare(&cfg, &prep, &fx->err), EILC_OK);
    eilc_batch_settings set = {.run_begin = a, .jobs = 2};
    eilc_batch *batch = NULL;
    if (eilc_batch_open(&batch, prep, &set, &fx->err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    run_and_finish(fx, batch);
    eilc_batch_free(batch);
    eilc_experiment_prepared_free(prep);
    eilc_config_free(&cfg);
}

/* Merge dir/names[] into dir/m.csv; returns the status, the message in fx->err. */
static eilc_status merge_of(fixture *fx, const char *const *names, int n, eilc_merge_info *info,
                            notes *said)
{
    const char *paths[8];
    static char buf[8][4200];
    for (int i = 0; i < n; i++) {
        snprintf(buf[i], sizeof buf[i], "%s/%s", fx->dir, names[i]);
        paths[i] = buf[i];
    }
    said->text[0] = '\0';
    eilc_merge_settings s = {.out = path_in(fx->dir, "m.csv"),
                             .shards = paths,
                             .nshards = n,
                             .note = take_note,
                             .note_ctx = said};
    eilc_error_clear(&fx->err);
    return eilc_merge(&s, info, &fx->err);
}

/* Run a shell command in fx->dir (making a shard by hand). */
static void shell_in(fixture *fx, const char *cmd)
{
    char out[4096];
    int rc = tu_run(out, sizeof out, "cd '%s' && %s", fx->dir, cmd);
    if (rc != 0)
        fail_msg("%s: exit %d: %s", cmd, rc, out);
}

/* A refusal: the status, the message (dir replaced by @D@ in want) and nothing written. */
static void expect_refusal(fixture *fx, eilc_status st, eilc_status want_st, const char *want)
{
    char text[8192], expect[8192];
    snprintf(expect, sizeof expect, "%s", want);
    const char *at = strstr(expect, "@D@");
    while (at) {
        char rest[8192];
        snprintf(rest, sizeof rest, "%s", at + 3);
        snprintf(expect + (at - expect), sizeof expect - (size_t)(at - expect), "%s%s", fx->dir,
                 rest);
        at = strstr(expect, "@D@");
    }
    snprintf(text, sizeof text, "%s", eilc_error_text(&fx->err));
    assert_int_equal(st, want_st);
    assert_string_equal(text, expect);
    assert_int_equal(access(path_in(fx->dir, "m.csv"), F_OK), -1);
    assert_int_equal(access(path_in(fx->dir, "m.effective.yaml"), F_OK), -1);
}

static void test_merge_equals_unsharded(void **state)
{
    fixture *fx = *state;
    run_shard(fx, 0, 3, "full.csv");
    run_shard(fx, 0, 1, "s0.csv");
    run_shard(fx, 1, 3, "s1.csv");
    const char *shards[] = {"s1.csv", "s0.csv"};
    eilc_merge_info info;
    notes said;
    if (merge_of(fx, shards, 2, &info, &said) != EILC_OK)
        fail_msg("%s", eilc_error_text(&fx->err));
    assert_int_equal(info.ncases, 2);
    assert_int_equal(info.runs, 3);
    assert_int_equal(info.unreadable, -1);
    assert_string_equal(said.text, "");
    char *a = tu_read_file(path_in(fx->dir, "full.csv")), *b = tu_read_file(path_in(fx->dir, "m.csv"));
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    free(a);
    free(b);
    /* the merged effective configuration: all three runs, the same experiment */
    eilc_config m;
    assert_int_equal(eilc_config_load(&m, path_in(fx->dir, "m.effective.yaml"), NULL, 0, &fx->err),
                     EILC_OK);
    assert_int_equal(m.runs, 3);
    assert_string_equal(m.csv_path, path_in(fx->dir, "m.csv"));
    assert_true(eilc_config_hash(&m) == eilc_config_hash(&fx->cfg));
    assert_true(eilc_batch_stated_hash(path_in(fx->dir, "m.effective.yaml")) ==
                eilc_config_hash(&fx->cfg));
    eilc_config_free(&m);
}

static void test_merge_refusals(void **state)
{
    fixture *fx = *state;
    run_shard(fx, 0, 1, "s0.csv");
    run_shard(fx, 1, 3, "s1.csv");
    run_shard(fx, 2, 3, "s2.csv");
    eilc_merge_info info;
    notes said;

    /* a gap: run 1 is in no shard */
    const char *gap[] = {"s0.csv", "s2.csv"};
    expect_refusal(fx, merge_of(fx, gap, 2, &info, &said), EILC_ERR_CONFIG,
                   "merge: 2 of 6 runs are missing; nothing written");
    assert_string_equal(said.text, "merge: runs 1..1 are in no shard\n");
    /* an overlap: run 2 twice */
    const char *twice[] = {"s0.csv", "s1.csv", "s2.csv"};
    expect_refusal(fx, merge_of(fx, twice, 3, &info, &said), EILC_ERR_CONFIG,
                   "merge: @D@/s2.csv:2: case 'kf' run 2 is also in an earlier file");
    /* an incomplete shard: case 2 of run 2 missing, said in its trailer */
    eilc_results part;
    assert_int_equal(eilc_results_alloc(&part, &fx->cfg, 2, 3), EILC_OK);
    fill_run(&part, 0, 2);
    set_output(&fx->cfg, path_in(fx->dir, "inc.csv"));
    assert_int_equal(eilc_batch_write_outputs(&fx->cfg, &part, path_in(fx->dir, "inc.effective.yaml"),
                                              NULL, false, NULL, &fx->err),
                     EILC_OK);
    eilc_results_free(&part);
    const char *inc[] = {"s0.csv", "inc.csv"};
    expect_refusal(fx, merge_of(fx, inc, 2, &info, &said), EILC_ERR_CONFIG,
                   "merge: @D@/inc.csv is incomplete (an interrupted or failed shard): finish it "
                   "with 'eilc run ... --resume' first");
    /* the same shard whose effective file was edited to say it is complete: the rows say
     * otherwise (the cases miss different runs) */
    shell_in(fx, "cp inc.csv cut.csv && "
                 "sed 's/^# incomplete: .*/# complete: 2 runs/' inc.effective.yaml "
                 ">cut.effective.yaml && grep -q '^# complete: 2 runs$' cut.effective.yaml");
    const char *cut[] = {"s0.csv", "cut.csv"};
    expect_refusal(fx, merge_of(fx, cut, 2, &info, &said), EILC_ERR_CONFIG,
                   "merge: 3 of 6 runs are missing; nothing written");
    assert_string_equal(said.text, "merge: case 'kf' runs 1..1 are in no shard\n"
                                   "merge: case 'kf, \"identity\"' runs 1..2 are in no shard\n");
    /* another configuration (another seed) */
    eilc_config other;
    const char *seed[] = {"montecarlo.seed=2"};
    load(&other, seed, 1);
    set_output(&other, path_in(fx->dir, "oth.csv"));
    assert_int_equal(eilc_batch_write_outputs(&other, &fx->a, path_in(fx->dir, "oth.effective.yaml"),
                                              NULL, false, NULL, &fx->err),
                     EILC_OK);
    const char *oth[] = {"s0.csv", "oth.csv"};
    char want[2048];
    snprintf(want, sizeof want,
             "merge: @D@/oth.csv is a different configuration from @D@/s0.csv (config-hash "
             "%016" PRIx64 " vs %016" PRIx64 "): shards must come from the same experiment",
             eilc_config_hash(&other), eilc_config_hash(&fx->cfg));
    expect_refusal(fx, merge_of(fx, oth, 2, &info, &said), EILC_ERR_CONFIG, want);
    eilc_config_free(&other);
    /* a hash edited by hand */
    shell_in(fx, "sed 's/^# config-hash: .*/# config-hash: 00000000000000ff/' s1.effective.yaml "
                 ">e.effective.yaml && cp s1.csv e.csv");
    const char *edited[] = {"s0.csv", "e.csv"};
    snprintf(want, sizeof want,
             "merge: @D@/e.effective.yaml states config-hash 00000000000000ff but its contents "
             "hash to %016" PRIx64 " (edited by hand?)",
             eilc_config_hash(&fx->cfg));
    expect_refusal(fx, merge_of(fx, edited, 2, &info, &said), EILC_ERR_CONFIG, want);
    assert_int_equal(info.unreadable, -1);
    /* a CSV that is not the file its effective file describes: a row edited after the run, a
     * CSV cut short, another configuration's CSV beside this one's effective file */
    shell_in(fx, "cp s1.effective.yaml t1.effective.yaml && sed '$ s/\\([0-9]\\)$/\\11/' s1.csv "
                 ">t1.csv && ! cmp -s s1.csv t1.csv && "
                 "cp s1.effective.yaml t2.effective.yaml && head -n 3 s1.csv >t2.csv && "
                 "cp s1.effective.yaml t3.effective.yaml && cp oth.csv t3.csv");
    for (int t = 1; t <= 3; t++) {
        char name[16], head[9000];
        snprintf(name, sizeof name, "t%d.csv", t);
        const char *tampered[] = {"s0.csv", name};
        assert_int_equal(merge_of(fx, tampered, 2, &info, &said), EILC_ERR_CONFIG);
        snprintf(head, sizeof head, "merge: %s/t%d.csv is not the file %s/t%d.effective.yaml describes (",
                 fx->dir, t, fx->dir, t);
        assert_memory_equal(eilc_error_text(&fx->err), head, strlen(head));
        assert_non_null(strstr(eilc_error_text(&fx->err), "): edited, cut short or replaced after its run"));
        assert_int_equal(access(path_in(fx->dir, "m.csv"), F_OK), -1);
    }
    /* an effective file of an older eilc, which records no digest */
    shell_in(fx, "grep -v '^# csv-' s1.effective.yaml >t4.effective.yaml && cp s1.csv t4.csv");
    const char *old[] = {"s0.csv", "t4.csv"};
    expect_refusal(fx, merge_of(fx, old, 2, &info, &said), EILC_ERR_CONFIG,
                   "merge: @D@/t4.effective.yaml records no digest of @D@/t4.csv (written by an "
                   "older eilc, or edited), so @D@/t4.csv cannot be shown to be its run's file");
    /* a shard without its configuration: the loader's message, and which shard */
    const char *lost[] = {"s0.csv", "lost.csv"};
    eilc_status st = merge_of(fx, lost, 2, &info, &said);
    assert_int_equal(st, EILC_ERR_CONFIG);
    assert_int_equal(info.unreadable, 1);
    assert_non_null(strstr(eilc_error_text(&fx->err), path_in(fx->dir, "lost.effective.yaml")));
    assert_int_equal(access(path_in(fx->dir, "m.csv"), F_OK), -1);
    /* and an output that cannot be written, checked before writing */
    const char *fine[] = {"s0.csv", "s1.csv"};
    assert_int_equal(mkdir(path_in(fx->dir, "m.csv"), 0755), 0);
    eilc_error_clear(&fx->err);
    assert_int_equal(merge_of(fx, fine, 2, &info, &said), EILC_ERR_CONFIG);
    snprintf(want, sizeof want, "merge: output file '%s': expected a file name, not a folder",
             path_in(fx->dir, "m.csv"));
    assert_string_equal(eilc_error_text(&fx->err), want);
}

/* ---- the outputs ------------------------------------------------------------------------------ */

/* One batch per output, also within one process; the lock file goes with the batch. */
static void test_one_batch_per_output(void **state)
{
    fixture *fx = *state;
    eilc_prepared *prep;
    assert_int_equal(eilc_experiment_prepare(&fx->cfg, &prep, &fx->err), EILC_OK);
    eilc_batch_settings set = {.jobs = 1};
    eilc_batch *a = open_batch(fx, prep, "x.csv", &set), *b = NULL;
    assert_int_equal(access(path_in(fx->dir, "x.csv.lock"), F_OK), 0);
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_open(&b, prep, &set, &fx->err), EILC_ERR_CONFIG);
    assert_null(b);
    char want[8400];
    snprintf(want, sizeof want, "output file '%s' is being written by another eilc (pid %ld on ",
             path_in(fx->dir, "x.csv"), (long)getpid());
    assert_non_null(strstr(eilc_error_text(&fx->err), want));
    eilc_batch_free(a);
    assert_int_equal(access(path_in(fx->dir, "x.csv.lock"), F_OK), -1);
    b = open_batch(fx, prep, "x.csv", &set);
    run_and_finish(fx, b);
    eilc_batch_summary sum = eilc_batch_summarize(b);
    assert_true(sum.written.csv && sum.written.effective && !sum.written.trajectories);
    eilc_batch_free(b);
    assert_int_equal(access(path_in(fx->dir, "x.csv.lock"), F_OK), -1);
    eilc_experiment_prepared_free(prep);
}

static void test_outputs_are_distinct_regular_files(void **state)
{
    fixture *fx = *state;
    assert_int_equal(mkdir(path_in(fx->dir, "sub"), 0755), 0);
    char a[4200], b[4200];
    snprintf(a, sizeof a, "%s", path_in(fx->dir, "a.csv"));
    snprintf(b, sizeof b, "%s", path_in(fx->dir, "sub/../a.csv"));
    const eilc_batch_file in[] = {{MSD, "the configuration file", false}};
    eilc_batch_file outs[] = {{a, "the results file", true}, {b, "output.trajectories", false}};
    /* not there yet: the same resolved path */
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check_distinct(in, 1, outs, 2, &fx->err), EILC_ERR_CONFIG);
    char want[9000];
    snprintf(want, sizeof want,
             "output.trajectories '%s' is the same file as the results file '%s'; choose another "
             "name",
             b, a);
    assert_string_equal(eilc_error_text(&fx->err), want);
    /* an input: by device and inode */
    outs[1] = (eilc_batch_file){EILC_SOURCE_DIR "/configs/../configs/mass_spring_damper.yaml",
                                "output.trajectories", false};
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check_distinct(in, 1, outs, 2, &fx->err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&fx->err),
                           "is the same file as the configuration file '" MSD
                           "', which this run reads: it would be replaced"));
    outs[1] = (eilc_batch_file){path_in(fx->dir, "t.csv"), "output.trajectories", false};
    assert_int_equal(eilc_batch_check_distinct(in, 1, outs, 2, &fx->err), EILC_OK);
    /* the lock file of a locked output is an output too: taking the lock would truncate an
     * input of that name, releasing it remove it */
    char lock[4300];
    snprintf(lock, sizeof lock, "%s.lock", a);
    FILE *lf = fopen(lock, "w");
    assert_non_null(lf);
    fclose(lf);
    const eilc_batch_file in_lock[] = {{lock, "the configuration file", false}};
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check_distinct(in_lock, 1, outs, 2, &fx->err), EILC_ERR_CONFIG);
    char *lock_want = malloc(3 * sizeof lock + 256);
    assert_non_null(lock_want);
    sprintf(lock_want,
            "the lock file of the results file '%s', '%s' is the same file as the configuration "
            "file '%s', which this run reads: it would be replaced; choose another name",
            a, lock, lock);
    assert_string_equal(eilc_error_text(&fx->err), lock_want);
    free(lock_want);
    outs[0].locked = false; /* an output not locked: its .lock is any file */
    assert_int_equal(eilc_batch_check_distinct(in_lock, 1, outs, 2, &fx->err), EILC_OK);
    outs[0].locked = true;
    unlink(lock);
    /* a FIFO is no output */
    assert_int_equal(mkfifo(path_in(fx->dir, "p"), 0644), 0);
    eilc_error_clear(&fx->err);
    assert_int_equal(eilc_batch_check_output(path_in(fx->dir, "p"), "output file", &fx->err),
                     EILC_ERR_CONFIG);
    snprintf(want, sizeof want,
             "output file '%s' exists and is a FIFO, not a regular file: writing the results "
             "would replace it; give the name of a file",
             path_in(fx->dir, "p"));
    assert_string_equal(eilc_error_text(&fx->err), want);
}

/* The temporaries of an output's dead writers (NAME.tmp. and mkstemp's six characters) go;
 * other files stay. */
static void test_stale_temporaries(void **state)
{
    fixture *fx = *state;
    shell_in(fx, "touch o.csv.tmp.aB3dE9 o.csv.tmp.XXXXXX o.csv.tmp.short o.csv.tmp.toolong1 "
                 "o.csv.tmp.a-b-c1 xo.csv.tmp.aB3dE9 o.csv");
    assert_int_equal(eilc_atomic_remove_stale(path_in(fx->dir, "o.csv")), 2);
    char out[4096];
    assert_int_equal(tu_run(out, sizeof out, "cd '%s' && ls", fx->dir), 0);
    assert_string_equal(out, "o.csv\no.csv.tmp.a-b-c1\no.csv.tmp.short\no.csv.tmp.toolong1\n"
                             "xo.csv.tmp.aB3dE9\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_journal_round_trip, setup, teardown),
        cmocka_unit_test_setup_teardown(test_journal_torn_last_line, setup, teardown),
        cmocka_unit_test_setup_teardown(test_journal_of_another_configuration, setup, teardown),
        cmocka_unit_test_setup_teardown(test_output_order_does_not_depend_on_completion, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_outputs_of_a_shard, setup, teardown),
        cmocka_unit_test_setup_teardown(test_resume_equals_uninterrupted, setup, teardown),
        cmocka_unit_test_setup_teardown(test_resume_with_traces_journals_run_0_once, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_resume_refuses_another_configuration, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_memory_check, setup, teardown),
        cmocka_unit_test_setup_teardown(test_traces_joined_in_case_order, setup, teardown),
        cmocka_unit_test_setup_teardown(test_merge_equals_unsharded, setup, teardown),
        cmocka_unit_test_setup_teardown(test_merge_refusals, setup, teardown),
        cmocka_unit_test_setup_teardown(test_one_batch_per_output, setup, teardown),
        cmocka_unit_test_setup_teardown(test_outputs_are_distinct_regular_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_stale_temporaries, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
