/*
 * What eilc writes never destroys anything, and the limits it checks are the real ones (issue
 * 15), through the real binary:
 *   1. an output that exists and is not a regular file (a device, a FIFO, a socket, a symbolic
 *      link to one or to nothing) is refused, exit 2, and stays what it was; a symbolic link to a
 *      regular file is written through (the link stays); the effective file, the journal, the
 *      trajectories and the lock file are outputs too;
 *   2. an output that is an input (the configuration, reference.file, a shard of a merge; by a
 *      symbolic or a hard link, or another spelling of the path) or another output is refused,
 *      and every file stays as it was;
 *   3. one writer at a time: a second run or a merge on an output being written is refused with
 *      the holder's pid, and the first one's files are its own and one pair; a writer killed
 *      with SIGKILL leaves a lock nobody holds; temporaries of dead writers are removed;
 *   4. OUT.csv and OUT.effective.yaml are verifiably one pair (the effective file records the
 *      CSV's size and SHA-256): --resume and merge refuse a CSV of another run, one cut short or
 *      edited, an effective file without the digest, and a shard with a journal beside it;
 *      --resume of a pair whose commit failed half way takes the journal's rows, and only when
 *      the CSV holds no row the journal does not;
 *   5. --blas-threads is part of the configuration: merge and --resume refuse to mix counts;
 *   6. a shard states the batch's total (--of): merge refuses shards that do not cover it;
 *   7. the memory check takes the address-space limit and OpenBLAS's buffers into account: a run
 *      that would spin for ever inside OpenBLAS 0.3.21 under `ulimit -v` is refused at once;
 *   8. write errors on standard output are reported (exit 1), a closed pipe ends quietly;
 *   9. the summary names only the files written;
 *  10. a signal delivered twice at once (Slurm's scancel) is one request: the graceful stop.
 * Each check fails without the change that introduced it (the device replaced, the input
 * overwritten, both writers exit 0, ..., the run spins until the test's timeout kills it).
 */
/* mknod() and S_IFCHR are X/Open's */
#define _XOPEN_SOURCE 700

#include "testutil.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#define BIN   EILC_BINARY
#define REF   EILC_TEST_DATA_DIR "/reference"
#define JD    REF "/joint_deterministic.yaml"
#define PAPER EILC_SOURCE_DIR "/configs/paper.yaml"
#define QUICK "--set sampling.N=200 --set ilc.iterations=2 --runs 1 --jobs 1"

static char out[65536];

static char *at(const char *dir, const char *name)
{
    static char slots[8][4200];
    static int next;
    char *p = slots[next++ % 8];
    snprintf(p, 4200, "%s/%s", dir, name);
    return p;
}

static int exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

static void remove_dir(const char *dir)
{
    char sink[256];
    tu_run(sink, sizeof sink, "rm -rf '%s'", dir);
}

static void expect_in_out(const char *part)
{
    if (!strstr(out, part))
        fail_msg("expected the output to contain\n  [%s]\nbut it is\n  [%s]", part, out);
}

/* What the folder holds: names, types and contents (for "nothing changed"). */
static char *snapshot(const char *dir)
{
    char *s = malloc(65536);
    assert_non_null(s);
    tu_run(s, 65536, "cd '%s' && ls -lA --time-style=+ | cut -c1-10,24- && "
                     "find . -type f -exec md5sum {} + | sort", dir);
    return s;
}

static void expect_unchanged(const char *dir, char *before)
{
    char *after = snapshot(dir);
    if (strcmp(before, after) != 0)
        fail_msg("the folder %s changed; before:\n%s\nafter:\n%s\neilc said:\n%s", dir, before,
                 after, out);
    free(after);
    free(before);
}

static void same_files(const char *a, const char *b)
{
    char *x = tu_read_file(a), *y = tu_read_file(b);
    if (!x || !y)
        fail_msg("missing %s or %s", a, b);
    if (strcmp(x, y) != 0)
        fail_msg("%s and %s differ", a, b);
    free(x);
    free(y);
}

/* A results CSV and its effective file are one pair: the effective file records the size and
 * the SHA-256 of the CSV's bytes, as stat and sha256sum (not eilc) find them. */
