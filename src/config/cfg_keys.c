/*
 * The keys of a configuration (cfg_keys.h): the table of the keys every plant type has, with
 * the places where a plant type's own rows (its class, plants/) and the estimators' own
 * (their operations, estimators/) stand; the view of a configuration, where its keys were
 * given (eilc_config_origin), the plant's view (eilc_config_plant); the sizes of its matrix
 * keys.
 */
#include "config/cfg_keys.h"

#include "plants/plant.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The table is laid out by hand, a key a few lines, rather than one field a line. */
/* clang-format off */
#define AT(field) .base = CFG_IN_CONFIG, .offset = offsetof(eilc_config, field)

/* The learning laws a row belongs to (cfg_key.laws). */
#define L_NO (1u << EILC_LAW_NORM_OPTIMAL)
#define L_PD (1u << EILC_LAW_PD)
#define L_GR (1u << EILC_LAW_GRADIENT)

/* The keys of a case; the ilc section has the same ones (but `name`) and gives a case what it
 * leaves out. We comes last in messages but is written after lambda; the learning law's keys
 * come after the norm-optimal update's.
 * X(key, flags, the row's other fields) */
#define CASE_KEYS(X)                                                                               \
    X("Wu", 0, .type = CFG_WEIGHT, .offset = offsetof(eilc_case, Wu), .range = R_NONNEGATIVE,         \
      .laws = L_NO, .rdim = CFG_D_NU, .def = "0.1",                                                \
      .allowed = "≥ 0, or an nu×nu symmetric PSD matrix", .help = "input weight")                 \
    X("lambda", 0, .type = CFG_DOUBLE, .offset = offsetof(eilc_case, lambda),                         \
      .range = R_NONNEGATIVE, .laws = L_NO, .def = "1.0",                                          \
      .allowed = "≥ 0; λ > 0 or Wu positive definite", .help = "step weight λ")                   \
    X("weighting", 0, .type = CFG_ENUM, .offset = offsetof(eilc_case, weighting),                     \
      .names = eilc_weighting_names, .nnames = EILC_WEIGHTING_COUNT, .laws = L_NO | L_GR,          \
      .def = "covariance",                                                                         \
      .help = "error weight Σe(t)⁻¹ (20), i.e. 1/P11(t\\|t) for the joint, or We")                 \
    X("scale_weights", 0, .type = CFG_BOOL, .offset = offsetof(eilc_case, scale_weights),             \
      .laws = L_NO | L_GR, .def = "true",                                                          \
      .help = "divide the weights by their value at t = 0 (Section 6)")                            \
    X("solver", 0, .type = CFG_ENUM, .offset = offsetof(eilc_case, solver),                           \
      .names = eilc_solver_names, .nnames = EILC_SOLVER_COUNT, .laws = L_NO | L_GR,                \
      .def = "riccati", .help = "see [Solvers](numerics.md#solvers)")                               \
    X("weight_floor", CFG_IF_SET, .type = CFG_DOUBLE, .offset = offsetof(eilc_case, weight_floor),     \
      .range = R_UNIT, .laws = L_NO | L_GR, .def = "0",                                          \
      .allowed = "[0, 1]; 0: off",                                                                 \
      .help = "covariance weights: each eigenvalue of Σe(t) raised to at least weight_floor · "   \
              "λmax(Σe(0)) before the inversion, a floor for a collapsing covariance "             \
              "([definition.md §3.4](definition.md#34-the-weights))")                              \
    X("We", 0, .type = CFG_WEIGHT, .offset = offsetof(eilc_case, We), .range = R_POSITIVE,            \
      .laws = L_NO | L_GR, .rdim = CFG_D_NZ, .after = "lambda", .def = "1",                        \
      .allowed = "> 0, or an nz×nz symmetric PD matrix",                                           \
      .help = "the error weight with `weighting: identity`")                                       \
    X("law", CFG_IF_SET, .type = CFG_ENUM, .offset = offsetof(eilc_case, law), .names = eilc_law_names,        \
      .nnames = EILC_LAW_COUNT, .def = "norm_optimal",                        \
      .help = "the learning law: the norm-optimal update (33), or the classic PD-type or "         \
              "gradient ILC ([Learning laws](laws.md))")                                           \
    X("kp", 0, .type = CFG_GAIN, .offset = offsetof(eilc_case, kp), .laws = L_PD, .rdim = CFG_D_NU,   \
      .cdim = CFG_D_NZ, .def = "0", .allowed = "a number, or an nu×nz matrix",                     \
      .help = "`pd`: gain on e(t+d)")                                                              \
    X("kd", 0, .type = CFG_GAIN, .offset = offsetof(eilc_case, kd), .laws = L_PD, .rdim = CFG_D_NU,   \
      .cdim = CFG_D_NZ, .def = "0", .allowed = "a number, or an nu×nz matrix",                     \
      .help = "`pd`: gain on e(t+d) − e(t+d−1)")                                                   \
    X("lead", 0, .type = CFG_INTEGER, .offset = offsetof(eilc_case, lead), .laws = L_PD, .lo = 0,     \
      .hi = 10000000, .def = "1", .unit = "samples",                                               \
      .help = "`pd`: the lead d (the plant's relative degree: u(t) first shows in z(t+d))")        \
    X("beta", CFG_REQUIRED, .type = CFG_GAIN, .offset = offsetof(eilc_case, beta), .laws = L_GR,                 \
      .rdim = CFG_D_NU, .cdim = CFG_D_NU, .def = "required",                \
      .allowed = "a number, or an nu×nu matrix",                                                   \
      .help = "`gradient`: the step β of u + β T'We")                                              \
    X("q_filter", 0, .type = CFG_MAPPING, .offset = offsetof(eilc_case, q_filter.enabled),            \
      .sub = CFG_S_QFILTER, .def = "none", .allowed = "a mapping: `cutoff`",                       \
      .help = "the zero-phase Q filter applied to u_{k+1}, any law")                               \
    X("constraints", 0, .type = CFG_MAPPING, .offset = offsetof(eilc_case, has_constraints),          \
      .laws = L_NO, .sub = CFG_S_CONSTRAINTS, .def = "none",                                       \
      .allowed = "a mapping: `u_min`, `u_max`, `du_max`, `z_min`, `z_max`",                        \
      .help = "bounds of the update (a case's mapping replaces the section's) "                    \
              "([Constraints](constraints.md))")

