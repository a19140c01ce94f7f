/* The real binary, end to end:
 * - the reference configurations (tests/reference/, written by an independent implementation
 *   of docs/definition.md) are reproduced row by row, both solvers, to 1e-8 relative (1e-6 for
 *   rmse_est rows is not needed: all columns use 1e-8);
 * - OUT.effective.yaml reruns to the identical CSV, byte for byte;
 * - the trajectories file; --set, --runs, --seed; exit statuses 0 / 1 / 2 and no output file
 *   on a configuration error. */
#include "testutil.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define BIN EILC_BINARY
#define REF EILC_TEST_DATA_DIR "/reference"

/* The next line of a results CSV that is not a comment (results CSVs of earlier versions, some
 * checked in here, end with `# config-hash:` and `# incomplete:` lines). */
static char *next_row(char **save)
{
    char *line;
    while ((line = strtok_r(NULL, "\n", save)) != NULL && line[0] == '#') {
    }
    return line;
}

/* Compare two result CSVs: same keys per row, numbers within rtol (relative). */
static void compare_results(const char *got_path, const char *want_path, double rtol)
{
    char *got = tu_read_file(got_path), *want = tu_read_file(want_path);
    assert_non_null(got);
    assert_non_null(want);
    char *sg, *sw;
    char *lg = strtok_r(got, "\n", &sg), *lw = strtok_r(want, "\n", &sw);
    assert_string_equal(lg, "case,run,iteration,rho,rmse,rmse_est");
    assert_string_equal(lw, "case,run,iteration,rho,rmse,rmse_est");
    int rows = 0;
    double worst = 0;
    for (;;) {
        lg = next_row(&sg);
        lw = next_row(&sw);
        if (!lg || !lw) {
            if (lg || lw)
                fail_msg("%s and %s have different row counts (after %d rows)", got_path, want_path,
                         rows);
            break;
        }
        char *fg[8], *fw[8];
        assert_int_equal(tu_split_csv(lg, fg, 8), 6);
        assert_int_equal(tu_split_csv(lw, fw, 8), 6);
        for (int i = 0; i < 3; i++)
            assert_string_equal(fg[i], fw[i]);
        for (int i = 3; i < 6; i++) {
            double a = strtod(fg[i], NULL), b = strtod(fw[i], NULL);
            double rel = fabs(a - b) / fmax(fabs(b), 1e-300);
            if (rel > worst)
                worst = rel;
            if (!(rel <= rtol))
                fail_msg("%s row %d (%s, run %s, k %s) column %d: %.17g, reference %.17g "
                         "(relative %.3g > %.3g)",
                         got_path, rows + 1, fg[0], fg[1], fg[2], i, a, b, rel, rtol);
        }
        rows++;
    }
    assert_true(rows > 0);
    print_message("%s: %d rows, worst relative deviation %.3g\n", want_path, rows, worst);
    free(got);
    free(want);
}

static void test_reference_joint_deterministic(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[16384];
    const char *solvers[] = {"lifted", "riccati"};
    for (int s = 0; s < 2; s++) {
        int rc = tu_run(out, sizeof out,
                        "%s run %s/joint_deterministic.yaml -o %s/jd_%s.csv "
                        "--set ilc.solver=%s --quiet",
                        BIN, REF, dir, solvers[s], solvers[s]);
        if (rc != 0)
            fail_msg("exit %d: %s", rc, out);
        char path[4200];
        snprintf(path, sizeof path, "%s/jd_%s.csv", dir, solvers[s]);
        /* the reference data are accurate to about 1e-9 relative (tests/reference/README.md);
         * the ill-conditioned "unscaled" case rounds differently by ~2e-9 */
        compare_results(path, REF "/joint_deterministic.csv", 1e-8);
    }
}

