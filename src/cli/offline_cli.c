/* The command-line front end of `eilc step`, `eilc simulate` and `eilc evaluate` (offline.h):
 * arguments, the configuration loaded and prepared, the messages and the model-consistency
 * warning. cli.c hands these commands here. */
#include "offline/offline.h"

#include <cblas.h>
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/atomic.h"
#include "cli/commands.h"
#include "cli/crash.h"
#include "config/config.h"
#include "base/sysmem.h"

typedef eilc_offline_args offline_args;

/* Parse by the table of commands.c (commands.h), then what each command requires. */
static eilc_status parse(int argc, char **argv, offline_args *a, bool *help)
{
    const eilc_cli_command *c = eilc_cli_command_find(argv[0]);
    const bool step = !strcmp(c->name, "step"), sim = !strcmp(c->name, "simulate");
    eilc_status st = eilc_cli_parse(c, argc, argv, a, NULL, help);
    if (st != EILC_OK || *help)
        return st;
    if (step && (!a->trial || !a->out))
        return eilc_cli_usage(c, "%s", "expected --trial TRIAL.csv and -o U_NEXT.csv");
    if (sim && !a->out)
        return eilc_cli_usage(c, "%s", "expected -o TRIAL.csv");
    if (!step && !sim && a->files.n == 0)
        return eilc_cli_usage(c, "%s", "expected TRUTH0.csv and more truth files");
    return EILC_OK;
}

/* The case named, or the only one. */
static eilc_status pick_case(const char *cmd, const eilc_config *cfg, const char *name, int *c)
{
    if (!name && cfg->ncases == 1) {
        *c = 0;
        return EILC_OK;
    }
    for (int i = 0; name && i < cfg->ncases; i++)
        if (!strcmp(cfg->cases[i].name, name)) {
            *c = i;
            return EILC_OK;
        }
    fprintf(stderr, "eilc: %s: %s; the cases of the configuration:", cmd,
            name ? "no case of that name" : "the configuration has several cases: give --case NAME");
    for (int i = 0; i < cfg->ncases; i++)
        fprintf(stderr, "%s '%s'", i ? "," : "", cfg->cases[i].name);
    fprintf(stderr, "\n");
    return EILC_ERR_CONFIG;
}

/* What a log's reader tells on the way (the columns it ignores). */
static void print_note(void *ctx, const char *text)
{
    (void)ctx;
    fprintf(stderr, "eilc: %s\n", text);
}

/* The model-consistency warning (docs/definition.md §11.5): which way the NIS points, what to
 * do about it, and each measurement channel's mean with its direction. */
static void warn_consistency(const eilc_step_result *r)
{
    if (!r->has_nis || r->nis_consistent)
        return;
    fprintf(stderr,
            "eilc: warning: the model and the data disagree: the filter's normalised innovation "
            "squared has mean %.4g (a consistent filter: %.4g to %.4g, 99 %%) and %.1f %% of the "
            "samples outside the 95 %% chi-square bounds (at most %.1f %%: %.1f %% above, %.1f %% "
            "below)\n",
            r->nis_mean, r->mean_lo, r->mean_hi, 100.0 * r->nis_outside, 100.0 * r->outside_max,
            100.0 * r->nis_above, 100.0 * r->nis_below);
    if (r->nis_direction == EILC_NIS_HIGH)
        fprintf(stderr,
                "eilc: the NIS is too high: the model or its noise is too optimistic: raise "
                "estimator.R (or estimator.Q) toward the machine's noise, check the model's "
                "parameters, a delay (--delay) and the columns of the log; for a strong "
                "nonlinearity try estimator.type: ukf\n");
    else if (r->nis_direction == EILC_NIS_LOW)
        fprintf(stderr,
                "eilc: the NIS is too low: the filter assumes more noise than the data shows: "
                "lower estimator.R (the measurement noise covariance is too large)\n");
    if (r->nchannels > 0) {
        fprintf(stderr, "eilc: per measurement channel (nu_i^2 / S_ii, chi-square(1): mean %.4g "
                        "to %.4g):",
                r->ch_mean_lo, r->ch_mean_hi);
        for (int i = 0; i < r->nchannels; i++)
            fprintf(stderr, "%s %s %.4g (%s)", i ? "," : "", r->channels[i].name,
                    r->channels[i].mean,
                    r->channels[i].direction == EILC_NIS_HIGH  ? "too high"
                    : r->channels[i].direction == EILC_NIS_LOW ? "too low"
                                                                : "consistent");
        fputc('\n', stderr);
    }
}

/* How a command ended with st: the message, and what is in place. */
static void report_failure(const char *cmd, eilc_status st, const eilc_error *err,
                           const eilc_offline_written *w)
{
    eilc_error_print(stderr, err, st);
    if (w->n == 0) {
        fprintf(stderr, "eilc: %s: %s; nothing was written\n", cmd, eilc_strerror(st));
        return;
    }
    fprintf(stderr, "eilc: %s: %s; written:", cmd, eilc_strerror(st));
    for (int i = 0; i < w->n; i++)
        fprintf(stderr, "%s %s", i ? " and" : "", w->path[i]);
    fprintf(stderr, "\n");
}

static void note_locks(const eilc_offline_written *w)
{
    if (w->no_locks)
        fprintf(stderr,
                "eilc: note: the file system has no locks (%s): a second eilc writing the same "
                "output at the same time would not be refused\n",
                strerror(w->no_locks));
}