const char *const eilc_bounds_method_names[EILC_BOUNDS_METHOD_COUNT] = {"optimum", "clip"};

/* The keys of the mappings in the ilc section and in a case. */
#define IN_CASE(field) .base = CFG_IN_CASE, .offset = offsetof(eilc_case, field)
#define BOUND_KEY(k, field, dim, rng, u, list, what)                                               \
    {.key = k, .section = CFG_S_CONSTRAINTS, IN_CASE(field), .type = CFG_BOUND, .range = rng,      \
     .rdim = dim, .def = "none", .unit = u, .allowed = list, .help = what}

#define ILC_KEY(k, f, ...)                                                                         \
    {.key = k, .section = CFG_S_ILC, .base = CFG_IN_CASE, .flags = (f), __VA_ARGS__},
#define CASE_KEY(k, f, ...)                                                                        \
    {.key = k, .section = CFG_S_CASE, .base = CFG_IN_CASE, .flags = CFG_GROUPED | (f), __VA_ARGS__},
#define SPLICE(s, what) {.section = s, .type = CFG_SPLICE, .splice = what},

static const cfg_key common_keys[] = {
    /* plant */
    {.key = "type", .section = CFG_S_PLANT, AT(plant_type), .type = CFG_PLANT_TYPE,
     .names = eilc_plant_type_names, .nnames = EILC_PLANT_COUNT, .def = "flexible_joint",
     .help = "the simulated system: the joint of §1, or a linear system ([Linear "
             "plants](#linear-plants-planttype-lti)), or a model in C loaded from a shared "
             "library ([Plugin plants](#plugin-plants-planttype-plugin)), or the scalar "
             "integrator, the smallest plant ([Architecture](architecture.md))"},
    SPLICE(CFG_S_PLANT, CFG_SPLICE_PLANT)

    /* controller */
    SPLICE(CFG_S_CONTROLLER, CFG_SPLICE_PLANT)

    /* sampling */
    {.key = "Ts", .section = CFG_S_SAMPLING, AT(Ts), .type = CFG_DOUBLE, .range = R_POSITIVE,
     .def = "1.0e-3", .unit = "s", .help = "sample time (explicit Euler)"},
    {.key = "N", .section = CFG_S_SAMPLING, AT(N), .type = CFG_INTEGER, .lo = 2, .hi = 10000000,
     .def = "1000", .unit = "samples", .help = "trial length"},

    /* reference: the built-in filtered step, or r from a file */
    {.key = "amplitude", .section = CFG_S_REFERENCE, AT(amplitude), .type = CFG_AMPLITUDE,
     .flags = CFG_STEP, .def = "0.25", .unit = "rad", .allowed = "number, or a list of nz numbers",
     .help = "step height (per component of z)"},
    {.key = "fir_length", .section = CFG_S_REFERENCE, AT(fir_length), .type = CFG_INTEGER,
     .lo = 1, .hi = 10000000, .flags = CFG_STEP, .def = "100", .unit = "samples",
     .allowed = "integer 1 … N", .help = "moving-average length"},
    {.key = "fir_passes", .section = CFG_S_REFERENCE, AT(fir_passes), .type = CFG_INTEGER,
     .lo = 0, .hi = 100, .flags = CFG_STEP, .def = "4", .help = "number of moving-average passes"},
    {.key = "file", .section = CFG_S_REFERENCE, AT(reference_file), .type = CFG_FILE,
     .def = "–", .allowed = "path",
     .help = "read r from a CSV instead: one row per sample (exactly N), one column per "
             "component of z, an optional first line of names; resolved against the config "
             "file's folder; not with amplitude/fir_length/fir_passes"},

    /* estimator: the plant type's estimator.type and filter keys, the smoother, the
     * estimators' own keys */
    SPLICE(CFG_S_ESTIMATOR, CFG_SPLICE_PLANT)
    {.key = "smoother", .section = CFG_S_ESTIMATOR, .base = CFG_IN_ESTIMATOR,
     .offset = offsetof(eilc_estimator_spec, smoother), .type = CFG_ENUM,
     .names = eilc_smoother_names, .nnames = EILC_SMOOTHER_COUNT,
     .flags = CFG_IF_SET | CFG_PER_CASE, .def = "none",
     .allowed = "`none`, `rts` (with `ekf` or `kf`)",
     .help = "`rts`: the ILC uses the Rauch–Tung–Striebel smoothed x̂(t\\|N−1) and its "
             "covariance, and T is linearised along it ([Smoothing](#smoothing-estimatorsmoother))"},
    SPLICE(CFG_S_ESTIMATOR, CFG_SPLICE_ESTIMATORS)

    /* model: what the estimator and the ILC assume */
    SPLICE(CFG_S_MODEL, CFG_SPLICE_PLANT)
    {.key = "type", .section = CFG_S_MODEL, .type = CFG_MODEL_TYPE,
     .flags = CFG_UNLISTED | CFG_GROUPED, .def = "`plant.type`",
     .help = "the model is the same kind of system as the plant"},

    /* ilc */
    {.key = "iterations", .section = CFG_S_ILC, AT(iterations), .type = CFG_INTEGER, .lo = 0,
     .hi = 1000000, .def = "100", .help = "K: trials k = 0..K are run"},
    CASE_KEYS(ILC_KEY)
    BOUND_KEY("u_min", u_min, CFG_D_NU, R_ANY, "u", "a number, or a list of nu",
              "u_min ≤ u_{k+1}(t), t = 0..N−1"),
    BOUND_KEY("u_max", u_max, CFG_D_NU, R_ANY, "u", "a number, or a list of nu",
              "u_{k+1}(t) ≤ u_max"),
    BOUND_KEY("du_max", du_max, CFG_D_NU, R_POSITIVE, "u/s", "> 0: a number, or a list of nu",
              "\\|u_{k+1}(t) − u_{k+1}(t−1)\\| ≤ du_max·Ts, t = 1..N−1"),
    BOUND_KEY("z_min", z_min, CFG_D_NZ, R_ANY, "z", "a number, or a list of nz",
              "z_min ≤ ẑ_k(t) + [T(u_{k+1} − u_k)](t), t = 1..N−1: the predicted output"),
    BOUND_KEY("z_max", z_max, CFG_D_NZ, R_ANY, "z", "a number, or a list of nz",
              "the predicted output ≤ z_max"),
    {.key = "method", .section = CFG_S_CONSTRAINTS, IN_CASE(bounds_method), .type = CFG_ENUM,
     .names = eilc_bounds_method_names, .nnames = EILC_BOUNDS_METHOD_COUNT, .flags = CFG_IF_SET,
     .def = "optimum",
     .help = "`optimum`: the constrained optimum of (33); `clip`: the unconstrained update, "
             "then clipped to the input and rate bounds (a baseline to compare with; no output "
             "bounds)"},
    {.key = "cutoff", .section = CFG_S_QFILTER, IN_CASE(q_filter.cutoff), .type = CFG_DOUBLE,
     .range = R_POSITIVE, .flags = CFG_REQUIRED, .def = "required", .unit = "Hz",
     .help = "corner frequency f_c of each pass: a = exp(−2π f_c Ts)"},

    /* montecarlo */
    {.key = "runs", .section = CFG_S_MONTECARLO, AT(runs), .type = CFG_INTEGER, .lo = 1,
     .hi = 1000000000, .flags = CFG_UNHASHED, .def = "100", .help = "Monte Carlo runs"},
    {.key = "seed", .section = CFG_S_MONTECARLO, AT(seed), .type = CFG_SEED, .lo = 0,
     .hi = INT64_MAX, .def = "1", .help = "seed of every noise stream"},
    {.key = "blas_threads", .section = CFG_S_MONTECARLO, AT(blas_threads), .type = CFG_INTEGER,
     .lo = 1, .hi = 1024, .def = "1",
     .help = "OpenBLAS threads of each run (`--blas-threads`); multi-threaded BLAS rounds "
             "differently, so results of different counts are not mixed"},

    /* cases */
    {.key = NULL, .section = CFG_S_CASES, .type = CFG_CASES, .def = "one case `default`",
     .allowed = "non-empty list",
     .help = "each item may set `name`, the keys of `ilc` but `iterations`, and `estimator`; "
             "what it leaves out comes from `ilc` (`estimator`: from the estimator section; a "
             "case's `constraints` or `q_filter` replaces the section's whole)"},
    {.key = "name", .section = CFG_S_CASE, .base = CFG_IN_CASE, .type = CFG_NAME,
     .offset = offsetof(eilc_case, name), .flags = CFG_GROUPED,
     .def = "`case1`, `case2`, … by position", .allowed = "a string of at most 200 bytes",
     .help = "the case's name in the CSV; unique"},
    CASE_KEYS(CASE_KEY)
    {.key = "estimator", .section = CFG_S_CASE, .base = CFG_IN_CASE, .type = CFG_CASE_ESTIMATOR,
     .offset = offsetof(eilc_case, has_estimator), .def = "the `estimator` section's",
     .allowed = "a mapping: `type` (not `none`), `smoother` and that type's keys (`alpha` … `ess_threshold`)",
     .help = "the case's own estimator on the same plant noise (common random numbers); what it "
             "leaves out, and Q, R, P0, x0, are the estimator section's"},

    /* output */
    {.key = "csv", .section = CFG_S_OUTPUT, AT(csv_path), .type = CFG_PATH,
     .flags = CFG_UNHASHED, .def = "`results/<config name>.csv`", .help = "results file"},
    {.key = "trajectories", .section = CFG_S_OUTPUT, AT(trajectories_path),
     .type = CFG_OPT_PATH, .flags = CFG_UNHASHED, .def = "null",
     .help = "per-sample traces of run 0"},

    /* log: the machine's files, for eilc step and simulate (not a run's numbers: unhashed) */
    {.key = "columns", .section = CFG_S_LOG, AT(log), .type = CFG_LOG_COLUMNS,
     .flags = CFG_UNHASHED, .def = "eilc's names",
     .allowed = "a mapping from eilc's column names to the file's, e.g. `{qm: enc_rad}`",
     .help = "the file's column of each of eilc's log columns (t, u, the measurements, r, tau); "
             "a column eilc does not use is ignored ([definition.md §11.1](definition.md#111-the-trial-log))"},
    {.key = "time_unit", .section = CFG_S_LOG, AT(log.time_unit), .type = CFG_ENUM,
     .names = eilc_log_time_unit_names, .nnames = EILC_LOG_TIME_UNIT_COUNT,
     .flags = CFG_UNHASHED | CFG_IF_SET, .def = "s",
     .help = "the unit of the logs' time column t (and of U_NEXT's)"},
};
/* clang-format on */