/* A reference configuration (tests/reference/NAME.yaml with NAME.csv) reproduced by the binary
 * with both solvers. lti_siso_kf.csv comes from the independent implementation that wrote
 * joint_deterministic.csv; the ref_*.csv from tests/reference/eilc_ref.py (numpy, written
 * from docs/definition.md and the LTI issue, not from the C code). */
static void test_reference_config(void **state)
{
    const char *name = *state;
    const char *dir = tu_temp_dir();
    char out[16384];
    const char *solvers[] = {"lifted", "riccati"};
    for (int s = 0; s < 2; s++) {
        int rc =
            tu_run(out, sizeof out, "%s run %s/%s.yaml -o %s/%s_%s.csv --set ilc.solver=%s --quiet",
                   BIN, REF, name, dir, name, solvers[s], solvers[s]);
        if (rc != 0)
            fail_msg("%s, %s: exit %d: %s", name, solvers[s], rc, out);
        char path[4200], want[4200];
        snprintf(path, sizeof path, "%s/%s_%s.csv", dir, name, solvers[s]);
        snprintf(want, sizeof want, "%s/%s.csv", REF, name);
        print_message("%s, solver %s: ", name, solvers[s]);
        compare_results(path, want, 1e-8);
    }
}

/* A reference configuration whose cases choose their own solvers (a section whose law has no
 * `solver` key, e.g. pd, refuses `--set ilc.solver`), run once as it is. */
static void test_reference_config_as_is(void **state)
{
    const char *name = *state;
    const char *dir = tu_temp_dir();
    char out[16384];
    int rc = tu_run(out, sizeof out, "%s run %s/%s.yaml -o %s/%s.csv --quiet", BIN, REF, name, dir,
                    name);
    if (rc != 0)
        fail_msg("%s: exit %d: %s", name, rc, out);
    char path[4200], want[4200];
    snprintf(path, sizeof path, "%s/%s.csv", dir, name);
    snprintf(want, sizeof want, "%s/%s.csv", REF, name);
    print_message("%s, as it is: ", name);
    compare_results(path, want, 1e-8);
}

/* eilc analyze: the predicted final rho (the fixed point of (9)/(27)) equals the limit of the
 * iterations on a noise-free LTI plant, and sigma_max = lambda / (lambda + Wu) (T'WT singular:
 * strictly causal T). */
static void test_analyze_predicts_the_limit(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    static char out[16384];
    int rc = tu_run(out, sizeof out, "%s analyze %s/lti_siso_kf.yaml", BIN, REF);
    if (rc != 0)
        fail_msg("analyze: exit %d: %s", rc, out);
    const char *row = strstr(out, "\na ");
    assert_non_null(row);
    double sigma, lmin, rho_inf;
    assert_int_equal(sscanf(row + 3, "%lf %lf %lf", &sigma, &lmin, &rho_inf), 3);
    assert_true(fabs(sigma - 0.5 / 0.55) < 1e-6); /* lambda = 0.5, Wu = 0.05 */
    rc = tu_run(out, sizeof out,
                "%s run %s/lti_siso_kf.yaml --set ilc.iterations=400 -o %s/long.csv -q && "
                "grep -v '^#' %s/long.csv | tail -n 1",
                BIN, REF, dir, dir);
    assert_int_equal(rc, 0);
    char *f[8];
    assert_int_equal(tu_split_csv(out, f, 8), 6);
    double rho_400 = strtod(f[3], NULL);
    print_message("analyze: rho_inf = %.10g %%, the run's rho_400 = %.10g %%\n", rho_inf, rho_400);
    assert_true(fabs(rho_inf - rho_400) <= 1e-6 * rho_400); /* printed with 7 digits */
}

/* eilc analyze on the joint (Theorem 4 along the first iteration's linearisation): T is strictly
 * causal, so T'WT is singular and sigma_max = lambda / (lambda + Wu) for every case of Table 1. */
