/* eilc command line: parse the arguments, call the modules (config, experiment, batch, merge,
 * report), print their messages and choose the exit status (error.h: eilc_exit_status of the
 * code returned; 128 + the signal after an interruption). It also owns the process: the signal
 * handlers (a first SIGINT/SIGTERM/SIGHUP stops a run after its current trials, a second one,
 * or workers that do not stop within STOP_GRACE_SECONDS, end it at once with its temporaries
 * removed), SIGPIPE (ignored: a closed pipe ends the output quietly) and standard output, whose
 * write errors are reported. */
#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli/check_model.h"
#include "cli/commands.h"
#include "cli/crash.h"
#include "base/atomic.h"
#include "batch/batch.h"
#include "config/config.h"
#include "eilc/error.h"
#include "experiment/experiment.h"
#include "batch/merge.h"
#include "offline/offline.h"
#include "batch/report.h"
#include "base/sysmem.h"

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

/* ---- signals -------------------------------------------------------------------------------- */

/* _exit, _Exit and pthread_exit, exported to the libraries eilc loads (src/cli/crash.exports): a
 * plugin that calls one is reported (crash.h); eilc's own immediate ends call eilc_crash_exit. */
void _exit(int status)
{
    eilc_crash_exit_called("_exit", status);
}

void _Exit(int status)
{
    eilc_crash_exit_called("_Exit", status);
}

void pthread_exit(void *value)
{
    eilc_crash_thread_exit_called(value);
}

/* How long the workers have, after the first signal, to finish their current trials: a worker
 * inside a library call that does not return (OpenBLAS 0.3.21 retrying a failed mmap for ever)
 * must not keep the process alive. */
#define STOP_GRACE_SECONDS 5

/* A signal within this time of the first is the same request delivered twice (on scancel,
 * Slurm signals eilc and its batch script, which passes the signal on), not a second one. */
#define REPEAT_MS 1000

/* the first signal (SIGINT, SIGTERM, SIGHUP), 0 while none */
static volatile sig_atomic_t stop_signal = 0;
/* when it came: 1 + milliseconds on the monotonic clock, 0 while none */
static _Atomic long first_signal_ms = 0;
/* a batch stops gracefully on the first signal (a merge: at once) */
static volatile sig_atomic_t graceful = 0;
/* the workers are computing: the watchdog is armed by the first signal */
static volatile sig_atomic_t computing = 0;
/* what the handler writes when it ends the process at once (prepared before, for write()) */
static char note_second[4400], note_watchdog[4400];
static volatile sig_atomic_t note_second_len = 0, note_watchdog_len = 0;

/* Async-signal-safe: remove the temporaries and the locks, say why, and end with 128 + the
 * first signal. The journal stays: it holds every completed run. */
static void end_now(int sig, const char *note, int len)
{
    eilc_atomic_remove_all();
    if (len > 0) {
        ssize_t w = write(STDERR_FILENO, note, (size_t)len);
        (void)w;
    }
    eilc_crash_exit(128 + sig); /* _exit, which on a thread inside a plugin is not the plugin's */
}

static void on_signal(int sig)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const long now = 1 + (long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
    long first = 0;
    if (graceful && atomic_compare_exchange_strong(&first_signal_ms, &first, now)) {
        stop_signal = sig;
        if (computing)
            alarm(STOP_GRACE_SECONDS);
        return;
    }
    if (graceful && now - first < REPEAT_MS)
        return;
    end_now(stop_signal ? stop_signal : sig, note_second, note_second_len);
}

static void on_alarm(int sig)
{
    (void)sig;
    end_now(stop_signal ? stop_signal : SIGTERM, note_watchdog, note_watchdog_len);
}

/* Handle SIGINT, SIGTERM and SIGHUP (and the watchdog's SIGALRM); stop: gracefully on the
 * first signal (a run) or at once (a merge). */
static void handle_signals(bool stop_gracefully)
{
    graceful = stop_gracefully;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sa.sa_handler = on_alarm;
    sigaction(SIGALRM, &sa, NULL);
}

/* The handler's notes (a printf-style text each, one line). */
static void set_end_notes(const char *second, const char *watchdog)
{
    int n = snprintf(note_second, sizeof note_second, "%s\n", second);
    note_second_len = n > 0 && (size_t)n < sizeof note_second ? n : 0;
    n = snprintf(note_watchdog, sizeof note_watchdog, "%s\n", watchdog);
    note_watchdog_len = n > 0 && (size_t)n < sizeof note_watchdog ? n : 0;
}

