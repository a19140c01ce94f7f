/*
 * The files of `eilc step`, `eilc simulate` and `eilc evaluate` follow the discipline of
 * `eilc run` (batch.h: eilc_batch_check_files, the locks, the set commit of atomic.h), through
 * the real binary:
 *   1. an output that is an input — the configuration file, plant.library of a plugin plant,
 *      reference.file, the trial, the baseline, --input, a truth file; by its name, a symbolic
 *      or a hard link — or another output, or an input named as an output's lock file or as
 *      one of its temporaries, is refused, exit 2, and every file stays as it was (run too);
 *   2. an output that exists and is not a regular file (a FIFO, a dangling symbolic link, a
 *      link to a FIFO, a character device of our own when root) is refused, exit 2, and stays;
 *   3. every output is checked before any work: a missing folder of the report or of the truth
 *      file leaves U_NEXT or the log untouched (exit 2); the outputs are committed as one set: a
 *      report that cannot be written (a file-size limit) leaves U_NEXT as it was, and the message
 *      then says "nothing was written" truthfully;
 *   4. an output another eilc holds the lock of is refused (exit 2, nothing written);
 *   5. step, simulate and check-model refuse at once when the address-space limit leaves no
 *      room for OpenBLAS's buffer (they spun for ever), as run and analyze do;
 *   6. evaluate reads its files row by row: two truth files of 10^6 rows each under a 300 MB
 *      address-space limit (131 doubles a row, 1 GB, before), rho and rmse to the closed form;
 *   7. a number leaves only finite: a baseline of zero estimated error is refused (exit 1, it
 *      was rho_est: inf); |u|_2 of u = 1e160 is 1e160 sqrt(N) (it was inf); evaluate's sums of
 *      an error of 1e200 and of errors of 1e-170 (whose squares overflow, underflow) give rho
 *      and rmse to 1e-15 of the closed form (they were inf and a made-up 0, and a refusal of
 *      an error "zero at every t"); a rho beyond the range of a double is refused (exit 1).
 * Each check fails without the change that introduced it (the input overwritten, the FIFO
 * replaced by a regular file, U_NEXT replaced, exit 0, a spin until the timeout, out of memory).
 */
/* mknod() and S_IFCHR are X/Open's */
#define _XOPEN_SOURCE 700

#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#define BIN     EILC_BINARY
#define MSD     EILC_TEST_DATA_DIR "/offline/msd.yaml"
#define REFCFG  EILC_TEST_DATA_DIR "/reference/ref_lti_reffile.yaml"
#define REFCSV  EILC_TEST_DATA_DIR "/reference/ref_lti_reffile_r.csv"
#define PLUGIN  EILC_SOURCE_DIR "/configs/plugins/flexible_joint.yaml"
#define LIBFJ   EILC_EXAMPLE_PLUGIN_DIR "/libflexible_joint.so"
#define SHORT   "--set sampling.N=50"
/* the plugin's configuration copied beside its library's copy (plant.library is relative to it) */
#define PSHORT  "--set sampling.N=200 --set plant.library=lib.so"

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

static void expect_unchanged(const char *dir, char *before, const char *what)
{
    char *after = snapshot(dir);
    if (strcmp(before, after) != 0)
        fail_msg("%s: the folder %s changed; before:\n%s\nafter:\n%s\neilc said:\n%s", what, dir,
                 before, after, out);
    free(after);
    free(before);
}

/* The folder of the checks: the configurations (the plugin's library a copy of its own), their
 * logs and truth files, a U_NEXT. */
