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

#include "eilc/config.h"
#include "eilc/atomic.h"
#include "eilc/csv.h"
#include "eilc/results.h"
#include "eilc/utf8.h"
#include "eilc/error.h"
#include "eilc/experiment.h"
#include "eilc/journal.h"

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

/* OUT.csv -> OUT<suffix>, e.g. OUT.effective.yaml */
static char *sibling_path(const char *csv, const char *suffix)
{
    size_t n = strlen(csv);
    size_t base = n >= 4 && strcmp(csv + n - 4, ".csv") == 0 ? n - 4 : n;
    char *p = malloc(base + strlen(suffix) + 1);
    if (p) {
        memcpy(p, csv, base);
        strcpy(p + base, suffix);
    }
    return p;
}

/* An output path must name a file (not a folder) in a folder that exists and is writable;
 * checked before the run starts. Returns 0 or 2 (message printed). */
static int check_output_path(const char *path, const char *what)
{
    size_t len = strlen(path);
    struct stat st;
    if (len == 0 || path[len - 1] == '/' || (stat(path, &st) == 0 && S_ISDIR(st.st_mode))) {
        fprintf(stderr, "eilc: %s '%s': expected a file name, not a folder\n", what, path);
        return 2;
    }
    if (!eilc_utf8_valid(path)) {
        fprintf(stderr,
                "eilc: %s '%s': the path is not valid UTF-8 (the effective YAML file "
                "could not name it)\n",
                what, path);
        return 2;
    }
    char *dir = strdup(path);
    if (!dir)
        return 2;
    char *slash = strrchr(dir, '/');
    const char *d = ".";
    if (slash) {
        *slash = '\0';
        d = slash == dir ? "/" : dir;
    }
    const char *problem = NULL;
    if (stat(d, &st) != 0)
        problem = errno == ENOENT ? "does not exist (create it first)" : strerror(errno);
    else if (!S_ISDIR(st.st_mode))
        problem = "is not a folder";
    else if (access(d, W_OK | X_OK) != 0)
        problem = "is not writable";
    if (problem)
        fprintf(stderr, "eilc: %s '%s': folder '%s' %s\n", what, path, d, problem);
    free(dir);
    return problem ? 2 : 0;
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

/* run context of the callbacks: the progress display and the journal */
typedef struct {
    progress_state ps;
    eilc_journal journal;
    const eilc_config *cfg;
    FILE **traces; /* per case: run 0's traces, joined in case order at the end */
} run_ctx;

/* Run 0's traces of case c, iteration k: into the case's own temporary file (workers run
 * cases in parallel), joined in case order when the experiment ends. */
static eilc_status on_trace(void *ctx, int c, long k, const eilc_trace *tr, eilc_error *err)
{
    run_ctx *rc = ctx;
    eilc_trace_write(rc->traces[c], rc->cfg->cases[c].name, k, tr);
    if (ferror(rc->traces[c]))
        return eilc_error_set(err, EILC_ERR_IO, "cannot write the trajectories: %s",
                              strerror(errno ? errno : EIO));
    return EILC_OK;
}

/* Append a temporary file's contents to out. */
static int append_file(FILE *out, FILE *in)
{
    char buf[65536];
    size_t n;
    rewind(in);
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out) != n)
            return -1;
    return ferror(in) ? -1 : 0;
}

