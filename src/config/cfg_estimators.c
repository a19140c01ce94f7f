/* The rules of the ukf's and the pf's keys that involve the model, and a case's own estimator
 * (cfg_estimators.h). */
#include "config/cfg_estimators.h"

#include "config/cfg_schema.h"

#include <stdio.h>
#include <string.h>

/* n + kappa > 0 for the ukf (kappa: its node, reported at path) */
static void check_kappa(cfg_ctx *x, const yt_node *kappa, const char *path, const eilc_config *c,
                        eilc_estimator_type t, double value)
{
    const int n = c->plant_type == EILC_PLANT_LTI      ? c->lti_model.nx
                  : c->plant_type == EILC_PLANT_PLUGIN ? cfg_plugin_dim(c, CFG_D_NX)
                                                       : 4;
    if (t != EILC_ESTIMATOR_UKF || !kappa || n <= 0 || (double)n + value > 0.0)
        return;
    cfg_report_value(x, kappa, path,
                     "the unscented transform needs n + kappa > 0 with n = %d, the model's "
                     "states (n + lambda = alpha^2 (n + kappa) spreads the sigma points)",
                     n);
}

/* smoother rts only with an estimator that has one (the registry's EILC_EST_SMOOTHER): the
 * message names both keys (under prefix: "estimator" or "cases[i].estimator"), the value and the
 * estimators allowed. est: the mapping (the smoother's node, if there, is reported; else the
 * type's: a case that inherits the section's smoother). */
static void check_smoother(cfg_ctx *x, const yt_node *est, const yt_node *etype,
                           const char *prefix, eilc_plant_type p, eilc_estimator_type t,
                           eilc_smoother s)
{
    if (s == EILC_SMOOTHER_NONE || eilc_estimator_has(t, EILC_EST_SMOOTHER))
        return;
    eilc_estimator_type all[EILC_ESTIMATOR_COUNT];
    const char *names[EILC_ESTIMATOR_COUNT];
    size_t n = 0;
    const int count = eilc_estimators_of(p, all, EILC_ESTIMATOR_COUNT);
    for (int i = 0; i < count; i++)
        if (eilc_estimator_has(all[i], EILC_EST_SMOOTHER))
            names[n++] = eilc_estimator_name(all[i]);
    char list[256], where[600] = " (the default)";
    cfg_join_words(list, sizeof list, names, n);
    if (etype && etype->mark.line > 0)
        snprintf(where, sizeof where, " (%s:%d)", etype->mark.origin, etype->mark.line);
    else if (etype)
        snprintf(where, sizeof where, " (%s)", etype->mark.origin);
    const yt_node *node = cfg_find_key(est, "smoother");
    char path[PATH_CAP], where_path[PATH_CAP];
    cfg_child_path(path, prefix, "smoother");
    cfg_child_path(where_path, prefix, node ? "smoother" : "type");
    cfg_report_value(x, node ? node : etype, where_path,
                     "%s.type %s%s has no smoother; %s %s needs %s.type %s%s", prefix,
                     eilc_estimator_name(t), where, path, eilc_smoother_name(s), prefix, list,
                     node ? "" : " (the case inherits estimator.smoother: give it smoother: none)");
}

void cfg_check_estimator_params(cfg_ctx *x, const yt_node *est, const yt_node *etype,
                                const eilc_config *c)
{
    check_smoother(x, est, etype, "estimator", c->plant_type, c->estimator_type,
                   c->est_params.smoother);
    check_kappa(x, cfg_find_key(est, "kappa"), "estimator.kappa", c, c->estimator_type,
                c->est_params.kappa);
}

void cfg_read_case_estimator(cfg_ctx *x, const yt_node *n, const eilc_config *c, eilc_case *k,
                             const char *path)
{
    char epath[PATH_CAP], tpath[PATH_CAP];
    cfg_child_path(epath, path, "estimator");
    cfg_child_path(tpath, epath, "type");
    eilc_estimator_type list[EILC_ESTIMATOR_COUNT];
    const char *names[EILC_ESTIMATOR_COUNT];
    int nnames = 0;
    const int nlist = eilc_estimators_of(c->plant_type, list, EILC_ESTIMATOR_COUNT);
    for (int i = 0; i < nlist; i++)
        names[nnames++] = eilc_estimator_name(list[i]);
    char allowed[256];
    cfg_join_words(allowed, sizeof allowed, names, (size_t)nnames);
    const yt_node *type = n->kind == YT_MAPPING ? cfg_find_key(n, "type") : NULL;
    if (!type) {
        cfg_report_value(x, n, epath,
                         "expected a mapping with the case's estimator.type (one of %s) and its "
                         "keys, got %s",
                         allowed, n->kind == YT_MAPPING ? "no type" : cfg_kind_desc(n));
        return;
    }
    int v;
    cfg_record_origin(x, tpath, type);
    if (!cfg_read_enum(x, type, tpath, names, (size_t)nnames, &v))
        return;
    const eilc_estimator_type t = list[v];
    if (eilc_estimator_has(t, EILC_EST_MEASURED) && !eilc_estimator_has(t, EILC_EST_TRUTH)) {
        cfg_report_value(x, type, tpath,
                         "not a case's estimator: with %s the plant's noise v is added to z "
                         "instead of y, so the case would not see the same noise; set it as "
                         "estimator.type",
                         names[v]);
        return;
    }
    if (c->plant_type == EILC_PLANT_LTI && eilc_estimator_has(t, EILC_EST_FILTER) &&
        !eilc_estimator_has(c->estimator_type, EILC_EST_FILTER)) {
        cfg_report_value(x, type, tpath,
                         "a filter needs estimator.Q, R, P0 and x0, which estimator.type %s does "
                         "not have; make the estimator section's type a filter",
                         eilc_estimator_name(c->estimator_type));
        return;
    }
    /* the type's keys, over the section's values, read as the section reads them */
    eilc_config own = *c;
    own.estimator_type = t;
    cfg_values vals;
    cfg_read_section(x, n, CFG_S_ESTIMATOR, c->plant_type, epath, &own, NULL, NULL, &vals);
    bool ok = true;
    for (size_t i = 0; i < vals.n; i++) {
        const cfg_value *e = &vals.v[i];
        if (!e->node || e->key->type == CFG_ESTIMATOR_TYPE)
            continue;
        ok = ok && e->ok;
        if (!e->key->estimators && !(e->key->flags & CFG_PER_CASE)) {
            char kpath[PATH_CAP];
            cfg_child_path(kpath, epath, e->key->key);
            cfg_report_flow(x, e->node, kpath,
                            "not a key of a case's estimator: what the filter assumes is the "
                            "estimator section's (estimator.%s); a case sets type, smoother and "
                            "the keys of the ukf and the pf",
                            e->key->key);
            ok = false;
        }
    }
    char kpath[PATH_CAP];
    cfg_child_path(kpath, epath, "kappa");
    check_kappa(x, cfg_find_key(n, "kappa"), kpath, c, t, own.est_params.kappa);
    if (ok)
        check_smoother(x, n, type, epath, c->plant_type, t, own.est_params.smoother);
    if (!eilc_estimator_has(t, EILC_EST_COVARIANCE) && k->weighting == EILC_WEIGHTING_COVARIANCE)
        cfg_report_value(x, type, tpath,
                         "estimator.type %s gives no covariance to weight with; give the case "
                         "weighting: identity",
                         names[v]);
    if (!ok)
        return;
    k->has_estimator = true;
    k->estimator_type = t;
    k->est_params = own.est_params;
}