static const char *setup_dir(void)
{
    const char *dir = tu_temp_dir();
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && cp '%s' cfg.yaml && cp '%s' ref.yaml && cp '%s' . && "
                    "cp '%s' lib.so && cp '%s' p.yaml && "
                    "'%s' simulate cfg.yaml " SHORT " -o trial.csv --truth truth0.csv && "
                    "'%s' simulate cfg.yaml " SHORT " --iteration 1 -o base.csv --truth truth1.csv "
                    "&& '%s' step cfg.yaml " SHORT " --trial trial.csv -o u1.csv && "
                    "'%s' simulate ref.yaml -o rtrial.csv && "
                    "'%s' simulate p.yaml " PSHORT " -o ptrial.csv && "
                    "ln -s cfg.yaml link.yaml && ln cfg.yaml hard.yaml && ln -s trial.csv "
                    "tlink.csv && ln truth1.csv thard.csv && cp trial.csv ul.csv.lock && "
                    "cp cfg.yaml o.csv.lock && cp trial.csv ut.csv.tmp.Ab12Cd && "
                    "cp cfg.yaml p.csv.tmp.q1w2e3",
                    dir, MSD, REFCFG, REFCSV, LIBFJ, PLUGIN, BIN, BIN, BIN, BIN, BIN);
    if (rc != 0)
        fail_msg("setup: exit %d: %s", rc, out);
    return dir;
}

/* ---- 1. outputs that are inputs ---------------------------------------------------------------- */

