/**
 * @file estimator.h
 * @brief What the ILC learns from: the registry of estimator.type.
 *
 * One line per estimator in EILC_ESTIMATOR_LIST: its enumerator, its name in YAML, the plant
 * types it works on and what it provides. The order is the order in which messages list the
 * allowed values; the first estimator of a plant type is its default. The estimator interface
 * (the table of operations each estimator implements) joins it here.
 */
#ifndef EILC_ESTIMATOR_H
#define EILC_ESTIMATOR_H

#include <stdbool.h>

#include "eilc/plant.h"

/** What an estimator provides (flags of the registry). */
enum {
    /** runs a filter on the model: needs Q, R, P0, x0 (and a measured y) */
    EILC_EST_FILTER = 1u << 0,
    /** gives the covariance Sigma_e(t) of what the ILC sees: `weighting: covariance` */
    EILC_EST_COVARIANCE = 1u << 1,
    /** that covariance does not depend on the data (a Kalman filter's P(t|t)): the same every
     *  trial of a linear plant, so the lifted solver may factor once */
    EILC_EST_FIXED_COVARIANCE = 1u << 2,
    /** its estimate is the simulated state itself (no estimation): linearise along the truth */
    EILC_EST_TRUTH = 1u << 3,
    /** the ILC sees a measurement of z, not g(x_hat): the plant's measurement of its output
     *  (the joint: the motor encoder taken for the arm angle; an LTI plant: z + v) */
    EILC_EST_MEASURED = 1u << 4
};

#define EILC_PLANT_BIT(id) (1u << EILC_PLANT_##id)

/* X(ID, name, plant types (EILC_PLANT_BIT), flags) */
#define EILC_ESTIMATOR_LIST(X)                                                                     \
    X(EKF, "ekf", EILC_PLANT_BIT(FLEXIBLE_JOINT), EILC_EST_FILTER | EILC_EST_COVARIANCE)           \
    X(KF, "kf", EILC_PLANT_BIT(LTI),                                                               \
      EILC_EST_FILTER | EILC_EST_COVARIANCE | EILC_EST_FIXED_COVARIANCE)                           \
    X(STATIONARY_KF, "stationary_kf", EILC_PLANT_BIT(LTI),                                         \
      EILC_EST_FILTER | EILC_EST_COVARIANCE | EILC_EST_FIXED_COVARIANCE)                           \
    X(NONE, "none", EILC_PLANT_BIT(LTI), EILC_EST_MEASURED)                                        \
    X(ORACLE, "oracle", EILC_PLANT_BIT(FLEXIBLE_JOINT), EILC_EST_TRUTH)                            \
    X(MOTOR_ONLY, "motor_only", EILC_PLANT_BIT(FLEXIBLE_JOINT), EILC_EST_TRUTH | EILC_EST_MEASURED)

typedef enum {
#define EILC_X_EST_ENUM(id, name, plants, flags) EILC_ESTIMATOR_##id,
    EILC_ESTIMATOR_LIST(EILC_X_EST_ENUM)
#undef EILC_X_EST_ENUM
        EILC_ESTIMATOR_COUNT
} eilc_estimator_type;

/** A registry entry. */
typedef struct {
    const char *name; ///< as written in YAML
    unsigned plants;  ///< EILC_PLANT_BIT of each plant type it works on
    unsigned flags;   ///< EILC_EST_*
} eilc_estimator_info;

/** The entry of t (NULL if t is not an estimator). */
const eilc_estimator_info *eilc_estimator_get(eilc_estimator_type t);

/** The estimator's name ("unknown" if t is not an estimator). */
const char *eilc_estimator_name(eilc_estimator_type t);

/** Does estimator t provide flag (EILC_EST_*)? */
bool eilc_estimator_has(eilc_estimator_type t, unsigned flag);

/** Does estimator t work on plant type p? */
bool eilc_estimator_fits(eilc_estimator_type t, eilc_plant_type p);

/** The estimators of plant type p in registry order, into out (at most max); returns the
 *  count. The first is p's default. */
int eilc_estimators_of(eilc_plant_type p, eilc_estimator_type *out, int max);

#endif
