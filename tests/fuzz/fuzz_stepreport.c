/*
 * libFuzzer target for the report of `eilc step` (stepreport.c, its strings by yamlwrite.c),
 * which eilc writes and does not read: the writer's output is parsed back by libyaml. The input
 * is the report's content: a byte of flags (a baseline, the bound, the NIS, consistent, a logged
 * tau, the NIS's direction), the 18 numbers as raw doubles (any bits: NaN, Inf, subnormals,
 * -0), N, the delay and the degrees of freedom as 32-bit integers, then the case name, the
 * solver's and the estimator's names as NUL-separated byte strings (any bytes: not UTF-8,
 * controls, YAML's indicators, "null"). (No channels: their keys are those of nis.)
 * Whatever the input:
 *   - a number that is not finite: eilc_step_report_check and the writer refuse with
 *     EILC_STATUS_RANGE naming the key, and nothing is written;
 *   - else the text is one YAML document libyaml parses: a mapping whose keys are the report's,
 *     in its order; each string reads back as the bytes given (a byte that is not UTF-8 as
 *     U+00NN, as the writer documents), and a string written plain is none that a YAML 1.1 or
 *     1.2 reader resolves to a null, a bool or a number (checked here with rules of this file's
 *     own); each number reads back (strtod) to the same bits, with a '.' before any exponent;
 *     rho_est, nis and tau are null exactly when there is no baseline, no NIS, no tau.
 */
#include "fuzz_common.h"

#include "base/utf8.h"
#include "offline/stepreport.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

static eilc_error err;

/* The next n bytes of the input (zeros past its end). */
static void take(const uint8_t **p, const uint8_t *end, void *out, size_t n)
{
    memset(out, 0, n);
    const size_t have = (size_t)(end - *p) < n ? (size_t)(end - *p) : n;
    memcpy(out, *p, have);
    *p += have;
}

/* The next NUL-terminated string of the input (malloc'd). */
static char *take_string(const uint8_t **p, const uint8_t *end)
{
    const uint8_t *q = *p;
    while (q < end && *q)
        q++;
    char *s = malloc((size_t)(q - *p) + 1);
    if (!s)
        fz_die("out of memory", NULL, NULL);
    memcpy(s, *p, (size_t)(q - *p));
    s[q - *p] = '\0';
    *p = q < end ? q + 1 : q;
    return s;
}

/* What a YAML reader gives back for s: s itself, each byte that is not UTF-8 as U+00NN. */
static char *read_back(const char *s)
{
    char *o = malloc(2 * strlen(s) + 1), *w = o;
    if (!o)
        fz_die("out of memory", NULL, NULL);
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        size_t n = eilc_utf8_decode(p, &c);
        if (n == 0) {
            *w++ = (char)(0xC0 | (*p >> 6));
            *w++ = (char)(0x80 | (*p & 0x3F));
            p++;
        } else {
            memcpy(w, p, n);
            w += n;
            p += n;
        }
    }
    *w = '\0';
    return o;
}

/* Could a YAML 1.1 (PyYAML) or 1.2 core reader take the plain scalar s for something else than
 * a string? A conservative rule of its own: empty; a word of the null and bool types in any
 * case; anything that begins like a number (a digit, a sign, a dot) or an indicator. */
static bool plain_resolves_to_other(const char *s)
{
    static const char *const words[] = {"null", "true", "false", "yes", "no", "on", "off",
                                        "y",    "n",    "~",     "nan", "inf"};
    if (!*s)
        return true;
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (strcasecmp(s, words[i]) == 0)
            return true;
    return strchr("0123456789+-.~*&!|>'\"%@`#,[]{}?:= \t", s[0]) != NULL;
}

typedef struct {
    yaml_document_t doc;
    yaml_node_t *map;
    size_t next; /* the next pair to read */
} reader;

/* The value of the next pair, whose key must be key. */
static yaml_node_t *next_value(reader *r, const char *key, const char *text)
{
    yaml_node_pair_t *pair = r->map->data.mapping.pairs.start + r->next;
    if (pair >= r->map->data.mapping.pairs.top)
        fz_die("a key missing", key, text);
    r->next++;
    yaml_node_t *k = yaml_document_get_node(&r->doc, pair->key);
    if (!k || k->type != YAML_SCALAR_NODE || strcmp((const char *)k->data.scalar.value, key) != 0)
        fz_die("another key than expected", key, text);
    return yaml_document_get_node(&r->doc, pair->value);
}

static const char *scalar(const yaml_node_t *v, const char *what, const char *text)
{
    if (!v || v->type != YAML_SCALAR_NODE)
        fz_die("not a scalar", what, text);
    return (const char *)v->data.scalar.value;
}

