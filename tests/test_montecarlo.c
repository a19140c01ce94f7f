/* Monte Carlo at scale through the real binary (docs/definition.md §5): the numbers do not depend
 * on how the runs are split.
 * - --jobs 1 and --jobs 2 give identical files (Riccati and lifted solvers);
 * - four shards (--runs A:B) merged equal the unsharded file byte for byte;
 * - a run killed half way (SIGKILL: only the journal survives) or interrupted (SIGINT: an
 *   incomplete OUT.csv) and resumed equals the uninterrupted file;
 * - merge refuses shards of different configurations, overlapping shards, gaps and incomplete
 *   shards, and --resume refuses an output of another configuration, with clear messages;
 * - the GNU parallel recipe of docs/batches.md, with local shards. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define BIN   EILC_BINARY
#define PAPER EILC_SOURCE_DIR "/configs/paper.yaml"
/* small but noisy: 5 cases, N = 300, 6 trials per run */
#define SMALL "--set sampling.N=300 --set ilc.iterations=5"

static char out[65536];

static void same_file(const char *dir, const char *a, const char *b)
{
    char pa[4300], pb[4300];
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    char *x = tu_read_file(pa), *y = tu_read_file(pb);
    if (!x || !y)
        fail_msg("missing %s or %s", pa, pb);
    if (strcmp(x, y) != 0)
        fail_msg("%s and %s differ", pa, pb);
    free(x);
    free(y);
}

static int run_in(const char *dir, const char *fmt, const char *arg)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, fmt, arg);
    return tu_run(out, sizeof out, "cd %s && %s", dir, cmd);
}

static void test_jobs_do_not_change_the_numbers(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    const char *solvers[] = {"riccati", "lifted"};
    for (int s = 0; s < 2; s++) {
        char cmd[1024];
        for (int j = 1; j <= 2; j++) {
            snprintf(cmd, sizeof cmd,
                     BIN " run " PAPER " " SMALL " --runs 4 --set ilc.solver=%s --jobs %d -q "
                         "-o %s_j%d.csv",
                     solvers[s], j, solvers[s], j);
            assert_int_equal(run_in(dir, "%s", cmd), 0);
        }
        char a[64], b[64];
        snprintf(a, sizeof a, "%s_j1.csv", solvers[s]);
        snprintf(b, sizeof b, "%s_j2.csv", solvers[s]);
        same_file(dir, a, b);
    }
}

/* An LTI plant (noisy, MIMO, three cases): its lifted cases reuse the factor of H from run to
 * run, and the jobs go case by case; the numbers still do not depend on --jobs or shards. */
static void test_lti_jobs_and_shards_do_not_change_the_numbers(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
#define MIMO                                                                                       \
    BIN " run " EILC_SOURCE_DIR "/configs/mimo_coupled.yaml --set sampling.N=150 "                 \
        "--set ilc.iterations=4 --runs 5 -q"
    assert_int_equal(run_in(dir, "%s", MIMO " --jobs 1 -o j1.csv"), 0);
    assert_int_equal(run_in(dir, "%s", MIMO " --jobs 2 -o j2.csv"), 0);
    same_file(dir, "j1.csv", "j2.csv");
    assert_int_equal(run_in(dir, "%s", MIMO " --runs 0:2 --jobs 2 -o s0.csv"), 0);
    assert_int_equal(run_in(dir, "%s", MIMO " --runs 2:5 --jobs 2 -o s1.csv"), 0);
#undef MIMO
    assert_int_equal(run_in(dir, "%s", BIN " merge -o merged.csv s0.csv s1.csv"), 0);
    same_file(dir, "j1.csv", "merged.csv");
}

static void test_shards_merge_to_the_unsharded_file(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    assert_int_equal(run_in(dir, "%s", BIN " run " PAPER " " SMALL " --runs 10 -q -o full.csv"), 0);
    const char *shards[] = {"0:3", "3:4", "4:8", "8:10"};
    for (int i = 0; i < 4; i++) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, BIN " run " PAPER " " SMALL " --runs %s --jobs 2 -q -o s%d.csv",
                 shards[i], i);
        assert_int_equal(run_in(dir, "%s", cmd), 0);
    }
    /* any order of the shards on the command line */
    int rc = run_in(dir, "%s", BIN " merge -o merged.csv s2.csv s0.csv s3.csv s1.csv");
    if (rc != 0)
        fail_msg("merge: exit %d: %s", rc, out);
    same_file(dir, "full.csv", "merged.csv");
    /* the merged effective configuration says 10 runs and reruns to the same file */
    rc = run_in(dir, "%s", BIN " run merged.effective.yaml -q -o again.csv");
    assert_int_equal(rc, 0);
    same_file(dir, "full.csv", "again.csv");

    /* refusals: a gap, an overlap, another configuration, an incomplete shard */
    rc = run_in(dir, "%s", BIN " merge -o bad.csv s0.csv s2.csv s3.csv");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "runs 3..3 are in no shard"));
    rc = run_in(dir, "%s", BIN " merge -o bad.csv s0.csv s1.csv s1.csv s2.csv s3.csv");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "run 3 is also in an earlier file"));
    assert_int_equal(
        run_in(dir, "%s", BIN " run " PAPER " " SMALL " --seed 2 --runs 3:4 -q -o other.csv"), 0);
    rc = run_in(dir, "%s", BIN " merge -o bad.csv s0.csv other.csv s2.csv s3.csv");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "different configuration"));
    assert_non_null(strstr(out, "config-hash"));
    char p[4300];
    snprintf(p, sizeof p, "%s/bad.csv", dir);
    assert_int_equal(access(p, F_OK), -1);
}

