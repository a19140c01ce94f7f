/* The registry of plants (plant.h). */
#include "eilc/plant.h"

static const char *const names[] = {
#define EILC_X_PLANT_NAME(id, name) name,
    EILC_PLANT_LIST(EILC_X_PLANT_NAME)
#undef EILC_X_PLANT_NAME
};

const char *eilc_plant_type_name(eilc_plant_type t)
{
    return (unsigned)t < EILC_PLANT_COUNT ? names[t] : "unknown";
}
