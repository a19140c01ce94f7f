/*
 * The constrained update through the binary (ilc.constraints; issue 20): on the flexible joint
 * with the EKF (N = 300, plant noise on, 2 runs, 4 iterations),
 *   - bounds no input reaches give the unconstrained CSV (every number within 1e-10 relative),
 *     with either solver;
 *   - with active bounds of each kind alone and all together the two solvers agree (1e-8
 *     relative on every number of the CSV), and the traces' u_k meets every bound (input:
 *     within 1e-9 of the bound's scale, rate: |u(t) - u(t-1)| <= du_max Ts (1 + 1e-9)) and
 *     counts rows at a bound;
 *   - output bounds that cannot be met stop the run with exit 1 and a message naming the case,
 *     the run, the iteration, the bound and the first t, and the CSV keeps the other case's runs;
 *   - `eilc step` on the log of trial 0 (`eilc simulate`) commands exactly the u_1 of `eilc run`
 *     (bit for bit), within the bounds.
 */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BIN EILC_BINARY

static char out[1 << 16];

static const char *const BASE = "sampling: {N: 300}\n"
                                "montecarlo: {runs: 2}\n"
                                "ilc: {iterations: 4}\n";

/* The numbers of a results CSV (rho, rmse, rmse_est of every row), at most cap. */
static int read_results(const char *path, double *v, int cap)
{
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("cannot open %s", path);
    char line[1024];
    int n = 0;
    assert_non_null(fgets(line, sizeof line, f)); /* header */
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        char *fields[8];
        int nf = tu_split_csv(line, fields, 8);
        assert_int_equal(nf, 6);
        for (int i = 3; i < 6 && n < cap; i++)
            v[n++] = strtod(fields[i], NULL);
    }
    fclose(f);
    return n;
}

/* Run the configuration text (with BASE first) in a fresh folder with solver s (and the options
 * extra): OUT.csv there. */
static const char *run_with(const char *name, const char *body, const char *solver,
                            const char *extra, int expect)
{
    const char *dir = tu_temp_dir();
    char text[4096], path[4200];
    snprintf(text, sizeof text, "%s%s", BASE, body);
    snprintf(path, sizeof path, "%s/%s.yaml", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && '%s' run %s.yaml -q --set ilc.solver=%s -o out.csv %s", dir, BIN,
                    name, solver, extra);
    if (rc != expect)
        fail_msg("%s (%s): exit %d, expected %d:\n%s\n%s", name, solver, rc, expect, out, text);
    static char csv[8][4200];
    static int next;
    char *p = csv[next++ % 8];
    snprintf(p, sizeof csv[0], "%s/out.csv", dir);
    return p;
}

static const char *run_config(const char *name, const char *body, const char *solver, int expect)
{
    return run_with(name, body, solver, "", expect);
}

/* Largest relative difference of the numbers of two results CSVs of the same shape. */
static double csv_diff(const char *a, const char *b)
{
    static double va[4096], vb[4096];
    const int na = read_results(a, va, 4096), nb = read_results(b, vb, 4096);
    assert_int_equal(na, nb);
    assert_true(na > 0);
    double worst = 0.0;
    for (int i = 0; i < na; i++) {
        double d = fabs(va[i] - vb[i]) / fmax(fabs(vb[i]), 1e-300);
        worst = fmax(worst, d);
    }
    return worst;
}

static void test_inactive_bounds_are_the_unconstrained_update(void **state)
{
    (void)state;
    static const char *const loose =
        "cases: [{name: a, constraints: {u_min: -100, u_max: 100, du_max: 1.0e6, z_min: -50, "
        "z_max: 50}}]\n";
    static const char *const free_ = "cases: [{name: a}]\n";
    static const char *const solvers[] = {"riccati", "lifted"};
    for (int s = 0; s < 2; s++) {
        const char *c = run_config("loose", loose, solvers[s], 0);
        const char *u = run_config("free", free_, solvers[s], 0);
        const double d = csv_diff(c, u);
        if (!(d <= 1e-10))
            fail_msg("%s: loose bounds differ from the unconstrained run by %.3g", solvers[s], d);
    }
}

/* The traces of run 0: check every u_k of the case against its bounds; returns the active
 * rows counted in the traces (their last iteration). */
static long check_traces(const char *traces, const char *case_name, double u_min, double u_max,
                         double du_max, double Ts)
{
    FILE *f = fopen(traces, "r");
    assert_non_null(f);
    char line[4096];
    assert_non_null(fgets(line, sizeof line, f));
    char *h[32];
    const int nh = tu_split_csv(line, h, 32);
    int iu = -1, ia = -1;
    for (int i = 0; i < nh; i++) {
        if (!strcmp(h[i], "u"))
            iu = i;
        if (!strcmp(h[i], "active_u"))
            ia = i;
    }
    assert_true(iu > 0 && ia > 0);
    double prev = NAN, scale = fmax(fabs(u_min), fabs(u_max));
    long last_active = 0, rows = 0;
    while (fgets(line, sizeof line, f)) {
        char *v[32];
        assert_int_equal(tu_split_csv(line, v, 32), nh);
        if (strcmp(v[0], case_name) != 0)
            continue;
        const long k = strtol(v[1], NULL, 10), t = strtol(v[2], NULL, 10);
        const double u = strtod(v[iu], NULL);
        if (k > 0) {
            if (u < u_min - 1e-9 * scale || u > u_max + 1e-9 * scale)
                fail_msg("%s: u_%ld(%ld) = %.17g outside [%g, %g]", case_name, k, t, u, u_min,
                         u_max);
            if (t > 0 && fabs(u - prev) > du_max * Ts * (1 + 1e-9))
                fail_msg("%s: u_%ld(%ld) - u_%ld(%ld) = %.17g, beyond du_max Ts = %g", case_name,
                         k, t, k, t - 1, u - prev, du_max * Ts);
        }
        last_active = strtol(v[ia], NULL, 10) + strtol(v[ia + 1], NULL, 10) +
                      strtol(v[ia + 2], NULL, 10);
        prev = u;
        rows++;
    }
    fclose(f);
    assert_true(rows > 0);
    return last_active;
}

