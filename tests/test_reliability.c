/*
 * Reliability of the real binary, end to end (docs/usage.md "Exit status and errors"). Every check
 * runs `eilc` as a separate process and asserts its exit status, the key parts of its message
 * (on stderr; stdout stays empty on an error) and what it left on disk:
 *
 *   1. every file in tests/configs/bad/ (its `# expect:` substrings): exit 2, nothing written
 *      (the output folder stays empty: no CSV, no effective YAML, no temporary file);
 *   2. bad --set paths and values, bad --runs / --seed, unknown options and arguments: exit 2,
 *      the offending text in the message;
 *   3. an output folder that does not exist or is not writable: exit 2 before the run;
 *   4. a trial whose lifted matrices do not fit in memory: exit 2, the bytes needed (equal to
 *      eilc_experiment_worker_bytes()) and available, and the hint `riccati`;
 *   5. a write error (file-size limit, SIGXFSZ ignored so that write() fails with EFBIG):
 *      exit 1, the file named, nothing under the final name and no temporary file;
 *   6. SIGINT / SIGTERM during a long batch: exit 130 / 143, the number of completed runs in
 *      the message, and a well-formed CSV holding exactly those runs, each with all its
 *      iterations (at least one run, fewer than all);
 *   7. a numerical fault: exit 1, case, run, iteration, t and the deflection named; the runs
 *      completed before it are in the CSV.
 *
 * Small N and few iterations keep the whole file at a few seconds on 2 cores.
 */
#include "testutil.h"

#include "config/config.h"
#include "experiment/experiment.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define BIN     EILC_BINARY
#define REF     EILC_TEST_DATA_DIR "/reference"
#define JD      REF "/joint_deterministic.yaml"
#define BAD_DIR EILC_TEST_DATA_DIR "/configs/bad"

/* Small and quick: 3 cases x 1 run of N = 200, 3 trials each. */
#define QUICK "--set sampling.N=200 --set ilc.iterations=2 --runs 1 --quiet"

/* ------------------------------------------------------------------------------------------ */
/* Running the binary                                                                          */

typedef struct {
    int status;  ///< exit status (WEXITSTATUS), or -1 if killed by a signal
    int signal;  ///< the signal that killed it, else 0
    double wall; ///< seconds from start to exit
    char out[65536];
    char err[65536];
} run_result;

static run_result R;       /* large buffers: not on the stack */
static char scratch[4096]; /* where the captured stdout/stderr go (never an output folder) */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_seconds(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
}

static void read_capture(const char *name, char *buf, size_t cap)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    char *text = tu_read_file(path);
    snprintf(buf, cap, "%s", text ? text : "");
    free(text);
}

/* Start `/bin/sh -c CMD` with stdout and stderr captured in the scratch folder; the shell
 * command should `exec` the binary so that the pid returned is the binary's. */
static pid_t start(const char *cmd)
{
    char po[4200], pe[4200];
    snprintf(po, sizeof po, "%s/stdout", scratch);
    snprintf(pe, sizeof pe, "%s/stderr", scratch);
    pid_t pid = fork();
    if (pid < 0)
        fail_msg("fork: %s", strerror(errno));
    if (pid == 0) {
        int fo = open(po, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fe = open(pe, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fi = open("/dev/null", O_RDONLY);
        if (fo < 0 || fe < 0 || fi < 0)
            _exit(127);
        dup2(fi, 0);
        dup2(fo, 1);
        dup2(fe, 2);
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Wait for pid (at most timeout seconds, then SIGKILL and fail) and fill R. */
static void finish(pid_t pid, double t0, double timeout, const char *cmd)
{
    int st = 0;
    for (;;) {
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid)
            break;
        if (w < 0 && errno != EINTR)
            fail_msg("waitpid: %s", strerror(errno));
        if (now() - t0 > timeout) {
            kill(pid, SIGKILL);
            waitpid(pid, &st, 0);
            fail_msg("still running after %.0f s, killed: %s", timeout, cmd);
        }
        sleep_seconds(0.005);
    }
    R.wall = now() - t0;
    R.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    R.signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
    read_capture("stdout", R.out, sizeof R.out);
    read_capture("stderr", R.err, sizeof R.err);
}

static void run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static void run(const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    double t0 = now();
    finish(start(cmd), t0, 60.0, cmd);
}

/* ------------------------------------------------------------------------------------------ */
/* Assertions                                                                                  */

static void expect_status(int want)
{
    if (R.signal)
        fail_msg("killed by signal %d, expected exit %d; stderr:\n%s", R.signal, want, R.err);
    if (R.status != want)
        fail_msg("exit %d, expected %d; stderr:\n%s\nstdout:\n%s", R.status, want, R.err, R.out);
}

static void expect_err(const char *part)
{
    if (!strstr(R.err, part))
        fail_msg("expected stderr to contain\n  [%s]\nbut it is\n  [%s]", part, R.err);
}

/* An error: the given status, the message on stderr, nothing on stdout. */
static void expect_error(int status)
{
    expect_status(status);
    if (R.err[0] == '\0')
        fail_msg("exit %d without a message on stderr", status);
    if (R.out[0] != '\0')
        fail_msg("an error printed on stdout:\n%s", R.out);
}

/* The entries of a folder (but . and ..), joined with spaces; returns how many. */
static int list_dir(const char *dir, char *names, size_t cap)
{
    DIR *d = opendir(dir);
    if (!d)
        fail_msg("cannot open folder %s: %s", dir, strerror(errno));
    int n = 0;
    size_t o = 0;
    names[0] = '\0';
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        n++;
        if (o < cap)
            o += (size_t)snprintf(names + o, cap - o, "%s%s", o ? " " : "", e->d_name);
    }
    closedir(d);
    return n;
}

static void expect_empty_dir(const char *dir)
{
    char names[4096];
    if (list_dir(dir, names, sizeof names) != 0)
        fail_msg("folder %s should be empty but holds: %s", dir, names);
}

/* No leftover temporary file (`*.tmp.*`, csv.c) in dir. */
static void expect_no_temporary(const char *dir)
{
    char names[4096];
    list_dir(dir, names, sizeof names);
    if (strstr(names, ".tmp."))
        fail_msg("a temporary file was left in %s: %s", dir, names);
}

static int exists(const char *dir, const char *name)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return access(p, F_OK) == 0;
}

static void remove_tree(const char *dir)
{
    char out[256];
    tu_run(out, sizeof out, "chmod -R u+rwx '%s' 2>/dev/null; rm -rf '%s'", dir, dir);
}

/* ------------------------------------------------------------------------------------------ */
/* The results CSV                                                                             */

static double number_field(const char *s, const char *what, int row)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || !isfinite(v))
        fail_msg("row %d: %s '%s' is not a finite number", row, what, s);
    return v;
}

