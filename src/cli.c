/* eilc command line: parse arguments, load the configuration, run, write the outputs.
 * The only place that prints fatal messages and chooses the exit status. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "eilc/config.h"
#include "eilc/csv.h"
#include "eilc/error.h"
#include "eilc/experiment.h"

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

static const char usage_text[] =
    "usage: eilc run CONFIG.yaml [-o OUT.csv] [--runs N] [--seed S] [--set KEY=VALUE]...\n"
    "                            [--quiet]\n"
    "       eilc --help | --version\n"
    "\n"
    "Estimation-based norm-optimal iterative learning control (Axelsson, Karlsson & Norrlof\n"
    "2013): simulate the experiment in CONFIG.yaml and write rho_k per case, run and\n"
    "iteration to OUT.csv (default: output.csv of the config), the configuration actually run\n"
    "to OUT.effective.yaml, and print a summary.\n"
    "\n"
    "  -o, --output OUT.csv   results file (overrides output.csv)\n"
    "  --runs N               Monte Carlo runs (overrides montecarlo.runs)\n"
    "  --seed S               seed of the noise streams (overrides montecarlo.seed)\n"
    "  --set KEY=VALUE        override any config key by its dotted path, e.g.\n"
    "                         --set ilc.lambda=10  --set cases[1].Wu=0.5\n"
    "                         --set estimator.R=[1e-4,1e-4]\n"
    "  -q, --quiet            no progress, no summary\n"
    "  -h, --help             this text\n"
    "  --version              print the version\n"
    "\n"
    "Exit status: 0 success, 2 usage or configuration error, 1 runtime failure,\n"
    "130/143 interrupted by SIGINT/SIGTERM (completed runs are kept).\n";

static volatile sig_atomic_t stop_signal = 0;

static void on_signal(int sig)
{
    stop_signal = sig;
}

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "eilc: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\nTry 'eilc --help'.\n");
    return 2;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* OUT.csv -> OUT.effective.yaml */
static char *effective_path(const char *csv)
{
    size_t n = strlen(csv);
    size_t base = n >= 4 && strcmp(csv + n - 4, ".csv") == 0 ? n - 4 : n;
    char *p = malloc(base + sizeof ".effective.yaml");
    if (p) {
        memcpy(p, csv, base);
        strcpy(p + base, ".effective.yaml");
    }
    return p;
}

/* The folder of an output path must exist and be writable before the run starts. */
static int check_output_dir(const char *path, const char *what)
{
    char *dir = strdup(path);
    if (!dir)
        return 1;
    char *slash = strrchr(dir, '/');
    const char *d = ".";
    if (slash) {
        *slash = '\0';
        d = slash == dir ? "/" : dir;
    }
    int ok = access(d, W_OK | X_OK) == 0;
    if (!ok)
        fprintf(stderr, "eilc: %s '%s': folder '%s' %s\n", what, path, d,
                errno == ENOENT ? "does not exist (create it first)" : "is not writable");
    free(dir);
    return ok ? 0 : 2;
}

/* Available memory from /proc/meminfo (bytes), 0 if unknown. */
static size_t available_memory(void)
{
    FILE *f = fopen("/proc/meminfo", "r");
    if (!f)
        return 0;
    char line[256];
    size_t kb = 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "MemAvailable: %zu kB", &kb) == 1)
            break;
    fclose(f);
    return kb * 1024;
}

typedef struct {
    int tty;
    double start;
} progress_state;

static void on_progress(void *ctx, long done, long total)
{
    progress_state *ps = ctx;
    if (!ps->tty)
        return;
    double el = now_seconds() - ps->start;
    double eta = done > 0 ? el * (double)(total - done) / (double)done : 0.0;
    fprintf(stderr, "\r  runs %ld/%ld  %.1f s elapsed, ETA %.0f s   ", done, total, el, eta);
    if (done == total)
        fputc('\n', stderr);
}

/* Per-case table: mean rho over the completed runs at k = 1, 10 and K. */
static void print_summary(const eilc_config *cfg, const eilc_results *res, double seconds)
{
    long K = cfg->iterations;
    long ks[3] = {K < 1 ? K : 1, K < 10 ? K : 10, K};
    char head[3][32];
    for (int i = 0; i < 3; i++)
        snprintf(head[i], sizeof head[i], "rho(k=%ld) %%", ks[i]);
    printf("%-24s %6s %14s %14s %14s\n", "case", "runs", head[0], head[1], head[2]);
    for (int c = 0; c < res->ncases; c++) {
        long n = 0;
        double sum[3] = {0, 0, 0};
        for (long m = 0; m < res->runs; m++) {
            if (!res->done[(size_t)c * (size_t)res->runs + (size_t)m])
                continue;
            n++;
            for (int i = 0; i < 3; i++)
                sum[i] += res->rho[eilc_results_index(res, c, m, ks[i])];
        }
        printf("%-24s %6ld", cfg->cases[c].name, n);
        for (int i = 0; i < 3; i++)
            if (n > 0)
                printf(" %14.4f", sum[i] / (double)n);
            else
                printf(" %14s", "-");
        printf("\n");
    }
    struct rusage ru;
    double peak_mib = getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss / 1024.0 : 0.0;
    printf("mean over runs; wall time %.2f s; peak memory %.1f MiB\n", seconds, peak_mib);
}