static void expect_pair(const char *csv, const char *eff)
{
    char a[256], b[256];
    tu_run(a, sizeof a, "echo \"# csv-sha256: $(sha256sum < '%s' | cut -d' ' -f1)\"; "
                        "echo \"# csv-bytes: $(stat -c %%s '%s')\"", csv, csv);
    tu_run(b, sizeof b, "grep -e '^# csv-sha256: ' -e '^# csv-bytes: ' '%s'", eff);
    if (strlen(a) < 90 || strcmp(a, b) != 0)
        fail_msg("%s is [%s], %s states [%s]: not one pair", csv, a, eff, b);
}

/* ---- 1. special files ------------------------------------------------------------------------ */

static void make_socket(const char *path)
{
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    assert_true(fd >= 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    snprintf(sa.sun_path, sizeof sa.sun_path, "%s", path);
    assert_int_equal(bind(fd, (struct sockaddr *)&sa, sizeof sa), 0);
    close(fd);
}

static void test_special_files_are_not_replaced(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    /* devices of our own (never /dev's): only root may make them */
    const int devices = mknod(at(dir, "null"), S_IFCHR | 0666, makedev(1, 3)) == 0 &&
                        mknod(at(dir, "full"), S_IFCHR | 0666, makedev(1, 7)) == 0;
    assert_int_equal(mkfifo(at(dir, "fifo"), 0644), 0);
    make_socket(at(dir, "sock"));
    assert_int_equal(symlink("fifo", at(dir, "to-fifo")), 0);
    assert_int_equal(symlink("nowhere", at(dir, "dangling")), 0);
    static const struct {
        const char *name, *says;
        int device;
    } cases[] = {
        {"null", "exists and is a character device, not a regular file", 1},
        {"full", "exists and is a character device, not a regular file", 1},
        {"fifo", "exists and is a FIFO, not a regular file", 0},
        {"sock", "exists and is a socket, not a regular file", 0},
        {"to-fifo", "exists and is a FIFO, not a regular file", 0},
        {"dangling", "is a symbolic link to a file that does not exist", 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        if (cases[i].device && !devices)
            continue;
        char *before = snapshot(dir);
        const char *p = at(dir, cases[i].name);
        assert_int_equal(tu_run(out, sizeof out, "%s run %s " QUICK " -q -o '%s'", BIN, JD, p), 2);
        expect_in_out(cases[i].says);
        assert_int_equal(tu_run(out, sizeof out, "%s run %s " QUICK " -q -o '%s/o.csv' --set "
                                                 "'output.trajectories=%s'",
                                BIN, JD, dir, p),
                         2);
        expect_in_out(cases[i].says);
        assert_int_equal(tu_run(out, sizeof out, "%s merge -q -o '%s' '%s/x.csv'", BIN, p, dir), 2);
        expect_in_out(cases[i].says);
        expect_unchanged(dir, before);
    }
    if (devices) { /* still the devices they were */
        struct stat st;
        assert_int_equal(stat(at(dir, "full"), &st), 0);
        assert_true(S_ISCHR(st.st_mode) && st.st_rdev == makedev(1, 7));
    }
    /* the files named after OUT.csv: its effective file, its journal, its lock file */
    static const char *const beside[] = {"e.effective.yaml", "j.csv.partial", "k.csv.lock"};
    static const char *const outputs[] = {"e.csv", "j.csv", "k.csv"};
    for (int i = 0; i < 3; i++) {
        assert_int_equal(mkfifo(at(dir, beside[i]), 0644), 0);
        char *before = snapshot(dir);
        assert_int_equal(tu_run(out, sizeof out, "%s run %s " QUICK " -q -o '%s'", BIN, JD,
                                at(dir, outputs[i])),
                         2);
        expect_in_out(i < 2 ? "exists and is a FIFO, not a regular file" : "is not a regular file");
        expect_unchanged(dir, before);
    }
    remove_dir(dir);
}

/* A symbolic link to a regular file: the file is written, the link stays a link. */
static void test_symlinked_output_is_written_through(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    assert_int_equal(mkdir(at(dir, "real"), 0755), 0);
    FILE *f = fopen(at(dir, "real/target.csv"), "w");
    assert_non_null(f);
    fputs("old\n", f);
    fclose(f);
    assert_int_equal(symlink("real/target.csv", at(dir, "out.csv")), 0);
    int rc = tu_run(out, sizeof out, "%s run %s " QUICK " -q -o '%s'", BIN, JD, at(dir, "out.csv"));
    if (rc != 0)
        fail_msg("exit %d: %s", rc, out);
    char link[256] = "";
    assert_true(readlink(at(dir, "out.csv"), link, sizeof link - 1) > 0);
    assert_string_equal(link, "real/target.csv");
    char *text = tu_read_file(at(dir, "real/target.csv"));
    assert_non_null(text);
    assert_memory_equal(text, "case,run,iteration,", 19);
    free(text);
    expect_pair(at(dir, "real/target.csv"), at(dir, "out.effective.yaml"));
    tu_run(out, sizeof out, "ls -A '%s' '%s/real'", dir, dir);
    if (strstr(out, ".lock") || strstr(out, ".tmp."))
        fail_msg("left behind: %s", out);
    remove_dir(dir);
}

/* ---- 2. outputs that are inputs -------------------------------------------------------------- */

static void test_outputs_that_are_inputs(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && cp %s/ref_lti_reffile.yaml cfg.yaml && cp %s/ref_lti_reffile_r.csv . "
                    "&& ln -s cfg.yaml link.csv && ln cfg.yaml hard.csv && cp cfg.yaml a.effective.yaml "
                    "&& mkdir sub",
                    dir, REF, REF);
    assert_int_equal(rc, 0);
    static const struct {
        const char *args, *says;
    } cases[] = {
        {"cfg.yaml -o cfg.yaml",
         "the results file 'cfg.yaml' is the same file as the configuration file 'cfg.yaml', "
         "which this run reads: it would be replaced"},
        {"cfg.yaml -o o.csv --set output.trajectories=cfg.yaml",
         "output.trajectories 'cfg.yaml' is the same file as the configuration file"},
        {"cfg.yaml -o ref_lti_reffile_r.csv", "is the same file as reference.file"},
        {"cfg.yaml -o link.csv", "the results file 'link.csv' is the same file as the "
                                 "configuration file 'cfg.yaml'"},
        {"cfg.yaml -o hard.csv", "the results file 'hard.csv' is the same file as the "
                                 "configuration file"},
        /* rerunning an effective file in place: its own effective output is the file read */
        {"a.effective.yaml -o a.csv",
         "the results' effective file 'a.effective.yaml' is the same file as the configuration "
         "file"},
        {"cfg.yaml -o x.csv --set output.trajectories=sub/../x.effective.yaml",
         "output.trajectories 'sub/../x.effective.yaml' is the same file as the results' "
         "effective file"},
        {"cfg.yaml -o x.csv --set output.trajectories=./x.csv.partial",
         "is the same file as the results' journal"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *before = snapshot(dir);
        rc = tu_run(out, sizeof out, "cd '%s' && %s run %s -q", dir, BIN, cases[i].args);
        if (rc != 2)
            fail_msg("eilc run %s: exit %d, expected 2: %s", cases[i].args, rc, out);
        expect_in_out(cases[i].says);
        expect_unchanged(dir, before);
    }
    /* merge: the output on a shard, or on a shard's effective file */
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run cfg.yaml -q --runs 0:1 --of 2 -o s0.csv && "
                "%s run cfg.yaml -q --runs 1:2 --of 2 -o s1.csv",
                dir, BIN, BIN);
    assert_int_equal(rc, 0);
    static const char *const merges[][2] = {
        {"-o s0.csv s0.csv s1.csv",
         "merge: output file 's0.csv' is the same file as shard 's0.csv', which this run reads"},
        {"-o s1.effective.yaml s0.csv s1.csv",
         "is the same file as the shard's effective file 's1.effective.yaml'"},
    };
    for (int i = 0; i < 2; i++) {
        char *before = snapshot(dir);
        assert_int_equal(tu_run(out, sizeof out, "cd '%s' && %s merge %s", dir, BIN, merges[i][0]),
                         2);
        expect_in_out(merges[i][1]);
        expect_unchanged(dir, before);
    }
    remove_dir(dir);
}

/* ---- 3. one writer at a time ----------------------------------------------------------------- */

#define LONG "--set sampling.N=300 --set ilc.iterations=20 --runs 12 --jobs 1 -q"

static void test_one_writer_at_a_time(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out, "cd '%s' && %s run %s " LONG " -o want.csv", dir, BIN, PAPER);
    assert_int_equal(rc, 0);
    /* a second run with another seed, and a merge, while the first one computes */
    rc = tu_run(out, sizeof out,
                "cd '%s' && (%s run %s " LONG " -o out.csv & p=$!; "
                "while [ ! -e out.csv.partial ]; do sleep 0.01; done; "
                "%s run %s " LONG " --seed 5 -o out.csv; echo \"second=$? first=$p\"; "
                "%s merge -o out.csv want.csv; echo \"merge=$?\"; "
                "wait $p; echo \"first_status=$?\")",
                dir, BIN, PAPER, BIN, PAPER, BIN);
    assert_int_equal(rc, 0);
    const char *p = strstr(out, "first=");
    assert_non_null(p);
    char holder[64];
    snprintf(holder, sizeof holder, "(pid %ld on ", strtol(p + 6, NULL, 10));
    expect_in_out("second=2 ");
    expect_in_out("merge=2");
    expect_in_out("first_status=0");
    expect_in_out("output file 'out.csv' is being written by another eilc");
    expect_in_out(holder);
    expect_in_out("wait for it to end, or choose another output");
    same_files(at(dir, "want.csv"), at(dir, "out.csv"));
    expect_pair(at(dir, "out.csv"), at(dir, "out.effective.yaml"));
    assert_false(exists(at(dir, "out.csv.lock")));

    /* killed with SIGKILL: its lock file stays, but nobody holds it */
    rc = tu_run(out, sizeof out,
                "cd '%s' && (%s run %s " LONG " -o k.csv & p=$!; "
                "while [ ! -e k.csv.partial ]; do sleep 0.01; done; kill -9 $p; wait $p; "
                "echo status=$?)",
                dir, BIN, PAPER);
    expect_in_out("status=137");
    assert_true(exists(at(dir, "k.csv.lock")));
    /* temporaries of dead writers of k.csv: removed; other names: kept */
    rc = tu_run(out, sizeof out,
                "cd '%s' && touch k.csv.tmp.Ab12Cd k.effective.yaml.tmp.Zz99Yy "
                "k.csv.partial.tmp.q1w2e3 k.csv.tmp.keep other.csv.tmp.Ab12Cd && "
                "%s run %s " QUICK " -o k.csv",
                dir, BIN, JD);
    if (rc != 0)
        fail_msg("the run after the kill: exit %d: %s", rc, out);
    expect_in_out("note: removed 3 temporary files of k.csv left by an eilc that was killed");
    tu_run(out, sizeof out, "cd '%s' && ls", dir);
    assert_string_equal(out, "k.csv\nk.csv.tmp.keep\nk.effective.yaml\nother.csv.tmp.Ab12Cd\n"
                             "out.csv\nout.effective.yaml\nwant.csv\nwant.effective.yaml\n");
    remove_dir(dir);
}

