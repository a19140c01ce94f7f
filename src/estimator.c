/* The registry of estimators (estimator.h). */
#include "eilc/estimator.h"

#include <stddef.h>

static const eilc_estimator_info registry[] = {
#define EILC_X_EST_INFO(id, nm, pl, fl) {.name = nm, .plants = pl, .flags = fl},
    EILC_ESTIMATOR_LIST(EILC_X_EST_INFO)
#undef EILC_X_EST_INFO
};

const eilc_estimator_info *eilc_estimator_get(eilc_estimator_type t)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT ? &registry[t] : NULL;
}

const char *eilc_estimator_name(eilc_estimator_type t)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT ? registry[t].name : "unknown";
}

bool eilc_estimator_has(eilc_estimator_type t, unsigned flag)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT && (registry[t].flags & flag) == flag;
}

bool eilc_estimator_fits(eilc_estimator_type t, eilc_plant_type p)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT && (unsigned)p < EILC_PLANT_COUNT &&
           (registry[t].plants & (1u << p)) != 0;
}

int eilc_estimators_of(eilc_plant_type p, eilc_estimator_type *out, int max)
{
    int n = 0;
    for (int t = 0; t < EILC_ESTIMATOR_COUNT && n < max; t++)
        if (eilc_estimator_fits((eilc_estimator_type)t, p))
            out[n++] = (eilc_estimator_type)t;
    return n;
}
