/*
 * The configuration's schema (cfg_schema.h): the table of every key, and what it drives here —
 * reading a section's keys into the configuration and filling the defaults. Defaults are
 * docs/definition.md §1 (the paper's experiment); each is written once, as text, and read as its
 * type when the defaults are filled, so that the keys table shows exactly the value a run uses.
 */
#include "config/cfg_schema.h"

#include "config/cfg_matrix.h"
#include "plants/plugin_load.h"

#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------------------------ */
/* The table                                                                                   */

const cfg_section_info cfg_sections[CFG_NSECTIONS + 1] = {
    [CFG_S_PLANT] = {"plant", "plant", 0},
    [CFG_S_CONTROLLER] = {"controller", "controller", 2},
    [CFG_S_SAMPLING] = {"sampling", "sampling", 3},
    [CFG_S_REFERENCE] = {"reference", "reference", 4},
    [CFG_S_ESTIMATOR] = {"estimator", "estimator", 5},
    [CFG_S_MODEL] = {"model", "model", 1},
    [CFG_S_ILC] = {"ilc", "ilc", 6},
    [CFG_S_MONTECARLO] = {"montecarlo", "montecarlo", 7},
    [CFG_S_CASES] = {"cases", "cases", 8},
    [CFG_S_OUTPUT] = {"output", "output", 9},
    [CFG_S_CASE] = {"cases[]", "a case", 8},
};

const char *const cfg_dim_names[CFG_NDIMS] = {"nx", "nu", "ny", "nz", "nw"};

/* The table is laid out by hand, a key a few lines, rather than one field a line. */
/* clang-format off */
#define JOINT EILC_PLANT_BIT(FLEXIBLE_JOINT)
#define LTI   EILC_PLANT_BIT(LTI)
#define ALL   ((1u << EILC_PLANT_COUNT) - 1u)
#define PLUGIN EILC_PLANT_BIT(PLUGIN)

/* The flexible joint's physical parameters (docs/definition.md §1): plant.KEY, and model.KEY, what
 * the EKF, the linearisation and T assume (the plant's value unless given).
 * X(key, default, unit, range, meaning) */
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

#define PLANT_PARAM(k, d, u, r, h)                                                                 \
    {.key = #k, .section = CFG_S_PLANT, .plants = JOINT, .type = CFG_DOUBLE,                       \
     .offset = offsetof(eilc_config, joint.k), .range = r, .def = d, .unit = u, .help = h},
#define MODEL_PARAM(k, d, u, r, h)                                                                 \
    {.key = #k, .section = CFG_S_MODEL, .plants = JOINT, .type = CFG_DOUBLE,                       \
     .offset = offsetof(eilc_config, model_joint.k), .range = r,                                   \
     .flags = CFG_GROUPED | CFG_INHERITS, .from = offsetof(eilc_config, joint.k),                  \
     .def = "the plant's", .unit = u, .help = h},

/* plant.A ... of plant.type lti, and model.A ..., the model the filter and the ILC use */
#define PLANT_MATRIX(k, r, c, d, h)                                                                \
    {.key = #k, .section = CFG_S_PLANT, .plants = LTI, .type = CFG_MATRIX,                         \
     .offset = offsetof(eilc_config, lti.k), .rdim = r, .cdim = c, .def = d, .help = h},
#define MODEL_MATRIX(k, r, c, d, h)                                                                \
    {.key = #k, .section = CFG_S_MODEL, .plants = LTI, .type = CFG_MATRIX,                         \
     .offset = offsetof(eilc_config, lti_model.k), .rdim = r, .cdim = c, .flags = CFG_GROUPED,     \
     .def = "the plant's", .help = h},

/* The keys of a case; the ilc section has the same ones (but `name`) and gives a case what it
 * leaves out. We comes last in messages but is written after lambda.
 * X(key, the row's other fields) */
#define CASE_KEYS(X)                                                                               \
    X("Wu", .type = CFG_WEIGHT, .offset = offsetof(eilc_case, Wu), .range = R_NONNEGATIVE,         \
      .def = "0.1", .allowed = "≥ 0, or an nu×nu symmetric PSD matrix", .help = "input weight")   \
    X("lambda", .type = CFG_DOUBLE, .offset = offsetof(eilc_case, lambda),                         \
      .range = R_NONNEGATIVE, .def = "1.0", .allowed = "≥ 0; λ > 0 or Wu positive definite",      \
      .help = "step weight λ")                                                                     \
    X("weighting", .type = CFG_ENUM, .offset = offsetof(eilc_case, weighting),                     \
      .names = eilc_weighting_names, .nnames = EILC_WEIGHTING_COUNT, .target = T_WEIGHTING,              \
      .def = "covariance",                                                                         \
      .help = "error weight Σe(t)⁻¹ (20), i.e. 1/P11(t\\|t) for the joint, or We")                 \
    X("scale_weights", .type = CFG_BOOL, .offset = offsetof(eilc_case, scale_weights),             \
      .def = "true", .help = "divide the weights by their value at t = 0 (Section 6)")             \
    X("solver", .type = CFG_ENUM, .offset = offsetof(eilc_case, solver),                           \
      .names = eilc_solver_names, .nnames = EILC_SOLVER_COUNT, .target = T_SOLVER, .def = "lifted",      \
      .help = "see [Solvers](#solvers)")                                                           \
    X("We", .type = CFG_WEIGHT, .offset = offsetof(eilc_case, We), .range = R_POSITIVE,            \
      .after = "lambda", .def = "1", .allowed = "> 0, or an nz×nz symmetric PD matrix",            \
      .help = "the error weight with `weighting: identity`")