static void test_outputs_that_are_inputs(void **state)
{
    (void)state;
    const char *dir = setup_dir();
    static const char *const step = "step cfg.yaml " SHORT " --trial trial.csv";
    static const char *const sim = "simulate cfg.yaml " SHORT;
    static const char *const pstep = "step p.yaml " PSHORT " --case 'Test 1' --trial ptrial.csv";
    static const char *const psim = "simulate p.yaml " PSHORT;
    static const struct {
        const char *cmd, *args, *says;
    } cases[] = {
        /* the configuration file, by its name and by links */
        {"step", "-o cfg.yaml", "U_NEXT (-o) 'cfg.yaml' is the same file as the configuration "
                                "file 'cfg.yaml', which this run reads: it would be replaced"},
        {"step", "-o u.csv --report cfg.yaml",
         "the report (--report) 'cfg.yaml' is the same file as the configuration file"},
        {"step", "-o u.csv --report hard.yaml",
         "the report (--report) 'hard.yaml' is the same file as the configuration file"},
        {"sim", "-o cfg.yaml", "the trial log (-o) 'cfg.yaml' is the same file as the "
                               "configuration file"},
        {"sim", "-o t.csv --truth link.yaml",
         "the truth file (--truth) 'link.yaml' is the same file as the configuration file"},
        /* the arguments read */
        {"step", "-o trial.csv", "U_NEXT (-o) 'trial.csv' is the same file as the trial (--trial)"},
        {"step", "-o u.csv --report tlink.csv",
         "the report (--report) 'tlink.csv' is the same file as the trial (--trial)"},
        {"step", "-o base.csv --baseline base.csv",
         "U_NEXT (-o) 'base.csv' is the same file as the baseline (--baseline)"},
        {"step", "-o u.csv --report ./base.csv --baseline base.csv",
         "the report (--report) './base.csv' is the same file as the baseline"},
        {"sim", "--input u1.csv -o u1.csv",
         "the trial log (-o) 'u1.csv' is the same file as the input (--input)"},
        {"sim", "--input u1.csv -o t.csv --truth u1.csv",
         "the truth file (--truth) 'u1.csv' is the same file as the input (--input)"},
        /* the outputs one another */
        {"step", "-o r.yaml --report r.yaml",
         "the report (--report) 'r.yaml' is the same file as U_NEXT (-o) 'r.yaml'"},
        {"sim", "-o x.csv --truth ./x.csv",
         "the truth file (--truth) './x.csv' is the same file as the trial log (-o)"},
        /* reference.file */
        {"rstep", "-o ref_lti_reffile_r.csv",
         "U_NEXT (-o) 'ref_lti_reffile_r.csv' is the same file as reference.file"},
        {"rsim", "-o t.csv --truth ref_lti_reffile_r.csv",
         "the truth file (--truth) 'ref_lti_reffile_r.csv' is the same file as reference.file"},
        /* plant.library of a plugin plant */
        {"pstep", "-o u.csv --report lib.so",
         "the report (--report) 'lib.so' is the same file as plant.library"},
        {"psim", "-o lib.so", "the trial log (-o) 'lib.so' is the same file as plant.library"},
        {"psim", "-o t.csv --truth lib.so",
         "the truth file (--truth) 'lib.so' is the same file as plant.library"},
        /* an input named as an output's lock file (taking the lock would truncate it,
         * releasing it remove it): for run too */
        {"raw", "step cfg.yaml " SHORT " --trial ul.csv.lock -o ul.csv",
         "the lock file of U_NEXT (-o) 'ul.csv', 'ul.csv.lock' is the same file as the trial"},
        {"raw", "run o.csv.lock " SHORT " --runs 1 -q -o o.csv",
         "the lock file of the results file 'o.csv', 'o.csv.lock' is the same file as the "
         "configuration file 'o.csv.lock'"},
        /* an input named as an output's temporary (removed as a dead writer's) */
        {"raw", "step cfg.yaml " SHORT " --trial ut.csv.tmp.Ab12Cd -o ut.csv",
         "the trial (--trial) 'ut.csv.tmp.Ab12Cd' is named as a temporary file of U_NEXT (-o) "
         "'ut.csv', which eilc removes as one a killed writer left"},
        {"raw", "run p.csv.tmp.q1w2e3 " SHORT " --runs 1 -q -o p.csv",
         "the configuration file 'p.csv.tmp.q1w2e3' is named as a temporary file of the results "
         "file 'p.csv'"},
        /* eilc run reads the same list of the configuration's files */
        {"prun", "-q --runs 1 -o lib.so",
         "the results file 'lib.so' is the same file as plant.library"},
        /* evaluate: a truth file read */
        {"eval", "truth0.csv truth1.csv -o truth0.csv",
         "the output (-o) 'truth0.csv' is the same file as truth file 'truth0.csv'"},
        {"eval", "truth0.csv truth1.csv -o thard.csv",
         "the output (-o) 'thard.csv' is the same file as truth file 'truth1.csv'"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *c = cases[i].cmd, *prefix = !strcmp(c, "step")    ? step
                                               : !strcmp(c, "sim")    ? sim
                                               : !strcmp(c, "rstep")  ? "step ref.yaml --trial rtrial.csv"
                                               : !strcmp(c, "rsim")   ? "simulate ref.yaml"
                                               : !strcmp(c, "pstep")  ? pstep
                                               : !strcmp(c, "psim")   ? psim
                                               : !strcmp(c, "prun")   ? "run p.yaml " PSHORT
                                               : !strcmp(c, "raw")    ? ""
                                                                      : "evaluate";
        char *before = snapshot(dir);
        int rc = tu_run(out, sizeof out, "cd '%s' && '%s' %s %s", dir, BIN, prefix, cases[i].args);
        if (rc != 2)
            fail_msg("eilc %s %s: exit %d, expected 2: %s", prefix, cases[i].args, rc, out);
        expect_in_out(cases[i].says);
        expect_unchanged(dir, before, cases[i].args);
    }
    remove_dir(dir);
}

/* ---- 2. special files ------------------------------------------------------------------------- */

static void test_special_outputs_are_not_replaced(void **state)
{
    (void)state;
    const char *dir = setup_dir();
    /* devices of our own (never /dev's): only root may make them */
    const int device = mknod(at(dir, "null"), S_IFCHR | 0666, makedev(1, 3)) == 0;
    assert_int_equal(mkfifo(at(dir, "fifo"), 0644), 0);
    assert_int_equal(symlink("fifo", at(dir, "to-fifo")), 0);
    assert_int_equal(symlink("nowhere", at(dir, "dangling")), 0);
    static const struct {
        const char *name, *says;
        int device;
    } files[] = {
        {"null", "exists and is a character device, not a regular file", 1},
        {"fifo", "exists and is a FIFO, not a regular file", 0},
        {"to-fifo", "exists and is a FIFO, not a regular file", 0},
        {"dangling", "is a symbolic link to a file that does not exist", 0},
    };
    static const char *const commands[] = {
        "step cfg.yaml " SHORT " --trial trial.csv -o %s",
        "step cfg.yaml " SHORT " --trial trial.csv -o u.csv --report %s",
        "simulate cfg.yaml " SHORT " -o %s",
        "simulate cfg.yaml " SHORT " -o t.csv --truth %s",
        "evaluate truth0.csv truth1.csv -o %s",
    };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        if (files[i].device && !device)
            continue;
        for (size_t j = 0; j < sizeof commands / sizeof commands[0]; j++) {
            char args[512];
            snprintf(args, sizeof args, commands[j], files[i].name);
            char *before = snapshot(dir);
            int rc = tu_run(out, sizeof out, "cd '%s' && '%s' %s", dir, BIN, args);
            if (rc != 2)
                fail_msg("eilc %s: exit %d, expected 2: %s", args, rc, out);
            expect_in_out(files[i].says);
            expect_unchanged(dir, before, args);
        }
    }
    if (device) { /* still the device it was */
        struct stat st;
        assert_int_equal(stat(at(dir, "null"), &st), 0);
        assert_true(S_ISCHR(st.st_mode) && st.st_rdev == makedev(1, 3));
    }
    remove_dir(dir);
}

