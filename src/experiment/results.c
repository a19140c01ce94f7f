/* The results table and its files: the results CSV, the traces (results.h). */
#include "experiment/results.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "base/csv.h"
#include "base/input.h"
#include "math/linalg.h"

bool eilc_config_has_pf(const eilc_config *cfg)
{
    bool pf = false;
    for (int c = -1; c < cfg->ncases; c++)
        pf = pf ||
             eilc_estimator_get((eilc_estimator_type)eilc_config_estimator(cfg, c)->type)
                     ->ops->stats != NULL;
    return pf;
}

bool eilc_config_has_constraints(const eilc_config *cfg)
{
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].law == EILC_LAW_NORM_OPTIMAL && cfg->cases[c].has_constraints)
            return true;
    return false;
}

eilc_status eilc_results_alloc(eilc_results *res, const eilc_config *cfg, long run0, long run_end)
{
    memset(res, 0, sizeof *res);
    res->ncases = cfg->ncases;
    res->run0 = run0;
    res->runs = run_end > run0 ? run_end - run0 : 0;
    res->iterations = cfg->iterations + 1;
    size_t runs = (size_t)res->ncases * (size_t)res->runs;
    size_t n = runs * (size_t)res->iterations;
    res->rho = eilc_alloc(n);
    res->rmse = eilc_alloc(n);
    res->rmse_est = eilc_alloc(n);
    res->done = calloc(runs ? runs : 1, 1);
    if (eilc_config_has_pf(cfg)) {
        res->ess = eilc_alloc(n);
        res->resamplings = eilc_alloc(n);
        if (!res->ess || !res->resamplings) {
            eilc_results_free(res);
            return EILC_ERR_NOMEM;
        }
        for (size_t i = 0; i < n; i++)
            res->ess[i] = res->resamplings[i] = NAN;
    }
    if (eilc_config_has_constraints(cfg)) {
        double **qp[4] = {&res->qp_iterations, &res->active_u, &res->active_du, &res->active_z};
        for (int j = 0; j < 4; j++) {
            if (!(*qp[j] = eilc_alloc(n))) {
                eilc_results_free(res);
                return EILC_ERR_NOMEM;
            }
            for (size_t i = 0; i < n; i++)
                (*qp[j])[i] = NAN;
        }
    }
    if (!res->rho || !res->rmse || !res->rmse_est || !res->done) {
        eilc_results_free(res);
        return EILC_ERR_NOMEM;
    }
    return EILC_OK;
}

void eilc_results_free(eilc_results *res)
{
    eilc_free(res->rho);
    eilc_free(res->rmse);
    eilc_free(res->rmse_est);
    eilc_free(res->ess);
    eilc_free(res->resamplings);
    eilc_free(res->qp_iterations);
    eilc_free(res->active_u);
    eilc_free(res->active_du);
    eilc_free(res->active_z);
    free(res->done);
    memset(res, 0, sizeof *res);
}

size_t eilc_results_bytes(const eilc_config *cfg, long runs_held)
{
    size_t runs = (size_t)cfg->ncases * (size_t)runs_held;
    const size_t arrays = 3u + (eilc_config_has_pf(cfg) ? 2u : 0u) +
                          (eilc_config_has_constraints(cfg) ? 4u : 0u);
    return runs * (arrays * sizeof(double) * (size_t)(cfg->iterations + 1) + 1);
}

void eilc_csv_write_run(FILE *f, const eilc_config *cfg, const eilc_results *res, int c, long m)
{
    for (long k = 0; k < res->iterations; k++) {
        size_t i = eilc_results_index(res, c, m, k);
        eilc_csv_write_field(f, cfg->cases[c].name);
        if (k == 0) /* rho_0 = 100 exactly (docs/definition.md §4) */
            fprintf(f, ",%ld,%ld,100,%.17g,%.17g\n", m, k, res->rmse[i], res->rmse_est[i]);
        else
            fprintf(f, ",%ld,%ld,%.17g,%.17g,%.17g\n", m, k, res->rho[i], res->rmse[i],
                    res->rmse_est[i]);
    }
}

long eilc_results_missing(const eilc_results *res)
{
    long missing = 0;
    for (size_t i = 0; i < (size_t)res->ncases * (size_t)res->runs; i++)
        missing += !res->done[i];
    return missing;
}

bool eilc_results_next_gap(const eilc_results *res, int c, long *m, long *first, long *last)
{
    const long end = res->run0 + res->runs;
    while (*m < end && res->done[eilc_results_run(res, c, *m)])
        ++*m;
    if (*m >= end)
        return false;
    *first = *m;
    while (*m < end && !res->done[eilc_results_run(res, c, *m)])
        ++*m;
    *last = *m - 1;
    return true;
}