static void test_analyze_joint_theorem_4(void **state)
{
    (void)state;
    static char out[16384];
    int rc = tu_run(out, sizeof out, "%s analyze %s/configs/paper.yaml --set sampling.N=300", BIN,
                    EILC_SOURCE_DIR);
    if (rc != 0)
        fail_msg("analyze: exit %d: %s", rc, out);
    const double Wu[] = {0.1, 0.01, 1, 0.1, 0.1}, lambda[] = {1, 1, 1, 0.1, 10};
    for (int c = 0; c < 5; c++) {
        char name[16];
        snprintf(name, sizeof name, "\nTest %d ", c + 1);
        const char *row = strstr(out, name);
        assert_non_null(row);
        double sigma, lmin, rho_inf;
        assert_int_equal(sscanf(row + strlen(name), "%lf %lf %lf", &sigma, &lmin, &rho_inf), 3);
        double want = lambda[c] / (lambda[c] + Wu[c]);
        print_message("Test %d: sigma_max %.6f (lambda / (lambda + Wu) = %.6f), predicted rho_inf "
                      "%.4g %%\n",
                      c + 1, sigma, want, rho_inf);
        assert_true(fabs(sigma - want) < 1e-6);
        assert_true(sigma < 1.0);
        assert_true(fabs(lmin - Wu[c]) < 1e-6 * (1 + Wu[c])); /* lambda_min(T'WT + Wu) = Wu */
        assert_true(rho_inf > 0.0 && rho_inf < 100.0);
    }
}

