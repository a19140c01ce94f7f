/*
 * plant.type flexible_joint: its class (plant.h) — its keys, rows into eilc_joint_settings
 * (joint_settings.h) and into the filter's block, their defaults (docs/definition.md §1, the
 * paper's experiment), and its reader: plain keys of the schema, read section by section; the
 * model takes the plant's parameters for what it leaves out. A key of the LTI plant type is
 * named as such in the unknown-key message.
 */
#include "plants/joint/joint_settings.h"
#include "plants/plant.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* The table is laid out by hand, a key a few lines, rather than one field a line. */
/* clang-format off */

/* The physical parameters: plant.KEY, and model.KEY, what the EKF, the linearisation and T
 * assume (the plant's value unless given). X(key, default, unit, range, meaning) */
#define JOINT_PARAMS(X)                                                                            \
    X(Jm, "5.0e-3", "kg m²", R_POSITIVE, "motor inertia")                                          \
    X(Ja, "0.042", "kg m²", R_POSITIVE, "arm inertia (motor side)")                                \
    X(k1, "16.7", "Nm/rad", R_NONNEGATIVE, "linear spring coefficient")                            \
    X(k3, "1.5e4", "Nm/rad³", R_NONNEGATIVE, "cubic spring coefficient")                           \
    X(d, "0.1", "Nm s/rad", R_POSITIVE, "spring damping")                                          \
    X(fv, "6.0e-3", "Nm s/rad", R_NONNEGATIVE, "viscous motor friction")                           \
    X(fc, "0.01", "Nm", R_NONNEGATIVE, "Coulomb friction level")                                   \
    X(mu_k, "0.5", "–", R_UNIT, "kinetic/static friction ratio")                                   \
    X(alpha, "100", "s/rad", R_NONNEGATIVE, "tanh slope of Coulomb friction")                      \
    X(beta, "10", "s/rad", R_NONNEGATIVE, "Stribeck decay")                                        \
    X(arm_length, "1.53", "m", R_POSITIVE, "lever of the accelerometer")                           \
    X(gear_ratio, "220", "–", R_POSITIVE, "motor/arm")

#define AT(field) .base = CFG_IN_PLANT, .offset = offsetof(eilc_joint_settings, field)
#define PLANT_PARAM(k, d, u, r, h)                                                                 \
    {.key = #k, .section = CFG_S_PLANT, AT(plant.k), .type = CFG_DOUBLE, .range = r, .def = d,     \
     .unit = u, .help = h},
#define MODEL_PARAM(k, d, u, r, h)                                                                 \
    {.key = #k, .section = CFG_S_MODEL, AT(model.k), .type = CFG_DOUBLE, .range = r,               \
     .flags = CFG_GROUPED | CFG_INHERITS, .from = offsetof(eilc_joint_settings, plant.k),          \
     .def = "the plant's", .unit = u, .help = h},
/* what the EKF assumes, in the filter's block: Q 1 x 1, R 2 x 2 and P0 4 x 4 diagonal, x0 */
#define FILTER(field) .base = CFG_IN_FILTER, .offset = offsetof(eilc_filter_spec, field)