/* ------------------------------------------------------------------------------------------ */
/* The rows of a plant type                                                                    */

size_t cfg_rows_of(int p, const cfg_key **out, cfg_row_origin *origin, size_t max)
{
    const eilc_plant_class *cls = eilc_plant_class_of(p);
    size_t n = 0;
#define ADD(k, o)                                                                                  \
    do {                                                                                           \
        if (n < max) {                                                                             \
            if (origin)                                                                            \
                origin[n] = (o);                                                                   \
            out[n++] = (k);                                                                        \
        }                                                                                          \
    } while (0)
    for (size_t i = 0; i < sizeof common_keys / sizeof common_keys[0]; i++) {
        const cfg_key *k = &common_keys[i];
        if (k->type != CFG_SPLICE) {
            ADD(k, CFG_ROW_COMMON);
        } else if (k->splice == CFG_SPLICE_PLANT) {
            for (size_t j = 0; cls && j < cls->nkeys; j++)
                if (cls->keys[j].section == k->section)
                    ADD(&cls->keys[j], CFG_ROW_PLANT);
        } else {
            for (int e = 0; e < EILC_ESTIMATOR_COUNT; e++) {
                const eilc_estimator_ops *ops = eilc_estimator_get((eilc_estimator_type)e)->ops;
                for (size_t j = 0; j < ops->nkeys; j++)
                    ADD(&ops->keys[j], CFG_ROW_ESTIMATOR);
            }
        }
    }
#undef ADD
    return n;
}