/* ---- 3. every output checked first, the outputs committed as a set ---------------------------- */

static void test_outputs_checked_and_committed_as_a_set(void **state)
{
    (void)state;
    const char *dir = setup_dir();
    int rc = tu_run(out, sizeof out, "cd '%s' && echo old >u.csv && echo old >t.csv", dir);
    assert_int_equal(rc, 0);
    static const struct {
        const char *args, *says;
    } cases[] = {
        {"step cfg.yaml " SHORT " --trial trial.csv -o u.csv --report nodir/r.yaml",
         "the report (--report) 'nodir/r.yaml': folder 'nodir' does not exist"},
        {"step cfg.yaml " SHORT " --trial trial.csv -o u.csv --report cfg.yaml/r.yaml",
         "the report (--report) 'cfg.yaml/r.yaml': folder 'cfg.yaml' is not a folder"},
        {"step cfg.yaml " SHORT " --trial trial.csv -o nodir/u.csv --report r.yaml",
         "U_NEXT (-o) 'nodir/u.csv': folder 'nodir' does not exist"},
        {"simulate cfg.yaml " SHORT " -o t.csv --truth nodir/truth.csv",
         "the truth file (--truth) 'nodir/truth.csv': folder 'nodir' does not exist"},
        {"simulate cfg.yaml " SHORT " -o t.csv --truth ''",
         "the truth file (--truth) '': expected a file name, not a folder"},
        {"evaluate truth0.csv truth1.csv -o nodir/rho.csv",
         "the output (-o) 'nodir/rho.csv': folder 'nodir' does not exist"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *before = snapshot(dir);
        rc = tu_run(out, sizeof out, "cd '%s' && '%s' %s", dir, BIN, cases[i].args);
        if (rc != 2)
            fail_msg("eilc %s: exit %d, expected 2: %s", cases[i].args, rc, out);
        expect_in_out(cases[i].says);
        expect_unchanged(dir, before, cases[i].args);
    }

    /* a path that is not UTF-8 is a file name like any other here (no effective file names
     * it, as run's does) */
    rc = tu_run(out, sizeof out,
                "cd '%s' && '%s' simulate cfg.yaml " SHORT " -o \"$(printf 'x\\377.csv')\" && "
                "test -f \"$(printf 'x\\377.csv')\" && rm \"$(printf 'x\\377.csv')\"",
                dir, BIN);
    if (rc != 0)
        fail_msg("simulate -o a path that is not UTF-8: exit %d: %s", rc, out);

    /* U_NEXT of N = 4 (about 150 bytes) fits under a file-size limit of 512 bytes, the report
     * (about 900) does not: the set is not committed, U_NEXT stays, and the message is true */
    rc = tu_run(out, sizeof out,
                "cd '%s' && cp '%s/logs/bad/config.yaml' c4.yaml && "
                "'%s' simulate c4.yaml -o t4.csv && '%s' step c4.yaml --trial t4.csv -o free.csv "
                "--report free.yaml && wc -c <free.csv && wc -c <free.yaml",
                dir, EILC_TEST_DATA_DIR, BIN, BIN);
    assert_int_equal(rc, 0);
    long usize = 0, rsize = 0;
    assert_int_equal(sscanf(out, "%ld %ld", &usize, &rsize), 2);
    assert_true(usize < 512 && rsize > 512);
    char *before = snapshot(dir);
    rc = tu_run(out, sizeof out,
                "cd '%s' && trap '' XFSZ; ulimit -f 1 || exit 99; exec '%s' step c4.yaml "
                "--trial t4.csv -o u.csv --report r.yaml",
                dir, BIN);
    if (rc == 99)
        skip();
    if (rc == 0) {
        /* a shell whose ulimit -f counts 1024-byte blocks: the report fits, nothing to see */
        print_message("[  NOTE    ] ulimit -f 1 is more than 512 bytes here: skipped\n");
        remove_dir(dir);
        skip();
    }
    if (rc != 1)
        fail_msg("step under a file-size limit: exit %d, expected 1: %s", rc, out);
    expect_in_out("cannot write r.yaml: File too large");
    expect_in_out("eilc: step: input/output error; nothing was written");
    expect_unchanged(dir, before, "the report cut by the file-size limit");
    remove_dir(dir);
}

/* ---- 4. one writer at a time ------------------------------------------------------------------ */

static void test_locked_output_is_refused(void **state)
{
    (void)state;
    if (tu_run(out, sizeof out, "command -v flock") != 0)
        skip(); /* util-linux's flock(1) is not installed */
    const char *dir = setup_dir();
    static const char *const commands[][2] = {
        {"step cfg.yaml " SHORT " --trial trial.csv -o u.csv --report r.yaml", "r.yaml"},
        {"simulate cfg.yaml " SHORT " -o t.csv --truth x.csv", "t.csv"},
        {"evaluate truth0.csv truth1.csv -o rho.csv", "rho.csv"},
    };
    for (int i = 0; i < 3; i++) {
        /* another holder of the output's lock (flock(1) on TARGET.lock, as eilc takes it) */
        int rc = tu_run(out, sizeof out,
                        "cd '%s' && rm -f held && (flock '%s.lock' -c 'touch held; while [ -e "
                        "held ]; do sleep 0.01; done' >/dev/null 2>&1 & p=$!; while [ ! -e held "
                        "]; do sleep 0.01; done; '%s' %s; echo \"rc=$?\"; rm -f held; wait $p; "
                        "rm -f '%s.lock')",
                        dir, commands[i][1], BIN, commands[i][0], commands[i][1]);
        assert_int_equal(rc, 0);
        expect_in_out("rc=2");
        expect_in_out("is being written by another eilc");
        tu_run(out, sizeof out, "cd '%s' && ls u.csv r.yaml t.csv x.csv rho.csv 2>/dev/null",
               dir);
        if (out[0])
            fail_msg("%s: written despite the lock: %s", commands[i][0], out);
    }
    remove_dir(dir);
}

/* ---- 5. no room for OpenBLAS's buffer --------------------------------------------------------- */

static void test_no_room_for_openblas(void **state)
{
    (void)state;
#if defined(__SANITIZE_ADDRESS__)
    /* AddressSanitizer's shadow memory does not fit under any such limit */
    skip();
#endif
    const char *dir = setup_dir();
    static const char *const commands[] = {
        "step cfg.yaml " SHORT " --trial trial.csv -o u.csv --report r.yaml",
        "simulate cfg.yaml " SHORT " -o t.csv --truth x.csv",
        "check-model p.yaml " PSHORT,
        "run cfg.yaml " SHORT " -q -o o.csv",
    };
    for (int i = 0; i < 4; i++) {
        char *before = snapshot(dir);
        int rc = tu_run(out, sizeof out,
                        "cd '%s' && ulimit -v 150000 && exec timeout -s KILL 30 '%s' %s", dir,
                        BIN, commands[i]);
        if (rc != 2)
            fail_msg("%s under ulimit -v 150000: exit %d (137: spun until killed), expected 2: %s",
                     commands[i], rc, out);
        expect_in_out("but OpenBLAS reserves 134221824 for the first thread that calls it");
        expect_unchanged(dir, before, commands[i]);
    }
    /* evaluate calls no BLAS: it runs */
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && ulimit -v 150000 && exec timeout -s KILL 30 '%s' evaluate "
                    "truth0.csv truth1.csv",
                    dir, BIN);
    if (rc != 0)
        fail_msg("evaluate under ulimit -v 150000: exit %d: %s", rc, out);
    remove_dir(dir);
}

