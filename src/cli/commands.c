/* The table of commands and options, the parser that reads argv by it, and the help and the
 * man page printed from it (commands.h). */
#include "cli/commands.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- the table ------------------------------------------------------------------------------ */

#define RUN_AT(field) offsetof(eilc_run_args, field)
#define OFF_AT(field) offsetof(eilc_offline_args, field)

/* Options several commands share, word for word. */
#define OPT_SET(at)                                                                               \
    {NULL, "--set", "KEY=VALUE",                                                                  \
     "override a configuration key by its dotted path (VALUE is YAML), e.g. ilc.lambda=10, "      \
     "'cases[1].Wu=0.5'; repeatable, applied in order after the file",                            \
     EILC_CLI_LIST, at, 0, 0, "KEY=VALUE", false}
#define OPT_SEED                                                                                  \
    {NULL, "--seed", "S", "seed of the noise streams (overrides montecarlo.seed)", EILC_CLI_OWN,  \
     0, 0, 0, "a number", false}
#define OPT_HELP_CONFIG                                                                           \
    {NULL, "--help-config", NULL,                                                                 \
     "print every configuration key (default, unit, allowed values, meaning), as eilc config "    \
     "--keys, and exit",                                                                          \
     EILC_CLI_FLAG, RUN_AT(help_config), 0, 0, NULL, true}
#define OPT_QUIET(what)                                                                           \
    {"-q", "--quiet", NULL, what, EILC_CLI_FLAG, RUN_AT(quiet), 0, 0, NULL, false}
#define OPT_END {NULL, NULL, NULL, NULL, EILC_CLI_FLAG, 0, 0, 0, NULL, false}
/* the offline commands' integers: 0 .. 10^9 */
#define OPT_OFF_LONG(name, value, field, help)                                                    \
    {NULL, name, value, help, EILC_CLI_LONG, OFF_AT(field), 0, 1000000000L, NULL, false}
#define OPT_OFF_FILE(alias, name, value, field, help)                                             \
    {alias, name, value, help, EILC_CLI_STRING, OFF_AT(field), 0, 0, NULL, false}

static const eilc_cli_option run_options[] = {
    {"-o", "--output", "OUT.csv",
     "the results file (default: output.csv of the configuration, see files below); its effective "
     "configuration goes to OUT.effective.yaml beside it",
     EILC_CLI_STRING, RUN_AT(out), 0, 0, "a file name", false},
    {NULL, "--runs", "N|A:B",
     "N: Monte Carlo runs 0..N-1 (overrides montecarlo.runs); A:B: only runs A..B-1, a shard to "
     "be joined with eilc merge",
     EILC_CLI_OWN, 0, 0, 0, "N or A:B", false},
    {NULL, "--of", "TOTAL",
     "with --runs A:B: the batch has TOTAL runs, so that eilc merge refuses shards that do not "
     "cover them all",
     EILC_CLI_LONG, RUN_AT(of), 1, 1000000000L, "the batch's number of runs", false},
    OPT_SEED,
    OPT_SET(RUN_AT(overrides)),
    {"-j", "--jobs", "J",
     "runs computed in parallel (default: the number of cores); the results do not depend on J",
     EILC_CLI_LONG, RUN_AT(jobs), 1, 1024, "a number", false},
    {NULL, "--blas-threads", "T",
     "OpenBLAS threads per run for the lifted solve (overrides montecarlo.blas_threads, default "
     "1); --resume and merge refuse to mix counts",
     EILC_CLI_OWN, 0, 0, 0, "a number", false},
    {NULL, "--resume", NULL,
     "continue an interrupted OUT.csv of the same configuration: keep its complete runs, compute "
     "the rest",
     EILC_CLI_FLAG, RUN_AT(resume), 0, 0, NULL, false},
    {NULL, "--keep-going", NULL,
     "a run that meets a numerical fault is left out (named on stderr and in "
     "OUT.effective.yaml) and the others go on; the exit status is still 1, and --resume "
     "computes the runs left out",
     EILC_CLI_FLAG, RUN_AT(keep_going), 0, 0, NULL, false},
    OPT_QUIET("no progress line, no summary"),
    OPT_HELP_CONFIG,
    OPT_END};

