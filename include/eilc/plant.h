/**
 * @file plant.h
 * @brief The kinds of plant eilc simulates (the registry of plant.type).
 *
 * One line per plant in EILC_PLANT_LIST: its enumerator and its name in YAML. The plant
 * interface (the table of operations each plant implements) joins it here.
 */
#ifndef EILC_PLANT_H
#define EILC_PLANT_H

/* X(ID, name) */
#define EILC_PLANT_LIST(X)                                                                         \
    X(FLEXIBLE_JOINT, "flexible_joint")                                                            \
    X(LTI, "lti")

typedef enum {
#define EILC_X_PLANT_ENUM(id, name) EILC_PLANT_##id,
    EILC_PLANT_LIST(EILC_X_PLANT_ENUM)
#undef EILC_X_PLANT_ENUM
        EILC_PLANT_COUNT
} eilc_plant_type;

/** The plant type's name as written in YAML ("flexible_joint", "lti"; "unknown" if invalid). */
const char *eilc_plant_type_name(eilc_plant_type t);

#endif