static void test_effective_yaml_reruns_identically(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[16384];
    int rc =
        tu_run(out, sizeof out,
               "umask 022; %s run %s/joint_deterministic.yaml -o %s/a.csv --set sampling.N=200 "
               "--set ilc.iterations=3 --set 'cases[2].Wu=0.5' --runs 2 --seed 7 --quiet",
               BIN, REF, dir);
    assert_int_equal(rc, 0);
    rc = tu_run(out, sizeof out, "%s run %s/a.effective.yaml -o %s/b.csv --quiet", BIN, dir, dir);
    if (rc != 0)
        fail_msg("rerun of the effective configuration: exit %d: %s", rc, out);
    char pa[4200], pb[4200], pe[4200];
    snprintf(pa, sizeof pa, "%s/a.csv", dir);
    snprintf(pb, sizeof pb, "%s/b.csv", dir);
    snprintf(pe, sizeof pe, "%s/a.effective.yaml", dir);
    char *a = tu_read_file(pa), *b = tu_read_file(pb), *e = tu_read_file(pe);
    /* written through a temporary file, but with the usual permissions (0666 & ~umask) */
    struct stat st;
    assert_int_equal(stat(pa, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0644);
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    /* the overrides are in the effective file, with the version */
    assert_non_null(strstr(e, "# eilc " EILC_VERSION));
    assert_non_null(strstr(e, "N: 200"));
    assert_non_null(strstr(e, "runs: 2"));
    assert_non_null(strstr(e, "seed: 7"));
    /* 3 cases x 2 runs x 4 iterations + the header: nothing else (a plain CSV) */
    int lines = 0;
    for (char *p = a; *p; p++)
        lines += *p == '\n';
    assert_int_equal(lines, 1 + 3 * 2 * 4);
    assert_null(strstr(a, "\n#"));
    free(a);
    free(b);
    free(e);
}

/* An LTI plant with nu = nz = 2: the columns are numbered per component, and the reference
 * columns hold the two amplitudes' FIR-filtered steps (r(0) = a / 50^4 for fir_length 50). */
static void test_trajectories_file_mimo(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[16384];
    int rc = tu_run(out, sizeof out,
                    "%s run %s/configs/mimo_coupled.yaml -o %s/m.csv --runs 1 --set sampling.N=100 "
                    "--set ilc.iterations=1 --set output.trajectories=%s/traj.csv --quiet",
                    BIN, EILC_SOURCE_DIR, dir, dir);
    if (rc != 0)
        fail_msg("exit %d: %s", rc, out);
    char p[4200];
    snprintf(p, sizeof p, "%s/traj.csv", dir);
    char *t = tu_read_file(p);
    assert_non_null(t);
    const char *head =
        "case,iteration,t,time_s,r1,r2,u1,u2,z1,z2,z_hat1,z_hat2,var_z1,var_z2\n";
    assert_memory_equal(t, head, strlen(head));
    int lines = 0;
    for (char *q = t; *q; q++)
        lines += *q == '\n';
    assert_int_equal(lines, 1 + 3 * 2 * 100); /* 3 cases x 2 trials x N samples */
    char *row = strchr(t, '\n') + 1;
    *strchr(row, '\n') = '\0';
    char *f[16];
    assert_int_equal(tu_split_csv(row, f, 16), 14);
    assert_string_equal(f[3], "0");                         /* time_s of t = 0 */
    assert_close(strtod(f[4], NULL), 1.0 / 6.25e6, 1e-15);  /* amplitude 1 */
    assert_close(strtod(f[5], NULL), -0.5 / 6.25e6, 1e-15); /* amplitude -0.5 */
    assert_true(strtod(f[12], NULL) > 0.0);                 /* Sigma_e(0) diagonal */
    free(t);
}

static void test_trajectories_file(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[16384];
    int rc = tu_run(out, sizeof out,
                    "%s run %s/joint_deterministic.yaml -o %s/t.csv --set sampling.N=150 "
                    "--set ilc.iterations=2 --set output.trajectories=%s/traj.csv --quiet",
                    BIN, REF, dir, dir);
    assert_int_equal(rc, 0);
    char p[4200];
    snprintf(p, sizeof p, "%s/traj.csv", dir);
    char *t = tu_read_file(p);
    assert_non_null(t);
    assert_memory_equal(t, "case,iteration,t,time_s,r,u,z,z_hat,var_z\n", 42);
    int lines = 0;
    for (char *q = t; *q; q++)
        lines += *q == '\n';
    assert_int_equal(lines, 1 + 3 * 3 * 150); /* 3 cases x 3 trials x N samples, run 0 */
    /* first data row: case Test 1, k 0, t 0, r(0) = 0.25/1e8, u = 0, z = 0 (plant at rest),
     * z_hat(0|0) pulled from the initial 0.005 towards 0 */
    char *row = strchr(t, '\n') + 1;
    char *f[10];
    char *end = strchr(row, '\n');
    /* the row of t = 149: time_s = 149 Ts (Ts = 1 ms), the product as a log's t column */
    char *row149 = strstr(t, "\nTest 1,0,149,");
    assert_non_null(row149);
    char want[64];
    snprintf(want, sizeof want, "\nTest 1,0,149,%.17g,", 149.0 * 0.001);
    assert_memory_equal(row149, want, strlen(want));
    *end = '\0';
    assert_int_equal(tu_split_csv(row, f, 10), 9);
    assert_string_equal(f[0], "Test 1");
    assert_string_equal(f[3], "0");
    assert_close(strtod(f[4], NULL), 0.25e-8, 1e-15);
    assert_true(strtod(f[5], NULL) == 0.0);
    assert_true(strtod(f[6], NULL) == 0.0);
    double zh = strtod(f[7], NULL), var = strtod(f[8], NULL);
    assert_true(zh > 0.0 && zh < 0.005);
    assert_true(var > 0.0 && var < 1e-4);
    free(t);
}

static void test_exit_statuses(void **state)
{
    (void)state;
    char out[16384];
    assert_int_equal(tu_run(out, sizeof out, "%s --help", BIN), 0);
    assert_non_null(strstr(out, "usage: eilc run CONFIG.yaml"));
    assert_int_equal(tu_run(out, sizeof out, "%s --version", BIN), 0);
    assert_non_null(strstr(out, "eilc " EILC_VERSION));
    assert_int_equal(tu_run(out, sizeof out, "%s", BIN), 2);
    assert_non_null(strstr(out, "missing command (expected run, merge, analyze, step,"));
    assert_int_equal(tu_run(out, sizeof out, "%s frobnicate", BIN), 2);
    /* the keys table, from the schema (test_schema holds docs/configuration.md to the same
     * function) */
    static char keys[1 << 16];
    assert_int_equal(tu_run(keys, sizeof keys, "%s config --keys", BIN), 0);
    assert_non_null(strstr(keys, "| key | default | unit | allowed | meaning |\n"));
    assert_non_null(strstr(keys, "| `ilc.lambda` |"));
    assert_non_null(strstr(keys, "| `plant.A` |"));
    assert_int_equal(tu_run(out, sizeof out, "%s run --help-config", BIN), 0);
    assert_string_equal(out, keys);
    assert_int_equal(tu_run(out, sizeof out, "%s config --bogus", BIN), 2);
    /* analyze takes no option of run alone */
    for (int i = 0; i < 4; i++) {
        static const char *const run_only[] = {"-o x.csv", "--resume", "--jobs 2", "--runs 0:2"};
        assert_int_equal(tu_run(out, sizeof out, "%s analyze %s/joint_deterministic.yaml %s", BIN,
                                REF, run_only[i]),
                         2);
        assert_non_null(strstr(out, "an option of eilc run"));
    }
    assert_int_equal(tu_run(out, sizeof out, "%s run", BIN), 2);
    assert_int_equal(
        tu_run(out, sizeof out, "%s run %s/joint_deterministic.yaml --bogus", BIN, REF), 2);
    assert_non_null(strstr(out, "--bogus"));
    assert_int_equal(
        tu_run(out, sizeof out, "%s run %s/joint_deterministic.yaml --runs 0", BIN, REF), 2);
    assert_int_equal(
        tu_run(out, sizeof out, "%s run %s/joint_deterministic.yaml --runs x", BIN, REF), 2);
    assert_int_equal(
        tu_run(out, sizeof out, "%s run %s/joint_deterministic.yaml --seed -1", BIN, REF), 2);
    assert_int_equal(
        tu_run(out, sizeof out, "%s run %s/joint_deterministic.yaml --set foo", BIN, REF), 2);
    assert_int_equal(tu_run(out, sizeof out, "%s run /nonexistent/x.yaml", BIN), 2);
    assert_non_null(strstr(out, "/nonexistent/x.yaml"));

    /* configuration error: exit 2, message with file:line and key, no output file created */
    const char *cfg = tu_write_temp("bad.yaml", "sampling:\n  N: 100\nilc:\n  lamda: 2\n");
    const char *dir = tu_temp_dir();
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -o %s/o.csv", BIN, cfg, dir), 2);
    assert_non_null(strstr(out, "bad.yaml:4:"));
    assert_non_null(strstr(out, "ilc.lamda"));
    assert_non_null(strstr(out, "lambda"));
    char p[4200];
    snprintf(p, sizeof p, "%s/o.csv", dir);
    assert_int_equal(access(p, F_OK), -1);

    /* output folder that does not exist: exit 2 before any work */
    assert_int_equal(tu_run(out, sizeof out,
                            "%s run %s/joint_deterministic.yaml -o %s/no/such/dir/o.csv", BIN, REF,
                            dir),
                     2);
    assert_non_null(strstr(out, "does not exist"));
}

/* A run that leaves the stable region of explicit Euler: exit 1, the message names case, run,
 * iteration, t and the deflection; the runs completed before it are written. */
static void test_runtime_failure_keeps_completed_runs(void **state)
{
    (void)state;
    const char *cfg = tu_write_temp(
        "unstable.yaml", "plant: {k3: 4.0e5, process_noise_var: 0, measurement_noise_var: [0, 0]}\n"
                         "sampling: {N: 300}\n"
                         "ilc: {iterations: 3}\n"
                         "montecarlo: {runs: 1}\n"
                         "cases:\n"
                         "  - {name: gentle, Wu: 1, lambda: 100}\n"
                         "  - {name: aggressive, Wu: 0.001, lambda: 0.001}\n");
    const char *dir = tu_temp_dir();
    char out[16384];
    int rc = tu_run(out, sizeof out, "%s run %s -o %s/u.csv --quiet", BIN, cfg, dir);
    if (rc != 1)
        fail_msg("exit %d, expected 1: %s", rc, out);
    assert_non_null(strstr(out, "case 'aggressive', run 0, iteration"));
    assert_non_null(strstr(out, "Delta"));
    assert_non_null(strstr(out, "explicit Euler"));
    char p[4200];
    snprintf(p, sizeof p, "%s/u.csv", dir);
    char *csv = tu_read_file(p);
    assert_non_null(csv);
    assert_non_null(strstr(csv, "gentle,0,3,"));
    /* no row of the failed case, no comment; the effective file says what is missing */
    assert_null(strstr(csv, "aggressive,"));
    assert_null(strstr(csv, "#"));
    char *eff = tu_read_effective(p);
    assert_non_null(eff);
    assert_non_null(strstr(eff, "\n# incomplete: 1 of 2 runs missing: case aggressive run 0;\n"));
    free(eff);
    free(csv);
}

static bool exists_at(const char *dir, const char *name)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    struct stat st;
    return stat(p, &st) == 0;
}