/* estimator.type: its values, default and what it means depend on the plant type */
#define ESTIMATOR_TYPE(p, h)                                                                       \
    {.key = "type", .section = CFG_S_ESTIMATOR, .plants = p, .type = CFG_ESTIMATOR_TYPE,           \
     .offset = offsetof(eilc_config, estimator_type), .help = h},

/* a key of some estimator types only: written, hashed and accepted only with them */
#define EST_KEY(k, e, ...)                                                                         \
    {.key = k, .section = CFG_S_ESTIMATOR, .plants = ALL,                                          \
     .estimators = 1u << EILC_ESTIMATOR_##e, __VA_ARGS__},

#define ILC_KEY(k, ...)                                                                            \
    {.key = k, .section = CFG_S_ILC, .plants = ALL, .in_case = true, __VA_ARGS__},
#define CASE_KEY(k, ...)                                                                           \
    {.key = k, .section = CFG_S_CASE, .plants = ALL, .in_case = true, .flags = CFG_GROUPED,        \
     __VA_ARGS__},

const cfg_key cfg_schema[] = {
    /* plant */
    {.key = "type", .section = CFG_S_PLANT, .plants = ALL, .type = CFG_PLANT_TYPE,
     .offset = offsetof(eilc_config, plant_type),
     .help = "the simulated system: the joint of §1, or a linear system ([Linear "
             "plants](#linear-plants-planttype-lti)), or a model in C loaded from a shared "
             "library ([Plugin plants](#plugin-plants-planttype-plugin))"},
    JOINT_PARAMS(PLANT_PARAM)
    {.key = "process_noise_var", .section = CFG_S_PLANT, .plants = JOINT, .type = CFG_DOUBLE,
     .offset = offsetof(eilc_config, process_noise_var), .range = R_NONNEGATIVE, .def = "1.0e-6",
     .unit = "Nm²", .help = "variance of the torque disturbance w applied to the plant"},
    {.key = "measurement_noise_var", .section = CFG_S_PLANT, .plants = JOINT, .type = CFG_LIST,
     .offset = offsetof(eilc_config, measurement_noise_var), .len = 2, .range = R_NONNEGATIVE,
     .def = "[1e-4, 1e-4]", .unit = "rad², (m/s²)²", .help = "variances of v applied to the plant"},
    {.key = "x0", .section = CFG_S_PLANT, .plants = JOINT, .type = CFG_LIST,
     .offset = offsetof(eilc_config, plant_x0), .len = 4, .range = R_ANY, .def = "[0, 0, 0, 0]",
     .unit = "rad, rad/s", .help = "plant initial state (qa, qm, qa', qm')"},
    CFG_LTI_MATRICES(PLANT_MATRIX)
    {.key = "process_noise_cov", .section = CFG_S_PLANT, .plants = LTI, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, lti_process_cov), .range = R_NONNEGATIVE, .rdim = CFG_D_NW,
     .def = "0", .help = "covariance of the process noise w"},
    {.key = "measurement_noise_cov", .section = CFG_S_PLANT, .plants = LTI,
     .type = CFG_SYMMETRIC, .offset = offsetof(eilc_config, lti_meas_cov),
     .range = R_NONNEGATIVE, .rdim = CFG_D_NV, .def = "0",
     .allowed = "ny×ny symmetric PSD matrix, or its diagonal (nz×nz with `estimator.type: none`)",
     .help = "covariance of the measurement noise v (added to z with `estimator.type: none`)"},
    {.key = "x0", .section = CFG_S_PLANT, .plants = LTI, .type = CFG_VECTOR,
     .offset = offsetof(eilc_config, lti_x0), .rdim = CFG_D_NX, .def = "0",
     .help = "initial state"},
    {.key = "library", .section = CFG_S_PLANT, .plants = PLUGIN, .type = CFG_PLUGIN_LIB,
     .offset = offsetof(eilc_config, plugin_library), .def = "required",
     .allowed = "path of a shared library, resolved against the config file's folder",
     .help = "the plugin ([Plugin plants](#plugin-plants-planttype-plugin)): exactly this file "
             "is loaded, no directory is searched"},
    {.key = "params", .section = CFG_S_PLANT, .plants = PLUGIN, .type = CFG_PARAMS,
     .offset = offsetof(eilc_config, plugin_params), .def = "the plugin's defaults",
     .allowed = "mapping of the plugin's parameter names to numbers in their ranges",
     .help = "the simulated plant's parameters"},
    {.key = "process_noise_cov", .section = CFG_S_PLANT, .plants = PLUGIN, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, plugin_process_cov), .range = R_NONNEGATIVE,
     .rdim = CFG_D_NW, .def = "0", .help = "covariance of the process noise w, an argument of f"},
    {.key = "measurement_noise_cov", .section = CFG_S_PLANT, .plants = PLUGIN,
     .type = CFG_SYMMETRIC, .offset = offsetof(eilc_config, plugin_meas_cov),
     .range = R_NONNEGATIVE, .rdim = CFG_D_NY, .def = "0",
     .help = "covariance of the measurement noise v, y = h(x) + v"},
    {.key = "x0", .section = CFG_S_PLANT, .plants = PLUGIN, .type = CFG_VECTOR,
     .offset = offsetof(eilc_config, plugin_x0), .rdim = CFG_D_NX, .def = "0",
     .help = "initial state"},

    /* controller */
    {.key = "kp", .section = CFG_S_CONTROLLER, .plants = JOINT, .type = CFG_DOUBLE,
     .offset = offsetof(eilc_config, kp), .range = R_NONNEGATIVE, .def = "1.0", .unit = "Nm/rad",
     .help = "P gain on the measured motor angle"},
    {.key = "Cy", .section = CFG_S_CONTROLLER, .plants = PLUGIN, .type = CFG_MATRIX,
     .offset = offsetof(eilc_config, ctrl_Cy), .rdim = CFG_D_NZ, .cdim = CFG_D_NY,
     .def = "required", .help = "the measurements compared with the reference: e = r + u − Cy y"},
    {.key = "Kp", .section = CFG_S_CONTROLLER, .plants = PLUGIN, .type = CFG_MATRIX,
     .offset = offsetof(eilc_config, ctrl_Kp), .rdim = CFG_D_NU, .cdim = CFG_D_NZ,
     .def = "required", .allowed = "ntau×nz matrix", .help = "proportional gain: τ = Kp e + …"},
    {.key = "Ki", .section = CFG_S_CONTROLLER, .plants = PLUGIN, .type = CFG_MATRIX,
     .offset = offsetof(eilc_config, ctrl_Ki), .rdim = CFG_D_NU, .cdim = CFG_D_NZ, .def = "0",
     .allowed = "ntau×nz matrix", .help = "integral gain: + Ki s, s(t) = s(t−1) + Ts e(t)"},
    {.key = "Kd", .section = CFG_S_CONTROLLER, .plants = PLUGIN, .type = CFG_MATRIX,
     .offset = offsetof(eilc_config, ctrl_Kd), .rdim = CFG_D_NU, .cdim = CFG_D_NZ, .def = "0",
     .allowed = "ntau×nz matrix", .help = "derivative gain: + Kd (e(t) − e(t−1))/Ts, e(−1) = 0"},
    {.key = "injection", .section = CFG_S_CONTROLLER, .plants = PLUGIN, .type = CFG_ENUM,
     .offset = offsetof(eilc_config, injection), .names = eilc_injection_names,
     .nnames = EILC_INJECTION_COUNT, .target = T_INJECTION, .def = "reference",
     .help = "where the ILC signal u enters: added to the loop's reference (nu = nz) or to the "
             "plant input τ (nu = ntau)"},

    /* sampling */
    {.key = "Ts", .section = CFG_S_SAMPLING, .plants = ALL, .type = CFG_DOUBLE,
     .offset = offsetof(eilc_config, Ts), .range = R_POSITIVE, .def = "1.0e-3", .unit = "s",
     .help = "sample time (explicit Euler)"},
    {.key = "N", .section = CFG_S_SAMPLING, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, N), .lo = 2, .hi = 10000000, .def = "1000",
     .unit = "samples", .help = "trial length"},

    /* reference: the built-in filtered step, or r from a file */
    {.key = "amplitude", .section = CFG_S_REFERENCE, .plants = ALL, .type = CFG_AMPLITUDE,
     .offset = offsetof(eilc_config, amplitude), .flags = CFG_STEP, .def = "0.25", .unit = "rad",
     .allowed = "number, or a list of nz numbers", .help = "step height (per component of z)"},
    {.key = "fir_length", .section = CFG_S_REFERENCE, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, fir_length), .lo = 1, .hi = 10000000, .flags = CFG_STEP,
     .def = "100", .unit = "samples", .allowed = "integer 1 … N", .help = "moving-average length"},
    {.key = "fir_passes", .section = CFG_S_REFERENCE, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, fir_passes), .lo = 0, .hi = 100, .flags = CFG_STEP,
     .def = "4", .help = "number of moving-average passes"},
    {.key = "file", .section = CFG_S_REFERENCE, .plants = ALL, .type = CFG_FILE,
     .offset = offsetof(eilc_config, reference_file), .def = "–", .allowed = "path",
     .help = "read r from a CSV instead: one row per sample (exactly N), one column per "
             "component of z, an optional first line of names; resolved against the config "
             "file's folder; not with amplitude/fir_length/fir_passes"},

    /* estimator */
    ESTIMATOR_TYPE(JOINT,
                   "what the ILC learns from: the EKF's arm angle; the true arm angle (the best an "
                   "estimator could do); the measured motor angle taken for the arm angle (no "
                   "accelerometer). `oracle` and `motor_only` linearise along the true "
                   "trajectory and need `weighting: identity`; `ukf`, `pf`: [Estimators beyond the "
                   "EKF](#estimators-beyond-the-ekf-ukf-pf)")
    {.key = "Q", .section = CFG_S_ESTIMATOR, .plants = JOINT, .type = CFG_DOUBLE,
     .offset = offsetof(eilc_config, est_Q), .range = R_NONNEGATIVE, .def = "1.0e-6",
     .unit = "Nm²", .help = "process noise variance the EKF assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, .plants = JOINT, .type = CFG_LIST,
     .offset = offsetof(eilc_config, est_R), .len = 2, .range = R_POSITIVE,
     .def = "[1e-4, 1e-4]", .unit = "rad², (m/s²)²",
     .help = "measurement noise variances the EKF assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, .plants = JOINT, .type = CFG_LIST,
     .offset = offsetof(eilc_config, est_P0), .len = 4, .range = R_POSITIVE,
     .def = "[1e-4, 1e-4, 1e-4, 1e-4]", .help = "diagonal of P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, .plants = JOINT, .type = CFG_LIST,
     .offset = offsetof(eilc_config, est_x0), .len = 4, .range = R_ANY, .def = "[0, 0, 0, 0]",
     .help = "x̂(0\\|−1)"},
    ESTIMATOR_TYPE(LTI,
                   "`kf` (time-varying Kalman filter from P0), `stationary_kf` (constant gain of "
                   "the filter DARE, solved by the doubling algorithm and checked by its residual "
                   "and the stability of A(I − KCy)), `none` (z is measured directly: the ILC sees "
                   "z + v, the plain norm-optimal ILC of Section 2.1; needs `weighting: identity`); `ukf`, "
                   "`pf`: [Estimators beyond the EKF](#estimators-beyond-the-ekf-ukf-pf)")
    {.key = "Q", .section = CFG_S_ESTIMATOR, .plants = LTI, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, lti_Q), .range = R_NONNEGATIVE, .rdim = CFG_D_NW,
     .def = "`plant.process_noise_cov`", .help = "the process noise covariance the filter assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, .plants = LTI, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, lti_R), .range = R_POSITIVE, .rdim = CFG_D_NY,
     .def = "`plant.measurement_noise_cov`",
     .help = "the measurement noise covariance the filter assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, .plants = LTI, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, lti_P0), .range = R_POSITIVE, .rdim = CFG_D_NX,
     .def = "identity", .help = "P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, .plants = LTI, .type = CFG_VECTOR,
     .offset = offsetof(eilc_config, lti_xhat0), .rdim = CFG_D_NX, .def = "0",
     .help = "x̂(0\\|−1)"},
    ESTIMATOR_TYPE(PLUGIN,
                   "`ekf` (the EKF on the plugin's model, linearised along the estimate), "
                   "`oracle` (the true state; needs `weighting: identity`); `ukf`, `pf`: "
                   "[Estimators beyond the EKF](#estimators-beyond-the-ekf-ukf-pf) on the "
                   "plugin's model")
    {.key = "Q", .section = CFG_S_ESTIMATOR, .plants = PLUGIN, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, plugin_Q), .range = R_NONNEGATIVE, .rdim = CFG_D_NW,
     .def = "`plant.process_noise_cov`", .help = "the process noise covariance the EKF assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, .plants = PLUGIN, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, plugin_R), .range = R_POSITIVE, .rdim = CFG_D_NY,
     .def = "`plant.measurement_noise_cov`",
     .help = "the measurement noise covariance the EKF assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, .plants = PLUGIN, .type = CFG_SYMMETRIC,
     .offset = offsetof(eilc_config, plugin_P0), .range = R_POSITIVE, .rdim = CFG_D_NX,
     .def = "identity", .help = "P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, .plants = PLUGIN, .type = CFG_VECTOR,
     .offset = offsetof(eilc_config, plugin_xhat0), .rdim = CFG_D_NX, .def = "0",
     .help = "x̂(0\\|−1)"},
    {.key = "smoother", .section = CFG_S_ESTIMATOR, .plants = ALL, .type = CFG_ENUM,
     .offset = offsetof(eilc_config, est_params.smoother), .names = eilc_smoother_names,
     .nnames = EILC_SMOOTHER_COUNT, .target = T_SMOOTHER, .flags = CFG_IF_SET | CFG_PER_CASE, .def = "none",
     .allowed = "`none`, `rts` (with `ekf` or `kf`)",
     .help = "`rts`: the ILC uses the Rauch–Tung–Striebel smoothed x̂(t\\|N−1) and its "
             "covariance, and T is linearised along it ([Smoothing](#smoothing-estimatorsmoother))"},
    /* the unscented Kalman filter and the particle filter (docs/estimators.md; docs/definition.md
     * §7, §8) */
    EST_KEY("alpha", UKF, .type = CFG_DOUBLE, .offset = offsetof(eilc_config, est_params.alpha),
            .range = R_POSITIVE, .def = "1",
            .help = "`ukf`: spread α of the sigma points, λ = α²(n + κ) − n")
    EST_KEY("beta", UKF, .type = CFG_DOUBLE, .offset = offsetof(eilc_config, est_params.beta),
            .range = R_NONNEGATIVE, .def = "2",
            .help = "`ukf`: β of the covariance weight of the centre point (2: Gaussian prior)")
    EST_KEY("kappa", UKF, .type = CFG_DOUBLE, .offset = offsetof(eilc_config, est_params.kappa),
            .range = R_ANY, .def = "0", .allowed = "n + κ > 0 (n: the model's states)",
            .help = "`ukf`: κ of the scaled unscented transform")
    EST_KEY("particles", PF, .type = CFG_INTEGER,
            .offset = offsetof(eilc_config, est_params.particles), .lo = 1, .hi = 100000000,
            .def = "1000", .help = "`pf`: number of particles (bounded by the memory check)")
    EST_KEY("resampling", PF, .type = CFG_ENUM,
            .offset = offsetof(eilc_config, est_params.resampling),
            .names = eilc_resampling_names, .nnames = EILC_RESAMPLING_COUNT,
            .target = T_RESAMPLING, .def = "systematic", .help = "`pf`: the resampling scheme")
    EST_KEY("ess_threshold", PF, .type = CFG_DOUBLE,
            .offset = offsetof(eilc_config, est_params.ess_threshold), .range = R_UNIT,
            .def = "0.5",
            .help = "`pf`: resample when the effective sample size < ess_threshold × particles")

    /* model: what the estimator and the ILC assume */
    {.key = "`model.*`", .section = CFG_S_MODEL, .plants = JOINT, .type = CFG_NOTE,
     .def = "the plant's values",
     .allowed = "any physical key of `plant` (Jm … gear_ratio); `model.type` may repeat "
                "`plant.type`",
     .help = "what the EKF, the linearisation and T assume; the trial simulates `plant` ([Model "
             "mismatch](#ablations-and-model-mismatch))"},
    {.key = "`model.A` … `model.Dzr`", .section = CFG_S_MODEL, .plants = LTI, .type = CFG_NOTE,
     .def = "the plant's", .allowed = "as in `plant`; `model.type` may repeat `plant.type`",
     .help = "the model the filter and the ILC use; nx and nw may differ from the plant's"},
    {.key = "type", .section = CFG_S_MODEL, .plants = ALL, .type = CFG_MODEL_TYPE,
     .flags = CFG_UNLISTED | CFG_GROUPED, .def = "`plant.type`",
     .help = "the model is the same kind of system as the plant"},
    JOINT_PARAMS(MODEL_PARAM)
    CFG_LTI_MATRICES(MODEL_MATRIX)
    {.key = "params", .section = CFG_S_MODEL, .plants = PLUGIN, .type = CFG_PARAMS,
     .offset = offsetof(eilc_config, plugin_model_params), .def = "the plant's",
     .allowed = "as `plant.params`",
     .help = "the parameters the EKF, the linearisation and T assume (model mismatch)"},

    /* ilc */
    {.key = "iterations", .section = CFG_S_ILC, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, iterations), .lo = 0, .hi = 1000000, .def = "100",
     .help = "K: trials k = 0..K are run"},
    CASE_KEYS(ILC_KEY)

    /* montecarlo */
    {.key = "runs", .section = CFG_S_MONTECARLO, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, runs), .lo = 1, .hi = 1000000000, .flags = CFG_UNHASHED,
     .def = "100", .help = "Monte Carlo runs"},
    {.key = "seed", .section = CFG_S_MONTECARLO, .plants = ALL, .type = CFG_SEED,
     .offset = offsetof(eilc_config, seed), .lo = 0, .hi = INT64_MAX, .def = "1",
     .help = "seed of every noise stream"},
    {.key = "blas_threads", .section = CFG_S_MONTECARLO, .plants = ALL, .type = CFG_INTEGER,
     .offset = offsetof(eilc_config, blas_threads), .lo = 1, .hi = 1024, .def = "1",
     .help = "OpenBLAS threads of each run (`--blas-threads`); multi-threaded BLAS rounds "
             "differently, so results of different counts are not mixed"},

    /* cases */
    {.key = NULL, .section = CFG_S_CASES, .plants = ALL, .type = CFG_CASES,
     .def = "one case `default`", .allowed = "non-empty list",
     .help = "each item may set `name`, `Wu`, `lambda`, `weighting`, `scale_weights`, `solver`, "
             "`We`, `estimator`; what it leaves out comes from `ilc` (`estimator`: from the "
             "estimator section)"},
    {.key = "name", .section = CFG_S_CASE, .plants = ALL, .type = CFG_NAME, .in_case = true,
     .offset = offsetof(eilc_case, name), .flags = CFG_GROUPED,
     .def = "`case1`, `case2`, … by position", .allowed = "a string of at most 200 bytes",
     .help = "the case's name in the CSV; unique"},
    CASE_KEYS(CASE_KEY)
    {.key = "estimator", .section = CFG_S_CASE, .plants = ALL, .type = CFG_CASE_ESTIMATOR,
     .in_case = true, .offset = offsetof(eilc_case, has_estimator),
     .def = "the `estimator` section's",
     .allowed = "a mapping: `type` (not `none`), `smoother` and that type's keys (`alpha` … `ess_threshold`)",
     .help = "the case's own estimator on the same plant noise (common random numbers); what it "
             "leaves out, and Q, R, P0, x0, are the estimator section's"},

    /* output */
    {.key = "csv", .section = CFG_S_OUTPUT, .plants = ALL, .type = CFG_PATH,
     .offset = offsetof(eilc_config, csv_path), .flags = CFG_UNHASHED,
     .def = "`results/<config name>.csv`", .help = "results file"},
    {.key = "trajectories", .section = CFG_S_OUTPUT, .plants = ALL, .type = CFG_OPT_PATH,
     .offset = offsetof(eilc_config, trajectories_path), .flags = CFG_UNHASHED, .def = "null",
     .help = "per-sample traces of run 0"},
};
/* clang-format on */
const size_t cfg_nschema = sizeof cfg_schema / sizeof cfg_schema[0];