/*
 * Check a results CSV: the header, 6 fields a row, numbers that read back, and runs that are
 * complete: every (case, run) block holds iterations 0..K in order, rho = 100 at k = 0; no other
 * line (a plain CSV). Its effective file (OUT.effective.yaml beside it) records its size and
 * SHA-256 (as stat and sha256sum find them) and says `# complete: T runs` or `# incomplete: M of
 * T runs missing: ...`; *missing is M (0 when complete). Returns the number of (case, run)
 * blocks.
 */
static long check_results_csv(const char *path, long K, long *missing)
{
    char *text = tu_read_file(path);
    if (!text)
        fail_msg("%s does not exist", path);
    *missing = 0;
    size_t len = strlen(text);
    if (len == 0 || text[len - 1] != '\n')
        fail_msg("%s does not end with a complete line", path);
    /* the effective file: the pair, and complete or what is missing */
    char eff[4300], want[256], got[512];
    snprintf(eff, sizeof eff, "%.*s.effective.yaml", (int)(strlen(path) - 4), path);
    tu_run(want, sizeof want, "echo \"# csv-sha256: $(sha256sum < '%s' | cut -d' ' -f1)\"; "
                              "echo \"# csv-bytes: $(stat -c %%s '%s')\"", path, path);
    tu_run(got, sizeof got, "grep -e '^# csv-sha256: ' -e '^# csv-bytes: ' '%s'", eff);
    if (strlen(want) < 90 || strcmp(want, got) != 0)
        fail_msg("%s is [%s], its effective file %s records [%s]: not one pair", path, want, eff,
                 got);
    tu_run(got, sizeof got, "grep -e '^# complete: ' -e '^# incomplete: ' '%s'", eff);
    long total = 0, runs = 0;
    if (sscanf(got, "# incomplete: %ld of %ld runs missing", missing, &total) == 2) {
        if (*missing < 1)
            fail_msg("%s: '%s'", eff, got);
    } else if (sscanf(got, "# complete: %ld runs", &runs) != 1 || strchr(got, '\n') != got + strlen(got) - 1) {
        fail_msg("%s says neither complete nor incomplete (one line): '%s'", eff, got);
    }
    char *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    if (!line || strcmp(line, "case,run,iteration,rho,rmse,rmse_est") != 0)
        fail_msg("%s: bad header '%s'", path, line ? line : "");
    char cur_case[256] = "";
    long cur_run = -1, expect_k = 0, blocks = 0;
    int row = 1;
    while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
        row++;
        if (line[0] == '#')
            fail_msg("%s row %d: a comment '%s' in a plain CSV", path, row, line);
        char *f[8];
        int nf = tu_split_csv(line, f, 8);
        if (nf != 6)
            fail_msg("%s row %d has %d fields, expected 6: '%s'", path, row, nf, line);
        long m = (long)number_field(f[1], "run", row);
        long k = (long)number_field(f[2], "iteration", row);
        double rho = number_field(f[3], "rho", row);
        number_field(f[4], "rmse", row);
        number_field(f[5], "rmse_est", row);
        if (strcmp(f[0], cur_case) != 0 || m != cur_run) {
            if (blocks > 0 && expect_k != K + 1)
                fail_msg("%s row %d: case '%s' run %ld ended at iteration %ld, expected %ld", path,
                         row, cur_case, cur_run, expect_k - 1, K);
            snprintf(cur_case, sizeof cur_case, "%s", f[0]);
            cur_run = m;
            expect_k = 0;
            blocks++;
        }
        if (k != expect_k)
            fail_msg("%s row %d: case '%s' run %ld: iteration %ld, expected %ld", path, row,
                     cur_case, m, k, expect_k);
        if (k == 0 && rho != 100.0)
            fail_msg("%s row %d: rho at k = 0 is %s, expected 100", path, row, f[3]);
        expect_k++;
    }
    if (blocks > 0 && expect_k != K + 1)
        fail_msg("%s: the last run (case '%s' run %ld) ends at iteration %ld, expected %ld", path,
                 cur_case, cur_run, expect_k - 1, K);
    if (runs > 0 && blocks != runs)
        fail_msg("%s holds %ld runs, its effective file says it is complete with %ld", path,
                 blocks, runs);
    free(text);
    return blocks;
}