void eilc_results_write_missing(FILE *f, const eilc_config *cfg, const eilc_results *res)
{
    if (eilc_results_missing(res) == 0)
        return;
    fprintf(f, "%ld of %ld runs missing:", eilc_results_missing(res),
            (long)res->ncases * res->runs);
    for (int c = 0; c < res->ncases; c++) {
        long m = res->run0, a, b;
        int first = 1;
        while (eilc_results_next_gap(res, c, &m, &a, &b)) {
            fputs(first ? " case " : ",", f);
            if (first)
                eilc_csv_write_field(f, cfg->cases[c].name);
            first = 0;
            if (a == b)
                fprintf(f, " run %ld", a);
            else
                fprintf(f, " runs %ld-%ld", a, b);
        }
        if (!first)
            fputc(';', f);
    }
}

eilc_status eilc_csv_write_results(FILE *f, const eilc_config *cfg, const eilc_results *res)
{
    fputs(EILC_CSV_HEADER "\n", f);
    for (int c = 0; c < res->ncases; c++)
        for (long m = res->run0; m < res->run0 + res->runs; m++)
            if (res->done[eilc_results_run(res, c, m)])
                eilc_csv_write_run(f, cfg, res, c, m);
    return ferror(f) ? EILC_ERR_IO : EILC_OK;
}

static int parse_long(const char *s, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end)
        return 0;
    *out = v;
    return 1;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end)
        return 0;
    *out = v;
    return 1;
}

eilc_status eilc_csv_read_results(const char *path, const eilc_config *cfg, eilc_results *res,
                                  int flags, eilc_csv_read_info *info, eilc_error *err)
{
    memset(info, 0, sizeof *info);
    FILE *f;
    const char *kind;
    long long size;
    switch (eilc_input_open(path, EILC_INPUT_ANY_SIZE, &f, &kind, &size)) {
    case EILC_INPUT_OK:
        break;
    case EILC_INPUT_NOT_REGULAR:
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s: is %s, not a regular file (a results CSV)",
                              path, kind);
    default:
        return eilc_error_set(err, EILC_ERR_IO, "%s: %s", path, strerror(errno));
    }
    const size_t nrun = (size_t)res->ncases * (size_t)res->runs;
    /* how many rows of each (case, run) were seen, and which iterations */
    unsigned char *seen = calloc(nrun * (size_t)res->iterations + 1, 1);
    long *count = calloc(nrun + 1, sizeof(long));
    unsigned char *before = malloc(nrun + 1);
    char *line = malloc(EILC_CSV_LINE_MAX + 1);
    long lineno = 0;
    eilc_status st = EILC_OK;
    if (!seen || !count || !before || !line) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory reading %s", path);
        goto done;
    }
    memcpy(before, res->done, nrun);
    int header = 0;
    eilc_input_line_info li;
    while (eilc_input_line(f, line, EILC_CSV_LINE_MAX + 1, &li)) {
        lineno++;
        /* a last line without its newline was cut off by a crash or a full disk mid-write:
         * ignore it (its run then counts as incomplete) */
        if (!li.ended)
            break;
        /* a comment (the journal's header; results files of older versions ended with comment
         * lines, one of which listed every gap) may be long: its start is kept */
        if (line[0] != '#' && li.nul) {
            st = eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld: a NUL byte: not a results CSV",
                                path, lineno);
            goto done;
        }
        if (line[0] != '#' && li.len > EILC_CSV_LINE_MAX) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: a line of %lld bytes, longer than any row (at most %d): "
                                "not a results CSV",
                                path, lineno, li.len, EILC_CSV_LINE_MAX);
            goto done;
        }
        size_t len = strlen(line);
        while (len > 0 && line[len - 1] == '\r')
            line[--len] = '\0';
        if (line[0] == '#') /* the journal's first line; a results CSV has none */
            continue;
        if (!header) {
            if (strcmp(line, EILC_CSV_HEADER) != 0) {
                st = eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld: header is '%s', expected '%s'",
                                    path, lineno, line, EILC_CSV_HEADER);
                goto done;
            }
            header = 1;
            continue;
        }
        if (len == 0)
            continue;
        char *fld[7];
        long m, k;
        double v[3];
        int c = -1;
        if (eilc_csv_split(line, fld, 7) != 6 || !parse_long(fld[1], &m) || !parse_long(fld[2], &k) ||
            !parse_double(fld[3], &v[0]) || !parse_double(fld[4], &v[1]) ||
            !parse_double(fld[5], &v[2])) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: not a row case,run,iteration,rho,rmse,rmse_est", path,
                                lineno);
            goto done;
        }
        /* what eilc writes: finite, non-negative, rho_0 = 100 by definition (38) */
        if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || v[0] < 0 || v[1] < 0 ||
            v[2] < 0 || (k == 0 && v[0] != 100)) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: rho %s, rmse %s, rmse_est %s: not numbers eilc writes "
                                "(finite, not negative, rho = 100 at iteration 0)",
                                path, lineno, fld[3], fld[4], fld[5]);
            goto done;
        }
        for (int i = 0; i < cfg->ncases && c < 0; i++)
            if (!strcmp(fld[0], cfg->cases[i].name))
                c = i;
        if (c < 0) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: case '%s' is not in the configuration", path, lineno,
                                fld[0]);
            goto done;
        }
        if (k < 0 || k >= res->iterations) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: iteration %ld, but the configuration has 0..%ld", path,
                                lineno, k, res->iterations - 1);
            goto done;
        }
        if (m < res->run0 || m >= res->run0 + res->runs) {
            if (m < 0 || (flags & EILC_CSV_STRICT_RANGE)) {
                st = eilc_error_set(err, EILC_ERR_CONFIG, "%s:%ld: run %ld outside %ld..%ld", path,
                                    lineno, m, res->run0, res->run0 + res->runs - 1);
                goto done;
            }
            continue; /* another shard's run: not wanted here */
        }
        size_t r = eilc_results_run(res, c, m), i = eilc_results_index(res, c, m, k);
        if (before[r] && (flags & EILC_CSV_NO_DUPLICATES)) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: case '%s' run %ld is also in an earlier file", path,
                                lineno, fld[0], m);
            goto done;
        }
        if (seen[i]) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: case '%s' run %ld iteration %ld appears twice", path,
                                lineno, fld[0], m, k);
            goto done;
        }
        if ((flags & EILC_CSV_KNOWN_ONLY) &&
            (!before[r] || res->rho[i] != v[0] || res->rmse[i] != v[1] ||
             res->rmse_est[i] != v[2])) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:%ld: case '%s' run %ld iteration %ld %s", path, lineno, fld[0],
                                m, k,
                                before[r] ? "differs from the journal's"
                                          : "is not in the journal");
            goto done;
        }
        seen[i] = 1;
        count[r]++;
        if (!before[r]) {
            res->rho[i] = v[0];
            res->rmse[i] = v[1];
            res->rmse_est[i] = v[2];
        }
        info->rows++;
    }
    if (ferror(f)) {
        st = eilc_error_set(err, EILC_ERR_IO, "%s: read error", path);
        goto done;
    }
    if (!header) {
        st = eilc_error_set(err, EILC_ERR_CONFIG, "%s: no header line (empty file?)", path);
        goto done;
    }
    /* a run counts when all of its iterations are there (a killed run may have left a part) */
    for (size_t r = 0; r < nrun; r++) {
        if (count[r] == res->iterations) {
            info->runs++;
            res->done[r] = 1;
        } else if (count[r] > 0) {
            info->partial_runs++;
        }
    }