/* ---- 6. evaluate row by row ------------------------------------------------------------------- */

static void test_evaluate_memory_does_not_grow_with_the_file(void **state)
{
    (void)state;
#if defined(__SANITIZE_ADDRESS__)
    skip();
#endif
    const char *dir = tu_temp_dir();
    /* e = 2 and e = 1 at every t: rho_1 = 100 * 1 / 2 = 50, rmse 2 and 1, exactly */
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && awk 'BEGIN { print \"t,e\"; for (i = 0; i < 1000000; i++) "
                    "print i \",2\" }' >a.csv && awk 'BEGIN { print \"t,e\"; for (i = 0; i < "
                    "1000000; i++) print i \",1\" }' >b.csv && ulimit -v 300000 && exec timeout "
                    "-s KILL 60 '%s' evaluate a.csv b.csv",
                    dir, BIN);
    if (rc != 0)
        fail_msg("evaluate of two files of 10^6 rows under ulimit -v 300000: exit %d: %s", rc,
                 out);
    assert_string_equal(out, "k,rho,rmse\n0,100,2\n1,50,1\n");
    remove_dir(dir);
}

/* ---- 7. numbers that leave are finite ---------------------------------------------------------- */

/* The number after "KEY: " in text (the report), failing when it is missing or not finite. */
static double report_number(const char *text, const char *key)
{
    char want[64];
    snprintf(want, sizeof want, "\n%s: ", key);
    const char *p = strstr(text, want);
    if (!p)
        fail_msg("no %s in the report:\n%s", key, text);
    char *end;
    const double v = strtod(p + strlen(want), &end);
    if (end == p + strlen(want) || !isfinite(v))
        fail_msg("%s is not a finite number in the report:\n%s", key, text);
    return v;
}