/* The first "M of T case-runs" in the message: M (and T in *total). */
static long runs_in_message(long *total)
{
    for (const char *p = R.err; *p; p++) {
        long done, n;
        int used = 0;
        if (*p >= '0' && *p <= '9' && (p == R.err || p[-1] == ' ') &&
            sscanf(p, "%ld of %ld case-runs%n", &done, &n, &used) == 2 && used > 0) {
            *total = n;
            return done;
        }
    }
    fail_msg("the message does not say how many runs completed ('M of T case-runs'):\n%s", R.err);
    return -1;
}

/* ------------------------------------------------------------------------------------------ */
/* 1. The rule files through the binary                                                        */

static void test_bad_file(void **state)
{
    const char *path = *state;
    char buf[4096];
    const char *parts[16];
    int nparts = tu_read_expect(path, buf, sizeof buf, parts, 16);
    const char *dir = tu_temp_dir();
    run("exec '%s' run '%s' -o '%s/out.csv'", BIN, path, dir);
    expect_error(2);
    for (int i = 0; i < nparts; i++)
        expect_err(parts[i]);
    expect_empty_dir(dir); /* no out.csv, out.effective.yaml or temporary file */
    remove_tree(dir);
}

/* ------------------------------------------------------------------------------------------ */
/* 2. Bad arguments                                                                            */