/* ---- 4. one pair ----------------------------------------------------------------------------- */

static void test_results_and_effective_file_are_one_pair(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
#define SMALL "--set sampling.N=300 --set ilc.iterations=3 -q"
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && %s run %s " SMALL " --runs 2 -o a.csv && "
                    "%s run %s " SMALL " --runs 2 --seed 2 -o b.csv && "
                    "cp b.csv mix.csv && cp a.effective.yaml mix.effective.yaml && "
                    "head -n -1 a.csv >cut.csv && cp a.effective.yaml cut.effective.yaml && "
                    "sed '2 s/,0,0,100,0\\./,0,0,100,1./' a.csv >ed.csv && ! cmp -s a.csv ed.csv && "
                    "cp a.effective.yaml ed.effective.yaml && cp a.csv old.csv && "
                    "grep -v '^# csv-' a.effective.yaml >old.effective.yaml",
                    dir, BIN, PAPER, BIN, PAPER);
    assert_int_equal(rc, 0);
    expect_pair(at(dir, "a.csv"), at(dir, "a.effective.yaml"));
    /* the numbers of seed 2 under the effective file of seed 1, a CSV cut short, a number
     * edited after the run: not resumed; an effective file without the digest (an older
     * eilc's): not trusted */
    char *before = snapshot(dir);
    static const char *const bad[] = {"mix", "cut", "ed"};
    for (int i = 0; i < 3; i++) {
        rc = tu_run(out, sizeof out, "cd '%s' && %s run %s " SMALL " --runs 2 --resume -o %s.csv",
                    dir, BIN, PAPER, bad[i]);
        assert_int_equal(rc, 2);
        char want[256];
        snprintf(want, sizeof want, "cannot resume: %s.csv is not the file %s.effective.yaml "
                                    "describes (", bad[i], bad[i]);
        expect_in_out(want);
        expect_in_out("): edited, cut short or replaced after its run; run without --resume to "
                      "compute it again");
    }
    rc = tu_run(out, sizeof out, "cd '%s' && %s run %s " SMALL " --runs 2 --resume -o old.csv",
                dir, BIN, PAPER);
    assert_int_equal(rc, 2);
    expect_in_out("cannot resume: old.effective.yaml records no digest of old.csv (written by an "
                  "older eilc, or edited), so old.csv cannot be shown to be its run's file");
    expect_unchanged(dir, before);

    /* a pair whose commit failed half way: the effective file of the complete batch renamed
     * into place, the CSV still the interrupted batch's (run 0 only), the journal holding every
     * run: resumed from the journal, since each row of the CSV is one of the journal's; the
     * same with a row of the CSV edited is refused */
    rc = tu_run(out, sizeof out,
                "cd '%s' && h=$(sed -n 's/^# config-hash: //p' a.effective.yaml) && "
                "for p in half bad; do cp a.effective.yaml $p.effective.yaml && "
                "{ echo \"# eilc journal: config-hash $h, runs 0:2\"; cat a.csv; } "
                ">$p.csv.partial && grep -e '^case,' -e ',0,[0-9]*,' a.csv >$p.csv; done && "
                "sed -i '3 s/,0,1,[0-9]/&1/' bad.csv && ! cmp -s half.csv bad.csv",
                dir);
    assert_int_equal(rc, 0);
    rc = tu_run(out, sizeof out, "cd '%s' && %s run %s " SMALL " --runs 2 --resume -o bad.csv",
                dir, BIN, PAPER);
    assert_int_equal(rc, 2);
    expect_in_out("cannot resume: bad.csv is not the file bad.effective.yaml describes (");
    expect_in_out("after its run, and bad.csv:3: case 'Test 1' run 0 iteration 1 differs from the journal's; "
                  "run without --resume to compute it again");
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run %s --set sampling.N=300 --set ilc.iterations=3 --runs 2 "
                "--resume -o half.csv",
                dir, BIN, PAPER);
    if (rc != 0)
        fail_msg("resume of a half-committed pair: exit %d: %s", rc, out);
    expect_in_out("--resume: half.csv is not the file half.effective.yaml describes (");
    expect_in_out("; each of its rows is in the journal half.csv.partial, which is used");
    same_files(at(dir, "a.csv"), at(dir, "half.csv"));
    expect_pair(at(dir, "half.csv"), at(dir, "half.effective.yaml"));
    tu_run(out, sizeof out, "grep -c '^# complete: 10 runs$' '%s'", at(dir, "half.effective.yaml"));
    assert_string_equal(out, "1\n");

    /* merge: a shard whose CSV is another run's, a shard still being written */
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run %s " SMALL " --runs 0:1 --of 2 -o s0.csv && "
                "%s run %s " SMALL " --runs 1:2 --of 2 -o s1.csv && "
                "%s run %s " SMALL " --runs 1:2 --of 2 --seed 3 -o s1x.csv && "
                "%s merge -q -o m.csv s0.csv s1.csv && cp s1.csv s1.orig.csv && "
                "cp s1x.csv s1.csv",
                dir, BIN, PAPER, BIN, PAPER, BIN, PAPER, BIN);
    assert_int_equal(rc, 0);
    rc = tu_run(out, sizeof out, "cd '%s' && %s merge -o m2.csv s0.csv s1.csv", dir, BIN);
    assert_int_equal(rc, 2);
    expect_in_out("merge: s1.csv is not the file s1.effective.yaml describes (");
    expect_in_out("): edited, cut short or replaced after its run");
    rc = tu_run(out, sizeof out,
                "cd '%s' && cp s1.orig.csv s1.csv && touch s0.csv.partial && "
                "%s merge -o m2.csv s0.csv s1.csv",
                dir, BIN);
    assert_int_equal(rc, 2);
    expect_in_out("merge: s0.csv has a journal s0.csv.partial: its run is still computing, or was "
                  "killed");
    assert_false(exists(at(dir, "m2.csv")));
    remove_dir(dir);
}

