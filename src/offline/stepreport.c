/* The report of `eilc step` (stepreport.h): one emitter writes it as YAML or as JSON, so that
 * both have the same keys in the same order. */
#include "offline/stepreport.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "base/jsonwrite.h"
#include "base/yamlwrite.h"

/* ---- the numbers ------------------------------------------------------------------------------- */

/* The numbers of the report, by key, in the order written. */
typedef struct {
    const char *key;
    double v;
} number;

enum { NUMBERS_MAX = 24 + 5 * EILC_STEP_CHANNELS_MAX };

static int numbers(const eilc_step_result *r, number *out)
{
    int n = 0;
    out[n++] = (number){"rmse_est", r->rmse_est};
    if (r->has_baseline) {
        out[n++] = (number){"rmse_est_baseline", r->rmse_est_baseline};
        out[n++] = (number){"rho_est", r->rho_est};
    }
    if (r->has_bound)
        out[n++] = (number){"sigma_max", r->sigma_max};
    out[n++] = (number){"u_norm", r->u_norm};
    out[n++] = (number){"du_norm", r->du_norm};
    if (r->has_nis) {
        out[n++] = (number){"nis.mean", r->nis_mean};
        out[n++] = (number){"nis.mean_interval_99[0]", r->mean_lo};
        out[n++] = (number){"nis.mean_interval_99[1]", r->mean_hi};
        out[n++] = (number){"nis.bounds_95[0]", r->nis_lo};
        out[n++] = (number){"nis.bounds_95[1]", r->nis_hi};
        out[n++] = (number){"nis.fraction_outside", r->nis_outside};
        out[n++] = (number){"nis.fraction_outside_max", r->outside_max};
        out[n++] = (number){"nis.fraction_above", r->nis_above};
        out[n++] = (number){"nis.fraction_below", r->nis_below};
        if (r->nchannels > 0) {
            out[n++] = (number){"nis.channel_bounds_95[0]", r->ch_lo};
            out[n++] = (number){"nis.channel_bounds_95[1]", r->ch_hi};
            out[n++] = (number){"nis.channel_mean_interval_99[0]", r->ch_mean_lo};
            out[n++] = (number){"nis.channel_mean_interval_99[1]", r->ch_mean_hi};
        }
        for (int i = 0; i < r->nchannels; i++) {
            out[n++] = (number){"nis.channels[].mean", r->channels[i].mean};
            out[n++] = (number){"nis.channels[].fraction_outside", r->channels[i].outside};
            out[n++] = (number){"nis.channels[].fraction_above", r->channels[i].above};
            out[n++] = (number){"nis.channels[].fraction_below", r->channels[i].below};
        }
    }
    if (r->has_tau) {
        out[n++] = (number){"tau.rms_difference", r->tau_rms_difference};
        out[n++] = (number){"tau.max_abs_difference", r->tau_max_difference};
        out[n++] = (number){"tau.rms_logged", r->tau_rms_logged};
    }
    return n;
}

eilc_status eilc_step_report_check(const eilc_step_result *res, eilc_error *err)
{
    number v[NUMBERS_MAX];
    const int n = numbers(res, v);
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i].v))
            return eilc_error_set(err, EILC_STATUS_RANGE,
                                  "the report's %s is %g, not a finite number", v[i].key,
                                  v[i].v);
    return EILC_OK;
}

const char *eilc_nis_direction_name(eilc_nis_direction d)
{
    return d == EILC_NIS_HIGH ? "high" : d == EILC_NIS_LOW ? "low" : "none";
}

/* ---- the emitter ------------------------------------------------------------------------------- */

enum { DEPTH_MAX = 8 };

/* The document being written: a mapping at the top, mappings and lists in it. YAML: block
 * style, two spaces a level, a list's items `- ` with their keys under the first; JSON: two
 * spaces a level, one member a line. */
typedef struct {
    FILE *f;
    bool json;
    int depth;                /* open containers, the top mapping included */
    bool list[DEPTH_MAX];     /* the container at each depth is a list (else a mapping) */
    int count[DEPTH_MAX];     /* members or items written in it */
    int indent[DEPTH_MAX];    /* YAML: the indentation of its keys (a list: of its items) */
    bool item_first;          /* YAML: the next key is a list item's first: "- key" */
} emitter;