static void on_progress(void *ctx, long done, long todo, long trials)
{
    run_ctx *rc = ctx;
    progress_state *ps = &rc->ps;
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

/* Each completed run goes to the journal (journal.h: flushed at once, synced once a second). */
static eilc_status on_run(void *ctx, const eilc_results *res, int c, long m, eilc_error *err)
{
    run_ctx *rc = ctx;
    if (!rc->journal.f)
        return EILC_OK;
    return eilc_journal_append(&rc->journal, rc->cfg, res, c, m, err);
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

/* ---- output files -------------------------------------------------------------------------- */

/* The `# config-hash:` line of an effective file; 0 if the file or the line is missing. */
static uint64_t read_config_hash(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    char line[256];
    uint64_t h = 0;
    for (int i = 0; i < 8 && fgets(line, sizeof line, f); i++)
        if (sscanf(line, "# config-hash: %" SCNx64, &h) == 1)
            break;
    fclose(f);
    return h;
}

/* Write the CSV (with an `# incomplete` trailer if runs are missing) and the effective
 * configuration, each atomically, and commit the trajectories if the run completed. */
static eilc_status write_outputs(const eilc_config *cfg, const eilc_results *res,
                                 const char *eff_path, eilc_atomic_file *traj, int complete,
                                 eilc_error *err)
{
    eilc_atomic_file csv = {0}, eff = {0};
    eilc_status st = eilc_atomic_open(&csv, cfg->csv_path, err);
    errno = 0;
    if (st == EILC_OK && eilc_csv_write_results(csv.f, cfg, res) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", cfg->csv_path,
                            strerror(errno ? errno : EIO));
    if (st == EILC_OK)
        st = eilc_atomic_commit(&csv, err);
    if (st == EILC_OK)
        st = eilc_atomic_open(&eff, eff_path, err);
    if (st == EILC_OK && eilc_config_write_effective(cfg, eff.f) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", eff_path,
                            strerror(errno ? errno : EIO));
    if (st == EILC_OK && res->run0 > 0)
        fprintf(eff.f, "# %s holds runs %ld..%ld of this configuration (--runs %ld:%ld)\n",
                cfg->csv_path, res->run0, res->run0 + res->runs - 1, res->run0,
                res->run0 + res->runs);
    if (st == EILC_OK)
        st = eilc_atomic_commit(&eff, err);
    if (traj && traj->f) {
        if (st == EILC_OK && complete)
            st = eilc_atomic_commit(traj, err);
        else
            eilc_atomic_abort(traj);
    }
    eilc_atomic_abort(&csv);
    eilc_atomic_abort(&eff);
    return st;
}

/* --resume: the complete runs of OUT.csv and of the journal OUT.csv.partial, if they belong to
 * this configuration. Returns 0, or 2 with a message. */
static int load_previous(const eilc_config *cfg, const char *eff_path, const char *journal,
                         int quiet, eilc_results *res, eilc_error *err)
{
    const uint64_t h = eilc_config_hash(cfg);
    eilc_csv_read_info info;
    int any = 0;
    if (access(journal, F_OK) == 0) {
        any = 1;
        if (eilc_journal_read(journal, cfg, res, &info, err) != EILC_OK) {
            fprintf(stderr, "eilc: cannot resume: %s\n", eilc_error_text(err));
            return 2;
        }
    }
    if (access(cfg->csv_path, F_OK) == 0) {
        any = 1;
        uint64_t eh = read_config_hash(eff_path);
        if (eh != h) {
            fprintf(stderr,
                    "eilc: cannot resume: %s belongs to another configuration (%s: hash "
                    "%016" PRIx64 ", this one is %016" PRIx64 "); choose another -o, or run "
                    "without --resume to replace it\n",
                    cfg->csv_path, eff_path, eh, h);
            return 2;
        }
        eilc_error_clear(err);
        if (eilc_csv_read_results(cfg->csv_path, cfg, res, 0, &info, err) != EILC_OK) {
            fprintf(stderr, "eilc: cannot resume: %s\n", eilc_error_text(err));
            return 2;
        }
    }
    long total = (long)res->ncases * res->runs;
    if (quiet)
        return 0;
    if (!any)
        fprintf(stderr, "eilc: --resume: no %s yet; computing all %ld runs\n", cfg->csv_path,
                total);
    else
        fprintf(stderr, "eilc: --resume: %ld of %ld runs already complete\n",
                total - eilc_results_missing(res), total);
    return 0;
}

/* ---- eilc run -------------------------------------------------------------------------------- */

static int cmd_run(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT, werr = EILC_ERROR_INIT;
    eilc_config cfg;
    eilc_results res = {0};
    eilc_atomic_file traj = {0};
    eilc_prepared *prep = NULL;
    char *eff_path = NULL, *journal_path = NULL;
    run_ctx rc = {0};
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
    if (cfg.csv_path) {
        eff_path = sibling_path(cfg.csv_path, ".effective.yaml");
        journal_path = sibling_path(cfg.csv_path, ".csv.partial");
    }
    if (!eff_path || !journal_path) {
        fprintf(stderr, "eilc: out of memory\n");
        goto done;
    }

    /* Checks before any work: the run range, output paths (distinct, in writable folders),
     * memory. */
    if (a->run_begin >= cfg.runs) {
        fprintf(stderr,
                "eilc: --runs %ld:...: the shard starts at or after montecarlo.runs = %ld, so it "
                "holds no run\n",
                a->run_begin, cfg.runs);
        code = 2;
        goto done;
    }
    code = check_output_path(cfg.csv_path, "output file");
    if (!code && cfg.trajectories_path)
        code = check_output_path(cfg.trajectories_path, "trajectories file");
    if (!code && cfg.trajectories_path &&
        (!strcmp(cfg.trajectories_path, cfg.csv_path) || !strcmp(cfg.trajectories_path, eff_path) ||
         !strcmp(cfg.trajectories_path, journal_path))) {
        fprintf(stderr,
                "eilc: output.trajectories '%s' is the same file as the results (%s, %s or %s); "
                "choose another name\n",
                cfg.trajectories_path, cfg.csv_path, eff_path, journal_path);
        code = 2;
    }
    if (code)
        goto done;
    int jobs = a->jobs;
    long todo_runs = cfg.runs - a->run_begin;
    if (jobs > (long)cfg.ncases * todo_runs)
        jobs = (int)((long)cfg.ncases * todo_runs);
    size_t need = eilc_experiment_worker_bytes(&cfg) * (size_t)(jobs > 0 ? jobs : 1);
    size_t avail = available_memory();
    if (avail > 0 && need > avail) {
        fprintf(stderr,
                "eilc: sampling.N = %ld with %d parallel runs needs %zu bytes of working memory "
                "(the lifted matrices are N x N per run), but only %zu bytes are available; use "
                "a shorter trial, fewer --jobs, or 'solver: riccati' (O(N) memory)\n",
                cfg.N, jobs, need, avail);
        code = 2;
        goto done;
    }
    code = 1;
    if (eilc_results_alloc(&res, &cfg, a->run_begin, cfg.runs) != EILC_OK) {
        fprintf(stderr, "eilc: out of memory for the results\n");
        goto done;
    }
    if (a->resume) {
        code = load_previous(&cfg, eff_path, journal_path, a->quiet, &res, &err);
        if (code)
            goto done;
        code = 1;
    } else if (access(journal_path, F_OK) == 0 && !a->quiet) {
        fprintf(stderr,
                "eilc: note: replacing %s left by an interrupted run (--resume would "
                "continue it)\n",
                journal_path);
    }
    if (cfg.trajectories_path) {
        if (eilc_atomic_open(&traj, cfg.trajectories_path, &err) != EILC_OK) {
            fprintf(stderr, "eilc: %s\n", eilc_error_text(&err));
            goto done;
        }
        char columns[4096];
        eilc_experiment_trace_columns(&cfg, columns, sizeof columns);
        eilc_trace_write_header(traj.f, columns);
        rc.traces = calloc((size_t)cfg.ncases, sizeof *rc.traces);
        for (int c = 0; rc.traces && c < cfg.ncases; c++)
            if (!(rc.traces[c] = tmpfile())) {
                fprintf(stderr, "eilc: cannot create a temporary file for the trajectories: %s\n",
                        strerror(errno));
                goto done;
            }
        if (!rc.traces) {
            fprintf(stderr, "eilc: out of memory\n");
            goto done;
        }
    }
    rc.cfg = &cfg;
    if (eilc_journal_create(&rc.journal, journal_path, &cfg, &res, &err) != EILC_OK) {
        fprintf(stderr, "eilc: %s\n", eilc_error_text(&err));
        goto done;
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    rc.ps.tty = !a->quiet && isatty(STDERR_FILENO);
    rc.ps.start = now_seconds();
    long missing_before = eilc_results_missing(&res);
    eilc_experiment_opts opts = {.jobs = a->jobs,
                                 .blas_threads = a->blas_threads,
                                 .on_trace = traj.f ? on_trace : NULL,
                                 .stop = &stop_signal,
                                 .on_run = on_run,
                                 .progress = on_progress,
                                 .ctx = &rc};
    eilc_error_clear(&err);
    st = eilc_experiment_run(prep, &opts, &res, &err);
    double seconds = now_seconds() - rc.ps.start;
    if (rc.ps.tty && st != EILC_OK)
        fputc('\n', stderr);
    for (int c = 0; st == EILC_OK && rc.traces && c < cfg.ncases; c++)
        if (append_file(traj.f, rc.traces[c]) != 0)
            st = eilc_error_set(&err, EILC_ERR_IO, "cannot write the trajectories");

    /* Write what was computed, complete or not: runs already done are never thrown away. The
     * journal goes once its runs are safely in OUT.csv. */
    eilc_status wst = write_outputs(&cfg, &res, eff_path, &traj, st == EILC_OK, &werr);
    eilc_journal_close(&rc.journal);
    if (wst == EILC_OK)
        unlink(journal_path);
    long total = (long)res.ncases * res.runs, missing = eilc_results_missing(&res);
    long computed = missing_before - missing;
    if (wst != EILC_OK) {
        if (st != EILC_OK && st != EILC_STATUS_INTERRUPTED && err.len)
            fprintf(stderr, "eilc: %s\n", eilc_error_text(&err)); /* e.g. the journal's write error */
        fprintf(stderr, "eilc: %s%s%s\n", werr.len ? eilc_error_text(&werr) : eilc_strerror(wst),
                access(journal_path, F_OK) == 0 ? "; the completed runs are in " : "",
                access(journal_path, F_OK) == 0 ? journal_path : "");
        code = 1;
    } else if (st == EILC_STATUS_INTERRUPTED) {
        fprintf(stderr,
                "eilc: interrupted by signal %d after %ld of %ld runs; the completed runs are in "
                "%s (continue with --resume)\n",
                (int)stop_signal, total - missing, total, cfg.csv_path);
        code = 128 + (int)stop_signal;
    } else if (st != EILC_OK) {
        fprintf(stderr, "eilc: %s\neilc: %s; %ld of %ld runs completed and written to %s\n",
                eilc_error_text(&err), eilc_strerror(st), total - missing, total, cfg.csv_path);
        code = eilc_exit_status(st);
    } else {
        code = 0;
    }
    if (!a->quiet && !rc.ps.tty && wst == EILC_OK)
        fprintf(stderr, "eilc: %ld runs (%ld trials) in %.1f s, %.0f trials/s\n", computed,
                computed * res.iterations, seconds,
                seconds > 0 ? (double)(computed * res.iterations) / seconds : 0.0);
    if (!a->quiet && (st == EILC_OK || missing < total)) {
        print_summary(&cfg, &res, seconds);
        printf("wrote %s and %s%s%s\n", cfg.csv_path, eff_path,
               cfg.trajectories_path && st == EILC_OK ? " and " : "",
               cfg.trajectories_path && st == EILC_OK ? cfg.trajectories_path : "");
    }
done:
    eilc_journal_close(&rc.journal);
    for (int c = 0; rc.traces && c < cfg.ncases; c++)
        if (rc.traces[c])
            fclose(rc.traces[c]);
    free(rc.traces);
    eilc_atomic_abort(&traj);
    eilc_results_free(&res);
    eilc_experiment_prepared_free(prep);
    eilc_config_free(&cfg);
    free(eff_path);
    free(journal_path);
    eilc_error_free(&err);
    eilc_error_free(&werr);
    return code;
}

/* ---- eilc merge ------------------------------------------------------------------------------ */

/* Print the runs missing from res as ranges: once if every case misses the same runs, else per
 * case. */
static void print_missing(const eilc_config *cfg, const eilc_results *res)
{
    int same = 1;
    for (int c = 1; c < res->ncases && same; c++)
        same = !memcmp(res->done, res->done + (size_t)c * (size_t)res->runs, (size_t)res->runs);
    for (int c = 0; c < (same ? 1 : res->ncases); c++)
        for (long m = res->run0; m < res->run0 + res->runs;) {
            if (res->done[eilc_results_run(res, c, m)]) {
                m++;
                continue;
            }
            long first = m;
            while (m < res->run0 + res->runs && !res->done[eilc_results_run(res, c, m)])
                m++;
            if (same)
                fprintf(stderr, "eilc: merge: runs %ld..%ld are in no shard\n", first, m - 1);
            else
                fprintf(stderr, "eilc: merge: case '%s' runs %ld..%ld are in no shard\n",
                        cfg->cases[c].name, first, m - 1);
        }
}

static int cmd_merge(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT;
    int n = a->ninputs, code = 2;
    eilc_config *cfgs = calloc((size_t)n, sizeof *cfgs);
    int loaded = 0;
    eilc_results res = {0};
    char *eff_out = sibling_path(a->out_path, ".effective.yaml");
    if (!cfgs || !eff_out) {
        fprintf(stderr, "eilc: out of memory\n");
        code = 1;
        goto done;
    }
    /* every shard's effective configuration: the same experiment (hash), stated and computed */
    long runs = 0;
    uint64_t h0 = 0;
    for (int i = 0; i < n; i++) {
        char *eff = sibling_path(a->inputs[i], ".effective.yaml");
        if (!eff) {
            code = 1;
            goto done;
        }
        eilc_error_clear(&err);
        eilc_status st = eilc_config_load(&cfgs[i], eff, NULL, 0, &err);
        uint64_t stated = read_config_hash(eff);
        if (st != EILC_OK) {
            fprintf(stderr, "%s\neilc: merge: cannot read %s, the configuration of %s\n", eilc_error_text(&err),
                    eff, a->inputs[i]);
            free(eff);
            goto done;
        }
        loaded = i + 1;
        uint64_t h = eilc_config_hash(&cfgs[i]);
        if (stated != h) {
            fprintf(stderr,
                    "eilc: merge: %s states config-hash %016" PRIx64 " but its contents hash to "
                    "%016" PRIx64 " (edited by hand?)\n",
                    eff, stated, h);
            free(eff);
            goto done;
        }
        if (i > 0 && h != h0) {
            fprintf(stderr,
                    "eilc: merge: %s is a different configuration from %s (config-hash %016" PRIx64
                    " vs %016" PRIx64 "): shards must come from the same experiment\n",
                    a->inputs[i], a->inputs[0], h, h0);
            free(eff);
            goto done;
        }
        h0 = h;
        if (cfgs[i].runs > runs)
            runs = cfgs[i].runs;
        free(eff);
    }
    if (eilc_results_alloc(&res, &cfgs[0], 0, runs) != EILC_OK) {
        fprintf(stderr, "eilc: out of memory\n");
        code = 1;
        goto done;
    }
    for (int i = 0; i < n; i++) {
        eilc_csv_read_info info;
        eilc_error_clear(&err);
        eilc_status st =
            eilc_csv_read_results(a->inputs[i], &cfgs[0], &res,
                                  EILC_CSV_STRICT_RANGE | EILC_CSV_NO_DUPLICATES, &info, &err);
        if (st != EILC_OK) {
            fprintf(stderr, "eilc: merge: %s\n", eilc_error_text(&err));
            code = st == EILC_ERR_IO ? 1 : 2;
            goto done;
        }
        if (info.incomplete || info.partial_runs > 0) {
            fprintf(stderr,
                    "eilc: merge: %s is incomplete (an interrupted or failed shard): finish it "
                    "with 'eilc run ... --resume' first\n",
                    a->inputs[i]);
            goto done;
        }
    }
    if (eilc_results_missing(&res) > 0) {
        print_missing(&cfgs[0], &res);
        fprintf(stderr, "eilc: merge: %ld of %ld runs are missing; nothing written\n",
                eilc_results_missing(&res), (long)res.ncases * res.runs);
        goto done;
    }
    code = check_output_path(a->out_path, "output file");
    if (code)
        goto done;
    cfgs[0].runs = runs;
    free(cfgs[0].csv_path);
    cfgs[0].csv_path = strdup(a->out_path);
    eilc_error_clear(&err);
    if (!cfgs[0].csv_path || write_outputs(&cfgs[0], &res, eff_out, NULL, 1, &err) != EILC_OK) {
        fprintf(stderr, "eilc: %s\n", err.len ? eilc_error_text(&err) : "out of memory");
        code = 1;
        goto done;
    }
    if (!a->quiet)
        printf("merged %d shards: %d cases x %ld runs into %s and %s\n", n, res.ncases, runs,
               a->out_path, eff_out);
    code = 0;
done:
    for (int i = 0; i < loaded; i++)
        eilc_config_free(&cfgs[i]);
    free(cfgs);
    eilc_results_free(&res);
    free(eff_out);
    eilc_error_free(&err);
    return code;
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