static eilc_status out_of_memory(void)
{
    fprintf(stderr, "eilc: out of memory\n");
    return EILC_ERR_NOMEM;
}

/* A module's message: each line after the program's name (the code's text if there is none). */
static void print_error(const eilc_error *err, eilc_status st)
{
    eilc_error_print(stderr, err, st);
}

/* What a module tells on the way (--resume's findings, the runs a merge misses). */
static void print_note(void *ctx, const char *text)
{
    (void)ctx;
    fprintf(stderr, "eilc: %s\n", text);
}

/* A run left out after a numerical fault (--keep-going): its message, each line after the
 * program's name, the first saying so; printed with --quiet too. */
static void print_failed(void *ctx, const char *text)
{
    (void)ctx;
    fputs("eilc: left out, the other runs go on (--keep-going): ", stderr);
    for (const char *p = text; *p; p++) {
        fputc(*p, stderr);
        if (*p == '\n' && p[1])
            fputs("eilc: ", stderr);
    }
    fputc('\n', stderr);
}

/* Under an address-space limit that leaves no room for OpenBLAS's buffer (read when main
 * starts): the first LAPACK call would retry an mmap for ever (0.3.21), and so may the threads
 * OpenBLAS started when it was loaded, whose exit handler then waits for them for ever. */
static eilc_memory_budget start_budget;

static bool no_room_for_blas(void)
{
    return !eilc_sysmem_blas_fits(&start_budget);
}

/* The commands that call OpenBLAS (LAPACK, the BLAS): run, analyze, step, simulate (the
 * lifted solver, the filters' Cholesky factors, the reference's filter) and check-model (the
 * reference). merge, evaluate, config and --help/--version do not. */
static bool calls_blas(const char *cmd)
{
    static const char *const with_blas[] = {"run", "analyze", "step", "simulate", "check-model"};
    for (size_t i = 0; i < sizeof with_blas / sizeof with_blas[0]; i++)
        if (!strcmp(cmd, with_blas[i]))
            return true;
    return false;
}

/* Does the command only print a text (its --help)? */
static bool asks_help(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help") ||
            !strcmp(argv[i], "--help-config"))
            return true;
    return false;
}

/* Before anything of a command that calls OpenBLAS, the same for every such command: refuse
 * when there is no room for OpenBLAS's buffer (sysmem.h, eilc_sysmem_blas_check). */
static eilc_status check_blas_room(void)
{
    char msg[512];
    if (eilc_sysmem_blas_check(&start_budget, msg, sizeof msg))
        return EILC_OK;
    fprintf(stderr, "eilc: %s\n", msg);
    return EILC_ERR_CONFIG;
}

/* The keys table on standard output, through memory: the writer flushes the stream it is given,
 * and a failed write on stdout is seen at the end (finish_stdout), with its reason. */
static eilc_status print_keys(void)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return out_of_memory();
    eilc_status st = eilc_config_write_keys(mem);
    if (fclose(mem) != 0 && st == EILC_OK)
        st = EILC_ERR_NOMEM;
    if (st == EILC_OK)
        fwrite(text, 1, len, stdout);
    else
        fprintf(stderr, "eilc: %s\n", eilc_strerror(st));
    free(text);
    return st;
}

static int default_jobs(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 && n < 1024 ? (int)n : 1;
}

/* ---- arguments ----------------------------------------------------------------------------- */

/* The arguments of `eilc run`, `eilc merge` and `eilc analyze` (commands.h, the table there). */
typedef eilc_run_args cli_args;

static void cli_args_free(cli_args *a)
{
    for (int i = 0; i < a->owned.n; i++)
        free((char *)a->owned.v[i]);
    eilc_cli_list_free(&a->owned);
    eilc_cli_list_free(&a->overrides);
    eilc_cli_list_free(&a->shards);
    memset(a, 0, sizeof *a);
}