static const eilc_cli_option merge_options[] = {
    {"-o", "--output", "OUT.csv", "the merged results file (required)", EILC_CLI_STRING,
     RUN_AT(out), 0, 0, "a file name", false},
    OPT_QUIET("print nothing on success"),
    OPT_END};

static const eilc_cli_option analyze_options[] = {
    OPT_SET(RUN_AT(overrides)),
    OPT_SEED,
    {NULL, "--frequency", "OUT.csv",
     "also write the frequency view of every case (a linear plant with one input and one "
     "output): conv, e_inf and delta_max per frequency to OUT.csv, the largest conv and the "
     "band where delta_max < 1 on stdout (docs/laws.md)",
     EILC_CLI_STRING, RUN_AT(frequency), 0, 0, "a file name (the frequency view's CSV)", false},
    {NULL, "--points", "M",
     "with --frequency: the number of frequencies, log-spaced from 2 pi/(N Ts) to the Nyquist "
     "frequency pi/Ts (default 200)",
     EILC_CLI_LONG, RUN_AT(points), 2, 100000, "a number", false},
    OPT_HELP_CONFIG,
    OPT_END};

static const eilc_cli_option step_options[] = {
    OPT_OFF_FILE(NULL, "--case", "NAME", case_name,
                 "the case whose Wu, lambda, weighting and solver the update uses (needed when "
                 "the configuration has several)"),
    OPT_OFF_FILE(NULL, "--trial", "TRIAL.csv", trial,
                 "the log of the trial just run: t, the input u, the measurements (required)"),
    OPT_OFF_FILE("-o", "--output", "U_NEXT.csv", out,
                 "the next trial's input: t and the u columns (required)"),
    OPT_OFF_FILE(NULL, "--report", "STEP.yaml", report,
                 "also write the report (YAML; JSON when the name ends in .json): rmse_est, the "
                 "convergence bound, the norms, the filter's NIS consistency check"),
    OPT_OFF_FILE(NULL, "--trace", "TRACE.csv", trace,
                 "also write, per sample, the estimate z_hat, its covariance Sigma_e and the "
                 "filter's innovations (docs/real-systems.md)"),
    OPT_OFF_FILE(NULL, "--baseline", "TRIAL0.csv", baseline,
                 "the log of trial 0, for the report's estimated rho (rho_est)"),
    OPT_OFF_LONG("--delay", "D", delay,
                 "the machine applies the commanded input D samples late (default 0)"),
    OPT_OFF_LONG("--run", "M", run,
                 "the run of the estimator's own noise stream (the particle filter draws from "
                 "it; default 0)"),
    OPT_OFF_LONG("--iteration", "K", iteration,
                 "the iteration of the estimator's own noise stream (default 0)"),
    OPT_SET(OFF_AT(sets)),
    OPT_END};

static const eilc_cli_option simulate_options[] = {
    OPT_OFF_FILE(NULL, "--case", "NAME", case_name,
                 "a case of the configuration (checked; a trial does not depend on the case)"),
    OPT_OFF_FILE(NULL, "--input", "U.csv", input,
                 "the ILC input of the trial, as step writes it (default: u = 0)"),
    OPT_OFF_LONG("--run", "M", run, "the Monte Carlo run whose noise the trial has (default 0)"),
    OPT_OFF_LONG("--iteration", "K", iteration,
                 "the iteration whose noise the trial has (default 0)"),
    OPT_OFF_LONG("--delay", "D", delay,
                 "apply the input D samples late, as a machine with a delay (default 0)"),
    OPT_OFF_FILE("-o", "--output", "TRIAL.csv", out,
                 "the trial's log: t, u, the measurements (required)"),
    OPT_OFF_FILE(NULL, "--truth", "TRUTH.csv", truth,
                 "also write the true z and e = r - z, for eilc evaluate"),
    OPT_SET(OFF_AT(sets)),
    OPT_END};

