/* The rules of the estimators' own keys that involve the model, the smoother, and a case's own
 * estimator (cfg_estimators.h). */
#include "config/cfg_estimators.h"

#include "config/cfg_keys.h"
#include "plants/plant.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The estimator's own rule that involves the model (its ops' check, with the model's states):
 * reported at the key at fault, under prefix ("estimator" or "cases[i].estimator"), when that
 * key was given in est. */
static void check_own(cfg_ctx *x, const yt_node *est, const char *prefix, const eilc_config *c,
                      const eilc_estimator_spec *spec)
{
    const eilc_estimator_ops *ops = eilc_estimator_get((eilc_estimator_type)spec->type)->ops;
    char why[512];
    const char *key = ops->check ? ops->check(spec->own.bytes, c->filter.nx, why, sizeof why)
                                 : NULL;
    const yt_node *node = key ? cfg_find_key(est, key) : NULL;
    if (!node)
        return;
    char path[PATH_CAP];
    cfg_child_path(path, prefix, key);
    cfg_report_value(x, node, path, "%s", why);
}

/* smoother rts only with an estimator that has one (the registry's EILC_EST_SMOOTHER): the
 * message names both keys (under prefix: "estimator" or "cases[i].estimator"), the value and the
 * estimators allowed. est: the mapping (the smoother's node, if there, is reported; else the
 * type's: a case that inherits the section's smoother). */
static void check_smoother(cfg_ctx *x, const yt_node *est, const yt_node *etype,
                           const char *prefix, int p, eilc_estimator_type t, eilc_smoother s)
{
    if (s == EILC_SMOOTHER_NONE || eilc_estimator_has(t, EILC_EST_SMOOTHER))
        return;
    eilc_estimator_type all[EILC_ESTIMATOR_COUNT];
    const char *names[EILC_ESTIMATOR_COUNT];
    size_t n = 0;
    const int count = eilc_plant_estimators(p, all, EILC_ESTIMATOR_COUNT);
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
    check_smoother(x, est, etype, "estimator", c->plant_type,
                   (eilc_estimator_type)c->estimator.type, c->estimator.smoother);
    check_own(x, est, "estimator", c, &c->estimator);
}

/* A scratch copy of the filter's block (its sizes, zeroed storage), for the estimator keys a
 * case may not set: read into it, so that their values are checked as the section checks them,
 * and then refused. NULL storage when out of memory. */
static double *scratch_filter(const eilc_config *c, eilc_filter_spec *f)
{
    *f = c->filter;
    const size_t nx = (size_t)f->nx, nw = (size_t)f->nw, ny = (size_t)f->ny;
    double *block = calloc(nw * nw + ny * ny + nx * nx + nx + 1, sizeof *block);
    f->Q = block;
    f->R = block ? block + nw * nw : NULL;
    f->P0 = block ? f->R + ny * ny : NULL;
    f->x0 = block ? f->P0 + nx * nx : NULL;
    return block;
}

void cfg_read_case_estimator(cfg_ctx *x, const yt_node *n, eilc_config *c, eilc_case *k,
                             const char *path)
{
    char epath[PATH_CAP], tpath[PATH_CAP];
    cfg_child_path(epath, path, "estimator");
    cfg_child_path(tpath, epath, "type");
    eilc_estimator_type list[EILC_ESTIMATOR_COUNT];
    const char *names[EILC_ESTIMATOR_COUNT];
    int nnames = 0;
    const int nlist = eilc_plant_estimators(c->plant_type, list, EILC_ESTIMATOR_COUNT);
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
    const eilc_estimator_type section = (eilc_estimator_type)c->estimator.type;
    if (eilc_estimator_has(t, EILC_EST_MEASURED) && !eilc_estimator_has(t, EILC_EST_TRUTH)) {
        cfg_report_value(x, type, tpath,
                         "not a case's estimator: with %s the plant's noise v is added to z "
                         "instead of y, so the case would not see the same noise; set it as "
                         "estimator.type",
                         names[v]);
        return;
    }
    if (eilc_estimator_has(t, EILC_EST_FILTER) && !c->filter.Q) {
        cfg_report_value(x, type, tpath,
                         "a filter needs estimator.Q, R, P0 and x0, which estimator.type %s does "
                         "not have; make the estimator section's type a filter",
                         eilc_estimator_name(section));
        return;
    }
    /* the type's keys, over the section's values (its smoother; its own keys when of the same
     * type, else the type's defaults), read as the section reads them */
    eilc_estimator_spec spec;
    if (eilc_estimator_spec_init(&spec, t) != EILC_OK) {
        x->nomem = true; /* a default that does not read as its type: a bug, reported so */
        return;
    }
    spec.smoother = c->estimator.smoother;
    if (t == section)
        spec.own = c->estimator.own;
    eilc_filter_spec scratch;
    double *block = scratch_filter(c, &scratch);
    if (!block) {
        x->nomem = true;
        return;
    }
    eilc_config shown = *c; /* the filter's keys read into the scratch block */
    shown.filter = scratch;
    cfg_view view = cfg_view_of(&shown, k, &spec);
    view.base[CFG_IN_PLANT] = NULL;
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t nkeys = cfg_section_keys(CFG_S_ESTIMATOR, c->plant_type, keys, CFG_SECTION_MAX);
    cfg_values vals;
    cfg_read_section(x, n, CFG_S_ESTIMATOR, keys, nkeys, epath, &view, NULL,
                     cfg_report_other_estimator, &vals);
    free(block);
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
    check_own(x, n, epath, c, &spec);
    if (ok)
        check_smoother(x, n, type, epath, c->plant_type, t, spec.smoother);
    if (!eilc_estimator_has(t, EILC_EST_COVARIANCE) && k->weighting == EILC_WEIGHTING_COVARIANCE)
        cfg_report_value(x, type, tpath,
                         "estimator.type %s gives no covariance to weight with; give the case "
                         "weighting: identity",
                         names[v]);
    if (!ok)
        return;
    k->has_estimator = true;
    k->estimator = spec;
}