static void test_bad_arguments(void **state)
{
    (void)state;
    static const struct {
        const char *args; /* after `eilc run JD -o DIR/out.csv` (shell words) */
        const char *expect[3];
    } cases[] = {
        /* --set: paths */
        {"--set ilc.lamda=1",
         {"--set ilc.lamda=1: ilc.lamda: unknown key", "did you mean 'lambda'", NULL}},
        {"--set 'cases[7].Wu=1'", {"--set cases[7].Wu=1: cases[7]", "index out of range", NULL}},
        {"--set ilc..lambda=1", {"--set ilc..lambda=1", "malformed key path 'ilc..lambda'", NULL}},
        {"--set '=1'", {"--set =1", "empty key path", NULL}},
        {"--set ilc.solver.x=1", {"--set ilc.solver.x=1", "has no key 'x'", NULL}},
        {"--set 'ilc[0]=1'", {"--set ilc[0]=1", "cannot take item [0]", NULL}},
        {"--set nosuchsection.key=1",
         {"--set nosuchsection.key=1", "nosuchsection", "unknown key"}},
        /* --set: values */
        {"--set ilc.lambda=abc",
         {"--set ilc.lambda=abc: ilc.lambda: abc: expected a number", NULL}},
        {"--set sampling.N=1e3", {"--set sampling.N=1e3: sampling.N: 1e3: expected an integer"}},
        {"--set ilc.lambda=-1", {"--set ilc.lambda=-1: ilc.lambda: -1: must be >= 0", NULL}},
        {"--set 'estimator.R=[1e-3,'", {"--set estimator.R=[1e-3,", "malformed YAML value", NULL}},
        {"--set 'estimator.R=[1e-3, 0]'", {"estimator.R[1]: 0: must be > 0", NULL}},
        {"--set ilc.solver=cholesky", {"--set ilc.solver=cholesky", "cholesky", "riccati"}},
        {"--set plant.k1=.nan", {"--set plant.k1=.nan", "not a finite number", NULL}},
        {"--set sampling.N=", {"--set sampling.N=", "a value is required", NULL}},
        {"--set foo", {"--set 'foo': expected KEY=VALUE", NULL}},
        {"--set", {"--set needs KEY=VALUE", NULL}},
        /* --runs, --seed */
        {"--runs 0", {"--runs '0'", ">= 1", NULL}},
        {"--runs x", {"--runs 'x'", NULL}},
        {"--runs 1.5", {"--runs '1.5'", NULL}},
        {"--runs ''", {"--runs ''", NULL}},
        {"--runs -3", {"--runs '-3'", NULL}},
        {"--runs 99999999999999999999", {"99999999999999999999", NULL}},
        {"--runs 1000000001", {"--runs '1000000001'", "at most 10^9", NULL}},
        {"--runs 0:1000000001", {"--runs '0:1000000001'", NULL}},
        {"--runs 5:3", {"--runs '5:3'", "A:B", NULL}},
        {"--runs 3:3", {"--runs '3:3'", NULL}},
        {"--runs a:b", {"--runs 'a:b'", NULL}},
        {"--runs :5", {"--runs ':5'", NULL}},
        {"--runs 5:", {"--runs '5:'", NULL}},
        {"--runs -1:5", {"--runs '-1:5'", NULL}},
        {"--runs", {"--runs needs", NULL}},
        {"--seed -1", {"--seed '-1'", ">= 0", NULL}},
        {"--seed abc", {"--seed 'abc'", NULL}},
        {"--seed 9223372036854775808", {"9223372036854775808", NULL}},
        {"--seed", {"--seed needs a number", NULL}},
        /* --jobs, --blas-threads */
        {"--jobs 0", {"--jobs '0'", NULL}},
        {"--jobs x", {"--jobs 'x'", NULL}},
        {"--jobs 1025", {"--jobs '1025'", NULL}},
        {"-j", {"-j needs a number", NULL}},
        {"--blas-threads 0", {"--blas-threads '0'", NULL}},
        {"--blas-threads", {"--blas-threads needs a number", NULL}},
        /* options and arguments */
        {"--resume=yes", {"unknown option '--resume=yes'", NULL}},
        {"--bogus", {"unknown option '--bogus'", NULL}},
        {"-x", {"unknown option '-x'", NULL}},
        {"--quiet=yes", {"--quiet=yes", NULL}},
        {"second.yaml", {"unexpected argument 'second.yaml'", NULL}},
        {"-o", {"-o needs a file name", NULL}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *dir = tu_temp_dir();
        run("exec '%s' run '%s' -o '%s/out.csv' %s", BIN, JD, dir, cases[i].args);
        if (R.status != 2 || R.signal)
            fail_msg("eilc run ... %s: exit %d, expected 2; stderr:\n%s", cases[i].args, R.status,
                     R.err);
        expect_error(2);
        for (int j = 0; j < 3 && cases[i].expect[j]; j++)
            expect_err(cases[i].expect[j]);
        expect_empty_dir(dir);
        remove_tree(dir);
    }

    /* no command, an unknown one, `run` without a file, a file that is not there */
    run("exec '%s'", BIN);
    expect_error(2);
    expect_err("missing command");
    run("exec '%s' frobnicate", BIN);
    expect_error(2);
    expect_err("unknown command 'frobnicate'");
    run("exec '%s' run", BIN);
    expect_error(2);
    expect_err("missing CONFIG.yaml");
    run("exec '%s' merge", BIN);
    expect_error(2);
    expect_err("merge: expected -o OUT.csv");
    run("exec '%s' merge -o /nonexistent/x.csv", BIN);
    expect_error(2);
    expect_err("at least one SHARD.csv");
    run("exec '%s' merge -o x.csv --runs 3 a.csv", BIN);
    expect_error(2);
    expect_err("merge: unknown option '--runs'");
    const char *dir = tu_temp_dir();
    run("exec '%s' run '%s/missing.yaml' -o '%s/out.csv'", BIN, dir, dir);
    expect_error(2);
    expect_err("missing.yaml");
    expect_err("cannot open the configuration file");
    expect_empty_dir(dir);
    remove_tree(dir);
}

/* ------------------------------------------------------------------------------------------ */
/* 3. Output folders                                                                           */

static void test_output_folder_missing(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    run("exec '%s' run '%s' -o '%s/no/such/dir/out.csv' " QUICK, BIN, JD, dir);
    expect_error(2);
    expect_err("no/such/dir/out.csv");
    expect_err("does not exist");
    expect_empty_dir(dir);

    /* the trajectories file's folder is checked too, before anything is written */
    run("exec '%s' run '%s' -o '%s/out.csv' --set 'output.trajectories=%s/nodir/t.csv' " QUICK, BIN,
        JD, dir, dir);
    expect_error(2);
    expect_err("nodir/t.csv");
    expect_err("does not exist");
    expect_empty_dir(dir);
    remove_tree(dir);
}

static void test_output_folder_not_writable(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char ro[4200];
    snprintf(ro, sizeof ro, "%s/readonly", dir);
    assert_int_equal(mkdir(ro, 0555), 0);
    assert_int_equal(chmod(ro, 0555), 0); /* whatever the umask */
    if (access(ro, W_OK) == 0) {
        /* root (CAP_DAC_OVERRIDE) may write into a 0555 folder: the case cannot be staged */
        print_message("[  NOTE    ] running as uid %d, a 0555 folder is writable: the "
                      "not-writable case is skipped\n",
                      (int)geteuid());
        remove_tree(dir);
        skip();
    }
    run("exec '%s' run '%s' -o '%s/out.csv' " QUICK, BIN, JD, ro);
    expect_error(2);
    expect_err("readonly/out.csv");
    expect_err("is not writable");
    expect_empty_dir(ro);
    remove_tree(dir);
}

/* Output paths that cannot work are refused before the run: not a file name, a file used as
 * a folder, not UTF-8, two outputs on one file, a shard that holds no run. */
static void test_bad_output_paths(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char sub[4200], file[4200];
    snprintf(sub, sizeof sub, "%s/sub", dir);
    snprintf(file, sizeof file, "%s/plain", dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fclose(f);

    run("exec '%s' run '%s' -o '' " QUICK, BIN, JD);
    expect_error(2);
    expect_err("expected a file name, not a folder");
    run("exec '%s' run '%s' -o '%s/' " QUICK, BIN, JD, sub);
    expect_error(2);
    expect_err("not a folder");
    run("exec '%s' run '%s' -o '%s' " QUICK, BIN, JD, sub);
    expect_error(2);
    expect_err("expected a file name, not a folder");
    run("exec '%s' run '%s' -o '%s/x.csv' " QUICK, BIN, JD, file);
    expect_error(2);
    expect_err("is not a folder");
    run("exec '%s' run '%s' -o \"$(printf '%s/bad\\377.csv')\" " QUICK, BIN, JD, dir);
    expect_error(2);
    expect_err("not valid UTF-8");
    /* the trajectories on the results file, or on its effective or journal file */
    const char *clash[] = {"out.csv", "out.effective.yaml", "out.csv.partial"};
    for (int i = 0; i < 3; i++) {
        run("exec '%s' run '%s' -o '%s/out.csv' --set output.trajectories='%s/%s' " QUICK, BIN, JD,
            sub, sub, clash[i]);
        expect_error(2);
        expect_err("is the same file as the results");
    }
    /* a shard after the last run */
    run("exec '%s' run '%s' -o '%s/out.csv' --runs 5:10 --set montecarlo.runs=3 --quiet", BIN, JD,
        sub);
    expect_error(2);
    expect_err("holds no run");
    expect_empty_dir(sub);
    remove_tree(dir);
}

/* ------------------------------------------------------------------------------------------ */
/* 4. A trial too long for the lifted matrices                                                 */

static void test_lifted_too_large(void **state)
{
    (void)state;
    /* what the binary should say it needs: the library's own estimate for that configuration */
    eilc_error err = EILC_ERROR_INIT;
    eilc_config cfg;
    const char *ov[] = {"sampling.N=10000000", "ilc.solver=lifted"};
    eilc_status st = eilc_config_load(&cfg, JD, ov, 2, &err);
    if (st != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    size_t need = eilc_experiment_worker_bytes(&cfg);
    eilc_config_free(&cfg);
    /* at least one N x N matrix of doubles */
    assert_true((double)need >= 8.0 * 1e7 * 1e7);

    const char *dir = tu_temp_dir();
    /* one worker (with J workers, J times as much is needed) */
    run("exec '%s' run '%s' -o '%s/out.csv' --set sampling.N=10000000 --set ilc.solver=lifted "
        "--jobs 1 --quiet",
        BIN, JD, dir);
    expect_error(2);
    char want[64];
    snprintf(want, sizeof want, "%zu", need);
    expect_err(want);
    expect_err("bytes");
    expect_err("available");
    expect_err("riccati");
    /* a second number: the bytes available, fewer than needed */
    int found_avail = 0;
    for (const char *p = R.err; *p;) {
        if (*p >= '0' && *p <= '9') {
            char *end;
            double v = strtod(p, &end);
            if (v >= 1e6 && v < (double)need)
                found_avail = 1;
            p = end > p ? end : p + 1;
        } else {
            p++;
        }
    }
    if (!found_avail)
        fail_msg("the message does not name the bytes available:\n%s", R.err);
    expect_empty_dir(dir);
    assert_true(R.wall < 10.0); /* refused before the run, not after trying */
    remove_tree(dir);
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */
/* 5. A write error                                                                            */

/* ~19 kB of CSV (3 cases x 4 runs x 21 rows) against a limit of at most 4 kB */
#define WRITE_ERROR_RUN "--set sampling.N=200 --set ilc.iterations=20 --runs 4 --jobs 1 --quiet"

/* Run with a file-size limit of 4 blocks (SIGXFSZ ignored: write() fails with EFBIG). */
static void run_with_size_limit(const char *csv)
{
    run("trap '' XFSZ; ulimit -f 4 || exit 99; exec '%s' run '%s' -o '%s' " WRITE_ERROR_RUN, BIN,
        JD, csv);
    if (R.status == 99)
        skip();
}

static void test_write_error_file_size_limit(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char p[4200], q[4200];
    snprintf(p, sizeof p, "%s/out.csv", dir);
    snprintf(q, sizeof q, "%s/clean.csv", dir);
    run_with_size_limit(p);
    expect_error(1);
    expect_err("cannot write");
    expect_err("out.csv");
    if (exists(dir, "out.csv"))
        fail_msg("a short out.csv was left under the final name; stderr:\n%s", R.err);
    expect_no_temporary(dir);

    /* without the limit the CSV is complete and larger than the limit: the limit was the fault */
    run("exec '%s' run '%s' -o '%s' " WRITE_ERROR_RUN, BIN, JD, q);
    expect_status(0);
    long missing;
    assert_int_equal(check_results_csv(q, 20, &missing), 3 * 4);
    assert_int_equal(missing, 0);
    struct stat sb;
    assert_int_equal(stat(q, &sb), 0);
    assert_true(sb.st_size > 4096);
    remove_tree(dir);
}

/* What a run that met a write error kept (the journal OUT.csv.partial, cut off by the limit in
 * the middle of a row) resumes to the file an uninterrupted run writes, byte for byte. With one
 * job the journal is the same every time: the limit cuts a row after its 4th field. */
static void test_write_error_then_resume(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char p[4200], q[4200];
    snprintf(p, sizeof p, "%s/out.csv", dir);
    snprintf(q, sizeof q, "%s/clean.csv", dir);
    run_with_size_limit(p);
    expect_error(1);
    run("exec '%s' run '%s' -o '%s' " WRITE_ERROR_RUN, BIN, JD, q);
    expect_status(0);
    run("exec '%s' run '%s' -o '%s' --resume " WRITE_ERROR_RUN, BIN, JD, p);
    expect_status(0);
    char *a = tu_read_file(p), *b = tu_read_file(q);
    assert_non_null(a);
    assert_non_null(b);
    int same = strcmp(a, b) == 0;
    free(a);
    free(b);
    if (!same)
        fail_msg("the resumed %s differs from the uninterrupted %s", p, q);
    assert_false(exists(dir, "out.csv.partial"));
    expect_no_temporary(dir);
    remove_tree(dir);
}

/* A journal whose last row was cut inside its last number (a crash or a full disk in the middle
 * of a write), in the row that completes a run: the cut row must not count, so the run is
 * computed again and the resumed file is the uninterrupted one, byte for byte. */
static void test_resume_torn_journal(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char p[4200], q[4200], j[4200];
    snprintf(p, sizeof p, "%s/out.csv", dir);
    snprintf(q, sizeof q, "%s/clean.csv", dir);
    snprintf(j, sizeof j, "%s/out.csv.partial", dir);
    run_with_size_limit(p);
    expect_error(1);
    char *journal = tu_read_file(j);
    if (!journal)
        fail_msg("the failed run left no journal %s; stderr:\n%s", j, R.err);
    /* the last row of the first run (Test 1, run 0, k = 20), without its last 6 bytes */
    const char *row = strstr(journal, "\nTest 1,0,20,");
    assert_non_null(row);
    const char *end = strchr(row + 1, '\n');
    assert_non_null(end);
    assert_int_equal(truncate(j, (off_t)(end - journal) - 6), 0);
    free(journal);

    run("exec '%s' run '%s' -o '%s' " WRITE_ERROR_RUN, BIN, JD, q);
    expect_status(0);
    run("exec '%s' run '%s' -o '%s' --resume " WRITE_ERROR_RUN, BIN, JD, p);
    expect_status(0);
    char *a = tu_read_file(p), *b = tu_read_file(q);
    assert_non_null(a);
    assert_non_null(b);
    char diff[1024] = "";
    if (strcmp(a, b) != 0) {
        const char *x = a, *y = b;
        while (*x && *x == *y)
            x++, y++;
        while (x > a && x[-1] != '\n')
            x--, y--;
        snprintf(diff, sizeof diff, "  resumed:       %.*s\n  uninterrupted: %.*s",
                 (int)strcspn(x, "\n"), x, (int)strcspn(y, "\n"), y);
    }
    free(a);
    free(b);
    if (diff[0])
        fail_msg("the resumed file differs from the uninterrupted one; first difference:\n%s",
                 diff);
    remove_tree(dir);
}

/* ------------------------------------------------------------------------------------------ */
/* 6. Interrupted batches                                                                      */

#define LONG_BATCH "--runs 200 --set ilc.iterations=20 --quiet"

static void interrupted_batch(int sig)
{
    const char *dir = tu_temp_dir();
    /* how long one run of each case takes here (sanitizers are slower): wait for several */
    run("exec '%s' run '%s' -o '%s/one.csv' --runs 1 --set ilc.iterations=20 --quiet", BIN, JD,
        dir);
    expect_status(0);
    double one = R.wall; /* 3 runs and the start-up */
    remove_tree(dir);
    dir = tu_temp_dir();

    char cmd[8192];
    snprintf(cmd, sizeof cmd, "exec '%s' run '%s' -o '%s/out.csv' " LONG_BATCH, BIN, JD, dir);
    double t0 = now();
    pid_t pid = start(cmd);
    double delay = 2.0 * one > 0.3 ? 2.0 * one : 0.3;
    sleep_seconds(delay);
    assert_int_equal(kill(pid, sig), 0);
    double t_sig = now();
    finish(pid, t0, 60.0, cmd);
    /* it stops after the current trial: promptly */
    if (now() - t_sig > 5.0 + 2.0 * one)
        fail_msg("took %.1f s to stop after the signal", now() - t_sig);
    expect_status(128 + sig);

    /* "... after M of 600 runs ..." */
    long total = 0;
    long done = runs_in_message(&total);
    assert_int_equal(total, 3 * 200);
    expect_err("out.csv");

    char p[4200];
    snprintf(p, sizeof p, "%s/out.csv", dir);
    long missing;
    long blocks = check_results_csv(p, 20, &missing);
    assert_int_equal(blocks, done);
    assert_int_equal(missing, total - done); /* the effective file says what is missing */
    if (blocks < 1 || blocks >= total)
        fail_msg("%ld of %ld runs in the CSV: expected at least one and fewer than all (waited "
                 "%.2f s)",
                 blocks, total, delay);
    assert_false(exists(dir, "out.csv.partial")); /* the journal goes once OUT.csv is written */
    assert_true(exists(dir, "out.effective.yaml"));
    expect_no_temporary(dir);
    print_message("signal %d after %.2f s: %ld of %ld runs written\n", sig, delay, blocks, total);
    remove_tree(dir);
}

static void test_sigint(void **state)
{
    (void)state;
    interrupted_batch(SIGINT);
}

static void test_sigterm(void **state)
{
    (void)state;
    interrupted_batch(SIGTERM);
}

/* ------------------------------------------------------------------------------------------ */
/* 7. A numerical fault                                                                        */

/* jobs = 1: the runs in order, so `gentle` run 0 completes before the fault; with parallel runs,
 * whatever the message says completed is what the CSV holds. */
static void numerical_fault(int jobs)
{
    const char *dir = tu_temp_dir();
    run("exec '%s' run '%s' -o '%s/out.csv' --set plant.k3=4e5 --set sampling.N=300 "
        "--set ilc.iterations=3 --runs 2 --jobs %d --quiet "
        "--set 'cases=[{name: gentle, Wu: 1, lambda: 100}, {name: aggressive, Wu: 0.001, "
        "lambda: 0.001}]'",
        BIN, JD, dir, jobs);
    expect_error(1);
    expect_err("case 'aggressive'");
    expect_err("run ");
    expect_err("iteration ");
    expect_err("t = ");
    expect_err("deflection");
    expect_err("Delta");
    expect_err("explicit Euler");
    long total = 0;
    long done = runs_in_message(&total);
    assert_int_equal(total, 4);

    char p[4200];
    snprintf(p, sizeof p, "%s/out.csv", dir);
    long missing;
    long blocks = check_results_csv(p, 3, &missing);
    assert_int_equal(blocks, done);
    assert_int_equal(missing, total - done);
    char *csv = tu_read_file(p);
    assert_non_null(csv);
    assert_null(strstr(csv, "\naggressive,")); /* no aggressive run completes */
    if (jobs == 1) {
        /* the jobs are handed out run by run (all cases of run 0 first): gentle run 0 is done
         * before aggressive run 0 fails */
        expect_err("case 'aggressive', run 0, iteration");
        assert_true(done >= 1);
        assert_non_null(strstr(csv, "\ngentle,0,3,"));
    }
    free(csv);
    assert_true(exists(dir, "out.effective.yaml"));
    expect_no_temporary(dir);
    remove_tree(dir);
}

static void test_numerical_fault(void **state)
{
    (void)state;
    numerical_fault(1);
    numerical_fault(2);
}

/* ------------------------------------------------------------------------------------------ */
/* 8. The effective configuration reloads to itself (what tools/fuzz.sh checks at random)       */

static char *effective_text(const eilc_config *c)
{
    /* static: gcc 12's -Wdangling-pointer takes the inlined local for the buffer's owner */
    static char *text;
    static size_t len;
    text = NULL;
    FILE *f = open_memstream(&text, &len);
    assert_non_null(f);
    assert_int_equal(eilc_config_write_effective(c, f), EILC_OK);
    fclose(f);
    return text;
}

/* Offset of what follows the `# source:` line (the only line that names the file read). */
static size_t after_source(const char *text)
{
    const char *s = strstr(text, "\n# source: ");
    if (!s || !strchr(s + 1, '\n'))
        fail_msg("no '# source:' line in\n%s", text);
    return (size_t)(strchr(s + 1, '\n') + 1 - text);
}

/* Load path, write the effective file, load that and write it again: the same text (when
 * identical is set; else only: it loads). */
static void round_trip(const char *path, int identical)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_config c;
    eilc_error_clear(&err);
    if (eilc_config_load(&c, path, NULL, 0, &err) != EILC_OK)
        fail_msg("%s does not load:\n%s", path, eilc_error_text(&err));
    char *first = effective_text(&c);
    eilc_config_free(&c);
    const char *eff = tu_write_temp("effective.yaml", first);
    eilc_error_clear(&err);
    if (eilc_config_load(&c, eff, NULL, 0, &err) != EILC_OK)
        fail_msg("the effective configuration of %s does not load:\n%s\n--- it is:\n%s", path,
                 eilc_error_text(&err), first);
    char *second = effective_text(&c);
    eilc_config_free(&c);
    if (identical && strcmp(first + after_source(first), second + after_source(second)) != 0)
        fail_msg("the effective configuration of %s does not reproduce itself:\n%s\n--- reloaded "
                 "and written again:\n%s",
                 path, first, second);
    free(first);
    free(second);
    eilc_error_free(&err);
}

static void test_round_trip_file(void **state)
{
    round_trip(*state, 1);
}

/* tests/reference/ also holds inputs of other programs: only the ones eilc loads */
static void test_round_trip_if_eilc(void **state)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_config c;
    if (eilc_config_load(&c, *state, NULL, 0, &err) != EILC_OK)
        skip();
    eilc_config_free(&c);
    round_trip(*state, 1);
    eilc_error_free(&err);
}

/* The file's name is in a comment of the effective file and, without output.csv, in the CSV
 * path: a name with a NEL (a line break to YAML 1.1), a DEL, a quote and a backslash. */
static void test_round_trip_strange_file_name(void **state)
{
    (void)state;
    round_trip(tu_write_temp("a\xc2\x85plant: 1 \x7f\"\\.yaml", "sampling: {N: 200}\n"), 1);
    /* a byte that is not UTF-8 cannot be written in YAML: the file loads all the same (the byte
     * comes back as the character U+00E9) */
    round_trip(tu_write_temp("caf\xe9.yaml", "sampling: {N: 200}\n"), 0);
}

/* ------------------------------------------------------------------------------------------ */

/* The sorted *.yaml files of a directory, as full paths (malloc'd). */
static char **list_yaml(const char *dir, size_t *n)
{
    *n = 0;
    DIR *d = opendir(dir);
    if (!d)
        return NULL;
    size_t cap = 16;
    char **names = malloc(cap * sizeof *names);
    struct dirent *e;
    while (names && (e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".yaml") != 0)
            continue;
        if (*n == cap) {
            char **more = realloc(names, 2 * cap * sizeof *names);
            if (!more)
                break;
            names = more;
            cap *= 2;
        }
        size_t sz = strlen(dir) + len + 2;
        names[*n] = malloc(sz);
        snprintf(names[*n], sz, "%s/%s", dir, e->d_name);
        (*n)++;
    }
    closedir(d);
    for (size_t i = 1; i < *n; i++)
        for (size_t j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char *t = names[j];
            names[j] = names[j - 1];
            names[j - 1] = t;
        }
    return names;
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    snprintf(scratch, sizeof scratch, "%s/eilc-reliability-XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(scratch)) {
        fprintf(stderr, "mkdtemp %s: %s\n", scratch, strerror(errno));
        return 1;
    }

    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_output_folder_missing),
        cmocka_unit_test(test_output_folder_not_writable),
        cmocka_unit_test(test_bad_output_paths),
        cmocka_unit_test(test_lifted_too_large),
        cmocka_unit_test(test_write_error_file_size_limit),
        cmocka_unit_test(test_write_error_then_resume),
        cmocka_unit_test(test_resume_torn_journal),
        cmocka_unit_test(test_sigint),
        cmocka_unit_test(test_sigterm),
        cmocka_unit_test(test_numerical_fault),
    };
    int failed = cmocka_run_group_tests_name("reliability", tests, NULL, NULL);

    size_t n = 0;
    char **paths = list_yaml(BAD_DIR, &n);
    if (!paths || n == 0) {
        fprintf(stderr, "no *.yaml files in %s\n", BAD_DIR);
        failed++;
    } else {
        struct CMUnitTest *bad = calloc(n, sizeof *bad);
        for (size_t i = 0; i < n; i++) {
            bad[i].name = strrchr(paths[i], '/') + 1;
            bad[i].test_func = test_bad_file;
            bad[i].initial_state = paths[i];
        }
        failed += _cmocka_run_group_tests("reliability_bad_files", bad, n, NULL, NULL);
        free(bad);
    }
    for (size_t i = 0; i < n; i++)
        free(paths[i]);
    free(paths);

    /* the round trip of every configuration in the repository that loads */
    static const char *const dirs[] = {EILC_SOURCE_DIR "/configs", EILC_TEST_DATA_DIR "/reference",
                                       EILC_TEST_DATA_DIR "/configs/good"};
    char **all = NULL;
    size_t nall = 0;
    for (size_t d = 0; d < sizeof dirs / sizeof dirs[0]; d++) {
        size_t k = 0;
        char **some = list_yaml(dirs[d], &k);
        char **grown = realloc(all, (nall + k + 1) * sizeof *all);
        if (!grown) {
            failed++;
            break;
        }
        all = grown;
        for (size_t i = 0; i < k; i++)
            all[nall++] = some[i];
        free(some);
    }
    struct CMUnitTest *trips = calloc(nall + 1, sizeof *trips);
    for (size_t i = 0; trips && i < nall; i++) {
        trips[i].name = all[i] + strlen(EILC_SOURCE_DIR) + 1;
        trips[i].test_func =
            strstr(all[i], "/reference/") ? test_round_trip_if_eilc : test_round_trip_file;
        trips[i].initial_state = all[i];
    }
    if (trips) {
        trips[nall].name = "strange file name";
        trips[nall].test_func = test_round_trip_strange_file_name;
        failed += _cmocka_run_group_tests("reliability_round_trip", trips, nall + 1, NULL, NULL);
    }
    for (size_t i = 0; i < nall; i++)
        free(all[i]);
    free(all);
    free(trips);
    remove_tree(scratch);
    return failed;
}
