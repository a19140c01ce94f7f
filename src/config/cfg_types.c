/*
 * plant.type and estimator.type (cfg_types.h), read first: they decide which keys plant, model
 * and estimator have. An estimator of the other plant type is named as such ("an estimator of
 * plant.type lti"), a near miss is suggested among this plant type's estimators.
 */
#include "config/cfg_types.h"

#include <stdio.h>
#include <string.h>

bool cfg_read_plant_type(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    cfg_record_origin(x, "plant.type", n);
    /* `plugin` is accepted but left out of the unknown-value message, whose text the golden
     * outputs record (tests/golden); the keys table and docs/configuration.md list it */
    if (n->kind == YT_SCALAR && !strcmp(n->text, eilc_plant_type_name(EILC_PLANT_PLUGIN))) {
        c->plant_type = EILC_PLANT_PLUGIN;
        return true;
    }
    const char *names[EILC_PLANT_COUNT];
    int v;
    size_t nn = cfg_plant_names(names);
    for (size_t i = 0; i < nn; i++)
        if (!strcmp(names[i], eilc_plant_type_name(EILC_PLANT_PLUGIN)))
            memmove(&names[i], &names[i + 1], (--nn - i) * sizeof names[0]);
    if (!cfg_read_enum(x, n, "plant.type", names, nn, &v))
        return false;
    c->plant_type = (eilc_plant_type)v;
    return true;
}

/* The first plant type estimator t works on (its "home" for messages). */
static const char *home_of(eilc_estimator_type t)
{
    for (int p = 0; p < EILC_PLANT_COUNT; p++)
        if (eilc_estimator_fits(t, (eilc_plant_type)p))
            return eilc_plant_type_name((eilc_plant_type)p);
    return "unknown";
}

bool cfg_read_estimator_type(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    cfg_record_origin(x, "estimator.type", n);
    eilc_estimator_type allowed[EILC_ESTIMATOR_COUNT];
    const int na = eilc_estimators_of(c->plant_type, allowed, EILC_ESTIMATOR_COUNT);
    const char *names[EILC_ESTIMATOR_COUNT], *pt = eilc_plant_type_name(c->plant_type);
    for (int i = 0; i < na; i++)
        names[i] = eilc_estimator_name(allowed[i]);
    char list[128];
    cfg_join_words(list, sizeof list, names, (size_t)na);
    if (n->kind != YT_SCALAR) {
        cfg_report_value(x, n, "estimator.type", "expected one of %s, got %s", list,
                         cfg_kind_desc(n));
        return false;
    }
    if (yt_is_null(n)) {
        cfg_report_value(x, n, "estimator.type",
                         "a value is required; allowed values: %s (for "
                         "plant.type %s)",
                         list, pt);
        return false;
    }
    for (int i = 0; i < na; i++)
        if (n->len == strlen(names[i]) && strcmp(n->text, names[i]) == 0) {
            c->estimator_type = allowed[i];
            return true;
        }
    for (int t = 0; t < EILC_ESTIMATOR_COUNT; t++) {
        const char *name = eilc_estimator_name((eilc_estimator_type)t);
        if (n->len == strlen(name) && strcmp(n->text, name) == 0) {
            cfg_report_value(x, n, "estimator.type",
                             "an estimator of plant.type %s; allowed values for plant.type %s: %s",
                             home_of((eilc_estimator_type)t), pt, list);
            return false;
        }
    }
    char hint[128];
    cfg_did_you_mean(hint, sizeof hint, n->text, names, (size_t)na);
    cfg_report_value(x, n, "estimator.type",
                     "unknown value%s; allowed values: %s (for plant.type %s)", hint, list, pt);
    return false;
}