/* KEY=VALUE appended to the overrides, in the order of the options. */
static eilc_status add_override(cli_args *a, const char *key, long long value)
{
    size_t n = strlen(key) + 32;
    char *o = malloc(n);
    if (!o)
        return out_of_memory();
    snprintf(o, n, "%s=%lld", key, value);
    if (eilc_cli_list_add(&a->owned, o) != EILC_OK) {
        free(o);
        return out_of_memory();
    }
    if (eilc_cli_list_add(&a->overrides, o) != EILC_OK)
        return out_of_memory();
    return EILC_OK;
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

/* --runs N | A:B: the runs, a shard */
static eilc_status parse_runs(cli_args *a, const eilc_cli_command *c, const char *value)
{
    const char *colon = strchr(value, ':');
    long long lo = 0, hi;
    if (colon) {
        char first[32];
        size_t n = (size_t)(colon - value);
        if (n >= sizeof first)
            return eilc_cli_usage(c, "--runs '%s': expected N or A:B with 0 <= A < B", value);
        memcpy(first, value, n);
        first[n] = '\0';
        if (!parse_int(first, 0, &lo) || !parse_int(colon + 1, 1, &hi) || hi <= lo ||
            hi > 1000000000)
            return eilc_cli_usage(c, "--runs '%s': expected N or A:B with 0 <= A < B <= 10^9",
                                  value);
    } else if (!parse_int(value, 1, &hi) || hi > 1000000000) {
        return eilc_cli_usage(c, "--runs '%s': expected an integer >= 1 (at most 10^9) or A:B",
                              value);
    }
    a->run_begin = (long)lo;
    a->run_end = colon ? (long)hi : 0;
    return add_override(a, "montecarlo.runs", hi);
}

/* The options of run and analyze that the table leaves to the command (EILC_CLI_OWN): they
 * become overrides in the order given. */
static eilc_status own_option(void *args, const eilc_cli_option *o, const char *value)
{
    cli_args *a = args;
    const eilc_cli_command *c = eilc_cli_command_find("run");
    long long v;
    if (!strcmp(o->name, "--runs"))
        return parse_runs(a, c, value);
    if (!strcmp(o->name, "--seed")) {
        if (!parse_int(value, 0, &v))
            return eilc_cli_usage(c, "--seed '%s': expected an integer >= 0", value);
        return add_override(a, "montecarlo.seed", v);
    }
    if (!strcmp(o->name, "--blas-threads")) {
        if (!parse_int(value, 1, &v) || v > 1024)
            return eilc_cli_usage(c, "--blas-threads '%s': expected an integer from 1 to 1024",
                                  value);
        return add_override(a, "montecarlo.blas_threads", v);
    }
    return eilc_cli_usage(c, "option '%s' has no handler", o->name);
}

/* Parse `eilc run ...` / `eilc merge ...` / `eilc analyze ...` (argv[0] is the command) by the
 * table of commands.c. Returns EILC_OK (*help: a help printed) or EILC_ERR_USAGE /
 * EILC_ERR_NOMEM (message printed). */
static eilc_status parse_args(int argc, char **argv, cli_args *a, bool *help)
{
    memset(a, 0, sizeof *a);
    a->jobs = default_jobs();
    const eilc_cli_command *c = eilc_cli_command_find(argv[0]);
    eilc_status st = eilc_cli_parse(c, argc, argv, a, own_option, help);
    if (st != EILC_OK || *help)
        return st;
    if (!strcmp(c->name, "merge") && (!a->out || a->shards.n == 0))
        return eilc_cli_usage(c, "%s", "expected -o OUT.csv and at least one SHARD.csv");
    /* --of: the shard's montecarlo.runs is the batch's total (after every other override) */
    if (a->of && !a->run_end)
        return eilc_cli_usage(c, "%s", "--of TOTAL goes with --runs A:B (a shard of TOTAL runs)");
    if (a->of && a->of < a->run_end)
        return eilc_cli_usage(c, "--runs %ld:%ld --of %ld: the shard ends after the batch's last "
                                 "run",
                              a->run_begin, a->run_end, a->of);
    if (a->of && (st = add_override(a, "montecarlo.runs", a->of)) != EILC_OK)
        return st;
    if (a->points && !a->frequency)
        return eilc_cli_usage(c, "%s", "--points M goes with --frequency OUT.csv");
    if (!a->points)
        a->points = EILC_FREQUENCY_POINTS_DEFAULT;
    return EILC_OK;
}

/* ---- eilc run, eilc analyze ----------------------------------------------------------------- */

/* `run` and `analyze`: load the configuration, the command's checks before any work (they need
 * only the configuration: output paths, memory), prepare it, then the command. A failure to load
 * or prepare is reported like a configuration error: the located lines, then the file. */
typedef eilc_status (*experiment_check)(cli_args *a, eilc_config *cfg);
typedef eilc_status (*experiment_command)(const cli_args *a, eilc_config *cfg,
                                          const eilc_prepared *prep);

static eilc_status with_experiment(cli_args *a, experiment_check check,
                                   experiment_command command)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_config cfg;
    eilc_prepared *prep = NULL;
    eilc_status st = eilc_config_load(&cfg, a->config, a->overrides.v, a->overrides.n, &err);
    const bool loaded = st == EILC_OK; /* a failed load leaves cfg freed */
    if (loaded) {
        eilc_status cst = check(a, &cfg); /* reported there */
        if (cst != EILC_OK) {
            eilc_config_free(&cfg);
            eilc_error_free(&err);
            return cst;
        }
        st = eilc_experiment_prepare(&cfg, &prep, &err);
    }
    if (st != EILC_OK)
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config);
    else
        st = command(a, &cfg, prep);
    eilc_experiment_prepared_free(prep);
    if (loaded)
        eilc_config_free(&cfg);
    eilc_error_free(&err);
    return st;
}