size_t cfg_section_keys(cfg_section s, int p, const cfg_key **out, size_t max)
{
    const cfg_key *rows[CFG_ROWS_MAX];
    const size_t nrows = cfg_rows_of(p, rows, NULL, CFG_ROWS_MAX);
    size_t n = 0;
    for (size_t i = 0; i < nrows && n < max; i++)
        if (rows[i]->section == s && rows[i]->type != CFG_NOTE &&
            !(rows[i]->flags & CFG_UNLISTED))
            out[n++] = rows[i];
    return n;
}

size_t cfg_section_names(cfg_section s, int p, const char **out, size_t max)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    size_t n = cfg_section_keys(s, p, keys, max < CFG_SECTION_MAX ? max : CFG_SECTION_MAX);
    for (size_t i = 0; i < n; i++)
        out[i] = keys[i]->key;
    return n;
}

const cfg_key *cfg_schema_find(cfg_section s, int p, const char *key)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t n = cfg_section_keys(s, p, keys, CFG_SECTION_MAX);
    for (size_t i = 0; i < n; i++)
        if (keys[i]->key && strcmp(keys[i]->key, key) == 0)
            return keys[i];
    return NULL;
}

int cfg_plant_index(const char *name)
{
    for (int p = 0; p < EILC_PLANT_COUNT; p++)
        if (strcmp(eilc_plant_type_name(p), name) == 0)
            return p;
    return -1;
}