/* ------------------------------------------------------------------------------------------ */
/* Looking keys up                                                                             */

void cfg_key_path(char *out, size_t cap, const cfg_key *k)
{
    const char *sec = cfg_sections[k->section].name;
    if (k->type == CFG_NOTE)
        snprintf(out, cap, "%s", k->key);
    else if (!k->key)
        snprintf(out, cap, "%s", sec);
    else
        snprintf(out, cap, "%s.%s", sec, k->key);
}

bool cfg_key_applies(const cfg_key *k, eilc_plant_type p)
{
    return (unsigned)p < EILC_PLANT_COUNT && (k->plants & (1u << p)) != 0;
}

size_t cfg_section_keys(cfg_section s, eilc_plant_type p, const cfg_key **out, size_t max)
{
    size_t n = 0;
    for (size_t i = 0; i < cfg_nschema && n < max; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section == s && cfg_key_applies(k, p) && k->type != CFG_NOTE &&
            !(k->flags & CFG_UNLISTED))
            out[n++] = k;
    }
    return n;
}

size_t cfg_section_names(cfg_section s, eilc_plant_type p, const char **out, size_t max)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    size_t n = cfg_section_keys(s, p, keys, max < CFG_SECTION_MAX ? max : CFG_SECTION_MAX);
    for (size_t i = 0; i < n; i++)
        out[i] = keys[i]->key;
    return n;
}