/* "A", "A and B", "A, B and C" of the outputs in place, into buf. */
static void list_written(char *buf, size_t cap, const eilc_batch_written *w,
                         const eilc_batch_paths *files, const char *traj)
{
    const char *names[3];
    int n = 0;
    if (w->csv)
        names[n++] = files->csv;
    if (w->effective)
        names[n++] = files->effective;
    if (w->trajectories)
        names[n++] = traj;
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && o < cap; i++)
        o += (size_t)snprintf(buf + o, cap - o, "%s%s", i == 0 ? "" : " and ", names[i]);
}

/* How the batch ended: the messages, and the status main() turns into the exit status. */
static eilc_status report_end(const eilc_batch *b, eilc_status st, const eilc_error *err,
                              eilc_status wst, const eilc_error *werr)
{
    const eilc_batch_summary sum = eilc_batch_summarize(b);
    const eilc_batch_paths *files = eilc_batch_files(b);
    if (wst != EILC_OK) {
        char wrote[8400];
        list_written(wrote, sizeof wrote, &sum.written, files, "the trajectories");
        if (st != EILC_OK && st != EILC_STATUS_INTERRUPTED && err->len)
            fprintf(stderr, "eilc: %s\n", eilc_error_text(err)); /* e.g. the journal's write error */
        fprintf(stderr, "eilc: %s%s%s%s%s\n", werr->len ? eilc_error_text(werr) : eilc_strerror(wst),
                wrote[0] ? "; written: " : "", wrote, sum.journal_kept ? "; the completed runs are in " : "",
                sum.journal_kept ? files->journal : "");
        return wst;
    }
    if (st == EILC_STATUS_INTERRUPTED)
        fprintf(stderr,
                "eilc: interrupted by signal %d after %ld of %ld case-runs; the completed runs are in "
                "%s (continue with --resume)\n",
                (int)stop_signal, sum.total - sum.missing, sum.total, files->csv);
    else if (st != EILC_OK && sum.failed > 0)
        fprintf(stderr,
                "eilc: %s\neilc: %s; %ld of %ld runs completed and written to %s, %ld left out "
                "(named in %s; --resume computes them again)\n",
                eilc_error_text(err), eilc_strerror(st), sum.total - sum.missing, sum.total,
                files->csv, sum.failed, files->effective);
    else if (st != EILC_OK)
        fprintf(stderr, "eilc: %s\neilc: %s; %ld of %ld case-runs completed and written to %s\n",
                eilc_error_text(err), eilc_strerror(st), sum.total - sum.missing, sum.total,
                files->csv);
    return st;
}

/* The interval of the progress lines off a terminal: EILC_PROGRESS_SECONDS in the environment
 * (a number > 0), else the default. */
static double progress_interval(void)
{
    const char *s = getenv("EILC_PROGRESS_SECONDS");
    char *end;
    double v = s ? strtod(s, &end) : 0.0;
    return s && end != s && !*end && v > 0 && v < 1e9 ? v : EILC_PROGRESS_SECONDS;
}

/* Run an open batch to its end: the signals stop it, the progress shows on stderr (on a
 * terminal a line redrawn in place, elsewhere a line every few seconds), the outputs are
 * written, the summary printed. */
