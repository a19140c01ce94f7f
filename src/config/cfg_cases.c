/*
 * The ilc section's rules and the cases (cfg_cases.h): every case inherits what it leaves out
 * from ilc; Wu + lambda > 0 (docs/definition.md §3); case names unique; `weighting: covariance`
 * only with an estimator that gives a covariance (the registry's EILC_EST_COVARIANCE).
 */
#include "config/cfg_cases.h"

#include "config/cfg_estimators.h"
#include "config/cfg_keys.h"
#include "schema/cfg_matrix.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* docs/definition.md §3: Wu + lambda > 0 makes H positive definite. */
static void check_weights(cfg_ctx *x, const eilc_case *k, const char *path, const yt_node *wu,
                          const yt_node *lambda, const yt_node *where, yt_mark fallback,
                          bool inherited)
{
    /* with a matrix Wu: lambda > 0 or Wu positive definite */
    if (k->lambda > 0 || (k->Wu.dim == 0 && k->Wu.value > 0))
        return;
    if (k->Wu.dim > 0 && cfg_is_positive_definite(x, k->Wu.dim, k->Wu.mat, NULL))
        return;
    if (x->nomem)
        return;
    const yt_node *at = lambda ? lambda : wu ? wu : where;
    const char *from = "";
    if (inherited)
        from = !wu && !lambda ? "; both are inherited from ilc"
               : !wu          ? "; Wu is inherited from ilc"
               : !lambda      ? "; lambda is inherited from ilc"
                              : "";
    if (k->Wu.dim > 0) {
        char mat[2 * VALUE_SHOWN + 16], value[4 * VALUE_SHOWN];
        cfg_show_matrix(mat, sizeof mat, k->Wu.mat, k->Wu.dim, k->Wu.dim);
        snprintf(value, sizeof value, "Wu = %s, lambda = %.17g", mat, k->lambda);
        cfg_report_mark(x, at ? at->mark : fallback, path, value,
                        "lambda must be > 0 or Wu positive definite (this Wu is only positive "
                        "semidefinite)%s",
                        from);
        return;
    }
    char value[96];
    snprintf(value, sizeof value, "Wu = %.17g, lambda = %.17g", k->Wu.value, k->lambda);
    cfg_report_mark(x, at ? at->mark : fallback, path, value,
                    "Wu + lambda must be > 0 (at least one of them positive)%s", from);
}

/* Does case k's law weight the error (norm_optimal, gradient: weighting, We)? */
static bool weights_error(const eilc_case *k)
{
    return k->law == EILC_LAW_NORM_OPTIMAL || k->law == EILC_LAW_GRADIENT;
}

/* The rules of case k's learning law that no single key can check (path: "ilc" or "cases[i]";
 * v: what its section gave; at: where to report what it left out): gradient's beta is given;
 * pd's gains as numbers need nu = nz; pd's lead is within the trial. */
static void check_law(cfg_ctx *x, const eilc_case *k, const eilc_config *c, const cfg_values *v,
                      const char *path, yt_mark at)
{
    char kpath[PATH_CAP];
    const cfg_value *law = cfg_value_of(v, "law");
    const yt_mark where = law && law->node ? law->node->mark : at;
    if (k->law == EILC_LAW_GRADIENT && k->beta.rows == 0 && isnan(k->beta.value)) {
        cfg_child_path(kpath, path, "beta");
        cfg_report_mark(x, where, kpath, NULL,
                        "required with law gradient: the step beta of u_{k+1} = u_k + beta T'W e "
                        "(every direction contracts for 0 < beta < 2 / lambda_max(T'WT): `eilc "
                        "analyze` prints lambda_max(T'WT) of the noise-free trial)");
    }
    if (k->law == EILC_LAW_PD && x->nu >= 0 && x->nz >= 0 && x->nu != x->nz) {
        static const char *const gains[2] = {"kp", "kd"};
        for (int g = 0; g < 2; g++) {
            const eilc_law_gain *gain = g ? &k->kd : &k->kp;
            if (gain->rows > 0 || gain->value == 0.0)
                continue;
            const cfg_value *given = cfg_value_of(v, gains[g]);
            cfg_child_path(kpath, path, gains[g]);
            cfg_report_mark(x, given && given->node ? given->node->mark : where, kpath,
                            cfg_num(gain->value),
                            "a number is that multiple of the identity, which needs nu = nz, but "
                            "nu = %d and nz = %d; give an nu x nz matrix",
                            x->nu, x->nz);
        }
    }
    if (k->law == EILC_LAW_PD && k->lead >= c->N) {
        const cfg_value *given = cfg_value_of(v, "lead");
        char value[32];
        snprintf(value, sizeof value, "%ld", k->lead);
        cfg_child_path(kpath, path, "lead");
        cfg_report_mark(x, given && given->node ? given->node->mark : where, kpath, value,
                        "must be below sampling.N = %ld: e(t + lead) is outside the trial for "
                        "every t, so nothing would be learnt",
                        c->N);
    }
}