/* ---- 5. --blas-threads ----------------------------------------------------------------------- */

static void test_blas_threads_are_part_of_the_configuration(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
#define LIFTED "--set sampling.N=300 --set ilc.iterations=2 --set ilc.solver=lifted -q"
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && %s run %s " LIFTED " --runs 0:1 --blas-threads 2 -o t2.csv && "
                    "%s run %s " LIFTED " --runs 1:2 -o t1.csv",
                    dir, BIN, JD, BIN, JD);
    assert_int_equal(rc, 0);
    rc = tu_run(out, sizeof out, "cd '%s' && %s merge -o m.csv t2.csv t1.csv", dir, BIN);
    assert_int_equal(rc, 2);
    expect_in_out("merge: t1.csv is a different configuration from t2.csv");
    tu_run(out, sizeof out, "grep -c '^  blas_threads: 2$' '%s'", at(dir, "t2.effective.yaml"));
    assert_string_equal(out, "1\n");
    /* --resume with another count */
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run %s " LIFTED " --runs 2 -o r.csv && "
                "%s run %s " LIFTED " --runs 2 --blas-threads 2 --resume -o r.csv",
                dir, BIN, JD, BIN, JD);
    assert_int_equal(rc, 2);
    expect_in_out("cannot resume: r.csv belongs to another configuration");
    /* the key and the option are one setting; the effective file reruns to the same numbers */
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run %s " LIFTED " --runs 2 --blas-threads 2 -o o.csv && "
                "%s run %s " LIFTED " --runs 2 --set montecarlo.blas_threads=2 -o k.csv && "
                "%s run o.effective.yaml -q -o again.csv",
                dir, BIN, JD, BIN, JD, BIN);
    assert_int_equal(rc, 0);
    same_files(at(dir, "o.csv"), at(dir, "k.csv"));
    same_files(at(dir, "o.csv"), at(dir, "again.csv"));
    assert_int_equal(tu_run(out, sizeof out, "%s analyze %s --blas-threads 2", BIN, JD), 2);
    remove_dir(dir);
}

