/* The progress line, the run summary and the analyze table (report.h). */
#include "batch/report.h"

#include "ilc/ilc.h"

#include <math.h>
#include <sys/resource.h>
#include <time.h>

#include "estimators/estimator.h"
#include "estimators/est_pf.h"
#include "plants/plant.h"

double eilc_report_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- progress --------------------------------------------------------------------------------- */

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

void eilc_progress_start(eilc_progress *p, FILE *out, bool terminal, double every)
{
    p->out = out;
    p->terminal = terminal;
    p->every = every > 0 && isfinite(every) ? every : EILC_PROGRESS_SECONDS;
    p->start = eilc_report_seconds();
    p->last = terminal ? 0.0 : p->start;
    p->drawn = false;
}

void eilc_progress_show(void *ctx, long done, long todo, long trials)
{
    eilc_progress *p = ctx;
    if (!p->out)
        return;
    double t = eilc_report_seconds(), el = t - p->start;
    if (p->terminal ? t - p->last < 0.2 && done < todo : t - p->last < p->every || done >= todo)
        return;
    p->last = t;
    char eta[32];
    format_duration(eta, sizeof eta, done > 0 ? el * (double)(todo - done) / (double)done : 0.0);
    fprintf(p->out, "%scase-runs %ld/%ld (%.0f%%)  %.0f trials/s  ETA %s%s",
            p->terminal ? "\r  " : "eilc: ", done, todo,
            todo > 0 ? 100.0 * (double)done / (double)todo : 100.0,
            el > 0 ? (double)trials / el : 0.0, eta, p->terminal ? "   " : "\n");
    p->drawn = p->terminal && done < todo;
    if (p->terminal && done == todo)
        fputc('\n', p->out);
    fflush(p->out);
}

void eilc_progress_abandon(const eilc_progress *p)
{
    if (p->out && p->drawn)
        fputc('\n', p->out);
}

/* ---- the run's summary ------------------------------------------------------------------------ */

/* The particle filter's figures per case, over the trials run in this call (those read back
 * from a file have none): mean ESS and resamplings per trial. */
static void report_pf(FILE *out, const eilc_config *cfg, const eilc_results *res)
{
    for (int c = 0; c < res->ncases; c++) {
        double ess = 0.0, nres = 0.0;
        long n = 0;
        for (long m = res->run0; m < res->run0 + res->runs; m++)
            for (long k = 0; k < res->iterations; k++) {
                size_t i = eilc_results_index(res, c, m, k);
                if (!isfinite(res->ess[i]))
                    continue;
                ess += res->ess[i];
                nres += res->resamplings[i];
                n++;
            }
        if (n > 0)
            fprintf(out,
                    "%-24s pf: mean ESS %.1f of %ld particles, %.1f resamplings per trial of N = "
                    "%ld (%ld trials)\n",
                    cfg->cases[c].name, ess / (double)n,
                    ((const eilc_pf_settings *)eilc_config_estimator(cfg, c)->own.bytes)
                        ->particles,
                    nres / (double)n, cfg->N, n);
    }
}

void eilc_report_summary(FILE *out, const eilc_config *cfg, const eilc_results *res,
                         double seconds)
{
    long K = cfg->iterations;
    long want[3] = {K < 1 ? K : 1, K < 10 ? K : 10, K}, ks[3];
    int nk = 0;
    for (int i = 0; i < 3; i++) /* distinct iterations only (K < 10 would repeat K) */
        if (nk == 0 || ks[nk - 1] != want[i])
            ks[nk++] = want[i];
    fprintf(out, "%-24s %6s", "case", "runs");
    for (int i = 0; i < nk; i++) {
        char head[32];
        snprintf(head, sizeof head, "rho(k=%ld) %%", ks[i]);
        fprintf(out, " %14s", head);
    }
    fprintf(out, "\n");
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
        fprintf(out, "%-24s %6ld", cfg->cases[c].name, n);
        for (int i = 0; i < nk; i++)
            if (n > 0)
                fprintf(out, " %14.4f", sum[i] / (double)n);
            else
                fprintf(out, " %14s", "-");
        fprintf(out, "\n");
    }
    if (res->ess)
        report_pf(out, cfg, res);
    struct rusage ru;
    double peak_mib = getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss / 1024.0 : 0.0;
    fprintf(out, "mean over runs; wall time %.2f s; peak memory %.1f MiB\n", seconds, peak_mib);
}

/* ---- eilc analyze ----------------------------------------------------------------------------- */

eilc_status eilc_report_analyze(FILE *out, const char *config_path, const eilc_prepared *prep,
                                eilc_error *err)
{
    const eilc_config *cfg = eilc_prepared_config(prep);
    /* a linear plant's lifted matrices are its model's, the others' a linearisation's */
    const bool linear = eilc_plant_class_of(cfg->plant_type)->offers & EILC_CAN_LINEAR;
    fprintf(out, "eilc analyze %s: plant %s, estimator %s, N = %ld\n", config_path,
            eilc_plant_type_name(cfg->plant_type),
            eilc_estimator_name((eilc_estimator_type)cfg->estimator.type), cfg->N);
    fprintf(out, "From one noise-free trial with u = 0 and the lifted matrices %s:\n",
            linear ? "of the model" : "along its linearisation (Theorem 4)");
    fprintf(out,
            "  sigma_max = sigma_max(lambda H^-1) = lambda / lambda_min(H), H = T'WT + Wu + "
            "lambda I: < 1 means convergence (eq. (10), Theorems 1, 3, 4);\n"
            "  e_inf = e_0 - T u_inf with (T'WT + Wu) u_inf = T'W e_0, the fixed point of (9)/(27)"
            "%s.\n\n",
            linear ? "" : " (first order for the nonlinear joint)");
    fprintf(out, "%-16s %12s %16s %12s %14s %14s\n", "case", "sigma_max", "lmin(T'WT+Wu)",
            "rho_inf [%]", "rms(e_inf)", "rms(e_0)");
    int ill = 0;
    for (int c = 0; c < cfg->ncases; c++) {
        eilc_analysis an;
        eilc_status st = eilc_experiment_analyze(prep, c, &an, err);
        if (st != EILC_OK)
            return st;
        char name[40], cond[32];
        snprintf(name, sizeof name, "%s", cfg->cases[c].name);
        snprintf(cond, sizeof cond, "cond %.1e", an.condition);
        if (an.has_fixed_point)
            fprintf(out, "%-16s %12.6f %16.6g %12.7g %14.6g %14.6g\n", name, an.sigma_max,
                    an.lambda_min, an.rho_inf, an.rms_einf, an.rms_e0);
        else
            fprintf(out, "%-16s %12.6f %16.6g %12s %14s %14.6g\n", name, an.sigma_max,
                    an.lambda_min, an.ill_conditioned ? "n/a" : "undefined",
                    an.ill_conditioned ? cond : "(singular)", an.rms_e0);
        ill = ill || an.ill_conditioned;
    }
    if (ill)
        fprintf(out,
                "\nn/a: T'WT + Wu is invertible but too ill-conditioned (cond > %.0e) for its fixed "
                "point to be computed in double precision: the error weights span too many "
                "decades (a floor under the estimator's covariance, or unscaled or identity "
                "weights, would help); sigma_max is then the bound lambda / (lambda_min(Wu) + "
                "lambda) of Theorem 4.\n",
                1.0 / EILC_RCOND_MIN);
    return EILC_OK;
}