/* A valid case name not used by an earlier case. */
static void check_case_names(cfg_ctx *x, const eilc_config *c, const yt_node *const *name_nodes,
                             yt_node *const *case_nodes)
{
    for (int i = 1; i < c->ncases; i++)
        for (int j = 0; j < i; j++) {
            if (strcmp(c->cases[i].name, c->cases[j].name) != 0)
                continue;
            char path[PATH_CAP], also[64] = "";
            snprintf(path, sizeof path, "cases[%d].name", i);
            const yt_node *prev = name_nodes[j] ? name_nodes[j] : case_nodes[j];
            if (prev->mark.line > 0)
                snprintf(also, sizeof also, " at line %d", prev->mark.line);
            const yt_node *at = name_nodes[i] ? name_nodes[i] : case_nodes[i];
            char value[CASE_NAME_MAX + 16];
            snprintf(value, sizeof value, "%s", c->cases[i].name);
            cfg_report_mark(
                x, at->mark, path, value,
                "duplicate case name (cases[%d]%s has the same name); names must be unique", j,
                also);
            break;
        }
}

/* `weighting: covariance` with an estimator that has no covariance. value: the weighting's
 * node, or NULL when it is the default (then reported at `at`). */
static void report_no_covariance(cfg_ctx *x, const yt_node *value, yt_mark at, const char *path,
                                 eilc_estimator_type t)
{
    if (value)
        cfg_report_value(x, value, path,
                         "estimator.type %s gives no covariance to weight with; use weighting: "
                         "identity",
                         eilc_estimator_name(t));
    else
        cfg_report_mark(x, at, path, "covariance",
                        "estimator.type %s gives no covariance to weight with; use weighting: "
                        "identity (covariance is the default weighting)",
                        eilc_estimator_name(t));
}

/* The cases; *inherits: some case takes its weighting from ilc. check_cov: report a case's
 * `weighting: covariance` (the estimator gives no covariance). */