/* ---- 6. the batch's total -------------------------------------------------------------------- */

static void test_shards_state_the_batch_total(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
#define SHARD "--set sampling.N=300 --set ilc.iterations=2 -q"
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && %s run %s " SHARD " --runs 6 -o full.csv && "
                    "%s run %s " SHARD " --runs 0:2 --of 6 -o s0.csv && "
                    "%s run %s " SHARD " --runs 2:4 --of 6 -o s1.csv && "
                    "%s run %s " SHARD " --runs 4:6 --of 6 -o s2.csv",
                    dir, BIN, PAPER, BIN, PAPER, BIN, PAPER, BIN, PAPER);
    assert_int_equal(rc, 0);
    /* the last shard missing: a gap like any other */
    rc = tu_run(out, sizeof out, "cd '%s' && %s merge -o m.csv s0.csv s1.csv", dir, BIN);
    assert_int_equal(rc, 2);
    expect_in_out("merge: runs 4..5 are in no shard");
    assert_false(exists(at(dir, "m.csv")));
    rc = tu_run(out, sizeof out, "cd '%s' && %s merge -q -o m.csv s2.csv s0.csv s1.csv", dir, BIN);
    assert_int_equal(rc, 0);
    same_files(at(dir, "full.csv"), at(dir, "m.csv"));
    tu_run(out, sizeof out, "grep -e '^  runs:' -e '^# s0.csv' '%s'", at(dir, "s0.effective.yaml"));
    assert_string_equal(out, "  runs: 6\n# s0.csv holds runs 0..1 of the 6 runs of this "
                             "configuration (--runs 0:2 --of 6)\n");
    /* --of only with a shard it holds; a shard without it is told what it states */
    static const char *const bad[][2] = {
        {"--of 6", "--of TOTAL goes with --runs A:B"},
        {"--runs 0:7 --of 6", "--runs 0:7 --of 6: the shard ends after the batch's last run"},
        {"--runs 0:2 --of 0", "--of '0': expected an integer from 1 to 10^9"},
        {"--runs 0:2 --of x", "--of 'x'"},
        {"--runs 0:2 --of", "--of needs the batch's number of runs"},
    };
    for (int i = 0; i < 5; i++) {
        rc = tu_run(out, sizeof out, "cd '%s' && %s run %s " SHARD " -o u.csv %s", dir, BIN, PAPER,
                    bad[i][0]);
        assert_int_equal(rc, 2);
        expect_in_out(bad[i][1]);
    }
    assert_int_equal(tu_run(out, sizeof out, "%s analyze %s --of 6", BIN, PAPER), 2);
    rc = tu_run(out, sizeof out,
                "cd '%s' && %s run %s --set sampling.N=300 --set ilc.iterations=1 --runs 0:1 "
                "-o n.csv >/dev/null",
                dir, BIN, PAPER);
    assert_int_equal(rc, 0);
    expect_in_out("note: --runs 0:1 is a shard of a batch of 1 runs; if the batch has more, give "
                  "--of TOTAL");
    remove_dir(dir);
}