static const eilc_cli_option evaluate_options[] = {
    OPT_OFF_FILE("-o", "--output", "RHO.csv", out,
                 "also write k,rho,rmse to RHO.csv (they are printed in any case)"),
    OPT_END};

static const eilc_cli_option check_model_options[] = {
    {NULL, "--tolerance", "T",
     "the largest normwise relative error a provided Jacobian may have (default 1e-6)",
     EILC_CLI_DOUBLE, offsetof(eilc_check_args, tolerance), 0, 0, NULL, false},
    OPT_SET(offsetof(eilc_check_args, sets)),
    OPT_END};

static const eilc_cli_option config_options[] = {
    {NULL, "--keys", NULL,
     "print the table of every configuration key: default, unit, allowed values, meaning",
     EILC_CLI_FLAG, offsetof(eilc_config_args, keys), 0, 0, NULL, false},
    OPT_END};

static const eilc_cli_option no_options[] = {OPT_END};

const eilc_cli_command eilc_cli_commands[] = {
    {"run",
     "CONFIG.yaml [-o OUT.csv] [--runs N | --runs A:B [--of TOTAL]] [--seed S] [--set "
     "KEY=VALUE]... [--jobs J] [--resume] [--blas-threads T] [--keep-going] [--quiet]\n"
     "--help-config",
     "the experiment: cases x Monte Carlo runs x ILC iterations, rho_k to OUT.csv",
     "Simulate the experiment of CONFIG.yaml: every case, Monte Carlo run and ILC iteration. "
     "Writes rho_k, rmse and rmse_est per case, run and iteration to OUT.csv, the configuration "
     "actually run (every default filled in, every override applied) to OUT.effective.yaml, "
     "and prints a summary: the mean rho at k = 1, 10 and K per case and the wall time.\n"
     "\n"
     "Progress goes to stderr: on a terminal a line redrawn in place, otherwise (a log file, "
     "nohup, a batch job) a line every 10 s (EILC_PROGRESS_SECONDS sets the interval). It "
     "counts case-runs: a case's Monte Carlo run, all its iterations.\n"
     "\n"
     "The numbers do not depend on --jobs or on how the runs are split into shards. A first "
     "SIGINT, SIGTERM or SIGHUP stops the run after its current trials and keeps the completed "
     "runs (continue with --resume); a second one ends it at once.",
     EILC_CLI_ONE, "CONFIG.yaml", RUN_AT(config), run_options},
    {"merge", "-o OUT.csv [--quiet] SHARD.csv...",
     "join the shards of one batch into the file an unsharded run writes",
     "Join shards of one configuration (eilc run --runs A:B, each with its SHARD.effective.yaml "
     "beside it) into the OUT.csv and OUT.effective.yaml that one run of all the runs writes, "
     "byte for byte. Shards of different configurations, shards that overlap and, with --of, "
     "missing runs are refused.",
     EILC_CLI_MANY, "SHARD.csv", RUN_AT(shards), merge_options},
    {"analyze",
     "CONFIG.yaml [--set KEY=VALUE]... [--seed S] [--frequency OUT.csv [--points M]]\n"
     "--help-config",
     "the theory's predictions for each case, without an experiment",
     "Print what the theory predicts for each case, without running the experiment: one "
     "noise-free trial with u = 0, the lifted matrices along it, and per case the convergence "
     "bound sigma_max = lambda/lambda_min(H) (below 1: the iteration converges), "
     "lambda_min(T'WT + Wu), the final rho_inf of the fixed point and the RMS of e_inf and e_0.",
     EILC_CLI_ONE, "CONFIG.yaml", RUN_AT(config), analyze_options},
    {"step",
     "CONFIG.yaml [--case NAME] --trial TRIAL.csv -o U_NEXT.csv [--report STEP.yaml] "
     "[--trace TRACE.csv] [--baseline TRIAL0.csv] [--delay D] [--run M] [--iteration K] [--set KEY=VALUE]...",
     "ILC on a real system: the next trial's input from a logged trial",
     "ILC on a real machine: run the configured estimator over a logged trial and compute the "
     "next trial's input with the update of eilc run (the same code: a loop of simulate and "
     "step gives eilc run's numbers byte for byte). A log that breaks a rule is refused with "
     "FILE:ROW:COLUMN before anything is computed. When the filter's normalised innovation "
     "squared says the model and the data disagree, a warning goes to stderr (the exit status "
     "stays 0). See docs/real-systems.md.",
     EILC_CLI_ONE, "CONFIG.yaml", OFF_AT(config), step_options},
    {"simulate",
     "CONFIG.yaml [--case NAME] [--input U.csv] [--run M] [--iteration K] [--delay D] -o "
     "TRIAL.csv [--truth TRUTH.csv] [--set KEY=VALUE]...",
     "one trial of the configured plant, written as the log step reads",
     "Run one trial of the configured plant and controller with the noise of run M, iteration "
     "K, and write it as the log a machine would: the times, the input, the measurements. With "
     "--truth, also the true controlled output, for eilc evaluate.",
     EILC_CLI_ONE, "CONFIG.yaml", OFF_AT(config), simulate_options},
    {"evaluate", "TRUTH0.csv TRUTH1.csv... [-o RHO.csv]",
     "the true rho_k and rmse_k of a sequence of truth files",
     "Print k,rho,rmse for the truth files (simulate --truth) in the order given: rho_k = 100 "
     "||e_k|| / ||e_0|| over t = 1..N-1, relative to the first file, summed as eilc run sums.",
     EILC_CLI_MANY, "TRUTH.csv", OFF_AT(files), evaluate_options},
    {"check-model", "CONFIG.yaml [--tolerance T] [--set KEY=VALUE]...",
     "a plugin plant's Jacobians against central differences",
     "Compare the Jacobians a plugin plant provides (through its integrator) with central "
     "differences of the same discrete map, at states sampled along a noise-free trial of the "
     "configured loop, and print the worst relative error per matrix. Exit status 1 when a "
     "matrix exceeds the tolerance.",
     EILC_CLI_ONE, "CONFIG.yaml", offsetof(eilc_check_args, config), check_model_options},
    {"config", "--keys", "the table of every configuration key",
     "Print the table of every configuration key from the schema the loader reads: its "
     "default, unit, allowed values and meaning (the table of docs/configuration.md).",
     EILC_CLI_NO_OPERAND, NULL, 0, config_options},
    {"help", "[COMMAND]", "a command's synopsis and options (as eilc COMMAND --help)",
     "Without a command, the list of commands; with one, its synopsis, what it does and every "
     "option it takes, as eilc COMMAND --help prints them.",
     EILC_CLI_NO_OPERAND, NULL, 0, no_options},
    {NULL, NULL, NULL, NULL, EILC_CLI_NO_OPERAND, NULL, 0, NULL}};