static eilc_status run_batch(const cli_args *a, const eilc_config *cfg, eilc_batch *b)
{
    eilc_error err = EILC_ERROR_INIT, werr = EILC_ERROR_INIT;
    eilc_progress progress;
    const bool terminal = isatty(STDERR_FILENO);
    eilc_progress_start(&progress, a->quiet ? NULL : stderr, terminal, progress_interval());
    if (!a->quiet && !terminal) { /* a log's first line: what is to come */
        const eilc_batch_summary todo = eilc_batch_summarize(b);
        fprintf(stderr,
                "eilc: %ld of %ld case-runs to compute (%d cases x %ld runs), %ld job%s; a "
                "progress line every %g s\n",
                todo.missing, todo.total, cfg->ncases,
                todo.total / (cfg->ncases > 0 ? cfg->ncases : 1), a->jobs, a->jobs == 1 ? "" : "s",
                progress.every);
    }
    eilc_batch_run_opts ro = {
        .stop = &stop_signal, .progress = eilc_progress_show, .ctx = &progress};
    computing = 1;
    if (stop_signal) /* a signal while the batch opened: the watchdog from now */
        alarm(STOP_GRACE_SECONDS);
    /* a plugin that crashes or exits ends the process: its completed runs stay in the journal */
    char note[4300];
    snprintf(note, sizeof note, "the completed runs are in %s (continue with --resume)",
             eilc_batch_files(b)->journal);
    eilc_crash_guard_note(note);
    eilc_status rst = eilc_batch_run(b, &ro, &err);
    eilc_crash_guard_note(NULL);
    computing = 0;
    alarm(0); /* writing the outputs is bounded: a second signal still ends it */
    double seconds = eilc_report_seconds() - progress.start;
    if (rst != EILC_OK)
        eilc_progress_abandon(&progress);
    eilc_status wst = eilc_batch_finish(b, rst == EILC_OK, &werr);
    set_end_notes("eilc: stopped at once by a second signal", "");
    eilc_status st = report_end(b, rst, &err, wst, &werr);

    const eilc_batch_summary sum = eilc_batch_summarize(b);
    if (!a->quiet && !terminal && wst == EILC_OK)
        fprintf(stderr, "eilc: %ld case-runs (%ld trials) in %.1f s, %.0f trials/s\n", sum.computed,
                sum.trials, seconds, seconds > 0 ? (double)sum.trials / seconds : 0.0);
    if (!a->quiet && (rst == EILC_OK || sum.missing < sum.total)) {
        const eilc_batch_paths *files = eilc_batch_files(b);
        char wrote[8400];
        list_written(wrote, sizeof wrote, &sum.written, files, cfg->trajectories_path);
        eilc_report_summary(stdout, cfg, eilc_batch_results(b), seconds);
        if (wrote[0])
            printf("wrote %s\n", wrote);
        else
            printf("wrote nothing%s%s\n", sum.journal_kept ? "; the completed runs are in " : "",
                   sum.journal_kept ? files->journal : "");
    }
    eilc_error_free(&err);
    eilc_error_free(&werr);
    return st;
}

static eilc_batch_settings batch_settings(const cli_args *a)
{
    return (eilc_batch_settings){.run_begin = a->run_begin,
                                 .run_end = a->of ? a->run_end : 0,
                                 .jobs = (int)a->jobs,
                                 .resume = a->resume,
                                 .budget = a->budget,
                                 .note = a->quiet ? NULL : print_note,
                                 .keep_going = a->keep_going,
                                 .failed = print_failed};
}

/* ---- the default results folder ------------------------------------------------------------ */

/* The folder a results file goes to by default (output.csv: results/NAME.csv), relative to the
 * working directory. It is the one folder eilc creates (docs/usage.md, "Where files go"): a
 * folder the user names must exist, so that a mistyped path is refused rather than created. */
#define RESULTS_FOLDER "results"

/* Did this run create it (then a refusal before any work removes it again)? */
static bool made_results_folder = false;

/* Is path a file directly in RESULTS_FOLDER ("results/x.csv", "./results/x.csv")? */
static bool in_results_folder(const char *path)
{
    const size_t n = strlen(RESULTS_FOLDER);
    if (!path)
        return false;
    if (!strncmp(path, "./", 2))
        path += 2;
    return !strncmp(path, RESULTS_FOLDER, n) && path[n] == '/' && path[n + 1] &&
           !strchr(path + n + 1, '/');
}

/* Create RESULTS_FOLDER when an output of the run goes there and it is missing. */
static void make_results_folder(const eilc_config *cfg)
{
    if ((in_results_folder(cfg->csv_path) || in_results_folder(cfg->trajectories_path)) &&
        mkdir(RESULTS_FOLDER, 0777) == 0)
        made_results_folder = true;
}

/* A run refused before any work leaves no folder it made (rmdir removes only an empty one). */
static void unmake_results_folder(void)
{
    if (made_results_folder && rmdir(RESULTS_FOLDER) == 0)
        made_results_folder = false;
}

/* Before any work: -o applied, the shard range, the output paths (the default results folder
 * made) and the memory a run needs. */