/* Where files go (docs/usage.md): an input the configuration names resolves against the
 * configuration's folder, an output against the working directory; the folder results/ of the
 * working directory, where output.csv goes by default, is created when missing (and removed
 * again when the run is refused before any work); a folder the user names must exist. */
static void test_default_results_folder(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[16384];
    const char *run = "cd '%s' && %s run cfg.yaml --set sampling.N=100 --set ilc.iterations=1 "
                      "--runs 1 -q";
    char cmd[8192];
    assert_int_equal(tu_run(out, sizeof out, "grep -v '^output' %s/joint_deterministic.yaml > "
                                             "'%s/cfg.yaml'",
                            REF, dir),
                     0);
    /* the default, results/cfg.csv: its folder made */
    assert_int_equal(tu_run(out, sizeof out, run, dir, BIN), 0);
    assert_true(exists_at(dir, "results/cfg.csv"));
    assert_true(exists_at(dir, "results/cfg.effective.yaml"));
    assert_int_equal(tu_run(out, sizeof out, "rm -r '%s/results'", dir), 0);
    /* a folder the user names must exist; nothing is made on the way */
    snprintf(cmd, sizeof cmd, "%s -o sub/x.csv", run);
    assert_int_equal(tu_run(out, sizeof out, cmd, dir, BIN), 2);
    assert_non_null(strstr(out, "folder 'sub' does not exist"));
    assert_false(exists_at(dir, "sub"));
    assert_false(exists_at(dir, "results"));
    /* refused before any work (the traces' folder is missing): results/ is not left behind */
    snprintf(cmd, sizeof cmd, "%s --set output.trajectories=nope/t.csv", run);
    assert_int_equal(tu_run(out, sizeof out, cmd, dir, BIN), 2);
    assert_non_null(strstr(out, "folder 'nope' does not exist"));
    assert_false(exists_at(dir, "results"));
    /* results/ named explicitly (the example configurations' output.csv) is made too */
    snprintf(cmd, sizeof cmd, "%s --set output.csv=./results/named.csv", run);
    assert_int_equal(tu_run(out, sizeof out, cmd, dir, BIN), 0);
    assert_true(exists_at(dir, "results/named.csv"));
    /* a file called results is not replaced */
    assert_int_equal(tu_run(out, sizeof out, "rm -r '%s/results' && touch '%s/results'", dir, dir),
                     0);
    assert_int_equal(tu_run(out, sizeof out, run, dir, BIN), 2);
    assert_non_null(strstr(out, "folder 'results' is not a folder"));
    /* reference.file is read from the configuration's folder, the output written here */
    assert_int_equal(tu_run(out, sizeof out, "cd '%s' && %s run %s/ref_lti_reffile.yaml -o o.csv -q",
                            dir, BIN, REF),
                     0);
    assert_true(exists_at(dir, "o.csv"));
}