static const char about_text[] =
    "Estimation-based norm-optimal iterative learning control (Axelsson, Karlsson & Norrlof "
    "2013): the controlled quantity is not measured but estimated, and the ILC weights the "
    "estimated error by the inverse of the estimator's covariance. An experiment is a YAML "
    "file: the plant (the paper's flexible joint, a linear system, or a model of your own in C), "
    "the estimator, the ILC's weights, the cases and the Monte Carlo runs.";

static const char files_text[] =
    "A file the configuration names for eilc to read (reference.file, plant.library) is "
    "relative to the configuration's folder; a file eilc writes (output.csv, "
    "output.trajectories, -o, --report, --truth) and a file named on the command line are "
    "relative to the working directory. The folder results/ of the working directory, where "
    "output.csv goes by default (results/NAME.csv for NAME.yaml), is created when a run "
    "writes there and it is missing; the folder of any other output must exist.\n"
    "\n"
    "Every file is written atomically (a temporary file renamed into place), under a lock "
    "(OUT.csv.lock beside it). An output that exists must be a regular file, and no output "
    "may be an input or another output.";

static const char exit_text[] =
    "0 success; 2 a usage or configuration error: nothing was computed and no output was "
    "created or changed; 1 a runtime failure (a numerical fault, an I/O error; the runs "
    "completed before it are written), or a Jacobian beyond the tolerance of check-model; "
    "129, 130, 143 interrupted by SIGHUP, SIGINT, SIGTERM (the completed runs are kept; a "
    "second signal ends eilc at once, its completed runs in OUT.csv.partial).";

