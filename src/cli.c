/* eilc command line: parse arguments, load the configuration, run or merge, write the outputs.
 * The only place that prints fatal messages and chooses the exit status. */
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "eilc/batch.h"
#include "eilc/config.h"
#include "eilc/error.h"
#include "eilc/experiment.h"
#include "eilc/merge.h"
#include "eilc/results.h"

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

static const char usage_text[] =
    "usage: eilc run CONFIG.yaml [-o OUT.csv] [--runs N | --runs A:B] [--seed S]\n"
    "                            [--set KEY=VALUE]... [--jobs J] [--resume] [--quiet]\n"
    "       eilc merge -o OUT.csv SHARD.csv...\n"
    "       eilc analyze CONFIG.yaml [--set KEY=VALUE]...\n"
    "       eilc --help | --version\n"
    "\n"
    "Estimation-based norm-optimal iterative learning control (Axelsson, Karlsson & Norrlof\n"
    "2013): simulate the experiment in CONFIG.yaml and write rho_k per case, run and\n"
    "iteration to OUT.csv (default: output.csv of the config), the configuration actually run\n"
    "to OUT.effective.yaml, and print a summary.\n"
    "\n"
    "run:\n"
    "  -o, --output OUT.csv   results file (overrides output.csv)\n"
    "  --runs N               Monte Carlo runs 0..N-1 (overrides montecarlo.runs)\n"
    "  --runs A:B             only runs A..B-1: a shard, to be merged with the others\n"
    "  --seed S               seed of the noise streams (overrides montecarlo.seed)\n"
    "  --set KEY=VALUE        override any config key by its dotted path, e.g.\n"
    "                         --set ilc.lambda=10  --set cases[1].Wu=0.5\n"
    "                         --set estimator.R=[1e-4,1e-4]\n"
    "  -j, --jobs J           parallel runs (default: the number of cores); results do not\n"
    "                         depend on J\n"
    "  --blas-threads T       OpenBLAS threads per run for the lifted solve (default 1); the\n"
    "                         numbers are bit-identical for every J and split of the runs at\n"
    "                         a fixed T (multi-threaded BLAS rounds differently)\n"
    "  --resume               continue an interrupted OUT.csv of the same configuration:\n"
    "                         keep its complete runs, compute the rest\n"
    "  -q, --quiet            no progress, no summary\n"
    "merge:\n"
    "  eilc merge -o OUT.csv SHARD.csv...   join shards of one configuration (each with its\n"
    "                         SHARD.effective.yaml) into the file an unsharded run writes\n"
    "\n"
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

static int default_jobs(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 && n < 1024 ? (int)n : 1;
}

/* ---- progress and summary ---------------------------------------------------------------- */

typedef struct {
    int tty;
    double start, last;
    long todo;
} progress_state;

static void format_duration(char *buf, size_t cap, double s)
{
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, cap, "%ldh%02ldm", t / 3600, t / 60 % 60);
    else if (t >= 60)
        snprintf(buf, cap, "%ldm%02lds", t / 60, t % 60);
    else
        snprintf(buf, cap, "%lds", t);
}

static void on_progress(void *ctx, long done, long todo, long trials)
{
    progress_state *ps = ctx;
    if (!ps->tty)
        return;
    double t = now_seconds(), el = t - ps->start;
    if (t - ps->last < 0.2 && done < todo)
        return;
    ps->last = t;
    char eta[32];
    format_duration(eta, sizeof eta, done > 0 ? el * (double)(todo - done) / (double)done : 0.0);
    fprintf(stderr, "\r  runs %ld/%ld (%.0f%%)  %.0f trials/s  ETA %s   ", done, todo,
            todo > 0 ? 100.0 * (double)done / (double)todo : 100.0,
            el > 0 ? (double)trials / el : 0.0, eta);
    if (done == todo)
        fputc('\n', stderr);
}

/* A batch's note (--resume's findings ...). */
static void print_note(void *ctx, const char *text)
{
    (void)ctx;
    fprintf(stderr, "eilc: %s\n", text);
}