/* ---- 7. memory limits ------------------------------------------------------------------------- */

static void test_address_space_limit(void **state)
{
    (void)state;
#if defined(__SANITIZE_ADDRESS__)
    /* AddressSanitizer's shadow memory does not fit under any such limit */
    skip();
#endif
    const char *dir = tu_temp_dir();
    /* 2 workers of a lifted N = 2000: 2 x 128 MiB of OpenBLAS buffers, stacks and arenas do not
     * fit in 500 MB; before, the run started and spun inside OpenBLAS until killed */
    int rc = tu_run(out, sizeof out,
                    "ulimit -v 500000 && exec timeout -s KILL 30 %s run %s --runs 2 "
                    "--set ilc.iterations=1 --set sampling.N=2000 --set ilc.solver=lifted "
                    "--set 'cases=[{name: a}]' --jobs 2 -q -o '%s/o.csv'",
                    BIN, PAPER, dir);
    if (rc != 2)
        fail_msg("exit %d (137: spun until killed), expected 2: %s", rc, out);
    expect_in_out("needs ");
    expect_in_out("bytes of address space");
    expect_in_out("OpenBLAS's buffer of 134221824 bytes for every thread that calls it");
    expect_in_out("but the address-space limit (ulimit -v) (512000000 bytes, ");
    /* one worker fits */
    rc = tu_run(out, sizeof out,
                "ulimit -v 500000 && exec timeout -s KILL 60 %s run %s --runs 1 "
                "--set ilc.iterations=1 --set sampling.N=2000 --set ilc.solver=lifted "
                "--set 'cases=[{name: a}]' --jobs 1 -q -o '%s/o.csv'",
                BIN, PAPER, dir);
    if (rc != 0)
        fail_msg("one worker: exit %d: %s", rc, out);
    /* no room for OpenBLAS's first buffer: refused before any LAPACK call, run or analyze */
    rc = tu_run(out, sizeof out,
                "ulimit -v 150000 && exec timeout -s KILL 30 %s run %s " QUICK " -o '%s/p.csv'", BIN,
                JD, dir);
    assert_int_equal(rc, 2);
    expect_in_out("but OpenBLAS reserves 134221824 for the first thread that calls it");
    rc = tu_run(out, sizeof out, "ulimit -v 150000 && exec timeout -s KILL 30 %s analyze %s", BIN,
                JD);
    assert_int_equal(rc, 2);
    rc = tu_run(out, sizeof out,
                "ulimit -v 400000 && exec timeout -s KILL 30 %s analyze %s --set sampling.N=4000",
                BIN, JD);
    assert_int_equal(rc, 2);
    expect_in_out("analyze: sampling.N = 4000 needs ");
    expect_in_out("bytes of address space");
    /* OpenBLAS's own threads (one per core unless OPENBLAS_NUM_THREADS says otherwise) retry
     * their buffer too when it does not fit: eilc still ends, also a command without LAPACK */
    rc = tu_run(out, sizeof out,
                "unset OPENBLAS_NUM_THREADS; ulimit -v 100000 && exec timeout -s KILL 30 %s "
                "--version",
                BIN);
    if (rc != 0)
        fail_msg("eilc --version under ulimit -v 100000: exit %d: %s", rc, out);
    tu_run(out, sizeof out, "ls -A '%s'", dir);
    assert_string_equal(out, "o.csv\no.effective.yaml\n");
    remove_dir(dir);
}