/* Arguments of `eilc run`. */
typedef struct {
    const char *config_path;
    const char *out_path;
    int quiet;
    const char **overrides; /* --set values and --runs/--seed as overrides, in order */
    int noverrides;
    char **owned; /* strings made here (montecarlo.runs=N ...) */
    int nowned;
} run_args;

static void run_args_free(run_args *a)
{
    for (int i = 0; i < a->nowned; i++)
        free(a->owned[i]);
    free(a->owned);
    free(a->overrides);
    memset(a, 0, sizeof *a);
}

/* Parse `eilc run ...` (argv[0] is "run"). Returns 0, 2 (usage error, message printed) or -1
 * (--help printed). */
static int parse_run_args(int argc, char **argv, run_args *a)
{
    memset(a, 0, sizeof *a);
    a->overrides = calloc((size_t)argc, sizeof *a->overrides);
    a->owned = calloc((size_t)argc, sizeof *a->owned);
    if (!a->overrides || !a->owned) {
        fprintf(stderr, "eilc: out of memory\n");
        return 2;
    }
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "-h") || !strcmp(arg, "--help")) {
            fputs(usage_text, stdout);
            return -1;
        } else if (!strcmp(arg, "-o") || !strcmp(arg, "--output")) {
            if (++i >= argc)
                return usage_error("%s needs a file name", arg);
            a->out_path = argv[i];
        } else if (!strcmp(arg, "--set")) {
            if (++i >= argc)
                return usage_error("%s needs KEY=VALUE", arg);
            if (!strchr(argv[i], '='))
                return usage_error("--set '%s': expected KEY=VALUE", argv[i]);
            a->overrides[a->noverrides++] = argv[i];
        } else if (!strcmp(arg, "--runs") || !strcmp(arg, "--seed")) {
            int is_runs = !strcmp(arg, "--runs");
            if (++i >= argc)
                return usage_error("%s needs a number", arg);
            char *end;
            errno = 0;
            long long v = strtoll(argv[i], &end, 10);
            if (errno || *end || end == argv[i] || v < (is_runs ? 1 : 0))
                return usage_error(is_runs ? "--runs '%s': expected an integer >= 1"
                                           : "--seed '%s': expected an integer >= 0",
                                   argv[i]);
            size_t n = strlen(argv[i]) + 32;
            char *o = malloc(n);
            if (!o)
                return usage_error("%s", "out of memory");
            snprintf(o, n, "montecarlo.%s=%s", is_runs ? "runs" : "seed", argv[i]);
            a->owned[a->nowned++] = o;
            a->overrides[a->noverrides++] = o;
        } else if (!strcmp(arg, "-q") || !strcmp(arg, "--quiet")) {
            a->quiet = 1;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            return usage_error("unknown option '%s'", arg);
        } else if (!a->config_path) {
            a->config_path = arg;
        } else {
            return usage_error("unexpected argument '%s' (one CONFIG.yaml only)", arg);
        }
    }
    if (!a->config_path)
        return usage_error("%s", "run: missing CONFIG.yaml");
    return 0;
}

/* Write the CSV and the effective configuration (each atomically) and commit the trajectories
 * if the run completed. */
static eilc_status write_outputs(const eilc_config *cfg, const eilc_results *res,
                                 const char *eff_path, eilc_atomic_file *traj, int complete,
                                 eilc_error *err)
{
    eilc_atomic_file csv = {0}, eff = {0};
    eilc_status st = eilc_atomic_open(&csv, cfg->csv_path, err);
    if (st == EILC_OK && eilc_csv_write_results(csv.f, cfg, res) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_IO, "cannot write %s", cfg->csv_path);
    if (st == EILC_OK)
        st = eilc_atomic_commit(&csv, err);
    if (st == EILC_OK)
        st = eilc_atomic_open(&eff, eff_path, err);
    if (st == EILC_OK && eilc_config_write_effective(cfg, eff.f) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_IO, "cannot write %s", eff_path);
    if (st == EILC_OK)
        st = eilc_atomic_commit(&eff, err);
    if (traj->f) {
        if (st == EILC_OK && complete)
            st = eilc_atomic_commit(traj, err);
        else
            eilc_atomic_abort(traj);
    }
    eilc_atomic_abort(&csv);
    eilc_atomic_abort(&eff);
    return st;
}