/* Before any work, on the configuration alone: the files (the outputs possible, none an input
 * or another output) and --delay; for step the memory of the step (the dense N nu x N nu
 * matrices of the lifted solver and of the report's bound). */
static eilc_status check_before(const char *cmd, const eilc_config *cfg, bool step,
                                const eilc_step_settings *ss, const eilc_simulate_settings *sm)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = step ? eilc_offline_step_check(cfg, ss, &err)
                          : eilc_offline_simulate_check(cfg, sm, &err);
    if (st != EILC_OK) {
        eilc_error_print(stderr, &err, st);
        eilc_error_free(&err);
        return st;
    }
    eilc_error_free(&err);
    if (!step)
        return EILC_OK;
    eilc_memory_budget b;
    eilc_sysmem_budget(&b, NULL);
    const size_t need = eilc_offline_step_bytes(cfg, ss->c, ss->report != NULL, ss->trace != NULL);
    const size_t space = need > SIZE_MAX - EILC_OPENBLAS_BUFFER_BYTES
                             ? SIZE_MAX
                             : need + EILC_OPENBLAS_BUFFER_BYTES;
    const bool memory = b.memory > 0 && need > b.memory;
    if (memory || (b.address_space > 0 && space > b.address_space)) {
        fprintf(stderr,
                "eilc: %s: sampling.N = %ld needs %zu bytes of %s (dense N x N matrices: "
                "the lifted Hessian%s%s), but %s leaves only %zu bytes\n",
                cmd, cfg->N, memory ? need : space, memory ? "working memory" : "address space",
                ss->report ? ", the report's bound" : "", memory ? "" : "; OpenBLAS's buffer",
                memory ? b.memory_from : b.address_from, memory ? b.memory : b.address_space);
        return EILC_ERR_CONFIG;
    }
    return EILC_OK;
}

static eilc_status run(const offline_args *a, bool step)
{
    const char *cmd = step ? "step" : "simulate";
    eilc_error err = EILC_ERROR_INIT;
    eilc_config cfg;
    eilc_prepared *prep = NULL;
    eilc_status st = eilc_config_load(&cfg, a->config, a->sets.v, a->sets.n, &err);
    const bool loaded = st == EILC_OK;
    int c = 0;
    /* simulate: a trial does not depend on the case (a name given is checked all the same) */
    if (loaded && (step || a->case_name))
        st = pick_case(cmd, &cfg, a->case_name, &c);
    eilc_step_settings ss = {.c = c,
                             .trial = a->trial,
                             .baseline = a->baseline,
                             .out = a->out,
                             .report = a->report,
                             .trace = a->trace,
                             .delay = a->delay,
                             .run = a->run,
                             .iteration = a->iteration,
                             .note = print_note};
    eilc_simulate_settings sm = {.input = a->input,
                                 .out = a->out,
                                 .truth = a->truth,
                                 .run = a->run,
                                 .iteration = a->iteration,
                                 .delay = a->delay,
                                 .note = print_note};
    if (loaded && st == EILC_OK)
        st = check_before(cmd, &cfg, step, &ss, &sm);
    if (loaded && st != EILC_OK) {
        eilc_config_free(&cfg);
        eilc_error_free(&err);
        return st;
    }
    if (loaded)
        st = eilc_experiment_prepare(&cfg, &prep, &err);
    /* the BLAS threads of eilc run (montecarlo.blas_threads): multi-threaded OpenBLAS rounds
     * differently, and step must compute what run computes */
    if (st == EILC_OK)
        openblas_set_num_threads((int)cfg.blas_threads);
    eilc_offline_written w = {0};
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st),
                a->config);
    } else if (step) {
        eilc_step_result r;
        st = eilc_offline_step(prep, &ss, &r, &err);
        w = r.written;
        if (st == EILC_OK)
            warn_consistency(&r);
    } else {
        st = eilc_offline_simulate(prep, &sm, &w, &err);
    }
    note_locks(&w);
    if (st != EILC_OK && prep)
        report_failure(cmd, st, &err, &w);
    eilc_experiment_prepared_free(prep);
    if (loaded)
        eilc_config_free(&cfg);
    eilc_error_free(&err);
    return st;
}

/* A signal ends step, simulate or evaluate at once (each is short, and nothing is worth keeping
 * half done), its temporary files removed: the outputs stay as they were. */
static void on_signal(int sig)
{
    eilc_atomic_remove_all();
    eilc_crash_exit(128 + sig); /* not _exit: on a thread inside a plugin, that is the plugin's */
}

eilc_status eilc_offline_main(int argc, char **argv)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    offline_args a;
    memset(&a, 0, sizeof a);
    bool help = false;
    eilc_status st = parse(argc, argv, &a, &help);
    if (st == EILC_OK && !help && !strcmp(argv[0], "evaluate")) {
        eilc_error err = EILC_ERROR_INIT;
        eilc_offline_written w = {0};
        st = eilc_offline_evaluate(a.files.v, a.files.n, a.out, &w, &err);
        note_locks(&w);
        if (st != EILC_OK)
            eilc_error_print(stderr, &err, st);
        eilc_error_free(&err);
    } else if (st == EILC_OK && !help) {
        st = run(&a, !strcmp(argv[0], "step"));
    }
    eilc_cli_list_free(&a.sets);
    eilc_cli_list_free(&a.files);
    return st;
}