static const char environment_text[] =
    "EILC_PROGRESS_SECONDS: the interval of eilc run's progress line when stderr is not a "
    "terminal (default 10). OPENBLAS_NUM_THREADS: OpenBLAS's threads outside the lifted solve "
    "(eilc sets the solve's own, --blas-threads).";

static const char see_also_text[] =
    "The manual: docs/usage.md (the command line, the outputs), docs/configuration.md (every "
    "key), docs/plugins.md, docs/real-systems.md, docs/batches.md and docs/definition.md (what "
    "is computed, exactly), installed under share/doc/eilc.";

/* ---- lookups, lists ------------------------------------------------------------------------- */

const eilc_cli_command *eilc_cli_command_find(const char *name)
{
    for (const eilc_cli_command *c = eilc_cli_commands; name && c->name; c++)
        if (!strcmp(c->name, name))
            return c;
    return NULL;
}

const eilc_cli_option *eilc_cli_option_find(const eilc_cli_command *c, const char *arg)
{
    for (const eilc_cli_option *o = c->options; o->name; o++)
        if (!strcmp(o->name, arg) || (o->alias && !strcmp(o->alias, arg)))
            return o;
    return NULL;
}

eilc_status eilc_cli_list_add(eilc_cli_list *l, const char *s)
{
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 8;
        const char **v = realloc(l->v, (size_t)cap * sizeof *v);
        if (!v)
            return EILC_ERR_NOMEM;
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = s;
    return EILC_OK;
}

void eilc_cli_list_free(eilc_cli_list *l)
{
    free(l->v);
    *l = (eilc_cli_list){0};
}

/* ---- the parser ----------------------------------------------------------------------------- */

eilc_status eilc_cli_usage(const eilc_cli_command *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "eilc: %s: ", c->name);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry 'eilc %s --help'.\n", c->name);
    va_end(ap);
    return EILC_ERR_USAGE;
}

/* An option that is not the command's: say whose it is, when it is another command's. */
static eilc_status unknown_option(const eilc_cli_command *c, const char *arg)
{
    for (const eilc_cli_command *d = eilc_cli_commands; d->name; d++)
        if (d != c && eilc_cli_option_find(d, arg))
            return eilc_cli_usage(c, "unknown option '%s' (an option of eilc %s)", arg, d->name);
    return eilc_cli_usage(c, "unknown option '%s'", arg);
}

static void range_text(char *buf, size_t cap, long v)
{
    if (v == 1000000000L)
        snprintf(buf, cap, "10^9");
    else
        snprintf(buf, cap, "%ld", v);
}

static eilc_status store(const eilc_cli_command *c, const eilc_cli_option *o, const char *arg,
                         const char *value, void *args, eilc_cli_handler own)
{
    char *at = (char *)args + o->offset;
    switch (o->kind) {
    case EILC_CLI_FLAG:
        *(int *)(void *)at = 1;
        return EILC_OK;
    case EILC_CLI_STRING: {
        const char **s = (const char **)(void *)at;
        if (*s)
            return eilc_cli_usage(c, "%s is given twice", arg);
        *s = value;
        return EILC_OK;
    }
    case EILC_CLI_LONG: {
        char *end;
        errno = 0;
        long v = strtol(value, &end, 10);
        if (errno || end == value || *end || v < o->lo || (o->hi && v > o->hi)) {
            char lo[32], hi[32];
            range_text(lo, sizeof lo, o->lo);
            range_text(hi, sizeof hi, o->hi);
            if (o->hi)
                return eilc_cli_usage(c, "%s '%s': expected an integer from %s to %s", arg, value,
                                      lo, hi);
            return eilc_cli_usage(c, "%s '%s': expected an integer >= %s", arg, value, lo);
        }
        *(long *)(void *)at = v;
        return EILC_OK;
    }
    case EILC_CLI_DOUBLE: {
        char *end;
        double v = strtod(value, &end);
        if (end == value || *end || !isfinite(v) || !(v >= (double)o->lo))
            return eilc_cli_usage(c, "%s: '%s' is not a number >= %ld", arg, value, o->lo);
        *(double *)(void *)at = v;
        return EILC_OK;
    }
    case EILC_CLI_LIST:
        if (o->needs && !strcmp(o->needs, "KEY=VALUE") && !strchr(value, '='))
            return eilc_cli_usage(c, "%s '%s': expected KEY=VALUE", arg, value);
        if (eilc_cli_list_add((eilc_cli_list *)(void *)at, value) != EILC_OK) {
            fprintf(stderr, "eilc: out of memory\n");
            return EILC_ERR_NOMEM;
        }
        return EILC_OK;
    case EILC_CLI_OWN:
        if (!own) /* a row the command does not handle: a bug the test of every row finds */
            return eilc_cli_usage(c, "option '%s' has no handler", arg);
        return own(args, o, value);
    }
    return eilc_cli_usage(c, "option '%s' has no handler", arg);
}