static eilc_status check_run(cli_args *a, eilc_config *cfg)
{
    if (a->out) {
        free(cfg->csv_path);
        if (!(cfg->csv_path = strdup(a->out)))
            return out_of_memory();
    }
    make_results_folder(cfg);
    eilc_sysmem_budget(&a->budget, NULL);
    eilc_error err = EILC_ERROR_INIT;
    eilc_batch_paths paths = {0};
    eilc_batch_settings set = batch_settings(a);
    eilc_status st = eilc_batch_paths_init(&paths, cfg->csv_path, &err);
    if (st == EILC_OK)
        st = eilc_batch_check(cfg, &paths, &set, &err);
    if (st != EILC_OK)
        print_error(&err, st);
    else if (a->run_end && !a->of && !a->quiet)
        fprintf(stderr,
                "eilc: note: --runs %ld:%ld is a shard of a batch of %ld runs; if the batch has "
                "more, give --of TOTAL, or eilc merge cannot tell that the shards after it are "
                "missing\n",
                a->run_begin, a->run_end, cfg->runs);
    eilc_batch_paths_free(&paths);
    eilc_error_free(&err);
    return st;
}

static eilc_status cmd_run(const cli_args *a, eilc_config *cfg, const eilc_prepared *prep)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_batch_settings set = batch_settings(a);
    eilc_batch_paths paths = {0};
    eilc_batch *b = NULL;
    eilc_status st = eilc_batch_paths_init(&paths, cfg->csv_path, &err);
    if (st == EILC_OK) {
        char second[4300], watchdog[4300];
        snprintf(second, sizeof second,
                 "eilc: stopped at once by a second signal; the completed runs are in %s "
                 "(continue with --resume)",
                 paths.journal);
        snprintf(watchdog, sizeof watchdog,
                 "eilc: the runs in progress did not stop within %d s of the signal (a library "
                 "call that does not return): stopped at once; the completed runs are in %s "
                 "(continue with --resume)",
                 STOP_GRACE_SECONDS, paths.journal);
        set_end_notes(second, watchdog);
        handle_signals(true);
        st = eilc_batch_open(&b, prep, &set, &err);
    }
    if (st != EILC_OK)
        print_error(&err, st);
    else
        st = run_batch(a, cfg, b);
    eilc_batch_free(b);
    eilc_batch_paths_free(&paths);
    eilc_error_free(&err);
    return st;
}

/* Before any work: analyze takes only what changes the configuration (--set, --seed, --runs N),
 * and needs the memory of its dense matrices (and the address space of them and of OpenBLAS's
 * buffer). */
static eilc_status check_analyze(cli_args *a, eilc_config *cfg)
{
    if (a->frequency) { /* the view's CSV: a file eilc may replace, none of the inputs */
        eilc_batch_file in[EILC_BATCH_CONFIG_INPUTS];
        const int nin = eilc_batch_config_inputs(cfg, in);
        const eilc_batch_file out = {a->frequency, "the frequency view (--frequency)", false};
        eilc_error err = EILC_ERROR_INIT;
        eilc_status st = eilc_experiment_frequency_check(cfg, &err);
        if (st == EILC_OK)
            st = eilc_batch_check_files(in, nin, &out, 1, false, &err);
        if (st != EILC_OK)
            fprintf(stderr, "eilc: %s\n", eilc_error_text(&err));
        eilc_error_free(&err);
        if (st != EILC_OK)
            return st;
    }
    eilc_sysmem_budget(&a->budget, NULL);
    const eilc_memory_budget *b = &a->budget;
    const size_t need = eilc_experiment_analyze_bytes(cfg);
    const size_t space = need > SIZE_MAX - EILC_OPENBLAS_BUFFER_BYTES
                             ? SIZE_MAX
                             : need + EILC_OPENBLAS_BUFFER_BYTES;
    const bool memory = b->memory > 0 && need > b->memory;
    if (memory || (b->address_space > 0 && space > b->address_space)) {
        fprintf(stderr,
                "eilc: analyze: sampling.N = %ld needs %zu bytes of %s (dense N x N matrices: "
                "the lifted Hessian, its factor and its eigenvalues%s), but %s leaves only %zu "
                "bytes; use a shorter trial\n",
                cfg->N, memory ? need : space, memory ? "working memory" : "address space",
                memory ? "" : "; OpenBLAS's buffer", memory ? b->memory_from : b->address_from,
                memory ? b->memory : b->address_space);
        return EILC_ERR_CONFIG;
    }
    return EILC_OK;
}

/* `analyze --frequency OUT.csv`: the view of every case into OUT.csv (written whole or not at
 * all) and its summary per case on stdout. */