static int cmd_run(const run_args *a)
{
    static eilc_error err; /* large message buffers: not on the stack */
    static eilc_error werr;
    eilc_error_clear(&err);
    eilc_error_clear(&werr);
    eilc_config cfg;
    eilc_results res = {0};
    eilc_atomic_file traj = {0};
    char *eff_path = NULL;
    int rc = 1;

    eilc_status st = eilc_config_load(&cfg, a->config_path, a->overrides, a->noverrides, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", err.msg, eilc_strerror(st), a->config_path);
        return eilc_exit_status(st) ? eilc_exit_status(st) : 2;
    }
    if (a->out_path) {
        free(cfg.csv_path);
        cfg.csv_path = strdup(a->out_path);
    }
    eff_path = cfg.csv_path ? effective_path(cfg.csv_path) : NULL;
    if (!eff_path) {
        fprintf(stderr, "eilc: out of memory\n");
        goto done;
    }

    /* Checks before any work: output folders, memory. */
    rc = check_output_dir(cfg.csv_path, "output file");
    if (!rc && cfg.trajectories_path)
        rc = check_output_dir(cfg.trajectories_path, "trajectories file");
    if (rc)
        goto done;
    size_t need = eilc_experiment_worker_bytes(&cfg), avail = available_memory();
    if (avail > 0 && need > avail) {
        fprintf(stderr,
                "eilc: sampling.N = %ld needs %zu bytes of working memory (the lifted matrices "
                "are N x N), but only %zu bytes are available; use a shorter trial or "
                "'solver: riccati' (O(N) memory)\n",
                cfg.N, need, avail);
        rc = 2;
        goto done;
    }
    rc = 1;
    if (eilc_results_alloc(&res, &cfg) != EILC_OK) {
        fprintf(stderr, "eilc: out of memory for the results\n");
        goto done;
    }
    if (cfg.trajectories_path) {
        if (eilc_atomic_open(&traj, cfg.trajectories_path, &err) != EILC_OK) {
            fprintf(stderr, "eilc: %s\n", err.msg);
            goto done;
        }
        fputs("case,iteration,t,r,u,z,z_hat,var_z\n", traj.f);
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    progress_state ps = {.tty = !a->quiet && isatty(STDERR_FILENO), .start = now_seconds()};
    eilc_experiment_opts opts = {
        .trajectories = traj.f, .stop = &stop_signal, .progress = on_progress, .progress_ctx = &ps};
    st = eilc_experiment_run(&cfg, &opts, &res, &err);
    double seconds = now_seconds() - ps.start;
    if (ps.tty && st != EILC_OK)
        fputc('\n', stderr);

    /* Write what was computed, complete or not: runs already done are never thrown away. */
    eilc_status wst = write_outputs(&cfg, &res, eff_path, &traj, st == EILC_OK, &werr);
    long complete = 0, total = (long)res.ncases * res.runs;
    for (long i = 0; i < total; i++)
        complete += res.done[i];
    if (wst != EILC_OK) {
        fprintf(stderr, "eilc: %s\n", werr.msg[0] ? werr.msg : eilc_strerror(wst));
        rc = 1;
    } else if (st == EILC_STATUS_INTERRUPTED) {
        fprintf(stderr,
                "eilc: interrupted by signal %d after %ld of %ld runs; the completed runs "
                "are in %s\n",
                (int)stop_signal, complete, total, cfg.csv_path);
        rc = 128 + (int)stop_signal;
    } else if (st != EILC_OK) {
        fprintf(stderr, "eilc: %s\neilc: %s; %ld of %ld runs completed and written to %s\n",
                err.msg, eilc_strerror(st), complete, total, cfg.csv_path);
        rc = eilc_exit_status(st);
    } else {
        rc = 0;
    }
    if (!a->quiet && (st == EILC_OK || complete > 0)) {
        print_summary(&cfg, &res, seconds);
        printf("wrote %s and %s%s%s\n", cfg.csv_path, eff_path,
               cfg.trajectories_path && st == EILC_OK ? " and " : "",
               cfg.trajectories_path && st == EILC_OK ? cfg.trajectories_path : "");
    }
done:
    eilc_atomic_abort(&traj);
    eilc_results_free(&res);
    eilc_config_free(&cfg);
    free(eff_path);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return usage_error("%s", "missing command (expected 'run')");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("eilc %s\n", EILC_VERSION);
        return 0;
    }
    if (strcmp(argv[1], "run") != 0)
        return usage_error("unknown command '%s' (expected 'run')", argv[1]);
    run_args a;
    int rc = parse_run_args(argc - 1, argv + 1, &a);
    if (rc == 0)
        rc = cmd_run(&a);
    run_args_free(&a);
    return rc < 0 ? 0 : rc;
}