static void spaces(FILE *f, int n)
{
    for (int i = 0; i < n; i++)
        fputc(' ', f);
}

static void em_begin(emitter *e, FILE *f, bool json)
{
    memset(e, 0, sizeof *e);
    e->f = f;
    e->json = json;
    e->depth = 1;
    if (json)
        fputc('{', f);
    else
        fprintf(f, "# eilc step: the report of one ILC update from a logged trial "
                   "(docs/real-systems.md)\n");
}

static void em_end(emitter *e)
{
    if (e->json)
        fputs("\n}\n", e->f);
}

/* A member's key in the mapping open at the top. */
static void em_key(emitter *e, const char *key)
{
    const int d = e->depth - 1;
    if (e->json) {
        fputs(e->count[d] ? ",\n" : "\n", e->f);
        spaces(e->f, 2 * e->depth);
        eilc_json_write_string(e->f, key);
        fputc(':', e->f);
    } else if (e->item_first) {
        spaces(e->f, e->indent[d] - 2);
        fprintf(e->f, "- %s:", key);
        e->item_first = false;
    } else {
        spaces(e->f, e->indent[d]);
        fprintf(e->f, "%s:", key);
    }
    e->count[d]++;
}

/* The end of a scalar value: a YAML comment (none in JSON), the line's end. */
static void em_done(emitter *e, const char *comment)
{
    if (e->json)
        return;
    if (comment)
        fprintf(e->f, "   # %s", comment);
    fputc('\n', e->f);
}

/* %.17g (reads back to the same bits); YAML: with ".0" before an exponent that has no '.'
 * before it (YAML 1.1, PyYAML, reads 1e+20 as a string, 1.0e+20 as a float). */
static void em_number_text(emitter *e, double v)
{
    if (e->json) {
        eilc_json_write_number(e->f, v); /* finite: eilc_step_report_check */
        return;
    }
    char s[40];
    snprintf(s, sizeof s, "%.17g", v);
    char *x = strchr(s, 'e');
    if (x && !memchr(s, '.', (size_t)(x - s)))
        fprintf(e->f, "%.*s.0%s", (int)(x - s), s, x);
    else
        fputs(s, e->f);
}

static void em_number(emitter *e, const char *key, double v, const char *comment)
{
    em_key(e, key);
    fputc(' ', e->f);
    em_number_text(e, v);
    em_done(e, comment);
}

static void em_integer(emitter *e, const char *key, long v)
{
    em_key(e, key);
    fprintf(e->f, " %ld", v);
    em_done(e, NULL);
}

static void em_string(emitter *e, const char *key, const char *s)
{
    em_key(e, key);
    fputc(' ', e->f);
    if (e->json)
        eilc_json_write_string(e->f, s);
    else
        eilc_yaml_write_string(e->f, s);
    em_done(e, NULL);
}

static void em_bool(emitter *e, const char *key, bool v)
{
    em_key(e, key);
    fputs(v ? " true" : " false", e->f);
    em_done(e, NULL);
}

static void em_null(emitter *e, const char *key, const char *comment)
{
    em_key(e, key);
    fputs(" null", e->f);
    em_done(e, comment);
}

/* [a, b] */
static void em_pair(emitter *e, const char *key, double a, double b)
{
    em_key(e, key);
    fputs(" [", e->f);
    em_number_text(e, a);
    fputs(", ", e->f);
    em_number_text(e, b);
    fputc(']', e->f);
    em_done(e, NULL);
}

/* A container as the value of a key (list) or as a list's next item (a mapping). */
static void em_open(emitter *e, bool list)
{
    const int d = e->depth;
    if (d >= DEPTH_MAX)
        return;
    const bool item = e->list[d - 1];
    if (e->json) {
        if (item) {
            fputs(e->count[d - 1] ? ",\n" : "\n", e->f);
            spaces(e->f, 2 * d);
        } else {
            fputc(' ', e->f);
        }
        fputc(list ? '[' : '{', e->f);
    } else if (!item) {
        fputc('\n', e->f);
    }
    if (item)
        e->count[d - 1]++;
    e->list[d] = list;
    e->count[d] = 0;
    /* YAML: a mapping value's keys two spaces in, a list's items ("- ") two in, an item's keys
     * two past its "- " */
    e->indent[d] = e->indent[d - 1] + 2;
    e->item_first = item && !list;
    e->depth++;
}