static eilc_status analyze_frequency(const cli_args *a, const eilc_config *cfg,
                                     const eilc_prepared *prep, eilc_error *err)
{
    const int M = (int)a->points, nc = cfg->ncases; /* --points: at most 100000 */
    eilc_frequency_case *cases = calloc((size_t)nc, sizeof *cases);
    eilc_frequency_point *points = calloc((size_t)nc * (size_t)M, sizeof *points);
    eilc_frequency_summary *sum = calloc((size_t)nc, sizeof *sum);
    eilc_status st = cases && points && sum ? EILC_OK
                                             : eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    if (st == EILC_OK)
        st = eilc_experiment_frequency(prep, M, cases, points, sum, err);
    eilc_atomic_file af = {0};
    if (st == EILC_OK)
        st = eilc_atomic_open(&af, a->frequency, err);
    if (st == EILC_OK)
        st = eilc_frequency_write_csv(af.f, cases, nc, M, points, err);
    if (st == EILC_OK)
        st = eilc_atomic_commit(&af, err);
    else
        eilc_atomic_abort(&af);
    if (st == EILC_OK)
        eilc_report_frequency(stdout, cfg, cases, sum, M, a->frequency);
    free(cases);
    free(points);
    free(sum);
    return st;
}

static eilc_status cmd_analyze(const cli_args *a, eilc_config *cfg, const eilc_prepared *prep)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_report_analyze(stdout, a->config, prep, &err);
    if (st == EILC_OK && a->frequency)
        st = analyze_frequency(a, cfg, prep, &err);
    if (st != EILC_OK)
        fprintf(stderr, "eilc: %s\neilc: %s\n", eilc_error_text(&err), eilc_strerror(st));
    eilc_error_free(&err);
    return st;
}

/* ---- eilc merge ------------------------------------------------------------------------------ */

static eilc_status cmd_merge(const cli_args *a)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_merge_settings set = {.out = a->out,
                               .shards = a->shards.v,
                               .nshards = a->shards.n,
                               .note = print_note};
    eilc_merge_info info = {.unreadable = -1};
    eilc_batch_paths out = {0}, shard = {0};
    eilc_status st = eilc_batch_paths_init(&out, a->out, &err);
    if (st == EILC_OK) {
        /* a merge has nothing worth keeping when interrupted: it ends at once, its temporaries
         * removed */
        set_end_notes("eilc: merge interrupted by a signal; nothing was written", "");
        handle_signals(false);
        st = eilc_merge(&set, &info, &err);
    }
    if (st != EILC_OK && info.unreadable >= 0 &&
        eilc_batch_paths_init(&shard, a->shards.v[info.unreadable], NULL) == EILC_OK)
        /* the loader's message, located in the shard's effective file, then which shard */
        fprintf(stderr, "%s\neilc: merge: cannot read %s, the configuration of %s\n",
                eilc_error_text(&err), shard.effective, shard.csv);
    else if (st != EILC_OK)
        print_error(&err, st);
    else if (!a->quiet)
        printf("merged %d shards: %d cases x %ld runs into %s and %s\n", a->shards.n, info.ncases,
               info.runs, out.csv, out.effective);
    eilc_batch_paths_free(&out);
    eilc_batch_paths_free(&shard);
    eilc_error_free(&err);
    return st;
}

/* `eilc run|merge|analyze ARGS...` (argv[0] is the command). */
static eilc_status run_command(int argc, char **argv)
{
    int merge = !strcmp(argv[0], "merge"), analyze = !strcmp(argv[0], "analyze");
    cli_args a;
    bool help = false;
    eilc_status st = parse_args(argc, argv, &a, &help);
    if (st == EILC_OK && help && a.help_config)
        st = print_keys();
    else if (st == EILC_OK && !help)
        st = merge     ? cmd_merge(&a)
             : analyze ? with_experiment(&a, check_analyze, cmd_analyze)
                       : with_experiment(&a, check_run, cmd_run);
    if (eilc_exit_status(st) == 2) /* refused: nothing computed, nothing made */
        unmake_results_folder();
    cli_args_free(&a);
    return st;
}

/* ---- eilc help, eilc config, an unknown command -------------------------------------------- */

/* No command, or one that is not in the table: the list of commands. */
static eilc_status unknown_command(const char *cmd)
{
    char names[512];
    size_t o = 0;
    int n = 0;
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++)
        n++;
    for (int i = 0; i < n && o < sizeof names; i++)
        o += (size_t)snprintf(names + o, sizeof names - o, "%s%s", i == 0 ? "" : i + 1 < n ? ", " : " or ",
                              eilc_cli_commands[i].name);
    fprintf(stderr, "eilc: %s%s%s (expected %s)\nTry 'eilc --help'.\n",
            cmd ? "unknown command '" : "missing command", cmd ? cmd : "", cmd ? "'" : "", names);
    return EILC_ERR_USAGE;
}