/* ---- 8. standard output ---------------------------------------------------------------------- */

static void test_standard_output_errors(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    if (mknod(at(dir, "full"), S_IFCHR | 0666, makedev(1, 7)) != 0) {
        print_message("[  NOTE    ] cannot make a full device (mknod: %s): skipped\n",
                      strerror(errno));
        skip();
    }
    static const char *const commands[] = {"analyze " JD " --set sampling.N=300", "--help",
                                           "config --keys", "run " JD " " QUICK " -o @/o.csv"};
    for (int i = 0; i < 4; i++) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "%s", commands[i]);
        char *slot = strchr(cmd, '@');
        if (slot) { /* the folder */
            char rest[1024];
            snprintf(rest, sizeof rest, "%s", slot + 1);
            snprintf(slot, sizeof cmd - (size_t)(slot - cmd), "%s%s", dir, rest);
        }
        int rc = tu_run(out, sizeof out, "%s %s >'%s/full'", BIN, cmd, dir);
        if (rc != 1)
            fail_msg("eilc %s > full: exit %d, expected 1: %s", cmd, rc, out);
        expect_in_out("eilc: cannot write to standard output: No space left on device");
    }
    /* the results themselves were written */
    expect_pair(at(dir, "o.csv"), at(dir, "o.effective.yaml"));
    /* a reader that goes away: quiet, and the command's own status (was 141, SIGPIPE) */
    int rc = tu_run(out, sizeof out,
                    "bash -c '{ sleep 0.3; exec %s analyze %s --set sampling.N=300; } | true; "
                    "echo status ${PIPESTATUS[0]}'",
                    BIN, JD);
    assert_int_equal(rc, 0);
    assert_string_equal(out, "status 0\n");
    remove_dir(dir);
}