/* Off a terminal (a log file, nohup, a batch job) eilc run prints a first line, a progress line
 * every EILC_PROGRESS_SECONDS (here 0.01 s; a line of its own, no carriage return) and a closing
 * line, counting case-runs (cases x runs); with the default interval of 10 s a run of a second
 * prints no progress line; --quiet prints none of them. */
static void test_progress_off_a_terminal(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    static char out[1 << 16];
    const char *cmd = "cd '%s' && %s %s run %s/configs/paper.yaml --runs 8 --set sampling.N=300 "
                      "--set ilc.iterations=10 --jobs 1 -o p.csv %s 2>err.txt >/dev/null; "
                      "echo $?; cat err.txt";
    int rc = tu_run(out, sizeof out, cmd, dir, "EILC_PROGRESS_SECONDS=0.01", BIN,
                    EILC_SOURCE_DIR, "");
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "0\neilc: 40 of 40 case-runs to compute (5 cases x 8 runs), 1 "
                                "job; a progress line every 0.01 s\n"));
    assert_null(strchr(out, '\r'));
    long last = 0;
    int lines = 0;
    for (char *p = strstr(out, "\neilc: case-runs "); p; p = strstr(p + 1, "\neilc: case-runs ")) {
        long done, todo;
        assert_int_equal(sscanf(p, "\neilc: case-runs %ld/%ld (", &done, &todo), 2);
        assert_int_equal(todo, 40);
        assert_true(done > last && done < todo);
        last = done;
        lines++;
    }
    printf("%d progress lines, the last at %ld of 40 case-runs\n", lines, last);
    assert_true(lines >= 2);
    assert_non_null(strstr(out, "\neilc: 40 case-runs (440 trials) in "));
    /* the default interval: no progress line in a run this short; --quiet: nothing at all */
    rc = tu_run(out, sizeof out, cmd, dir, "", BIN, EILC_SOURCE_DIR, "");
    assert_int_equal(rc, 0);
    assert_null(strstr(out, "eilc: case-runs "));
    assert_non_null(strstr(out, "a progress line every 10 s"));
    rc = tu_run(out, sizeof out, cmd, dir, "EILC_PROGRESS_SECONDS=0.01", BIN, EILC_SOURCE_DIR,
                "-q");
    assert_string_equal(out, "0\n");
    /* on a terminal (script gives eilc one): the line is redrawn in place */
    if (tu_run(NULL, 0, "command -v script") == 0) {
        rc = tu_run(out, sizeof out,
                    "cd '%s' && script -qec \"%s run %s/configs/paper.yaml --runs 8 --set "
                    "sampling.N=300 --set ilc.iterations=10 --jobs 1 -o t.csv\" /dev/null",
                    dir, BIN, EILC_SOURCE_DIR);
        assert_int_equal(rc, 0);
        assert_non_null(strstr(out, "\r  case-runs 40/40 (100%)"));
        assert_null(strstr(out, "eilc: case-runs"));
    }
}