static void em_close(emitter *e)
{
    const int d = --e->depth;
    if (e->json) {
        fputc('\n', e->f);
        spaces(e->f, 2 * d);
        fputc(e->list[d] ? ']' : '}', e->f);
    }
}

/* ---- the report -------------------------------------------------------------------------------- */

static void put_channel(emitter *e, const eilc_step_channel *c)
{
    em_open(e, false);
    em_string(e, "name", c->name);
    em_number(e, "mean", c->mean, NULL);
    em_number(e, "fraction_outside", c->outside, NULL);
    em_number(e, "fraction_above", c->above, NULL);
    em_number(e, "fraction_below", c->below, NULL);
    em_bool(e, "consistent", c->consistent);
    em_string(e, "direction", eilc_nis_direction_name(c->direction));
    em_close(e);
}

static void put_nis(emitter *e, const eilc_step_result *res)
{
    if (!res->has_nis) {
        em_null(e, "nis", "the estimator gives no innovation");
        return;
    }
    em_key(e, "nis");
    em_open(e, false);
    em_integer(e, "dof", res->nis_dof);
    em_number(e, "mean", res->nis_mean, NULL);
    em_pair(e, "mean_interval_99", res->mean_lo, res->mean_hi);
    em_pair(e, "bounds_95", res->nis_lo, res->nis_hi);
    em_number(e, "fraction_outside", res->nis_outside, NULL);
    em_number(e, "fraction_outside_max", res->outside_max, NULL);
    em_bool(e, "consistent", res->nis_consistent);
    em_string(e, "direction", eilc_nis_direction_name(res->nis_direction));
    em_number(e, "fraction_above", res->nis_above, NULL);
    em_number(e, "fraction_below", res->nis_below, NULL);
    if (res->nchannels > 0) {
        em_pair(e, "channel_bounds_95", res->ch_lo, res->ch_hi);
        em_pair(e, "channel_mean_interval_99", res->ch_mean_lo, res->ch_mean_hi);
        em_key(e, "channels");
        em_open(e, true);
        for (int i = 0; i < res->nchannels; i++)
            put_channel(e, &res->channels[i]);
        em_close(e);
    }
    em_close(e);
}

static void put_tau(emitter *e, const eilc_step_result *res)
{
    if (!res->has_tau) {
        em_null(e, "tau", "the log has no tau: the time update used the modelled plant input");
        return;
    }
    em_key(e, "tau");
    em_open(e, false);
    em_integer(e, "components", res->ntau);
    em_number(e, "rms_difference", res->tau_rms_difference,
              "sqrt(mean over t and components of (tau_logged - tau_model)^2)");
    em_number(e, "max_abs_difference", res->tau_max_difference, NULL);
    em_number(e, "rms_logged", res->tau_rms_logged, NULL);
    em_close(e);
}

eilc_status eilc_step_report_write(FILE *f, const eilc_step_report_info *info,
                                   const eilc_step_result *res, eilc_error *err)
{
    eilc_status st = eilc_step_report_check(res, err);
    if (st != EILC_OK)
        return st;
    emitter e;
    em_begin(&e, f, info->json);
    em_string(&e, "case", info->case_name);
    em_string(&e, "solver", info->solver);
    em_integer(&e, "N", res->N);
    em_integer(&e, "delay", info->delay);
    em_string(&e, "estimator", info->estimator);
    em_number(&e, "rmse_est", res->rmse_est, "sqrt(mean over t = 1..N-1 of |r - z_hat|^2)");
    if (res->has_baseline) {
        em_number(&e, "rmse_est_baseline", res->rmse_est_baseline, NULL);
        em_number(&e, "rho_est", res->rho_est, "100 |r - z_hat|_k / |r - z_hat|_baseline [%]");
    } else {
        em_null(&e, "rho_est", "no --baseline");
    }
    if (res->has_bound)
        em_number(&e, "sigma_max", res->sigma_max,
                  "lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)");
    em_number(&e, "u_norm", res->u_norm, NULL);
    em_number(&e, "du_norm", res->du_norm, "|u_{k+1} - u_k|_2");
    put_nis(&e, res);
    put_tau(&e, res);
    em_end(&e);
    if (ferror(f))
        return eilc_error_set(err, EILC_ERR_IO, "cannot write the report: %s",
                              strerror(errno ? errno : EIO));
    return EILC_OK;
}
