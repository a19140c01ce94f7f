/* The progress line, the run summary and the analyze table (report.h). */
#include "batch/report.h"

#include "ilc/ilc.h"

#include <math.h>
#include <stdlib.h>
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

/* The constrained update's figures per constrained case, over the trials run in this call:
 * its interior-point iterations per update (mean and largest) and the rows the last iteration's
 * input holds at a bound, averaged over the runs. */
static void report_qp(FILE *out, const eilc_config *cfg, const eilc_results *res)
{
    for (int c = 0; c < res->ncases; c++) {
        const eilc_case *cs = &cfg->cases[c];
        if (cs->law != EILC_LAW_NORM_OPTIMAL || !cs->has_constraints)
            continue;
        double it = 0.0, most = 0.0, au = 0.0, adu = 0.0, az = 0.0;
        long n = 0, nlast = 0;
        for (long m = res->run0; m < res->run0 + res->runs; m++)
            for (long k = 1; k < res->iterations; k++) {
                size_t i = eilc_results_index(res, c, m, k);
                if (!isfinite(res->qp_iterations[i]))
                    continue;
                it += res->qp_iterations[i];
                most = fmax(most, res->qp_iterations[i]);
                n++;
                if (k == res->iterations - 1) {
                    au += res->active_u[i];
                    adu += res->active_du[i];
                    az += res->active_z[i];
                    nlast++;
                }
            }
        if (n > 0 && nlast > 0)
            fprintf(out,
                    "%-24s constraints: %.1f interior-point iterations per update (at most %.0f); "
                    "at k = %ld the input holds %.1f input, %.1f rate and %.1f output rows at a "
                    "bound (mean over %ld runs)\n",
                    cs->name, it / (double)n, most, res->iterations - 1, au / (double)nlast,
                    adu / (double)nlast, az / (double)nlast, nlast);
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
    if (res->qp_iterations)
        report_qp(out, cfg, res);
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
    int ill = 0, ill_generic = 0, generic = 0, diverging = 0;
    eilc_analysis *an = calloc((size_t)cfg->ncases, sizeof *an);
    if (!an)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    for (int c = 0; c < cfg->ncases; c++) {
        eilc_analysis *a = &an[c];
        eilc_status st = eilc_experiment_analyze(prep, c, a, err);
        if (st != EILC_OK) {
            free(an);
            return st;
        }
        char name[40], cond[32], lmin[24];
        snprintf(name, sizeof name, "%s%s", cfg->cases[c].name, a->generic ? " *" : "");
        snprintf(cond, sizeof cond, "cond %.1e", a->condition);
        snprintf(lmin, sizeof lmin, a->generic ? "-" : "%.6g", a->lambda_min);
        const bool conv = !a->generic || a->sigma_max < 1.0;
        if (a->has_fixed_point)
            fprintf(out, "%-16s %12.6f %16s %12.7g %14.6g %14.6g\n", name, a->sigma_max, lmin,
                    a->rho_inf, a->rms_einf, a->rms_e0);
        else
            fprintf(out, "%-16s %12.6f %16s %12s %14s %14.6g\n", name, a->sigma_max, lmin,
                    !conv ? "-" : a->ill_conditioned ? "n/a" : "undefined",
                    !conv ? "(sigma >= 1)" : a->ill_conditioned ? cond : "(singular)",
                    a->rms_e0);
        ill = ill || (a->ill_conditioned && !a->generic);
        ill_generic = ill_generic || (a->ill_conditioned && a->generic);
        generic = generic || a->generic;
        diverging = diverging || !conv;
    }
    if (generic)
        fprintf(out,
                "\n*: a law other than the bare norm-optimal update (pd, gradient, a Q filter): "
                "sigma_max is the largest singular value of its lifted iteration u_{k+1} = M u_k "
                "+ b along the trial (M x = Qf[law(x, -T x)]; without a Q filter over the inputs "
                "that reach z(t), t >= 1), and u_inf solves (I - M) u_inf = b.%s%s\n",
                diverging ? " sigma_max >= 1: the law does not contract u in every direction "
                            "(it may still converge, but not monotonically in the 2-norm): no "
                            "fixed point is predicted."
                          : "",
                ill_generic ? " n/a: sigma_max is so close to 1 that the bound (1 + sigma) / "
                              "(1 - sigma) on the condition of I - M exceeds 1e+10: a direction "
                              "the law barely learns (a small singular value of T)."
                            : "");
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].law == EILC_LAW_GRADIENT)
            fprintf(out,
                    "\n%s: lambda_max(T'WT) = %.6g: beta = %.6g takes every direction of T'WT by "
                    "1 - beta lambda; 0 < beta < 2 / lambda_max(T'WT) = %.6g keeps each of them "
                    "contracting\n",
                    cfg->cases[c].name, an[c].twt_max, cfg->cases[c].beta.value,
                    2.0 / an[c].twt_max);
    for (int c = 0; c < cfg->ncases; c++) {
        const eilc_qp_info *q = &an[c].qp;
        if (!an[c].constrained)
            continue;
        fprintf(out, "\n%s: the constrained update after the noise-free trial 0 ", cfg->cases[c].name);
        if (q->active == 0) {
            fprintf(out, "activates no bound (the unconstrained update meets them all)\n");
            continue;
        }
        fprintf(out, "(%d interior-point iterations) holds", q->iterations);
        const long n[3] = {q->active_u, q->active_du, q->active_z};
        const long first[3] = {q->first_u, q->first_du, q->first_z};
        static const char *const what[3] = {"input (u_min, u_max)", "rate (du_max)",
                                            "output (z_min, z_max)"};
        int said = 0;
        for (int i = 0; i < 3; i++)
            if (n[i] > 0)
                fprintf(out, "%s %ld %s rows at a bound from t = %ld", said++ ? "," : "", n[i],
                        what[i], first[i]);
        fprintf(out, "\n");
    }
    free(an);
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

/* ---- eilc analyze --frequency ----------------------------------------------------------------- */

void eilc_report_frequency(FILE *out, const eilc_config *cfg, const eilc_frequency_case *cases,
                           const eilc_frequency_summary *sum, int M, const char *path)
{
    fprintf(out,
            "\nFrequency view (%d points from 2 pi / (N Ts) = %.6g to pi / Ts = %.6g rad/s, "
            "written to %s):\n"
            "  conv = |Q (1 - L G)| < 1 at every frequency: monotone convergence for long trials;\n"
            "  delta_max = (1 - conv) / |Q L G|: the multiplicative model error that keeps conv < "
            "1.\n\n",
            M, 2.0 * 3.14159265358979323846 / ((double)cfg->N * cfg->Ts),
            3.14159265358979323846 / cfg->Ts, path);
    fprintf(out, "%-22s %-12s %9s %10s %14s  %s\n", "case", "law", "w", "max conv", "at [rad/s]",
            "delta_max < 1");
    for (int c = 0; c < cfg->ncases; c++) {
        const eilc_frequency_summary *s = &sum[c];
        char band[96];
        if (s->band_points == 0)
            snprintf(band, sizeof band, "nowhere");
        else
            snprintf(band, sizeof band, "%s%.6g to %.6g rad/s (%d points)",
                     s->band_contiguous ? "" : "within ", s->band_lo, s->band_hi, s->band_points);
        fprintf(out, "%-22s %-12s %9.3g %10.6f %14.6g  %s%s\n", cases[c].name,
                eilc_law_name(cases[c].law->type), cases[c].w, s->conv_max, s->conv_max_omega,
                band, s->monotone ? "" : "  (conv >= 1: not monotone)");
    }
}