eilc_estimator_type cfg_default_estimator(int p)
{
    eilc_estimator_type t[EILC_ESTIMATOR_COUNT];
    return eilc_plant_estimators(p, t, EILC_ESTIMATOR_COUNT) > 0 ? t[0] : EILC_ESTIMATOR_COUNT;
}

/* ------------------------------------------------------------------------------------------ */
/* The view                                                                                    */

const char *eilc_config_origin(const eilc_config *c, const char *key)
{
    for (int i = 0; i < c->norigins; i++)
        if (strcmp(c->origins[i].key, key) == 0)
            return c->origins[i].text;
    return NULL;
}

const eilc_estimator_spec *eilc_config_estimator(const eilc_config *cfg, int c)
{
    return c >= 0 && c < cfg->ncases && cfg->cases[c].has_estimator ? &cfg->cases[c].estimator
                                                                    : &cfg->estimator;
}

/* eilc_config_origin for the plant's view */
static const char *origin_of(const void *ctx, const char *key)
{
    return eilc_config_origin(ctx, key);
}

eilc_plant_config eilc_config_plant(const eilc_config *c)
{
    return (eilc_plant_config){.settings = c->plant,
                               .filter = (eilc_filter_spec *)&c->filter,
                               .estimator = c->estimator.type,
                               .Ts = c->Ts,
                               .N = c->N,
                               .origin = origin_of,
                               .origin_ctx = c};
}