/* A message of the batch: every line after the program's name (the code's text if none). */
static void print_error(const eilc_error *err, eilc_status st)
{
    const char *text = err->len ? eilc_error_text(err) : eilc_strerror(st);
    for (;;) {
        const char *nl = strchr(text, '\n');
        int len = nl ? (int)(nl - text) : (int)strlen(text);
        fprintf(stderr, "eilc: %.*s\n", len, text);
        if (!nl)
            break;
        text = nl + 1;
    }
}

/* Per-case table: mean rho over the completed runs at k = 1, 10 and K. */
static void print_summary(const eilc_config *cfg, const eilc_results *res, double seconds)
{
    long K = cfg->iterations;
    long want[3] = {K < 1 ? K : 1, K < 10 ? K : 10, K}, ks[3];
    int nk = 0;
    for (int i = 0; i < 3; i++) /* distinct iterations only (K < 10 would repeat K) */
        if (nk == 0 || ks[nk - 1] != want[i])
            ks[nk++] = want[i];
    printf("%-24s %6s", "case", "runs");
    for (int i = 0; i < nk; i++) {
        char head[32];
        snprintf(head, sizeof head, "rho(k=%ld) %%", ks[i]);
        printf(" %14s", head);
    }
    printf("\n");
    for (int c = 0; c < res->ncases; c++) {
        long n = 0;
        double sum[3] = {0, 0, 0};
        for (long m = res->run0; m < res->run0 + res->runs; m++) {
            if (!res->done[eilc_results_run(res, c, m)])
                continue;
            n++;
            for (int i = 0; i < nk; i++)
                sum[i] += res->rho[eilc_results_index(res, c, m, ks[i])];
        }
        printf("%-24s %6ld", cfg->cases[c].name, n);
        for (int i = 0; i < nk; i++)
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

/* ---- arguments ----------------------------------------------------------------------------- */

/* Arguments of `eilc run` and `eilc merge`. */
typedef struct {
    const char *config_path;
    const char *out_path;
    int quiet, resume, jobs, blas_threads;
    long run_begin;         /* --runs A:B: A (else 0) */
    const char **overrides; /* --set values and --runs/--seed as overrides, in order */
    int noverrides;
    char **owned; /* strings made here (montecarlo.runs=N ...) */
    int nowned;
    const char **inputs; /* merge: the shards */
    int ninputs;
} cli_args;

static void cli_args_free(cli_args *a)
{
    for (int i = 0; i < a->nowned; i++)
        free(a->owned[i]);
    free(a->owned);
    free(a->overrides);
    free(a->inputs);
    memset(a, 0, sizeof *a);
}

static int add_override(cli_args *a, const char *key, long long value)
{
    size_t n = strlen(key) + 32;
    char *o = malloc(n);
    if (!o)
        return 0;
    snprintf(o, n, "%s=%lld", key, value);
    a->owned[a->nowned++] = o;
    a->overrides[a->noverrides++] = o;
    return 1;
}

static int parse_int(const char *s, long long lo, long long *out)
{
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (errno || end == s || *end || v < lo)
        return 0;
    *out = v;
    return 1;
}

/* Parse `eilc run ...` / `eilc merge ...` (argv[0] is the command). Returns 0, 2 (usage error,
 * message printed) or -1 (--help printed). */
static int parse_args(int argc, char **argv, int merge, cli_args *a)
{
    memset(a, 0, sizeof *a);
    a->jobs = default_jobs();
    a->blas_threads = 1;
    a->overrides = calloc((size_t)argc, sizeof *a->overrides);
    a->owned = calloc((size_t)argc, sizeof *a->owned);
    a->inputs = calloc((size_t)argc, sizeof *a->inputs);
    if (!a->overrides || !a->owned || !a->inputs)
        return usage_error("%s", "out of memory");
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        long long v;
        if (!strcmp(arg, "-h") || !strcmp(arg, "--help")) {
            fputs(usage_text, stdout);
            return -1;
        } else if (!strcmp(arg, "-o") || !strcmp(arg, "--output")) {
            if (++i >= argc)
                return usage_error("%s needs a file name", arg);
            a->out_path = argv[i];
        } else if (!strcmp(arg, "-q") || !strcmp(arg, "--quiet")) {
            a->quiet = 1;
        } else if (merge && arg[0] != '-') {
            a->inputs[a->ninputs++] = arg;
        } else if (merge) {
            return usage_error("merge: unknown option '%s'", arg);
        } else if (!strcmp(arg, "--set")) {
            if (++i >= argc)
                return usage_error("%s needs KEY=VALUE", arg);
            if (!strchr(argv[i], '='))
                return usage_error("--set '%s': expected KEY=VALUE", argv[i]);
            a->overrides[a->noverrides++] = argv[i];
        } else if (!strcmp(arg, "--runs")) {
            if (++i >= argc)
                return usage_error("%s needs N or A:B", arg);
            const char *colon = strchr(argv[i], ':');
            long long lo = 0, hi;
            if (colon) {
                char first[32];
                size_t n = (size_t)(colon - argv[i]);
                if (n >= sizeof first)
                    return usage_error("--runs '%s': expected N or A:B with 0 <= A < B", argv[i]);
                memcpy(first, argv[i], n);
                first[n] = '\0';
                if (!parse_int(first, 0, &lo) || !parse_int(colon + 1, 1, &hi) || hi <= lo ||
                    hi > 1000000000)
                    return usage_error("--runs '%s': expected N or A:B with 0 <= A < B <= 10^9",
                                       argv[i]);
            } else if (!parse_int(argv[i], 1, &hi) || hi > 1000000000) {
                return usage_error("--runs '%s': expected an integer >= 1 (at most 10^9) or A:B",
                                   argv[i]);
            }
            a->run_begin = (long)lo;
            if (!add_override(a, "montecarlo.runs", hi))
                return usage_error("%s", "out of memory");
        } else if (!strcmp(arg, "--seed")) {
            if (++i >= argc)
                return usage_error("%s needs a number", arg);
            if (!parse_int(argv[i], 0, &v))
                return usage_error("--seed '%s': expected an integer >= 0", argv[i]);
            if (!add_override(a, "montecarlo.seed", v))
                return usage_error("%s", "out of memory");
        } else if (!strcmp(arg, "-j") || !strcmp(arg, "--jobs")) {
            if (++i >= argc)
                return usage_error("%s needs a number", arg);
            if (!parse_int(argv[i], 1, &v) || v > 1024)
                return usage_error("--jobs '%s': expected an integer from 1 to 1024", argv[i]);
            a->jobs = (int)v;
        } else if (!strcmp(arg, "--blas-threads")) {
            if (++i >= argc)
                return usage_error("%s needs a number", arg);
            if (!parse_int(argv[i], 1, &v) || v > 1024)
                return usage_error("--blas-threads '%s': expected an integer from 1 to 1024",
                                   argv[i]);
            a->blas_threads = (int)v;
        } else if (!strcmp(arg, "--resume")) {
            a->resume = 1;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            return usage_error("unknown option '%s'", arg);
        } else if (!a->config_path) {
            a->config_path = arg;
        } else {
            return usage_error("unexpected argument '%s' (one CONFIG.yaml only)", arg);
        }
    }
    if (merge && (!a->out_path || a->ninputs == 0))
        return usage_error("%s", "merge: expected -o OUT.csv and at least one SHARD.csv");
    if (!merge && !a->config_path)
        return usage_error("%s", "run: missing CONFIG.yaml");
    return 0;
}

/* ---- eilc run -------------------------------------------------------------------------------- */

static int cmd_run(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT, werr = EILC_ERROR_INIT;
    eilc_config cfg;
    eilc_prepared *prep = NULL;
    eilc_batch *b = NULL;
    int code = 1;

    eilc_status st = eilc_config_load(&cfg, a->config_path, a->overrides, a->noverrides, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config_path);
        eilc_error_free(&err);
        return eilc_exit_status(st) ? eilc_exit_status(st) : 2;
    }
    st = eilc_experiment_prepare(&cfg, &prep, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config_path);
        code = eilc_exit_status(st);
        goto done;
    }
    if (a->out_path) {
        free(cfg.csv_path);
        cfg.csv_path = strdup(a->out_path);
    }
    eilc_batch_settings set = {.run_begin = a->run_begin,
                               .jobs = a->jobs,
                               .resume = a->resume,
                               .available = available_memory(),
                               .note = a->quiet ? NULL : print_note};
    st = eilc_batch_open(&b, prep, &set, &err);
    if (st != EILC_OK) {
        print_error(&err, st);
        code = eilc_exit_status(st);
        goto done;
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    progress_state ps = {.tty = !a->quiet && isatty(STDERR_FILENO), .start = now_seconds()};
    eilc_batch_run_opts ro = {
        .blas_threads = a->blas_threads, .stop = &stop_signal, .progress = on_progress, .ctx = &ps};
    eilc_error_clear(&err);
    st = eilc_batch_run(b, &ro, &err);
    double seconds = now_seconds() - ps.start;
    if (ps.tty && st != EILC_OK)
        fputc('\n', stderr);

    eilc_status wst = eilc_batch_finish(b, st == EILC_OK, &werr);
    const eilc_batch_summary sum = eilc_batch_summarize(b);
    const eilc_batch_paths *files = eilc_batch_files(b);
    if (wst != EILC_OK) {
        if (st != EILC_OK && st != EILC_STATUS_INTERRUPTED && err.len)
            fprintf(stderr, "eilc: %s\n", eilc_error_text(&err)); /* e.g. the journal's write error */
        fprintf(stderr, "eilc: %s%s%s\n", werr.len ? eilc_error_text(&werr) : eilc_strerror(wst),
                sum.journal_kept ? "; the completed runs are in " : "",
                sum.journal_kept ? files->journal : "");
        code = 1;
    } else if (st == EILC_STATUS_INTERRUPTED) {
        fprintf(stderr,
                "eilc: interrupted by signal %d after %ld of %ld runs; the completed runs are in "
                "%s (continue with --resume)\n",
                (int)stop_signal, sum.total - sum.missing, sum.total, files->csv);
        code = 128 + (int)stop_signal;
    } else if (st != EILC_OK) {
        fprintf(stderr, "eilc: %s\neilc: %s; %ld of %ld runs completed and written to %s\n",
                eilc_error_text(&err), eilc_strerror(st), sum.total - sum.missing, sum.total,
                files->csv);
        code = eilc_exit_status(st);
    } else {
        code = 0;
    }
    if (!a->quiet && !ps.tty && wst == EILC_OK)
        fprintf(stderr, "eilc: %ld runs (%ld trials) in %.1f s, %.0f trials/s\n", sum.computed,
                sum.trials, seconds, seconds > 0 ? (double)sum.trials / seconds : 0.0);
    if (!a->quiet && (st == EILC_OK || sum.missing < sum.total)) {
        print_summary(&cfg, eilc_batch_results(b), seconds);
        printf("wrote %s and %s%s%s\n", files->csv, files->effective,
               cfg.trajectories_path && st == EILC_OK ? " and " : "",
               cfg.trajectories_path && st == EILC_OK ? cfg.trajectories_path : "");
    }
done:
    eilc_batch_free(b);
    eilc_experiment_prepared_free(prep);
    eilc_config_free(&cfg);
    eilc_error_free(&err);
    eilc_error_free(&werr);
    return code;
}