/* A refusal to resume names the keys whose values differ and says how to continue the file with
 * its own configuration; that command, run as printed, continues it to the file an
 * uninterrupted run writes. */
static void test_resume_refusal_names_the_keys(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    static char out[1 << 16];
    const char *base = "cd '%s' && %s run %s/configs/paper.yaml --set sampling.N=200 --set "
                       "ilc.iterations=2 --jobs 1 -q";
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s --runs 3 -o full.csv && %s --runs 2 -o x.csv", base, base);
    assert_int_equal(tu_run(out, sizeof out, cmd, dir, BIN, EILC_SOURCE_DIR, dir, BIN,
                            EILC_SOURCE_DIR),
                     0);
    snprintf(cmd, sizeof cmd, "%s --runs 3 -o x.csv --resume --set ilc.lambda=3 --set "
                              "'cases[1].Wu=0.5'",
             base);
    assert_int_equal(tu_run(out, sizeof out, cmd, dir, BIN, EILC_SOURCE_DIR), 2);
    printf("%s", out);
    assert_non_null(strstr(out, "eilc: cannot resume: x.csv belongs to another configuration "
                                "(x.effective.yaml: hash "));
    assert_non_null(strstr(out, "; the keys that differ:\n"
                                "eilc:   ilc.lambda: 1 in x.effective.yaml, 3 now\n"
                                "eilc:   cases[1].Wu: 0.01 in x.effective.yaml, 0.5 now\n"));
    const char *hint = "run a copy of its effective file: ";
    char *h = strstr(out, hint);
    assert_non_null(h);
    h += strlen(hint);
    *strchr(h, '\n') = '\0';
    assert_string_equal(h, "cp x.effective.yaml x.resume.yaml && eilc run x.resume.yaml -o x.csv "
                           "--resume");
    /* as printed (with this build's eilc), with the batch's 3 runs */
    char *run = strstr(h, "eilc run");
    char line[4096];
    snprintf(line, sizeof line, "cd '%s' && %.*s%s%s --runs 3 -q", dir, (int)(run - h), h, BIN,
             run + strlen("eilc"));
    char again[1 << 12];
    assert_int_equal(tu_run(again, sizeof again, "%s", line), 0);
    snprintf(line, sizeof line, "cmp '%s/x.csv' '%s/full.csv'", dir, dir);
    assert_int_equal(tu_run(again, sizeof again, "%s", line), 0);
}