/* The sizes of a matrix row: the filter's block's for its keys, else the plant type's. */
static int view_dim(const void *ctx, const cfg_key *k, int d)
{
    const eilc_config *c = ctx;
    if (k->base == CFG_IN_FILTER) {
        switch (d) {
        case CFG_D_NX:
            return c->filter.nx;
        case CFG_D_NW:
            return c->filter.nw;
        default:
            return c->filter.ny;
        }
    }
    const eilc_plant_class *cls = eilc_plant_class_of(c->plant_type);
    const eilc_plant_config pc = eilc_config_plant(c);
    return cls && cls->key_dim ? cls->key_dim(&pc, k, d) : 0;
}

cfg_view cfg_view_of(eilc_config *c, eilc_case *kase, eilc_estimator_spec *est)
{
    eilc_estimator_spec *spec = est ? est : &c->estimator;
    eilc_case *cs = kase ? kase : &c->ilc;
    cfg_view v = {.dim = view_dim, .ctx = c, .estimator = spec->type, .law = cs->law};
    v.base[CFG_IN_CONFIG] = c;
    v.base[CFG_IN_CASE] = cs;
    v.base[CFG_IN_PLANT] = c->plant;
    v.base[CFG_IN_FILTER] = &c->filter;
    v.base[CFG_IN_ESTIMATOR] = spec;
    v.base[CFG_IN_EST_OWN] = spec->own.bytes;
    return v;
}