/* `eilc help [COMMAND]`: the command list, or what COMMAND --help prints. */
static eilc_status cmd_help(int argc, char **argv)
{
    const eilc_cli_command *help = eilc_cli_command_find("help");
    if (argc == 1) {
        eilc_cli_print_overview(stdout);
        return EILC_OK;
    }
    if (argc == 2 && (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help"))) {
        eilc_cli_print_help(stdout, help);
        return EILC_OK;
    }
    if (argc > 2)
        return eilc_cli_usage(help, "one COMMAND only ('%s' is a second)", argv[2]);
    const eilc_cli_command *c = eilc_cli_command_find(argv[1]);
    if (!c)
        return unknown_command(argv[1]);
    eilc_cli_print_help(stdout, c);
    return EILC_OK;
}

/* `eilc config --keys` */
static eilc_status cmd_config(int argc, char **argv)
{
    const eilc_cli_command *c = eilc_cli_command_find("config");
    eilc_config_args a = {0};
    bool help = false;
    eilc_status st = eilc_cli_parse(c, argc, argv, &a, NULL, &help);
    if (st != EILC_OK || help)
        return st;
    if (!a.keys)
        return eilc_cli_usage(c, "%s", "expected --keys (the table of every key)");
    return print_keys();
}

/* Standard output at the end: a write error that the buffer hid until now is reported (exit 1:
 * a report on a full disk is not a report); a reader that went away (EPIPE) ends it quietly. */
static eilc_status finish_stdout(eilc_status st)
{
    errno = 0;
    if (fflush(stdout) == 0 && !ferror(stdout))
        return st;
    const int e = errno ? errno : EIO;
    if (e == EPIPE)
        return st;
    fprintf(stderr, "eilc: cannot write to standard output: %s\n", strerror(e));
    return st == EILC_OK ? EILC_ERR_IO : st;
}

int main(int argc, char **argv)
{
    /* a crash or an exit inside a plugin's code is a failure that names the plugin (crash.h) */
    eilc_crash_guard_install();
    /* a closed pipe is seen as EPIPE on the write (finish_stdout), not a killing signal */
    signal(SIGPIPE, SIG_IGN);
    /* what eilc prints (the keys table is the longest, 20 kB) stays in the buffer until
     * finish_stdout writes it, so that a failed write is seen there with its reason; a terminal
     * keeps its lines as they come */
    static char stdout_buffer[1 << 16];
    if (!isatty(STDOUT_FILENO))
        setvbuf(stdout, stdout_buffer, _IOFBF, sizeof stdout_buffer);
    eilc_sysmem_budget(&start_budget, NULL);
    const char *cmd = argc >= 2 ? argv[1] : NULL;
    eilc_status st = EILC_OK;
    if (!cmd || !eilc_cli_command_find(cmd)) {
        if (cmd && (!strcmp(cmd, "--help") || !strcmp(cmd, "-h")))
            eilc_cli_print_overview(stdout);
        else if (cmd && !strcmp(cmd, "--version"))
            printf("eilc %s\n", EILC_VERSION);
        else
            st = unknown_command(cmd);
    } else if (!strcmp(cmd, "help")) {
        st = cmd_help(argc - 1, argv + 1);
    } else if (!strcmp(cmd, "config")) {
        st = cmd_config(argc - 1, argv + 1);
    } else if (calls_blas(cmd) && !asks_help(argc - 1, argv + 1) &&
               (st = check_blas_room()) != EILC_OK) {
        /* refused, before the command reads anything */
    } else if (!strcmp(cmd, "step") || !strcmp(cmd, "simulate") || !strcmp(cmd, "evaluate")) {
        st = eilc_offline_main(argc - 1, argv + 1); /* ILC on a real system (offline.h) */
    } else if (!strcmp(cmd, "check-model")) { /* check_model.c */
        st = eilc_check_model_command(argc - 1, argv + 1);
    } else {
        st = run_command(argc - 1, argv + 1);
    }
    st = finish_stdout(st);
    /* interrupted: the shell's convention for a process ended by that signal */
    const int status =
        st == EILC_STATUS_INTERRUPTED && stop_signal ? 128 + (int)stop_signal : eilc_exit_status(st);
    if (no_room_for_blas()) { /* past OpenBLAS's exit handler, which would wait for ever */
        fflush(stderr);
        _exit(status);
    }
    return status;
}