eilc_status eilc_cli_parse(const eilc_cli_command *c, int argc, char **argv, void *args,
                           eilc_cli_handler own, bool *help)
{
    *help = false;
    int operands = 0;
    char *base = args;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "-h") || !strcmp(arg, "--help")) {
            eilc_cli_print_help(stdout, c);
            *help = true;
            return EILC_OK;
        }
        if (arg[0] == '-' && arg[1] != '\0') {
            const eilc_cli_option *o = eilc_cli_option_find(c, arg);
            if (!o)
                return unknown_option(c, arg);
            const char *value = NULL;
            if (o->value) {
                if (++i >= argc)
                    return eilc_cli_usage(c, "%s needs %s", arg, o->needs ? o->needs : o->value);
                value = argv[i];
            }
            eilc_status st = store(c, o, arg, value, args, own);
            if (st != EILC_OK)
                return st;
            if (o->ends) {
                *help = true;
                return EILC_OK;
            }
            continue;
        }
        /* an operand */
        if (c->operands == EILC_CLI_ONE && operands == 0) {
            *(const char **)(void *)(base + c->operand_offset) = arg;
        } else if (c->operands == EILC_CLI_ONE) {
            return eilc_cli_usage(c, "unexpected argument '%s' (one %s only)", arg, c->operand);
        } else if (c->operands == EILC_CLI_MANY) {
            if (eilc_cli_list_add((eilc_cli_list *)(void *)(base + c->operand_offset), arg) !=
                EILC_OK) {
                fprintf(stderr, "eilc: out of memory\n");
                return EILC_ERR_NOMEM;
            }
        } else {
            return eilc_cli_usage(c, "unexpected argument '%s'", arg);
        }
        operands++;
    }
    if (c->operands == EILC_CLI_ONE && operands == 0)
        return eilc_cli_usage(c, "missing %s", c->operand);
    return EILC_OK;
}

/* ---- the help ------------------------------------------------------------------------------- */

#define WIDTH 79
#define OPTION_COLUMN 26

/* Print the words of text (up to its end or a newline) from column col, wrapped at WIDTH with
 * the following lines at indent; returns where the text stopped. keep_brackets: break only
 * outside [ ] when it can (a synopsis). */
static const char *wrap(FILE *out, const char *text, int col, int indent, bool keep_brackets)
{
    const char *p = text;
    bool first = true;
    while (*p && *p != '\n') {
        while (*p == ' ')
            p++;
        /* the next word: up to a blank outside brackets (inside, when there is no room) */
        const char *q = p;
        int depth = 0;
        while (*q && *q != '\n' && (*q != ' ' || (keep_brackets && depth > 0))) {
            depth += *q == '[' ? 1 : *q == ']' ? -1 : 0;
            q++;
        }
        int len = (int)(q - p);
        if (keep_brackets && col + 1 + len > WIDTH && len > WIDTH - indent) {
            q = p; /* a group too long for a line of its own: break inside it */
            while (*q && *q != '\n' && *q != ' ')
                q++;
            len = (int)(q - p);
        }
        if (!first && col + 1 + len > WIDTH) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else if (!first) {
            fputc(' ', out);
            col++;
        }
        fprintf(out, "%.*s", len, p);
        col += len;
        first = false;
        p = q;
        while (*p == ' ')
            p++;
    }
    return p;
}