static void expect_string(reader *r, const char *key, const char *want, const char *text)
{
    const yaml_node_t *v = next_value(r, key, text);
    const char *got = scalar(v, key, text);
    char *back = read_back(want);
    if (v->data.scalar.length != strlen(back) || memcmp(got, back, strlen(back)) != 0)
        fz_die("a string reads back as other bytes", want, text);
    if (v->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && plain_resolves_to_other(got))
        fz_die("a string written plain that a reader resolves to another type", want, text);
    free(back);
}

static void check_number(const yaml_node_t *v, double want, const char *key, const char *text)
{
    const char *s = scalar(v, key, text);
    if (v->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        fz_die("a number written quoted", key, text);
    char *end;
    const double got = strtod(s, &end);
    if (*end || memcmp(&got, &want, sizeof got) != 0)
        fz_die("a number reads back as other bits", key, text);
    const char *e = strpbrk(s, "eE");
    if (e && !memchr(s, '.', (size_t)(e - s)))
        fz_die("an exponent without a '.' before it (a string to YAML 1.1)", key, text);
}

static void expect_number(reader *r, const char *key, double want, const char *text)
{
    check_number(next_value(r, key, text), want, key, text);
}

static void expect_null(reader *r, const char *key, const char *text)
{
    const char *s = scalar(next_value(r, key, text), key, text);
    if (strcmp(s, "null") != 0)
        fz_die("expected null", key, text);
}

static void expect_long(reader *r, const char *key, long want, const char *text)
{
    const char *s = scalar(next_value(r, key, text), key, text);
    char *end;
    if (strtol(s, &end, 10) != want || *end)
        fz_die("an integer reads back as another", key, text);
}

/* A flow sequence of two numbers. */
static void expect_pair(reader *r, const char *key, double a, double b, const char *text)
{
    const yaml_node_t *v = next_value(r, key, text);
    if (!v || v->type != YAML_SEQUENCE_NODE ||
        v->data.sequence.items.top - v->data.sequence.items.start != 2)
        fz_die("not a sequence of two", key, text);
    check_number(yaml_document_get_node(&r->doc, v->data.sequence.items.start[0]), a, key, text);
    check_number(yaml_document_get_node(&r->doc, v->data.sequence.items.start[1]), b, key, text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *p = data, *end = data + size;
    uint8_t flags;
    take(&p, end, &flags, 1);
    eilc_step_result res;
    memset(&res, 0, sizeof res);
    res.has_baseline = flags & 1;
    res.has_bound = flags & 2;
    res.has_nis = flags & 4;
    res.nis_consistent = flags & 8;
    res.has_tau = flags & 16;
    res.nis_direction = (flags >> 5) % 3 == 0 ? EILC_NIS_CONSISTENT
                        : (flags >> 5) % 3 == 1 ? EILC_NIS_HIGH
                                                : EILC_NIS_LOW;
    double *const v[] = {&res.rmse_est,   &res.rmse_est_baseline, &res.rho_est,
                         &res.sigma_max,  &res.u_norm,            &res.du_norm,
                         &res.nis_mean,   &res.mean_lo,           &res.mean_hi,
                         &res.nis_lo,     &res.nis_hi,            &res.nis_outside,
                         &res.outside_max, &res.nis_above,        &res.nis_below,
                         &res.tau_rms_difference, &res.tau_max_difference, &res.tau_rms_logged};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        take(&p, end, v[i], sizeof(double));
    int32_t N, delay, dof;
    take(&p, end, &N, sizeof N);
    take(&p, end, &delay, sizeof delay);
    take(&p, end, &dof, sizeof dof);
    res.N = N;
    res.nis_dof = dof;
    char *names[3];
    for (int i = 0; i < 3; i++)
        names[i] = take_string(&p, end);
    res.ntau = 1;
    const eilc_step_report_info info = {.case_name = names[0],
                                        .solver = names[1],
                                        .estimator = names[2],
                                        .delay = delay,
                                        .json = false};

    /* which numbers the report holds */
    bool finite = isfinite(res.rmse_est) && isfinite(res.u_norm) && isfinite(res.du_norm);
    if (res.has_baseline)
        finite = finite && isfinite(res.rmse_est_baseline) && isfinite(res.rho_est);
    if (res.has_bound)
        finite = finite && isfinite(res.sigma_max);
    for (size_t i = 6; res.has_nis && i < 15; i++)
        finite = finite && isfinite(*v[i]);
    for (size_t i = 15; res.has_tau && i < 18; i++)
        finite = finite && isfinite(*v[i]);

    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        fz_die("open_memstream failed", NULL, NULL);
    eilc_error_clear(&err);
    eilc_status check = eilc_step_report_check(&res, &err);
    eilc_error_clear(&err);
    eilc_status st = eilc_step_report_write(f, &info, &res, &err);
    fclose(f);
    if (!finite) {
        if (check != EILC_STATUS_RANGE || st != EILC_STATUS_RANGE || len != 0 ||
            !strstr(eilc_error_text(&err), "the report's "))
            fz_die("a number that is not finite was not refused", text, eilc_error_text(&err));
    } else {
        if (check != EILC_OK || st != EILC_OK)
            fz_die("a report of finite numbers refused", eilc_error_text(&err), NULL);
        yaml_parser_t parser;
        reader r = {.next = 0};
        if (!yaml_parser_initialize(&parser))
            fz_die("yaml_parser_initialize failed", NULL, NULL);
        yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
        if (!yaml_parser_load(&parser, &r.doc))
            fz_die("the report is not YAML", text, parser.problem);
        r.map = yaml_document_get_root_node(&r.doc);
        if (!r.map || r.map->type != YAML_MAPPING_NODE)
            fz_die("the report is not a mapping", text, NULL);
        expect_string(&r, "case", names[0], text);
        expect_string(&r, "solver", names[1], text);
        expect_long(&r, "N", res.N, text);
        expect_long(&r, "delay", delay, text);
        expect_string(&r, "estimator", names[2], text);
        expect_number(&r, "rmse_est", res.rmse_est, text);
        if (res.has_baseline) {
            expect_number(&r, "rmse_est_baseline", res.rmse_est_baseline, text);
            expect_number(&r, "rho_est", res.rho_est, text);
        } else {
            expect_null(&r, "rho_est", text);
        }
        if (res.has_bound)
            expect_number(&r, "sigma_max", res.sigma_max, text);
        expect_number(&r, "u_norm", res.u_norm, text);
        expect_number(&r, "du_norm", res.du_norm, text);
        if (!res.has_nis) {
            expect_null(&r, "nis", text);
        } else {
            reader n = r;
            n.map = next_value(&r, "nis", text);
            n.next = 0;
            if (!n.map || n.map->type != YAML_MAPPING_NODE)
                fz_die("nis is not a mapping", text, NULL);
            expect_long(&n, "dof", res.nis_dof, text);
            expect_number(&n, "mean", res.nis_mean, text);
            expect_pair(&n, "mean_interval_99", res.mean_lo, res.mean_hi, text);
            expect_pair(&n, "bounds_95", res.nis_lo, res.nis_hi, text);
            expect_number(&n, "fraction_outside", res.nis_outside, text);
            expect_number(&n, "fraction_outside_max", res.outside_max, text);
            const char *c = scalar(next_value(&n, "consistent", text), "consistent", text);
            if (strcmp(c, res.nis_consistent ? "true" : "false") != 0)
                fz_die("consistent reads back as another", text, NULL);
            expect_string(&n, "direction", eilc_nis_direction_name(res.nis_direction), text);
            expect_number(&n, "fraction_above", res.nis_above, text);
            expect_number(&n, "fraction_below", res.nis_below, text);
            if (n.map->data.mapping.pairs.start + n.next != n.map->data.mapping.pairs.top)
                fz_die("nis has more keys", text, NULL);
        }
        if (!res.has_tau) {
            expect_null(&r, "tau", text);
        } else {
            reader t = r;
            t.map = next_value(&r, "tau", text);
            t.next = 0;
            if (!t.map || t.map->type != YAML_MAPPING_NODE)
                fz_die("tau is not a mapping", text, NULL);
            expect_long(&t, "components", res.ntau, text);
            expect_number(&t, "rms_difference", res.tau_rms_difference, text);
            expect_number(&t, "max_abs_difference", res.tau_max_difference, text);
            expect_number(&t, "rms_logged", res.tau_rms_logged, text);
            if (t.map->data.mapping.pairs.start + t.next != t.map->data.mapping.pairs.top)
                fz_die("tau has more keys", text, NULL);
        }
        if (r.map->data.mapping.pairs.start + r.next != r.map->data.mapping.pairs.top)
            fz_die("the report has more keys", text, NULL);
        yaml_document_t extra;
        if (!yaml_parser_load(&parser, &extra))
            fz_die("the report does not end after one document", text, parser.problem);
        if (yaml_document_get_root_node(&extra))
            fz_die("the report holds a second document", text, NULL);
        yaml_document_delete(&extra);
        yaml_document_delete(&r.doc);
        yaml_parser_delete(&parser);
    }
    free(text);
    for (int i = 0; i < 3; i++)
        free(names[i]);
    return 0;
}