static const cfg_key joint_keys[] = {
    JOINT_PARAMS(PLANT_PARAM)
    {.key = "process_noise_var", .section = CFG_S_PLANT, AT(process_noise_var),
     .type = CFG_DOUBLE, .range = R_NONNEGATIVE, .def = "1.0e-6", .unit = "Nm²",
     .help = "variance of the torque disturbance w applied to the plant"},
    {.key = "measurement_noise_var", .section = CFG_S_PLANT, AT(measurement_noise_var),
     .type = CFG_LIST, .len = 2, .range = R_NONNEGATIVE, .def = "[1e-4, 1e-4]",
     .unit = "rad², (m/s²)²", .help = "variances of v applied to the plant"},
    {.key = "x0", .section = CFG_S_PLANT, AT(x0), .type = CFG_LIST, .len = 4, .range = R_ANY,
     .def = "[0, 0, 0, 0]", .unit = "rad, rad/s", .help = "plant initial state (qa, qm, qa', qm')"},

    {.key = "kp", .section = CFG_S_CONTROLLER, AT(kp), .type = CFG_DOUBLE,
     .range = R_NONNEGATIVE, .def = "1.0", .unit = "Nm/rad",
     .help = "P gain on the measured motor angle"},

    EILC_PLANT_ESTIMATOR_TYPE_KEY(
        "ekf",
        "what the ILC learns from: the EKF's arm angle; the true arm angle (the best an "
        "estimator could do); the measured motor angle taken for the arm angle (no "
        "accelerometer). `oracle` and `motor_only` linearise along the true "
        "trajectory and need `weighting: identity`; `ukf`, `pf`: [Estimators beyond the "
        "EKF](#estimators-beyond-the-ekf-ukf-pf)"),
    {.key = "Q", .section = CFG_S_ESTIMATOR, FILTER(Q), .type = CFG_DOUBLE,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_NONNEGATIVE, .def = "1.0e-6",
     .unit = "Nm²", .help = "process noise variance the EKF assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, FILTER(R), .type = CFG_LIST, .len = 2,
     .flags = CFG_INDIRECT | CFG_DIAGONAL | CFG_FILTER_KEY, .range = R_POSITIVE,
     .def = "[1e-4, 1e-4]", .unit = "rad², (m/s²)²",
     .help = "measurement noise variances the EKF assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, FILTER(P0), .type = CFG_LIST, .len = 4,
     .flags = CFG_INDIRECT | CFG_DIAGONAL | CFG_FILTER_KEY, .range = R_POSITIVE,
     .def = "[1e-4, 1e-4, 1e-4, 1e-4]", .help = "diagonal of P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, FILTER(x0), .type = CFG_LIST, .len = 4,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_ANY, .def = "[0, 0, 0, 0]",
     .help = "x̂(0\\|−1)"},

    {.key = "`model.*`", .section = CFG_S_MODEL, .type = CFG_NOTE, .def = "the plant's values",
     .allowed = "any physical key of `plant` (Jm … gear_ratio); `model.type` may repeat "
                "`plant.type`",
     .help = "what the EKF, the linearisation and T assume; the trial simulates `plant` ([Model "
             "mismatch](#ablations-and-model-mismatch))"},
    JOINT_PARAMS(MODEL_PARAM)
};
/* clang-format on */

/* The filter's block of the joint's fixed sizes (4 states, 1 noise, 2 measurements), zero; the
 * rows' defaults fill it. */
static eilc_status joint_init(const eilc_plant_config *pc)
{
    return eilc_filter_spec_alloc(pc->filter, 4, 1, 2);
}

static void joint_read(const cfg_reading *r)
{
    cfg_ctx *x = r->x;
    const char *lti_keys[CFG_SECTION_MAX], *plant_keys[CFG_SECTION_MAX];
    const size_t nlti = r->keys_of("lti", CFG_S_PLANT, lti_keys, CFG_SECTION_MAX);
    const size_t nplant = r->keys_of("flexible_joint", CFG_S_PLANT, plant_keys, CFG_SECTION_MAX);
    const cfg_keyhint plant_hint = {NULL, lti_keys, nlti, "is a key of plant.type lti"};
    const cfg_keyhint model_hint = {"plant.type flexible_joint", plant_keys, nplant,
                                    "is a key of plant only (the model is the system the "
                                    "estimator and the ILC assume; their noise is estimator.Q "
                                    "and estimator.R)"};
    cfg_values v;
    r->section(r, CFG_S_PLANT, &plant_hint, &v);
    /* the model: what it leaves out is the plant's */
    for (size_t i = 0; i < sizeof joint_keys / sizeof joint_keys[0]; i++)
        cfg_inherit(&joint_keys[i], r->pc->settings);
    r->section(r, CFG_S_MODEL, &model_hint, &v);
    x->nu = x->nz = 1;
    snprintf(x->nu_src, sizeof x->nu_src, "the flexible joint has one input (nu = 1)");
    snprintf(x->nz_src, sizeof x->nz_src, "the flexible joint has one output z (nz = 1)");
    r->section(r, CFG_S_ESTIMATOR, NULL, &v);
    r->section(r, CFG_S_CONTROLLER, NULL, &v);
}

static int joint_key_dim(const eilc_plant_config *pc, const cfg_key *k, int d)
{
    (void)pc;
    (void)k;
    (void)d;
    return 0; /* no matrix keys */
}

extern const eilc_plant_ops eilc_plant_joint_ops;

const eilc_plant_class eilc_plant_joint = {
    .offers = EILC_CAN_NONLINEAR | EILC_CAN_TRUTH | EILC_CAN_MEASURED,
    .keys = joint_keys,
    .nkeys = sizeof joint_keys / sizeof joint_keys[0],
    .settings_size = sizeof(eilc_joint_settings),
    .init = joint_init,
    .read = joint_read,
    .key_dim = joint_key_dim,
    .ops = &eilc_plant_joint_ops,
};