const cfg_key *cfg_schema_find(cfg_section s, eilc_plant_type p, const char *key)
{
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section == s && cfg_key_applies(k, p) && k->key && strcmp(k->key, key) == 0)
            return k;
    }
    return NULL;
}

void *cfg_key_ptr(const cfg_key *k, eilc_config *c, eilc_case *kase)
{
    char *base = k->in_case ? (char *)(kase ? kase : &c->ilc) : (char *)c;
    return base + k->offset;
}

const void *cfg_key_cptr(const cfg_key *k, const eilc_config *c, const eilc_case *kase)
{
    const char *base = k->in_case ? (const char *)(kase ? kase : &c->ilc) : (const char *)c;
    return base + k->offset;
}

int cfg_plugin_dim(const eilc_config *c, int d)
{
    const eilc_plugin *p = c->plugin ? c->plugin->d : NULL;
    if (!p)
        return 0;
    switch (d) {
    case CFG_D_NX:
        return p->nx;
    case CFG_D_NU:
        return p->ntau;
    case CFG_D_NZ:
        return p->nz;
    case CFG_D_NW:
        return p->nw;
    default: /* CFG_D_NY, CFG_D_NV */
        return p->ny;
    }
}

int cfg_key_dim(const cfg_key *k, const eilc_config *c, int d)
{
    if (c->plant_type == EILC_PLANT_PLUGIN)
        return cfg_plugin_dim(c, d);
    /* the estimator is sized by the model */
    const eilc_lti_matrices *m = k->section == CFG_S_PLANT ? &c->lti : &c->lti_model;
    switch (d) {
    case CFG_D_NX:
        return m->nx;
    case CFG_D_NU:
        return m->nu;
    case CFG_D_NY:
        return m->ny;
    case CFG_D_NZ:
        return m->nz;
    case CFG_D_NW:
        return m->nw;
    default:
        return cfg_z_measured(c->estimator_type) ? c->lti.nz : c->lti.ny;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Reading a section                                                                           */

static void store_enum(const cfg_key *k, void *p, int v)
{
    switch (k->target) {
    case T_WEIGHTING:
        *(eilc_weighting *)p = (eilc_weighting)v;
        break;
    case T_SOLVER:
        *(eilc_solver *)p = (eilc_solver)v;
        break;
    case T_SMOOTHER:
        *(eilc_smoother *)p = (eilc_smoother)v;
        break;
    case T_RESAMPLING:
        *(eilc_resampling *)p = (eilc_resampling)v;
        break;
    case T_INJECTION:
        *(eilc_injection *)p = (eilc_injection)v;
        break;
    case T_NONE:
        break;
    }
}

/*
 * Wu or We of a case (u: Wu): a number (Wu >= 0, We > 0) or a symmetric matrix, nu x nu PSD
 * (Wu) or nz x nz PD (We), at most EILC_WEIGHT_DIM_MAX. A 1 x 1 matrix is stored as the number.
 */
static bool read_weight(cfg_ctx *x, const yt_node *n, const char *path, bool u, eilc_case *k)
{
    double *scalar = u ? &k->Wu : &k->We;
    int *dim = u ? &k->Wu_dim : &k->We_dim;
    double *mat = u ? k->Wu_mat : k->We_mat;
    const size_t matsize = sizeof k->Wu_mat;
    if (n->kind != YT_SEQUENCE) {
        double v;
        if (!cfg_read_double(x, n, path, u ? R_NONNEGATIVE : R_POSITIVE, &v))
            return false;
        *scalar = v;
        *dim = 0;
        memset(mat, 0, matsize);
        return true;
    }
    const int need = u ? x->nu : x->nz;
    const char *name = u ? "Wu" : "We", *dname = u ? "nu" : "nz";
    if (need > EILC_WEIGHT_DIM_MAX) {
        cfg_report_flow(x, n, path,
                        "a matrix %s needs %s <= %d, but %s = %d (%s); give a number (a multiple "
                        "of the identity)",
                        name, dname, EILC_WEIGHT_DIM_MAX, dname, need, u ? x->nu_src : x->nz_src);
        return false;
    }
    char why[256];
    snprintf(why, sizeof why, "%s, so %s must be a number or %s x %s = %d x %d",
             u ? x->nu_src : x->nz_src, name, dname, dname, need, need);
    double *a;
    int got;
    if (!cfg_read_sym(x, n, path, need, why, u ? CFG_PSD : CFG_PD, &a, &got))
        return false;
    if (got > EILC_WEIGHT_DIM_MAX) {
        cfg_report_flow(x, n, path, "is %d x %d; a matrix %s is at most %d x %d", got, got, name,
                        EILC_WEIGHT_DIM_MAX, EILC_WEIGHT_DIM_MAX);
        free(a);
        return false;
    }
    memset(mat, 0, matsize);
    if (got == 1) {
        *scalar = a[0];
        *dim = 0;
    } else {
        memcpy(mat, a, (size_t)got * (size_t)got * sizeof *a);
        *scalar = 0.0;
        *dim = got;
    }
    free(a);
    return true;
}

/* One key of a type up to CFG_WEIGHT, read and stored at p (kase: for weights). */
static bool read_key(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path, void *p,
                     eilc_case *kase)
{
    switch (k->type) {
    case CFG_DOUBLE:
        return cfg_read_double(x, n, path, k->range, (double *)p);
    case CFG_INTEGER: {
        long long v;
        if (!cfg_read_integer(x, n, path, k->lo, k->hi, &v))
            return false;
        *(long *)p = (long)v;
        return true;
    }
    case CFG_SEED: {
        long long v;
        if (!cfg_read_integer(x, n, path, k->lo, k->hi, &v))
            return false;
        *(uint64_t *)p = (uint64_t)v;
        return true;
    }
    case CFG_LIST: {
        if (n->kind != YT_SEQUENCE) {
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %s", k->len,
                             cfg_kind_desc(n));
            return false;
        }
        if (n->n != (size_t)k->len) {
            cfg_report_value(x, n, path, "expected a list of %d numbers, got %zu", k->len, n->n);
            return false;
        }
        double v[8];
        bool ok = true;
        for (size_t i = 0; i < n->n; i++) {
            char ipath[PATH_CAP];
            cfg_item_path(ipath, path, i);
            ok = cfg_read_double(x, n->items[i], ipath, k->range, &v[i]) && ok;
        }
        if (ok)
            memcpy(p, v, n->n * sizeof v[0]);
        return ok;
    }
    case CFG_BOOL:
        return cfg_read_bool(x, n, path, (bool *)p);
    case CFG_ENUM: {
        int v;
        if (!cfg_read_enum(x, n, path, k->names, k->nnames, &v))
            return false;
        store_enum(k, p, v);
        return true;
    }
    case CFG_NAME:
    case CFG_PATH:
    case CFG_OPT_PATH: {
        char *s;
        cfg_string_kind kind = k->type == CFG_NAME   ? CFG_STR_NAME
                               : k->type == CFG_PATH ? CFG_STR_PATH
                                                     : CFG_STR_OPT_PATH;
        if (!cfg_read_string(x, n, path, kind, &s))
            return false;
        free(*(char **)p);
        *(char **)p = s;
        return true;
    }
    case CFG_WEIGHT:
        return read_weight(x, n, path, k->offset == offsetof(eilc_case, Wu), kase);
    default: /* read by the section's own reader */
        return true;
    }
}

/* A key of the ukf or the pf given with another estimator.type (with an LTI plant's `none` the
 * LTI reader has already said that no estimator key is used). */
static void cfg_report_other_estimator(cfg_ctx *x, const cfg_key *k, const yt_node *n,
                                       const char *path, eilc_estimator_type t)
{
    if (!eilc_estimator_has(t, EILC_EST_FILTER) && !eilc_estimator_fits(t, EILC_PLANT_FLEXIBLE_JOINT))
        return;
    const char *names[EILC_ESTIMATOR_COUNT];
    size_t n_names = 0;
    for (int e = 0; e < EILC_ESTIMATOR_COUNT; e++)
        if (k->estimators & (1u << e))
            names[n_names++] = eilc_estimator_name((eilc_estimator_type)e);
    char list[128];
    cfg_join_words(list, sizeof list, names, n_names);
    cfg_report_flow(x, n, path,
                    "a key of estimator.type %s, not used with estimator.type %s; leave it out "
                    "or set estimator.type: %s",
                    list, eilc_estimator_name(t), names[0]);
}

void cfg_read_section(cfg_ctx *x, const yt_node *map, cfg_section s, eilc_plant_type p,
                      const char *path, eilc_config *c, eilc_case *kase, const cfg_keyhint *h,
                      cfg_values *out)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    const char *names[CFG_SECTION_MAX];
    const size_t n = cfg_section_keys(s, p, keys, CFG_SECTION_MAX);
    out->n = n;
    for (size_t i = 0; i < n; i++) {
        out->v[i] = (cfg_value){keys[i], NULL, true};
        names[i] = keys[i]->key;
    }
    if (!map || yt_is_null(map))
        return;
    if (map->kind != YT_MAPPING) {
        char list[512];
        cfg_join_words(list, sizeof list, names, n);
        cfg_report_value(x, map, path, "expected a mapping with keys %s, got %s", list,
                         cfg_kind_desc(map));
        return;
    }
    const yt_node *values[CFG_SECTION_MAX];
    cfg_check_keys(x, map, path, cfg_sections[s].where, names, n, values, h);
    eilc_case *k = kase ? kase : &c->ilc;
    for (size_t i = 0; i < n; i++) {
        if (!values[i])
            continue;
        char kpath[PATH_CAP];
        cfg_child_path(kpath, path, keys[i]->key);
        out->v[i].node = values[i];
        /* the types were read (and recorded) before the sections */
        if (keys[i]->type != CFG_PLANT_TYPE && keys[i]->type != CFG_ESTIMATOR_TYPE)
            cfg_record_origin(x, kpath, values[i]);
        if (keys[i]->type > CFG_WEIGHT)
            continue; /* its section's reader reads it */
        out->v[i].ok = read_key(x, keys[i], values[i], kpath, cfg_key_ptr(keys[i], c, k), k);
        if (keys[i]->estimators && !(keys[i]->estimators & (1u << c->estimator_type)))
            cfg_report_other_estimator(x, keys[i], values[i], kpath, c->estimator_type);
    }
}