/* ---- 9. the summary -------------------------------------------------------------------------- */

static void test_summary_names_what_was_written(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out, "%s run %s " QUICK " -o '%s/o.csv' --set "
                                     "'output.trajectories=%s/t.csv' 2>/dev/null",
                    BIN, JD, dir, dir);
    assert_int_equal(rc, 0);
    char want[8400];
    snprintf(want, sizeof want, "wrote %s/o.csv and %s/o.effective.yaml and %s/t.csv\n", dir, dir,
             dir);
    expect_in_out(want);
    /* a file-size limit: nothing could be written (was: "wrote OUT.csv and ...") */
    rc = tu_run(out, sizeof out,
                "trap '' XFSZ; ulimit -f 4 || exit 99; exec %s run %s --set sampling.N=200 "
                "--set ilc.iterations=20 --runs 4 --jobs 1 -o '%s/big.csv' 2>/dev/null",
                BIN, JD, dir);
    if (rc == 99)
        skip();
    assert_int_equal(rc, 1);
    if (strstr(out, "wrote ") && !strstr(out, "wrote nothing"))
        fail_msg("the summary claims files were written:\n%s", out);
    snprintf(want, sizeof want, "wrote nothing; the completed runs are in %s/big.csv.partial\n",
             dir);
    expect_in_out(want);
    assert_false(exists(at(dir, "big.csv")));
    remove_dir(dir);
}

/* ---- 10. a signal delivered twice ------------------------------------------------------------ */

/* scancel signals eilc and its batch script, which passes the signal on: two SIGTERMs a moment
 * apart are one request, so the completed runs are still written to OUT.csv (not only
 * journalled). The trial in progress takes a while (a lifted update at N = 3000), so that the
 * second signal comes while eilc still computes. */
static void test_signal_delivered_twice_is_one_request(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && (%s run %s --set sampling.N=3000 --set ilc.iterations=1 --runs 50 "
                    "--set ilc.solver=lifted --set 'cases=[{name: a}]' --jobs 1 -q -o out.csv & "
                    "p=$!; "
                    "while [ \"$(cat out.csv.partial 2>/dev/null | wc -l)\" -lt 4 ]; do sleep 0.01; "
                    "done; kill -TERM $p; sleep 0.05; kill -TERM $p; wait $p; echo status=$?)",
                    dir, BIN, PAPER);
    assert_int_equal(rc, 0);
    expect_in_out("status=143");
    expect_in_out("interrupted by signal 15 after ");
    tu_run(out, sizeof out, "grep -c '^# incomplete: ' '%s'", at(dir, "out.effective.yaml"));
    assert_string_equal(out, "1\n");
    tu_run(out, sizeof out, "grep -c '^#' '%s'", at(dir, "out.csv"));
    assert_string_equal(out, "0\n");
    assert_false(exists(at(dir, "out.csv.partial")));
    remove_dir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_special_files_are_not_replaced),
        cmocka_unit_test(test_symlinked_output_is_written_through),
        cmocka_unit_test(test_outputs_that_are_inputs),
        cmocka_unit_test(test_one_writer_at_a_time),
        cmocka_unit_test(test_results_and_effective_file_are_one_pair),
        cmocka_unit_test(test_blas_threads_are_part_of_the_configuration),
        cmocka_unit_test(test_shards_state_the_batch_total),
        cmocka_unit_test(test_address_space_limit),
        cmocka_unit_test(test_standard_output_errors),
        cmocka_unit_test(test_summary_names_what_was_written),
        cmocka_unit_test(test_signal_delivered_twice_is_one_request),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