/* Paragraphs apart by a blank line, each wrapped; a line that begins with two blanks as it is. */
static void print_text(FILE *out, const char *text, int indent)
{
    const char *p = text;
    while (*p) {
        if (p[0] == ' ' && p[1] == ' ') {
            const char *e = strchr(p, '\n');
            int len = e ? (int)(e - p) : (int)strlen(p);
            fprintf(out, "%*s%.*s\n", indent, "", len, p);
            p += len;
        } else if (*p == '\n') {
            fputc('\n', out); /* the blank line between paragraphs */
        } else {
            fprintf(out, "%*s", indent, "");
            p = wrap(out, p, indent, indent, false);
            fputc('\n', out);
        }
        if (*p == '\n')
            p++;
    }
}

/* "usage: eilc NAME FORM" and "       eilc NAME FORM" for each form of the synopsis. */
static void print_synopsis(FILE *out, const eilc_cli_command *c, const char *lead)
{
    const char *p = c->synopsis;
    bool first = true;
    do {
        int col = fprintf(out, "%s eilc %s ", first ? lead : "      ", c->name);
        p = wrap(out, p, col, col, true);
        fputc('\n', out);
        first = false;
    } while (*p == '\n' && *++p);
}

/* "-o, --output OUT.csv" */
static int option_words(char *buf, size_t cap, const eilc_cli_option *o)
{
    return snprintf(buf, cap, "%s%s%s%s%s", o->alias ? o->alias : "", o->alias ? ", " : "",
                    o->name, o->value ? " " : "", o->value ? o->value : "");
}

static void print_option(FILE *out, const char *words, const char *help)
{
    int col = fprintf(out, "  %s", words);
    if (col + 2 > OPTION_COLUMN) {
        fprintf(out, "\n%*s", OPTION_COLUMN, "");
    } else {
        fprintf(out, "%*s", OPTION_COLUMN - col, "");
    }
    wrap(out, help, OPTION_COLUMN, OPTION_COLUMN, false);
    fputc('\n', out);
}

void eilc_cli_print_help(FILE *out, const eilc_cli_command *c)
{
    print_synopsis(out, c, "usage:");
    fputc('\n', out);
    print_text(out, c->text, 0);
    fprintf(out, "\noptions:\n");
    char words[256];
    for (const eilc_cli_option *o = c->options; o->name; o++) {
        option_words(words, sizeof words, o);
        print_option(out, words, o->help);
    }
    print_option(out, "-h, --help", "print this help and exit");
    if (c->operands != EILC_CLI_NO_OPERAND && strcmp(c->name, "help")) {
        fprintf(out, "\nfiles:\n");
        print_text(out, files_text, 2);
    }
    fprintf(out, "\nexit status:\n");
    print_text(out, exit_text, 2);
    fprintf(out, "\nSee 'man eilc' and docs/usage.md.\n");
}

void eilc_cli_print_overview(FILE *out)
{
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++)
        print_synopsis(out, c, c == eilc_cli_commands ? "usage:" : "      ");
    fprintf(out, "       eilc --help | --version\n\n");
    print_text(out, about_text, 0);
    fprintf(out, "\ncommands:\n");
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++) {
        char words[64];
        snprintf(words, sizeof words, "%s", c->name);
        print_option(out, words, c->summary);
    }
    fprintf(out, "\nEach command's options: eilc help COMMAND (or eilc COMMAND --help).\n");
    fprintf(out, "\nexit status:\n");
    print_text(out, exit_text, 2);
    fprintf(out, "\nSee 'man eilc' and docs/usage.md.\n");
}

/* ---- the man page --------------------------------------------------------------------------- */

/* Text for troff: a backslash doubled as \e, every '-' as \- (a hyphen-minus, which option names
 * need), and a line that would begin with '.' or '\'' (a request) guarded with \&. */