/* ---- eilc merge ------------------------------------------------------------------------------ */

static int cmd_merge(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_merge_settings set = {.out = a->out_path,
                               .shards = (const char *const *)a->inputs,
                               .nshards = a->ninputs,
                               .note = print_note};
    eilc_merge_info info = {.unreadable = -1};
    eilc_batch_paths out = {0}, shard = {0};
    eilc_status st = eilc_batch_paths_init(&out, a->out_path, &err);
    if (st == EILC_OK)
        st = eilc_merge(&set, &info, &err);
    if (st != EILC_OK && info.unreadable >= 0 &&
        eilc_batch_paths_init(&shard, a->inputs[info.unreadable], NULL) == EILC_OK)
        /* the loader's message, located in the shard's effective file, then which shard */
        fprintf(stderr, "%s\neilc: merge: cannot read %s, the configuration of %s\n",
                eilc_error_text(&err), shard.effective, shard.csv);
    else if (st != EILC_OK)
        print_error(&err, st);
    else if (!a->quiet)
        printf("merged %d shards: %d cases x %ld runs into %s and %s\n", a->ninputs, info.ncases,
               info.runs, out.csv, out.effective);
    eilc_batch_paths_free(&out);
    eilc_batch_paths_free(&shard);
    eilc_error_free(&err);
    return eilc_exit_status(st);
}