/* An interrupted batch, resumed, equals the uninterrupted one. */
static void test_kill_and_resume(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
#define LONG "--set sampling.N=300 --set ilc.iterations=20 --runs 40 --jobs 2"
    /* the signal is sent once the journal holds some complete runs (300 of its 4200 rows), so
     * that it lands half way whatever the speed of the machine or the build */
#define WAIT_THEN(sig, csv)                                                                        \
    "(" BIN " run " PAPER " " LONG " -q -o " csv " & pid=$!; "                                     \
    "while kill -0 $pid 2>/dev/null && [ \"$(cat " csv ".partial 2>/dev/null | wc -l)\" -lt "      \
    "300 ]; do sleep 0.02; done; kill -" sig " $pid; wait $pid; echo status=$?)"
    assert_int_equal(run_in(dir, "%s", BIN " run " PAPER " " LONG " -q -o full.csv"), 0);

    /* SIGKILL: nothing but the journal of completed runs survives */
    int rc = run_in(dir, "%s", WAIT_THEN("KILL", "k.csv"));
    assert_non_null(strstr(out, "status=137"));
    char p[4300];
    snprintf(p, sizeof p, "%s/k.csv.partial", dir);
    char *journal = tu_read_file(p);
    assert_non_null(journal);
    assert_non_null(strstr(journal, "# eilc journal: config-hash "));
    free(journal);
    rc = run_in(dir, "%s", BIN " run " PAPER " " LONG " --resume -o k.csv");
    if (rc != 0)
        fail_msg("resume after SIGKILL: exit %d: %s", rc, out);
    assert_non_null(strstr(out, "runs already complete"));
    same_file(dir, "full.csv", "k.csv");
    assert_int_equal(access(p, F_OK), -1); /* the journal is gone once k.csv is complete */

    /* SIGINT: an incomplete i.csv (a plain CSV: no comment line) whose effective file says
     * what is missing, then --resume */
    rc = run_in(dir, "%s", WAIT_THEN("INT", "i.csv"));
    assert_non_null(strstr(out, "status=130"));
    snprintf(p, sizeof p, "%s/i.csv", dir);
    char *partial = tu_read_file(p);
    assert_non_null(partial);
    assert_null(strstr(partial, "#"));
    free(partial);
    partial = tu_read_effective(p);
    assert_non_null(partial);
    assert_non_null(strstr(partial, "\n# incomplete: "));
    free(partial);
    /* an incomplete shard cannot be merged */
    rc = run_in(dir, "%s", BIN " merge -o m.csv i.csv");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "is incomplete"));
    rc = run_in(dir, "%s", BIN " run " PAPER " " LONG " --resume -q -o i.csv");
    assert_int_equal(rc, 0);
    same_file(dir, "full.csv", "i.csv");
    /* resuming a complete file computes nothing and changes nothing */
    rc = run_in(dir, "%s", BIN " run " PAPER " " LONG " --resume -q -o i.csv");
    assert_int_equal(rc, 0);
    same_file(dir, "full.csv", "i.csv");

    /* --resume refuses an output of another configuration */
    rc = run_in(dir, "%s", BIN " run " PAPER " " LONG " --seed 3 --resume -q -o i.csv");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "belongs to another configuration"));
    same_file(dir, "full.csv", "i.csv");
#undef LONG
#undef WAIT_THEN
}

/* The GNU parallel recipe of docs/batches.md, with local shards (skipped without parallel). */
static void test_gnu_parallel_shards(void **state)
{
    (void)state;
    if (tu_run(out, sizeof out, "command -v parallel") != 0) {
        print_message("GNU parallel not installed: skipped (tools/deps.sh installs it)\n");
        skip();
    }
    const char *dir = tu_temp_dir();
    assert_int_equal(run_in(dir, "%s", BIN " run " PAPER " " SMALL " --runs 8 -q -o full.csv"), 0);
    int rc = run_in(dir, "%s",
                    "parallel --will-cite -j 2 " BIN " run " PAPER " " SMALL
                    " --runs {}:'{=$_+=2=}' --jobs 1 -q -o shard_{}.csv ::: 0 2 4 6 && " BIN
                    " merge -q -o merged.csv shard_*.csv");
    if (rc != 0)
        fail_msg("parallel + merge: exit %d: %s", rc, out);
    same_file(dir, "full.csv", "merged.csv");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jobs_do_not_change_the_numbers),
        cmocka_unit_test(test_lti_jobs_and_shards_do_not_change_the_numbers),
        cmocka_unit_test(test_shards_merge_to_the_unsharded_file),
        cmocka_unit_test(test_kill_and_resume),
        cmocka_unit_test(test_gnu_parallel_shards),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