static void man_escape(FILE *out, const char *s, size_t n)
{
    for (size_t i = 0; i < n && s[i]; i++) {
        if (s[i] == '\\')
            fputs("\\e", out);
        else if (s[i] == '-')
            fputs("\\-", out);
        else
            fputc(s[i], out);
    }
}

static void man_line(FILE *out, const char *s, size_t n)
{
    while (n > 0 && *s == ' ') {
        s++;
        n--;
    }
    if (n > 0 && (*s == '.' || *s == '\''))
        fputs("\\&", out);
    man_escape(out, s, n);
    fputc('\n', out);
}

/* Paragraphs as .PP, a line that begins with two blanks in no-fill mode. */
static void man_text(FILE *out, const char *text)
{
    const char *p = text;
    bool first = true;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == 0) {
            first = true;
        } else if (p[0] == ' ' && p[1] == ' ') {
            fputs(".PP\n.nf\n", out);
            fputs("\\&", out);
            man_escape(out, p, len);
            fputs("\n.fi\n", out);
            first = true;
        } else {
            if (first)
                fputs(".PP\n", out);
            man_line(out, p, len);
            first = false;
        }
        p += len;
        if (*p == '\n')
            p++;
    }
}

/* s in font f (B bold, I italic), back to roman after it */
static void man_font(FILE *out, char f, const char *s)
{
    fprintf(out, "\\f%c", f);
    man_escape(out, s, strlen(s));
    fputs("\\fR", out);
}

/* Each form as .SY/.YS (a synopsis with a hanging indent). */
static void man_synopsis(FILE *out, const eilc_cli_command *c)
{
    const char *p = c->synopsis;
    for (;;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        fprintf(out, ".SY \"eilc %s\"\n", c->name);
        man_line(out, p, len);
        fputs(".YS\n", out);
        if (!e)
            break;
        p = e + 1;
    }
}

void eilc_cli_write_man(FILE *out, const char *version)
{
    fprintf(out, ".\\\" eilc(1), written by mkman from src/cli/commands.c: edit that table\n");
    fprintf(out, ".TH EILC 1 \"\" \"eilc %s\" \"User Commands\"\n", version);
    fputs(".SH NAME\neilc \\- estimation\\-based norm\\-optimal iterative learning control\n", out);
    fputs(".SH SYNOPSIS\n", out);
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++)
        man_synopsis(out, c);
    fputs(".SY eilc\n\\-\\-help | \\-\\-version\n.YS\n", out);
    fputs(".SH DESCRIPTION\n", out);
    man_text(out, about_text);
    fputs(".PP\nEach command prints its synopsis and options with\n.B eilc help\n"
          ".IR COMMAND ,\nor\n.B eilc\n.I COMMAND\n.BR \\-\\-help .\n",
          out);
    fputs(".SH COMMANDS\n", out);
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++) {
        fprintf(out, ".SS eilc %s\n", c->name);
        man_synopsis(out, c);
        man_text(out, c->text);
        for (const eilc_cli_option *o = c->options; o->name; o++) {
            /* the tag, one line: \fB-o\fR, \fB--output\fR \fIOUT.csv\fR */
            fputs(".TP\n", out);
            if (o->alias) {
                man_font(out, 'B', o->alias);
                fputs(", ", out);
            }
            man_font(out, 'B', o->name);
            if (o->value) {
                fputc(' ', out);
                man_font(out, 'I', o->value);
            }
            fputc('\n', out);
            man_line(out, o->help, strlen(o->help));
        }
        fputs(".TP\n\\fB\\-h\\fR, \\fB\\-\\-help\\fR\nprint the command's help and exit\n", out);
    }
    fputs(".SH FILES\n", out);
    man_text(out, files_text);
    fputs(".SH ENVIRONMENT\n", out);
    man_text(out, environment_text);
    fputs(".SH EXIT STATUS\n", out);
    man_text(out, exit_text);
    fputs(".SH SEE ALSO\n", out);
    man_text(out, see_also_text);
}