const cfg_value *cfg_value_of(const cfg_values *v, const char *key)
{
    for (size_t i = 0; i < v->n; i++)
        if (strcmp(v->v[i].key->key, key) == 0)
            return &v->v[i];
    return NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Defaults                                                                                    */

char *cfg_default_csv_path(const char *file)
{
    const char *base = file ? strrchr(file, '/') : NULL;
    base = base ? base + 1 : file ? file : "";
    size_t len = strlen(base);
    if (len > 5 && cfg_equal_nocase(base + len - 5, ".yaml"))
        len -= 5;
    else if (len > 4 && cfg_equal_nocase(base + len - 4, ".yml"))
        len -= 4;
    if (len == 0) {
        base = "default";
        len = strlen(base);
    }
    size_t cap = len + sizeof "results/.csv";
    char *s = malloc(cap);
    if (s)
        snprintf(s, cap, "results/%.*s.csv", (int)len, base);
    return s;
}

/* A default as written in the table: the whole text is one number. */
static bool parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && errno == 0;
}

/* "[a, b, ...]" with n numbers. */
static bool parse_list(const char *s, double *v, int n)
{
    if (*s++ != '[')
        return false;
    for (int i = 0; i < n; i++) {
        char *end;
        v[i] = strtod(s, &end);
        if (end == s || *end != (i + 1 < n ? ',' : ']'))
            return false;
        s = end + 1;
    }
    return *s == '\0';
}