/* Field j (from 0) of line i (from 0) of text, a finite number. */
static double csv_number(const char *text, int i, int j)
{
    const char *p = text;
    for (int k = 0; k < i && p; k++)
        p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL;
    for (int k = 0; k < j && p; k++)
        p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
    if (!p)
        fail_msg("no field %d on line %d of\n%s", j, i, text);
    char *end;
    const double v = strtod(p, &end);
    if (end == p || !isfinite(v))
        fail_msg("field %d of line %d is not a finite number:\n%s", j, i, text);
    return v;
}

static void test_numbers_are_finite_or_refused(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    /* the LTI plant measured directly (estimator none: z_hat is the measurement z1): a baseline
     * whose z1 is its r has an estimated error of exactly zero; u = 1e160 at every sample has
     * |u|_2 = 1e160 sqrt(N), whose square overflows */
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && cp '%s/offline/msd_none.yaml' none.yaml && "
                    "'%s' simulate none.yaml " SHORT " -o tn.csv && "
                    "awk -F, 'BEGIN { OFS = \",\" } NR > 1 { $3 = $4 } { print }' tn.csv >zero.csv && "
                    "awk -F, 'BEGIN { OFS = \",\" } NR > 1 { $2 = \"1e160\" } { print }' tn.csv "
                    ">big.csv",
                    dir, EILC_TEST_DATA_DIR, BIN);
    assert_int_equal(rc, 0);
    rc = tu_run(out, sizeof out,
                "cd '%s' && '%s' step none.yaml " SHORT " --trial tn.csv --baseline zero.csv -o "
                "u.csv --report r.yaml",
                dir, BIN);
    if (rc != 1)
        fail_msg("a baseline of zero error: exit %d, expected 1: %s", rc, out);
    expect_in_out("zero.csv: the estimated error r - z_hat of the baseline is zero at every t >= 1");
    expect_in_out("nothing was written");
    assert_int_equal(access(at(dir, "u.csv"), F_OK), -1);
    assert_int_equal(access(at(dir, "r.yaml"), F_OK), -1);

    rc = tu_run(out, sizeof out,
                "cd '%s' && '%s' step none.yaml " SHORT " --trial big.csv -o u.csv --report "
                "r.yaml && cat r.yaml",
                dir, BIN);
    if (rc != 0)
        fail_msg("u = 1e160: exit %d: %s", rc, out);
    if (strstr(out, "inf") || strstr(out, "nan"))
        fail_msg("a number that is not finite in the report:\n%s", out);
    assert_close(report_number(out, "u_norm"), 1e160 * sqrt(50.0), 1e-15);
    assert_true(report_number(out, "du_norm") > 0.0);
    report_number(out, "rmse_est");

    /* evaluate (N = 4, sums over t = 1..3): one error of 1e200 (its square overflows), errors
     * of 1e-170 (their squares underflow to 0: the error is not zero), a rho beyond the range */
    rc = tu_run(out, sizeof out,
                "cd '%s' && printf 't,e\\n0,0\\n1,1e200\\n2,0\\n3,0\\n' >big0.csv && "
                "printf 't,e\\n0,0\\n1,1\\n2,1\\n3,1\\n' >one.csv && "
                "printf 't,e\\n0,1\\n1,1e-170\\n2,1e-170\\n3,1e-170\\n' >tiny0.csv && "
                "printf 't,e\\n0,1\\n1,2e-170\\n2,2e-170\\n3,2e-170\\n' >tiny1.csv && "
                "printf 't,e\\n0,1\\n1,1e-300\\n2,1e-300\\n3,1e-300\\n' >small0.csv && "
                "printf 't,e\\n0,1\\n1,1e200\\n2,1e200\\n3,1e200\\n' >large1.csv && "
                "'%s' evaluate big0.csv one.csv",
                dir, BIN);
    if (rc != 0)
        fail_msg("evaluate with an error of 1e200: exit %d: %s", rc, out);
    assert_close(csv_number(out, 1, 2), 1e200 / sqrt(3.0), 1e-15);
    assert_close(csv_number(out, 2, 1), 100.0 * sqrt(3.0) / 1e200, 1e-15);
    assert_close(csv_number(out, 2, 2), 1.0, 1e-15);
    rc = tu_run(out, sizeof out, "cd '%s' && '%s' evaluate tiny0.csv tiny1.csv", dir, BIN);
    if (rc != 0)
        fail_msg("evaluate with errors of 1e-170: exit %d: %s", rc, out);
    assert_close(csv_number(out, 1, 2), 1e-170, 1e-15);
    assert_close(csv_number(out, 2, 1), 200.0, 1e-15);
    assert_close(csv_number(out, 2, 2), 2e-170, 1e-15);
    rc = tu_run(out, sizeof out, "cd '%s' && '%s' evaluate small0.csv large1.csv -o rho.csv", dir,
                BIN);
    if (rc != 1)
        fail_msg("rho_1 = 1e502: exit %d, expected 1: %s", rc, out);
    expect_in_out("large1.csv: row k = 1: rho_1 = 100 |e_1| / |e_0| = inf is beyond the range of a "
                  "double");
    assert_int_equal(access(at(dir, "rho.csv"), F_OK), -1);
    remove_dir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_outputs_that_are_inputs),
        cmocka_unit_test(test_special_outputs_are_not_replaced),
        cmocka_unit_test(test_outputs_checked_and_committed_as_a_set),
        cmocka_unit_test(test_locked_output_is_refused),
        cmocka_unit_test(test_no_room_for_openblas),
        cmocka_unit_test(test_evaluate_memory_does_not_grow_with_the_file),
        cmocka_unit_test(test_numbers_are_finite_or_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