static void test_active_bounds_both_solvers(void **state)
{
    (void)state;
    static const struct {
        const char *name, *bounds;
        double u_min, u_max, du_max;
    } kinds[] = {
        {"u", "{u_min: -0.02, u_max: 0.02}", -0.02, 0.02, INFINITY},
        {"du", "{du_max: 2}", -INFINITY, INFINITY, 2.0},
        {"z", "{z_max: 0.24}", -INFINITY, INFINITY, INFINITY},
        {"all", "{u_min: -0.03, u_max: 0.03, du_max: 3, z_max: 0.245}", -0.03, 0.03, 3.0},
    };
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        char body[512];
        snprintf(body, sizeof body,
                 "output: {trajectories: traces.csv}\ncases: [{name: free}, {name: %s, "
                 "constraints: %s}]\n",
                 kinds[i].name, kinds[i].bounds);
        const char *r = run_config(kinds[i].name, body, "riccati", 0);
        const char *l = run_config(kinds[i].name, body, "lifted", 0);
        const double d = csv_diff(r, l);
        if (!(d <= 1e-8))
            fail_msg("%s: the two solvers differ by %.3g", kinds[i].name, d);
        char traces[4200];
        snprintf(traces, sizeof traces, "%.*s/traces.csv", (int)(strrchr(r, '/') - r), r);
        const long active = check_traces(traces, kinds[i].name, kinds[i].u_min, kinds[i].u_max,
                                         kinds[i].du_max, 1e-3);
        if (active <= 0)
            fail_msg("%s: no row at a bound in the last iteration (the test needs active bounds)",
                     kinds[i].name);
        assert_int_equal(check_traces(traces, "free", -INFINITY, INFINITY, INFINITY, 1e-3), 0);
    }
}

static void test_infeasible_output_bounds(void **state)
{
    (void)state;
    /* z(1) cannot leave the neighbourhood of its initial value in one sample */
    const char *csv = run_with("infeasible",
                               "cases: [{name: fine}, {name: tight, constraints: {z_min: 0.1}}]\n",
                               "riccati", "--jobs 1", 1);
    static const char *const want[] = {"case 'tight'", "run 0", "iteration 0", "z_min",
                                       "t = 1", "cannot be met"};
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++)
        if (!strstr(out, want[i]))
            fail_msg("the message lacks '%s':\n%s", want[i], out);
    static double v[4096];
    /* one job at a time, run by run: the other case's run 0, done before, is kept (5 rows x 3
     * numbers) */
    assert_int_equal(read_results(csv, v, 4096), 5 * 3);
}

static void test_step_commands_the_runs_update(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char path[4200];
    snprintf(path, sizeof path, "%s/s.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "%scases: [{name: b, constraints: {u_min: -0.02, u_max: 0.02, du_max: 3}}]\n"
               "output: {trajectories: traces.csv}\n",
            BASE);
    fclose(f);
    int rc = tu_run(out, sizeof out,
                    "cd '%s' && '%s' run s.yaml -q --set ilc.solver=riccati -o run.csv && "
                    "'%s' simulate s.yaml --set ilc.solver=riccati -o trial.csv && "
                    "'%s' step s.yaml --set ilc.solver=riccati --trial trial.csv -o u1.csv",
                    dir, BIN, BIN, BIN);
    if (rc != 0)
        fail_msg("exit %d: %s", rc, out);
    /* u_1 of run 0 from the traces (iteration 1), and U_NEXT's u column */
    char a[4200], b[4200];
    snprintf(a, sizeof a, "%s/traces.csv", dir);
    snprintf(b, sizeof b, "%s/u1.csv", dir);
    FILE *ft = fopen(a, "r"), *fu = fopen(b, "r");
    assert_true(ft && fu);
    char lt[4096], lu[4096];
    assert_non_null(fgets(lt, sizeof lt, ft));
    assert_non_null(fgets(lu, sizeof lu, fu));
    char *h[32];
    const int nh = tu_split_csv(lt, h, 32);
    int iu = -1;
    for (int i = 0; i < nh; i++)
        if (!strcmp(h[i], "u"))
            iu = i;
    assert_true(iu > 0);
    long n = 0;
    while (fgets(lt, sizeof lt, ft)) {
        char *v[32];
        assert_int_equal(tu_split_csv(lt, v, 32), nh);
        if (strtol(v[1], NULL, 10) != 1)
            continue;
        assert_non_null(fgets(lu, sizeof lu, fu));
        char *w[4];
        assert_int_equal(tu_split_csv(lu, w, 4), 2);
        if (strtod(v[iu], NULL) != strtod(w[1], NULL))
            fail_msg("t = %ld: run's u_1 %s, step's %s", n, v[iu], w[1]);
        assert_true(fabs(strtod(w[1], NULL)) <= 0.02 * (1 + 1e-9));
        n++;
    }
    assert_int_equal(n, 300);
    fclose(ft);
    fclose(fu);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_inactive_bounds_are_the_unconstrained_update),
        cmocka_unit_test(test_active_bounds_both_solvers),
        cmocka_unit_test(test_infeasible_output_bounds),
        cmocka_unit_test(test_step_commands_the_runs_update),
    };
    return cmocka_run_group_tests_name("constrained", tests, NULL, NULL);
}