void cfg_schema_inherit(cfg_section s, eilc_plant_type p, eilc_config *c)
{
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section == s && cfg_key_applies(k, p) && (k->flags & CFG_INHERITS))
            *(double *)cfg_key_ptr(k, c, NULL) = *(const double *)((const char *)c + k->from);
    }
}

/* Store k's default into c; false if its text does not read as k's type. */
static bool store_default(const cfg_key *k, eilc_config *c)
{
    void *p = cfg_key_ptr(k, c, NULL);
    if (k->flags & CFG_INHERITS) /* filled below, once the keys it inherits are */
        return true;
    switch (k->type) {
    case CFG_DOUBLE:
    case CFG_AMPLITUDE:
    case CFG_WEIGHT: /* a number: the multiple of the identity */
        return parse_double(k->def, (double *)p);
    case CFG_INTEGER:
    case CFG_SEED: {
        char *end;
        errno = 0;
        long long v = strtoll(k->def, &end, 10);
        if (end == k->def || *end != '\0' || errno != 0 || v < k->lo || v > k->hi)
            return false;
        if (k->type == CFG_SEED)
            *(uint64_t *)p = (uint64_t)v;
        else
            *(long *)p = (long)v;
        return true;
    }
    case CFG_LIST:
        return parse_list(k->def, (double *)p, k->len);
    case CFG_BOOL:
        *(bool *)p = strcmp(k->def, "true") == 0;
        return *(bool *)p || strcmp(k->def, "false") == 0;
    case CFG_ENUM:
        for (size_t i = 0; i < k->nnames; i++)
            if (strcmp(k->def, k->names[i]) == 0) {
                store_enum(k, p, (int)i);
                return true;
            }
        return false;
    case CFG_PLANT_TYPE:
        *(eilc_plant_type *)p = (eilc_plant_type)0; /* the registry's first */
        return true;
    case CFG_ESTIMATOR_TYPE: /* the default plant type's first */
        if (cfg_key_applies(k, c->plant_type))
            *(eilc_estimator_type *)p = cfg_default_estimator(c->plant_type);
        return true;
    default: /* matrices: their readers fill them; a file, cases, names and paths: below */
        return true;
    }
}

eilc_status cfg_schema_defaults(eilc_config *c)
{
    for (size_t i = 0; i < cfg_nschema; i++) {
        const cfg_key *k = &cfg_schema[i];
        if (k->section == CFG_S_CASE || k->type == CFG_NOTE || k->type == CFG_MODEL_TYPE)
            continue; /* the cases are copies of the ilc section's values */
        if (!store_default(k, c))
            return EILC_ERR_BUG;
    }
    for (int s = 0; s < CFG_NSECTIONS; s++)
        cfg_schema_inherit((cfg_section)s, c->plant_type, c);
    /* output.csv: results/default.csv without a file; one case "default", the ilc section's */
    c->csv_path = cfg_default_csv_path(NULL);
    c->cases = calloc(1, sizeof *c->cases);
    if (!c->csv_path || !c->cases)
        return EILC_ERR_NOMEM;
    c->ncases = 1;
    c->cases[0] = c->ilc;
    c->cases[0].name = strdup("default");
    return c->cases[0].name ? EILC_OK : EILC_ERR_NOMEM;
}
