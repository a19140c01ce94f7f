/*
 * What eilc writes never destroys anything (issue 15), through the real binary:
 *   1. an output that exists and is not a regular file (a device, a FIFO, a socket, a symbolic
 *      link to one or to nothing) is refused, exit 2, and stays what it was; a symbolic link to a
 *      regular file is written through (the link stays); the effective file, the journal and the
 *      trajectories are outputs too;
 *   2. an output that is an input (the configuration, reference.file, a shard of a merge; by a
 *      symbolic or a hard link, or another spelling of the path) or another output is refused,
 *      and every file stays as it was;
 * Each check fails without the change that introduced it (the device replaced, the input
 * overwritten, both writers exit 0, ...).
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
    /* the files named after OUT.csv: its effective file, its journal */
    static const char *const beside[] = {"e.effective.yaml", "j.csv.partial"};
    static const char *const outputs[] = {"e.csv", "j.csv"};
    for (int i = 0; i < 2; i++) {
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
                "cd '%s' && %s run cfg.yaml -q --runs 0:1 -o s0.csv && "
                "%s run cfg.yaml -q --runs 1:2 -o s1.csv",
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_special_files_are_not_replaced),
        cmocka_unit_test(test_symlinked_output_is_written_through),
        cmocka_unit_test(test_outputs_that_are_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