#define REFERENCE(name)                                                                            \
    {                                                                                              \
        "reference " name, test_reference_config, NULL, NULL, (void *)(name)                       \
    }
#define REFERENCE_AS_IS(name)                                                                      \
    {                                                                                              \
        "reference " name, test_reference_config_as_is, NULL, NULL, (void *)(name)                 \
    }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_joint_deterministic),
        REFERENCE("lti_siso_kf"),
        cmocka_unit_test(test_analyze_predicts_the_limit),
        cmocka_unit_test(test_analyze_joint_theorem_4),
        REFERENCE("ref_lti_stationary"),
        REFERENCE("ref_lti_mimo"),
        REFERENCE("ref_lti_none"),
        REFERENCE("ref_lti_mismatch"),
        REFERENCE("ref_lti_reffile"),
        REFERENCE("ref_joint_mismatch"),
        REFERENCE("ref_joint_oracle"),
        REFERENCE("ref_joint_motor_only"),
        REFERENCE("ref_joint_rts"),
        REFERENCE("ref_lti_rts"),
        REFERENCE("ref_joint_ukf"),
        REFERENCE("ref_lti_ukf"),
        REFERENCE("ref_joint_pf"),
        REFERENCE("ref_lti_pf"),
        REFERENCE("ref_joint_laws"),
        REFERENCE("ref_lti_floor"),
        REFERENCE("ref_lti_pf_floor"),
        REFERENCE_AS_IS("ref_lti_laws"),
        cmocka_unit_test(test_effective_yaml_reruns_identically),
        cmocka_unit_test(test_trajectories_file),
        cmocka_unit_test(test_trajectories_file_mimo),
        cmocka_unit_test(test_exit_statuses),
        cmocka_unit_test(test_runtime_failure_keeps_completed_runs),
        cmocka_unit_test(test_default_results_folder),
        cmocka_unit_test(test_progress_off_a_terminal),
        cmocka_unit_test(test_resume_refusal_names_the_keys),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