/* ---- eilc analyze ---------------------------------------------------------------------------- */

static const char *estimator_label(eilc_estimator_type e)
{
    static const char *const names[] = {"ekf",  "kf",     "stationary_kf",
                                        "none", "oracle", "motor_only"};
    return (unsigned)e < sizeof names / sizeof names[0] ? names[e] : "?";
}

static int cmd_analyze(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_config cfg;
    eilc_status st = eilc_config_load(&cfg, a->config_path, a->overrides, a->noverrides, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config_path);
        eilc_error_free(&err);
        return eilc_exit_status(st) ? eilc_exit_status(st) : 2;
    }
    eilc_prepared *prep = NULL;
    st = eilc_experiment_prepare(&cfg, &prep, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config_path);
        eilc_config_free(&cfg);
        eilc_error_free(&err);
        return eilc_exit_status(st);
    }
    printf("eilc analyze %s: plant %s, estimator %s, N = %ld\n", a->config_path,
           cfg.plant_type == EILC_PLANT_LTI ? "lti" : "flexible_joint",
           estimator_label(cfg.estimator_type), cfg.N);
    printf("From one noise-free trial with u = 0 and the lifted matrices %s:\n",
           cfg.plant_type == EILC_PLANT_LTI ? "of the model"
                                            : "along its linearisation (Theorem 4)");
    printf("  sigma_max = sigma_max(lambda H^-1) = lambda / lambda_min(H), H = T'WT + Wu + "
           "lambda I: < 1 means convergence (eq. (10), Theorems 1, 3, 4);\n"
           "  e_inf = e_0 - T u_inf with (T'WT + Wu) u_inf = T'W e_0, the fixed point of (9)/(27)"
           "%s.\n\n",
           cfg.plant_type == EILC_PLANT_LTI ? "" : " (first order for the nonlinear joint)");
    printf("%-16s %12s %16s %12s %14s %14s\n", "case", "sigma_max", "lmin(T'WT+Wu)", "rho_inf [%]",
           "rms(e_inf)", "rms(e_0)");
    int code = 0;
    for (int c = 0; c < cfg.ncases && code == 0; c++) {
        eilc_analysis an;
        eilc_error_clear(&err);
        st = eilc_experiment_analyze(prep, c, &an, &err);
        if (st != EILC_OK) {
            fprintf(stderr, "eilc: %s\neilc: %s\n", eilc_error_text(&err), eilc_strerror(st));
            code = eilc_exit_status(st);
            break;
        }
        char name[40];
        snprintf(name, sizeof name, "%s", cfg.cases[c].name);
        if (an.has_fixed_point)
            printf("%-16s %12.6f %16.6g %12.7g %14.6g %14.6g\n", name, an.sigma_max, an.lambda_min,
                   an.rho_inf, an.rms_einf, an.rms_e0);
        else
            printf("%-16s %12.6f %16.6g %12s %14s %14.6g\n", name, an.sigma_max, an.lambda_min,
                   "undefined", "(singular)", an.rms_e0);
    }
    eilc_experiment_prepared_free(prep);
    eilc_config_free(&cfg);
    eilc_error_free(&err);
    return code;
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return usage_error("%s", "missing command (expected 'run' or 'merge')");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("eilc %s\n", EILC_VERSION);
        return 0;
    }
    int merge = !strcmp(argv[1], "merge"), analyze = !strcmp(argv[1], "analyze");
    if (!merge && !analyze && strcmp(argv[1], "run") != 0)
        return usage_error("unknown command '%s' (expected 'run', 'merge' or 'analyze')", argv[1]);
    cli_args a;
    int code = parse_args(argc - 1, argv + 1, merge, &a);
    if (code == 0)
        code = merge ? cmd_merge(&a) : analyze ? cmd_analyze(&a) : cmd_run(&a);
    cli_args_free(&a);
    return code < 0 ? 0 : code;
}