void cfg_report_other_estimator(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                                int estimator)
{
    const eilc_estimator_type t = (eilc_estimator_type)estimator;
    /* an estimator without a filter and without the truth (an LTI plant's none): its plant's
     * reader says that no estimator key is used */
    if (!eilc_estimator_has(t, EILC_EST_FILTER) && !eilc_estimator_has(t, EILC_EST_TRUTH))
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

/* The law a section of a case's keys is read with: `law` given in map (-1 when its value is
 * not a law's name: then every law's keys are read, and the value is reported as the section
 * is read), else what the case already has (inherited from ilc, or the default). */
static int law_of_map(const yt_node *map, const eilc_case *kase)
{
    const yt_node *n = map && map->kind == YT_MAPPING ? cfg_find_key(map, "law") : NULL;
    if (!n)
        return kase->law;
    for (int l = 0; n->kind == YT_SCALAR && n->text && l < EILC_LAW_COUNT; l++)
        if (strcmp(n->text, eilc_law_name((eilc_law_type)l)) == 0)
            return l;
    return -1;
}

/* The bounds just read into constraints (out: what the mapping held): every lower bound at or
 * below its upper one, component by component (a number stands for every component). */
static void check_bounds(cfg_ctx *x, const cfg_values *out, const cfg_view *v, const char *path)
{
    const cfg_value *method = cfg_value_of(out, "method");
    if (method && method->node && method->ok &&
        *(const int *)cfg_key_ptr(method->key, v) == EILC_BOUNDS_CLIP)
        for (int i = 0; i < 2; i++) {
            const cfg_value *z = cfg_value_of(out, i ? "z_max" : "z_min");
            char kpath[PATH_CAP];
            cfg_child_path(kpath, path, z->key->key);
            if (z->node)
                cfg_report_flow(x, z->node, kpath,
                                "an output bound cannot be met by clipping the input (method: "
                                "clip takes u_min, u_max and du_max); use method: optimum");
        }
    static const char *const pairs[2][2] = {{"u_min", "u_max"}, {"z_min", "z_max"}};
    for (int p = 0; p < 2; p++) {
        const cfg_value *lo = cfg_value_of(out, pairs[p][0]), *hi = cfg_value_of(out, pairs[p][1]);
        if (!lo || !hi || !lo->node || !hi->node || !lo->ok || !hi->ok)
            continue;
        const eilc_bound *a = cfg_key_ptr(lo->key, v), *b = cfg_key_ptr(hi->key, v);
        const int n = a->n > b->n ? a->n : b->n;
        for (int i = 0; i < (n ? n : 1); i++) {
            const double l = a->v[a->n ? i : 0], h = b->v[b->n ? i : 0];
            if (l <= h)
                continue;
            char kpath[PATH_CAP], comp[48] = "";
            cfg_child_path(kpath, path, pairs[p][1]);
            if (n > 0)
                snprintf(comp, sizeof comp, " in component %d", i + 1);
            cfg_report_flow(x, hi->node, kpath, "is below %s%s (%s < %s): no input meets both",
                            pairs[p][0], comp, cfg_num(h), cfg_num(l));
            break;
        }
    }
}

/* The mapping of row k (a CFG_MAPPING) given as n at path: its keys replace what the case had
 * (a case's mapping replaces the section's: every key of it back to its default first), read
 * with the case's view. The row's flag says whether the mapping holds a key; a key marked
 * CFG_REQUIRED must be given in a mapping that holds any. */
static void read_mapping(cfg_ctx *x, const cfg_key *k, const yt_node *n, const eilc_config *c,
                         const char *path, const cfg_view *v)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t nk = cfg_section_keys(k->sub, c->plant_type, keys, CFG_SECTION_MAX);
    for (size_t i = 0; i < nk; i++)
        cfg_store_default(keys[i], cfg_key_ptr(keys[i], v));
    bool *given = cfg_key_ptr(k, v);
    *given = false;
    cfg_values out;
    cfg_read_section(x, n, k->sub, keys, nk, path, v, NULL, cfg_report_other_estimator, &out);
    for (size_t i = 0; i < out.n; i++)
        *given = *given || out.v[i].node != NULL;
    for (size_t i = 0; *given && i < out.n; i++)
        if ((out.v[i].key->flags & CFG_REQUIRED) && !out.v[i].node) {
            char kpath[PATH_CAP];
            cfg_child_path(kpath, path, out.v[i].key->key);
            cfg_report_mark(x, n->mark, kpath, NULL, "required in %s (%s)", path,
                            out.v[i].key->help);
        }
    if (k->sub == CFG_S_CONSTRAINTS)
        check_bounds(x, &out, v, path);
}

void cfg_read_config_section(cfg_ctx *x, const yt_node *map, cfg_section s, eilc_config *c,
                             eilc_case *kase, const char *path, const cfg_keyhint *h,
                             cfg_values *out)
{
    const cfg_key *keys[CFG_SECTION_MAX];
    const size_t n = cfg_section_keys(s, c->plant_type, keys, CFG_SECTION_MAX);
    cfg_view v = cfg_view_of(c, kase, NULL);
    if (s == CFG_S_ILC || s == CFG_S_CASE)
        v.law = law_of_map(map, kase ? kase : &c->ilc);
    cfg_read_section(x, map, s, keys, n, path, &v, h, cfg_report_other_estimator, out);
    /* the mappings within the section, read with what the section set (its law) */
    for (size_t i = 0; i < out->n; i++) {
        const cfg_value *val = &out->v[i];
        if (val->key->type != CFG_MAPPING || !val->node || !val->ok)
            continue;
        char kpath[PATH_CAP];
        cfg_child_path(kpath, path, val->key->key);
        read_mapping(x, val->key, val->node, c, kpath, &v);
    }
}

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