done:
    free(line);
    free(seen);
    free(count);
    free(before);
    fclose(f);
    return st;
}

size_t eilc_csv_read_bytes(const eilc_config *cfg, long runs_held)
{
    /* seen: a byte per row; count: a long per run; before: a byte per run */
    size_t runs = (size_t)cfg->ncases * (size_t)runs_held;
    return runs * (size_t)(cfg->iterations + 1) + 1 + (runs + 1) * (sizeof(long) + 1);
}

void eilc_trace_write_header(FILE *f, const char *columns)
{
    fprintf(f, "case,iteration,t,time_s%s\n", columns);
}

void eilc_trace_write(FILE *f, const char *case_name, long k, const eilc_trace *tr)
{
    const int nz = tr->nz, nu = tr->nu;
    for (long t = 0; t < tr->N; t++) {
        const size_t tz = (size_t)t * (size_t)nz;
        eilc_csv_write_field(f, case_name);
        fprintf(f, ",%ld,%ld,%.17g", k, t, (double)t * tr->Ts); /* time_s as a log's t */
        for (int i = 0; i < nz; i++)
            fprintf(f, ",%.17g", tr->r[tz + (size_t)i]);
        for (int i = 0; i < nu; i++)
            fprintf(f, ",%.17g", tr->u[(size_t)t * (size_t)nu + (size_t)i]);
        for (int i = 0; i < nz; i++)
            fprintf(f, ",%.17g", tr->z[tz + (size_t)i]);
        for (int i = 0; i < nz; i++)
            fprintf(f, ",%.17g", tr->zhat[tz + (size_t)i]);
        for (int i = 0; i < nz; i++) /* the diagonal of Sigma_e(t) */
            fprintf(f, ",%.17g",
                    tr->Sigma ? tr->Sigma[tz * (size_t)nz + (size_t)i * (size_t)(nz + 1)] : 0.0);
        if (tr->pf && tr->has_stats)
            fprintf(f, ",%.17g,%ld", tr->ess_mean, tr->resamplings);
        else if (tr->pf)
            fputs(",,", f); /* a case of another estimator: no figures */
        if (tr->qp)
            fprintf(f, ",%ld,%ld,%ld,%ld", tr->qp_iterations, tr->active_u, tr->active_du,
                    tr->active_z);
        fputc('\n', f);
    }
}