static void read_cases(cfg_ctx *x, const yt_node *list, eilc_config *c, bool ilc_wu_ok,
                       bool ilc_lambda_ok, bool check_cov, bool *inherits)
{
    *inherits = false;
    cfg_record_origin(x, "cases", list);
    if (yt_is_null(list) || list->kind != YT_SEQUENCE) {
        cfg_report_value(
            x, list, "cases",
            "expected a list of cases (mappings with keys name, Wu, lambda, weighting, "
            "scale_weights, solver), got %s; leave `cases` out for one case from the "
            "ilc section",
            cfg_kind_desc(list));
        return;
    }
    if (list->n == 0) {
        cfg_report_value(x, list, "cases",
                         "must contain at least one case; leave `cases` out for one case from the "
                         "ilc section");
        return;
    }
    if (list->n > MAX_CASES) {
        cfg_report_value(x, list, "cases", "at most %d cases are allowed", MAX_CASES);
        return;
    }
    size_t n = list->n;
    eilc_case *cases = calloc(n, sizeof *cases);
    const yt_node **name_nodes = calloc(n, sizeof *name_nodes);
    if (!cases || !name_nodes) {
        free(cases);
        free(name_nodes);
        x->nomem = true;
        return;
    }
    /* Free what the defaults put there; from here c->cases is the new list. */
    for (int i = 0; i < c->ncases; i++)
        free(c->cases[i].name);
    free(c->cases);
    c->cases = cases;
    c->ncases = (int)n;

    bool names_ok = true;
    for (size_t i = 0; i < n; i++) {
        const yt_node *item = list->items[i];
        char path[PATH_CAP];
        cfg_item_path(path, "cases", i);
        cases[i] = c->ilc; /* inheritance: what the case leaves out comes from ilc */
        cases[i].name = NULL;
        if (item->kind != YT_MAPPING)
            cfg_report_value(x, item, path,
                             "expected a mapping with keys name, Wu, lambda, weighting, "
                             "scale_weights, solver, got %s",
                             cfg_kind_desc(item));
        cfg_values v; /* nothing found in an item that is not a mapping */
        cfg_read_config_section(x, item->kind == YT_MAPPING ? item : NULL, CFG_S_CASE, c,
                                &cases[i], path, NULL, &v);
        const cfg_value *given = cfg_value_of(&v, "name"), *wu = cfg_value_of(&v, "Wu");
        const cfg_value *lambda = cfg_value_of(&v, "lambda");
        const cfg_value *w = cfg_value_of(&v, "weighting");
        const cfg_value *own = cfg_value_of(&v, "estimator");
        if (own && own->node)
            cfg_read_case_estimator(x, own->node, c, &cases[i], path);
        name_nodes[i] = given->node;
        if (!cases[i].name) {
            if (given->node)
                names_ok = false; /* an invalid name was reported */
            char name[32];
            snprintf(name, sizeof name, "case%zu", i + 1);
            cases[i].name = strdup(name);
            if (!cases[i].name) {
                x->nomem = true;
                break;
            }
        }
        bool wu_ok = wu->node ? wu->ok : ilc_wu_ok;
        bool lambda_ok = lambda->node ? lambda->ok : ilc_lambda_ok;
        if (item->kind == YT_MAPPING && wu_ok && lambda_ok &&
            cases[i].law == EILC_LAW_NORM_OPTIMAL)
            check_weights(x, &cases[i], path, wu->node, lambda->node, item, item->mark, true);
        if (item->kind == YT_MAPPING)
            check_law(x, &cases[i], c, &v, path, item->mark);
        if (item->kind == YT_MAPPING && weights_error(&cases[i])) {
            if (!w->node) {
                *inherits = *inherits || !cases[i].has_estimator; /* else checked with it */
            } else if (check_cov && !cases[i].has_estimator && w->ok &&
                       cases[i].weighting == EILC_WEIGHTING_COVARIANCE) {
                char wpath[PATH_CAP];
                cfg_child_path(wpath, path, "weighting");
                report_no_covariance(x, w->node, w->node->mark, wpath, (eilc_estimator_type)c->estimator.type);
            }
        }
    }
    if (!x->nomem && names_ok)
        check_case_names(x, c, name_nodes, list->items);
    free(name_nodes);
}

void cfg_read_cases(cfg_ctx *x, const yt_node *list, const yt_node *ilc_node, const cfg_values *ilc,
                    eilc_config *c, const yt_node *etype, bool etype_ok, yt_mark root)
{
    const cfg_value *wu = cfg_value_of(ilc, "Wu"), *lambda = cfg_value_of(ilc, "lambda");
    const cfg_value *weighting = cfg_value_of(ilc, "weighting");
    /* oracle, motor_only and none give no covariance for `weighting: covariance` */
    const bool check_cov =
        etype_ok &&
        !eilc_estimator_has((eilc_estimator_type)c->estimator.type, EILC_EST_COVARIANCE);
    bool inherits = false;
    if (list) {
        read_cases(x, list, c, wu->ok, lambda->ok, check_cov, &inherits);
    } else {
        /* One case "default" with the ilc section's values. */
        char *name = c->cases[0].name;
        c->cases[0] = c->ilc;
        c->cases[0].name = name;
        if (wu->ok && lambda->ok && c->ilc.law == EILC_LAW_NORM_OPTIMAL)
            check_weights(x, &c->ilc, "ilc", wu->node, lambda->node, ilc_node, root, false);
        check_law(x, &c->ilc, c, ilc, "ilc", ilc_node ? ilc_node->mark : root);
        inherits = weights_error(&c->ilc);
    }
    if (check_cov && inherits && weighting->ok && c->ilc.weighting == EILC_WEIGHTING_COVARIANCE)
        report_no_covariance(x, weighting->node, etype ? etype->mark : root, "ilc.weighting",
                             (eilc_estimator_type)c->estimator.type);
}
