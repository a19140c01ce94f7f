/*
 * plant.type lti: its class (plant.h) — its keys, rows into eilc_lti_settings (lti_settings.h)
 * and into the filter's block — and its reader: the sections plant, model and estimator of a
 * linear plant, the system S of the paper's eq. (23)-(24), Fig. 1. The sizes nx, nu, ny, nz, nw
 * come from the matrices themselves (read_lti_system), so the matrices are read here rather
 * than one by one by the rows' machinery; their names, sizes and order are the rows'
 * (LTI_MATRICES). Whether the model has a stationary Kalman filter is the prepare step's
 * (est_stationary.c).
 */
#include "plants/lti/lti_settings.h"
#include "plants/plant.h"

#include "schema/cfg_matrix.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The matrices of the system S, eq. (23)-(24): X(name, rows, columns, default, meaning) */
#define LTI_MATRICES(X)                                                                            \
    X(A, CFG_D_NX, CFG_D_NX, "required", "state matrix: x(t+1) = A x + Bu u + Br r + G w")         \
    X(Bu, CFG_D_NX, CFG_D_NU, "required", "how the ILC input u enters")                            \
    X(Br, CFG_D_NX, CFG_D_NZ, "0", "how the reference r enters")                                   \
    X(G, CFG_D_NX, CFG_D_NW, "identity (nw = nx)", "how the process noise w enters")               \
    X(Cy, CFG_D_NY, CFG_D_NX, "required (not with `estimator.type: none`)",                        \
      "measurement matrix: y = Cy x + Dyu u + Dyr r + v")                                          \
    X(Dyu, CFG_D_NY, CFG_D_NU, "0", "feedthrough of u to y")                                       \
    X(Dyr, CFG_D_NY, CFG_D_NZ, "0", "feedthrough of r to y")                                       \
    X(Cz, CFG_D_NZ, CFG_D_NX, "required", "the controlled output: z = Cz x + Dzu u + Dzr r")       \
    X(Dzu, CFG_D_NZ, CFG_D_NU, "0", "feedthrough of u to z")                                       \
    X(Dzr, CFG_D_NZ, CFG_D_NZ, "0", "feedthrough of r to z")

enum {
#define CFG_X_MATRIX_ENUM(name, r, c, d, h) CFG_M_##name,
    LTI_MATRICES(CFG_X_MATRIX_ENUM)
#undef CFG_X_MATRIX_ENUM
        CFG_NMATS
};

/* The table is laid out by hand, a key a few lines, rather than one field a line. */
/* clang-format off */
#define AT(field) .base = CFG_IN_PLANT, .offset = offsetof(eilc_lti_settings, field)
#define FILTER(field) .base = CFG_IN_FILTER, .offset = offsetof(eilc_filter_spec, field)
/* plant.A ..., and model.A ..., the model the filter and the ILC use */
#define PLANT_MATRIX(k, r, c, d, h)                                                                \
    {.key = #k, .section = CFG_S_PLANT, AT(plant.k), .type = CFG_MATRIX, .rdim = r, .cdim = c,     \
     .def = d, .help = h},
#define MODEL_MATRIX(k, r, c, d, h)                                                                \
    {.key = #k, .section = CFG_S_MODEL, AT(model.k), .type = CFG_MATRIX, .rdim = r, .cdim = c,     \
     .flags = CFG_GROUPED, .def = "the plant's", .help = h},

static const cfg_key lti_keys[] = {
    LTI_MATRICES(PLANT_MATRIX)
    {.key = "process_noise_cov", .section = CFG_S_PLANT, AT(process_cov), .type = CFG_SYMMETRIC,
     .range = R_NONNEGATIVE, .rdim = CFG_D_NW, .def = "0",
     .help = "covariance of the process noise w"},
    {.key = "measurement_noise_cov", .section = CFG_S_PLANT, AT(meas_cov),
     .type = CFG_SYMMETRIC, .range = R_NONNEGATIVE, .rdim = CFG_D_NV, .def = "0",
     .allowed = "ny×ny symmetric PSD matrix, or its diagonal (nz×nz with `estimator.type: none`)",
     .help = "covariance of the measurement noise v (added to z with `estimator.type: none`)"},
    {.key = "x0", .section = CFG_S_PLANT, AT(x0), .type = CFG_VECTOR, .rdim = CFG_D_NX,
     .def = "0", .help = "initial state"},

    EILC_PLANT_ESTIMATOR_TYPE_KEY(
        "kf",
        "`kf` (time-varying Kalman filter from P0), `stationary_kf` (constant gain of "
        "the filter DARE, solved by the doubling algorithm and checked by its residual "
        "and the stability of A(I − KCy)), `none` (z is measured directly: the ILC sees "
        "z + v, the plain norm-optimal ILC of Section 2.1; needs `weighting: identity`); `ukf`, "
        "`pf`: [Estimators beyond the EKF](#estimators-beyond-the-ekf-ukf-pf)"),
    {.key = "Q", .section = CFG_S_ESTIMATOR, FILTER(Q), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_NONNEGATIVE, .rdim = CFG_D_NW,
     .def = "`plant.process_noise_cov`", .help = "the process noise covariance the filter assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, FILTER(R), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_POSITIVE, .rdim = CFG_D_NY,
     .def = "`plant.measurement_noise_cov`",
     .help = "the measurement noise covariance the filter assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, FILTER(P0), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_POSITIVE, .rdim = CFG_D_NX, .def = "identity",
     .help = "P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, FILTER(x0), .type = CFG_VECTOR,
     .flags = CFG_FILTER_KEY, .rdim = CFG_D_NX, .def = "0", .help = "x̂(0\\|−1)"},

    {.key = "`model.A` … `model.Dzr`", .section = CFG_S_MODEL, .type = CFG_NOTE,
     .def = "the plant's", .allowed = "as in `plant`; `model.type` may repeat `plant.type`",
     .help = "the model the filter and the ILC use; nx and nw may differ from the plant's"},
    LTI_MATRICES(MODEL_MATRIX)
};
/* clang-format on */

/* x(t+1) = A x + Bu u + Br r + G w,  y = Cy x + Dyu u + Dyr r + v,  z = Cz x + Dzu u + Dzr r:
 * each matrix's key, the dimensions of its rows and columns, and where it is stored */
static const struct {
    const char *key;
    int rdim, cdim;
    size_t slot;
} mat_spec[CFG_NMATS] = {
#define CFG_X_MATRIX_SPEC(name, r, c, d, h) {#name, r, c, offsetof(eilc_lti_matrices, name)},
    LTI_MATRICES(CFG_X_MATRIX_SPEC)
#undef CFG_X_MATRIX_SPEC
};
/* The matrix whose rows (cols false) or columns give each dimension: nx = rows of A, nu =
 * columns of Bu, ny = rows of Cy, nz = rows of Cz, nw = columns of G. */
static const struct {
    int mat;
    bool cols;
} dim_def[CFG_NDIMS] = {
    {CFG_M_A, false}, {CFG_M_Bu, true}, {CFG_M_Cy, false}, {CFG_M_Cz, false}, {CFG_M_G, true}};

/* One system (plant or model) while it is read. */
typedef struct {
    const char *sec;    ///< "plant" or "model"
    const yt_node *map; ///< the section's mapping (NULL: absent)
    cfg_mat m[CFG_NMATS];
    int dim[CFG_NDIMS]; ///< -1: unknown (a matrix is missing or invalid)
    bool bad;           ///< a problem was reported: the system is not built
} lti_sys;

static double **lti_slot(eilc_lti_matrices *s, int k)
{
    return (double **)((char *)s + mat_spec[k].slot);
}

static void lti_sys_free(lti_sys *s)
{
    for (int k = 0; k < CFG_NMATS; k++) {
        free(s->m[k].v);
        s->m[k].v = NULL;
    }
}

static double *copy_doubles(cfg_ctx *x, const double *v, size_t n)
{
    double *d = malloc((n ? n : 1) * sizeof *d);
    if (!d)
        x->nomem = true;
    else if (n)
        memcpy(d, v, n * sizeof *d);
    return d;
}

/* A matrix's name in messages: "Bu" in the plant's own, "plant.Bu" / "model.Bu" (full). */
static void mat_name(char *buf, size_t cap, const lti_sys *s, int k, bool full)
{
    if (full)
        snprintf(buf, cap, "%s.%s", s->m[k].from_plant || !s->map ? "plant" : s->sec,
                 mat_spec[k].key);
    else
        snprintf(buf, cap, "%s", mat_spec[k].key);
}

/* Where dimension d of s comes from: "A is 2 x 2", "G is omitted (the identity, nw = nx = 2)". */
static void dim_source(char *buf, size_t cap, const lti_sys *s, int d, bool full)
{
    char name[64];
    const cfg_mat *m = &s->m[dim_def[d].mat];
    mat_name(name, sizeof name, s, dim_def[d].mat, full);
    if (d == CFG_D_NW && !m->node)
        snprintf(buf, cap, "%s is omitted (the identity, nw = nx = %d)", name, s->dim[CFG_D_NX]);
    else if (d == CFG_D_NY && !m->node)
        snprintf(buf, cap, "%s is omitted (no y, ny = 0)", name);
    else
        snprintf(buf, cap, "%s is %d x %d", name, m->rows, m->cols);
}

/* Rows (cols false) or columns of matrix k against dimension d; false (reported) if not. */
static bool check_dim(cfg_ctx *x, lti_sys *s, int k, bool cols, int d)
{
    const cfg_mat *m = &s->m[k];
    const int have = cols ? m->cols : m->rows, need = s->dim[d];
    if (need < 0 || have == need)
        return true;
    const bool full = strcmp(s->sec, "plant") != 0;
    const char *key = mat_spec[k].key;
    char name[64], src[160], path[PATH_CAP], what[64];
    mat_name(name, sizeof name, s, k, full);
    dim_source(src, sizeof src, s, d, full);
    snprintf(path, sizeof path, "%s.%s", s->sec, key);
    snprintf(what, sizeof what, "%s = %d %s", cfg_dim_names[d], need,
             cols ? cfg_cols_word(need) : cfg_rows_word(need));
    const char *have_word = cols ? cfg_cols_word(have) : cfg_rows_word(have);
    if (!m->from_plant) {
        if (d == CFG_D_NY && need == 0)
            cfg_report_flow(x, m->node, path,
                            "%s without Cy: %s; give Cy (ny = rows of Cy) or leave %s out", key,
                            src, key);
        else
            cfg_report_flow(x, m->node, path, "has %d %s; %s, so %s must have %s", have, have_word,
                            src, name, what);
    } else {
        /* the model inherits the plant's matrix, which does not fit the model's own ones */
        const cfg_mat *cause = &s->m[dim_def[d].mat];
        yt_mark at = cause->node && !cause->from_plant ? cause->node->mark
                     : s->map                          ? s->map->mark
                                                       : m->node->mark;
        char shown[2 * VALUE_SHOWN + 16];
        cfg_show_flow(shown, sizeof shown, m->node);
        cfg_report_mark(x, at, path, shown,
                        "inherited from plant.%s, which has %d %s; %s, so the model's %s must have "
                        "%s: give model.%s",
                        key, have, have_word, src, key, what, key);
    }
    s->bad = true;
    return false;
}

/*
 * Read the matrices of one system: vals[k] is the value given for matrix k (NULL: omitted).
 * The model (p: the plant) takes what it omits from the plant. Sizes: nx = rows of A (square),
 * nu = columns of Bu, ny = rows of Cy (0 without Cy when need_cy is false), nz = rows of Cz,
 * nw = columns of G (nx without G); every matrix is checked against them, and the model's nu,
 * ny, nz against the plant's.
 */
static void read_lti_system(cfg_ctx *x, lti_sys *s, const yt_node *const *vals, const lti_sys *p,
                            bool need_cy)
{
    const bool model = p != NULL;
    for (int d = 0; d < CFG_NDIMS; d++)
        s->dim[d] = -1;
    for (int k = 0; k < CFG_NMATS; k++) {
        cfg_mat *m = &s->m[k];
        char path[PATH_CAP];
        snprintf(path, sizeof path, "%s.%s", s->sec, mat_spec[k].key);
        if (vals[k]) {
            m->node = vals[k];
            m->ok = cfg_read_matrix(x, vals[k], path, m);
            if (!m->ok)
                s->bad = true;
        } else if (model && p->m[k].node && !p->bad) {
            *m = p->m[k];
            m->from_plant = true;
            m->v = copy_doubles(x, p->m[k].v, (size_t)m->rows * (size_t)m->cols);
            if (!m->v)
                m->ok = false;
        }
    }
    if (model && p->bad) {
        s->bad = true; /* reported at the plant; the model cannot be checked against it */
        return;
    }
    if (!model) {
        static const struct {
            int k;
            const char *what;
        } required[] = {
            {CFG_M_A, "the nx x nx state matrix"},
            {CFG_M_Bu, "the nx x nu input matrix"},
            {CFG_M_Cz, "the nz x nx matrix of the controlled output z"},
            {CFG_M_Cy, "the ny x nx matrix of the measured output y; only estimator.type none "
                       "works without it"},
        };
        for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
            if ((required[i].k == CFG_M_Cy && !need_cy) || s->m[required[i].k].node)
                continue;
            char path[PATH_CAP];
            snprintf(path, sizeof path, "plant.%s", mat_spec[required[i].k].key);
            cfg_report_mark(x, s->map->mark, path, NULL, "required for plant.type lti (%s)",
                            required[i].what);
            s->bad = true;
        }
    }

    /* the dimensions */
    cfg_mat *A = &s->m[CFG_M_A];
    if (A->node && A->ok) {
        if (A->rows != A->cols) {
            char path[PATH_CAP];
            snprintf(path, sizeof path, "%s.A", s->sec);
            cfg_report_flow(x, A->node, path, "is %d x %d; A must be square (nx x nx)", A->rows,
                            A->cols);
            s->bad = true;
        } else {
            s->dim[CFG_D_NX] = A->rows;
        }
    }
    for (int d = CFG_D_NU; d < CFG_NDIMS; d++) {
        const cfg_mat *m = &s->m[dim_def[d].mat];
        if (m->node) {
            if (m->ok)
                s->dim[d] = dim_def[d].cols ? m->cols : m->rows;
        } else if (d == CFG_D_NW) {
            s->dim[d] = s->dim[CFG_D_NX];
        } else if (d == CFG_D_NY && !need_cy) {
            s->dim[d] = 0;
        }
    }
    if (model) {
        static const int same[] = {CFG_D_NU, CFG_D_NY, CFG_D_NZ};
        for (size_t i = 0; i < sizeof same / sizeof same[0]; i++) {
            int d = same[i], k = dim_def[d].mat;
            if (s->dim[d] < 0 || p->dim[d] < 0 || s->dim[d] == p->dim[d])
                continue;
            char src[160], path[PATH_CAP];
            dim_source(src, sizeof src, p, d, true);
            snprintf(path, sizeof path, "model.%s", mat_spec[k].key);
            const bool cols = dim_def[d].cols;
            const char *node_text = s->m[k].node ? NULL : "(omitted)";
            if (node_text)
                cfg_report_mark(x, s->map ? s->map->mark : p->m[k].node->mark, path, node_text,
                                "%s is omitted in the model but %s; the model's nu, ny and nz are "
                                "the plant's",
                                mat_spec[k].key, src);
            else
                cfg_report_flow(x, s->m[k].node, path,
                                "has %d %s; %s, so the model's %s must have %s = %d %s too (the "
                                "model's nu, ny and nz are the plant's; only nx and nw may differ)",
                                cols ? s->m[k].cols : s->m[k].rows,
                                cols ? cfg_cols_word(s->m[k].cols) : cfg_rows_word(s->m[k].rows),
                                src, mat_spec[k].key, cfg_dim_names[d], p->dim[d],
                                cols ? cfg_cols_word(p->dim[d]) : cfg_rows_word(p->dim[d]));
            s->dim[d] = -1;
            s->bad = true;
        }
    }
    /* every matrix against them (A's own size is the square check above) */
    for (int k = 0; k < CFG_NMATS; k++) {
        const cfg_mat *m = &s->m[k];
        if (!m->node || !m->ok || k == CFG_M_A)
            continue;
        const int rd = mat_spec[k].rdim, cd = mat_spec[k].cdim;
        const bool rows_define = dim_def[rd].mat == k && !dim_def[rd].cols;
        const bool cols_define = dim_def[cd].mat == k && dim_def[cd].cols;
        if (!rows_define && !check_dim(x, s, k, false, rd))
            continue;
        if (!cols_define)
            check_dim(x, s, k, true, cd);
    }
}

/* Move the system's matrices into out: omitted Br and D matrices zero, an omitted G the
 * identity. False if the system had a problem (out is left empty). */
static bool build_lti(cfg_ctx *x, lti_sys *s, eilc_lti_matrices *out)
{
    if (s->bad)
        return false;
    for (int d = 0; d < CFG_NDIMS; d++)
        if (s->dim[d] < 0)
            return false;
    out->nx = s->dim[CFG_D_NX];
    out->nu = s->dim[CFG_D_NU];
    out->ny = s->dim[CFG_D_NY];
    out->nz = s->dim[CFG_D_NZ];
    out->nw = s->dim[CFG_D_NW];
    for (int k = 0; k < CFG_NMATS; k++) {
        const int r = s->dim[mat_spec[k].rdim], cc = s->dim[mat_spec[k].cdim];
        double **slot = lti_slot(out, k);
        if (r == 0 || cc == 0) {
            *slot = NULL; /* ny = 0: no Cy, Dyu, Dyr */
        } else if (s->m[k].node) {
            *slot = s->m[k].v;
            s->m[k].v = NULL;
        } else {
            *slot = calloc((size_t)r * (size_t)cc, sizeof **slot);
            if (!*slot) {
                x->nomem = true;
                return false;
            }
            if (k == CFG_M_G)
                for (int i = 0; i < r; i++)
                    (*slot)[(size_t)i * (size_t)r + (size_t)i] = 1.0;
        }
    }
    return true;
}

static double *identity(cfg_ctx *x, int n)
{
    double *a = calloc((size_t)n * (size_t)n, sizeof *a);
    if (!a)
        x->nomem = true;
    for (int i = 0; a && i < n; i++)
        a[(size_t)i * (size_t)n + (size_t)i] = 1.0;
    return a;
}

static double *zeros(cfg_ctx *x, size_t n)
{
    double *a = calloc(n ? n : 1, sizeof *a);
    if (!a)
        x->nomem = true;
    return a;
}

/* The plant's noise covariances and initial state, sized by the plant P (v is on z when z is
 * measured directly: none); zero when not given. */
static void read_plant_noise(cfg_ctx *x, eilc_lti_settings *ls, const lti_sys *P,
                             const cfg_values *pv, bool none, const char *ename)
{
    const yt_node *wcov = cfg_value_of(pv, "process_noise_cov")->node;
    const yt_node *vcov = cfg_value_of(pv, "measurement_noise_cov")->node;
    const yt_node *px0 = cfg_value_of(pv, "x0")->node;
    char src[160], why[400];
    int got;
    const int nx = P->bad ? -1 : P->dim[CFG_D_NX], nw = P->bad ? -1 : P->dim[CFG_D_NW];
    const int nv = P->bad ? -1 : none ? P->dim[CFG_D_NZ] : P->dim[CFG_D_NY];
    if (wcov) {
        dim_source(src, sizeof src, P, CFG_D_NW, false);
        snprintf(why, sizeof why, "%s, so process_noise_cov must be nw x nw = %d x %d", src, nw,
                 nw);
        cfg_read_sym(x, wcov, "plant.process_noise_cov", nw, why, CFG_PSD, &ls->process_cov,
                     &got);
    } else if (nw > 0) {
        ls->process_cov = zeros(x, (size_t)nw * (size_t)nw);
    }
    if (vcov) {
        if (none) {
            dim_source(src, sizeof src, P, CFG_D_NZ, false);
            snprintf(why, sizeof why,
                     "with estimator.type %s the noise v is added to z, and %s, so "
                     "measurement_noise_cov must be nz x nz = %d x %d",
                     ename, src, nv, nv);
        } else {
            dim_source(src, sizeof src, P, CFG_D_NY, false);
            snprintf(why, sizeof why, "%s, so measurement_noise_cov must be ny x ny = %d x %d", src,
                     nv, nv);
        }
        cfg_read_sym(x, vcov, "plant.measurement_noise_cov", nv, why, CFG_PSD, &ls->meas_cov,
                     &got);
    } else if (nv > 0) {
        ls->meas_cov = zeros(x, (size_t)nv * (size_t)nv);
    }
    if (px0) {
        dim_source(src, sizeof src, P, CFG_D_NX, false);
        snprintf(why, sizeof why, "%s, so x0 must have nx = %d %s", src, nx, cfg_entries_word(nx));
        cfg_read_vector(x, px0, "plant.x0", nx, why, &ls->x0, &got);
    } else if (nx > 0) {
        ls->x0 = zeros(x, (size_t)nx);
    }
}

/* Without a filter (z measured directly) the filter's block is not used: each of its keys given
 * is refused (the spec's own keys, type and smoother, have their own rules). */
static void refuse_filter_keys(cfg_ctx *x, const cfg_values *ev, const char *ename)
{
    for (size_t i = 0; i < ev->n; i++)
        if (ev->v[i].node && ev->v[i].key->base != CFG_IN_ESTIMATOR) {
            char path[PATH_CAP];
            snprintf(path, sizeof path, "estimator.%s", ev->v[i].key->key);
            cfg_report_flow(x, ev->v[i].node, path,
                            "not used with estimator.type %s (z is measured directly, with "
                            "the noise plant.measurement_noise_cov); leave it out",
                            ename);
        }
}

/* The filter's block estimator.Q, R, P0, x0, sized by the model M: Q and R default to the
 * plant's noise covariances (when the sizes agree), P0 to I, x0 to 0. */
static void read_filter_block(cfg_ctx *x, const cfg_reading *r, const eilc_lti_settings *ls,
                              const lti_sys *P, const lti_sys *M, const cfg_values *pv,
                              const cfg_values *ev)
{
    eilc_filter_spec *f = r->pc->filter;
    const char *ename = eilc_estimator_name((eilc_estimator_type)r->pc->estimator);
    const yt_node *vcov = cfg_value_of(pv, "measurement_noise_cov")->node;
    const yt_node *eq = cfg_value_of(ev, "Q")->node, *er = cfg_value_of(ev, "R")->node;
    const yt_node *ep0 = cfg_value_of(ev, "P0")->node, *ex0 = cfg_value_of(ev, "x0")->node;
    char src[160], why[400];
    int got;
    const int nw = P->bad ? -1 : P->dim[CFG_D_NW];
    const int nxm = M->bad ? -1 : M->dim[CFG_D_NX], nwm = M->bad ? -1 : M->dim[CFG_D_NW];
    const int nym = M->bad ? -1 : M->dim[CFG_D_NY];
    if (eq) {
        dim_source(src, sizeof src, M, CFG_D_NW, true);
        snprintf(why, sizeof why, "%s, so estimator.Q must be nw x nw = %d x %d", src, nwm, nwm);
        cfg_read_sym(x, eq, "estimator.Q", nwm, why, CFG_PSD, &f->Q, &got);
    } else if (nwm >= 0 && nw >= 0) {
        if (nwm != nw)
            cfg_report_mark(x, M->map ? M->map->mark : P->map->mark, "estimator.Q", NULL,
                            "required: the model's nw = %d differs from the plant's nw = %d, so "
                            "Q cannot default to plant.process_noise_cov",
                            nwm, nw);
        else if (ls->process_cov)
            f->Q = copy_doubles(x, ls->process_cov, (size_t)nw * (size_t)nw);
    }
    if (er) {
        dim_source(src, sizeof src, M, CFG_D_NY, true);
        snprintf(why, sizeof why, "%s, so estimator.R must be ny x ny = %d x %d", src, nym, nym);
        cfg_read_sym(x, er, "estimator.R", nym, why, CFG_PD, &f->R, &got);
    } else if (nym > 0 && ls->meas_cov) {
        f->R = copy_doubles(x, ls->meas_cov, (size_t)nym * (size_t)nym);
        if (f->R && r->etype_ok && !cfg_is_positive_definite(x, nym, f->R, NULL) && !x->nomem) {
            char value[2 * VALUE_SHOWN + 16];
            cfg_show_matrix(value, sizeof value, f->R, nym, nym);
            const yt_node *at = vcov ? vcov : r->etype ? r->etype : P->map;
            cfg_report_mark(x, at->mark, "estimator.R", value,
                            "not given, so R is plant.measurement_noise_cov, which is not "
                            "positive definite; estimator.type %s needs R positive definite: "
                            "estimator.R must be given when the plant's measurement noise is "
                            "zero (or singular)",
                            ename);
        }
    }
    if (ep0) {
        dim_source(src, sizeof src, M, CFG_D_NX, true);
        snprintf(why, sizeof why, "%s, so estimator.P0 must be nx x nx = %d x %d", src, nxm, nxm);
        cfg_read_sym(x, ep0, "estimator.P0", nxm, why, CFG_PD, &f->P0, &got);
    } else if (nxm > 0) {
        f->P0 = identity(x, nxm);
    }
    if (ex0) {
        dim_source(src, sizeof src, M, CFG_D_NX, true);
        snprintf(why, sizeof why, "%s, so estimator.x0 must have nx = %d %s", src, nxm,
                 cfg_entries_word(nxm));
        cfg_read_vector(x, ex0, "estimator.x0", nxm, why, &f->x0, &got);
    } else if (nxm > 0) {
        f->x0 = zeros(x, (size_t)nxm);
    }
}

/*
 * The plant, the model and the estimator (their sizes follow the model). Defaults: plant noise
 * covariances and x0 zero; estimator Q = plant.process_noise_cov, R =
 * plant.measurement_noise_cov, P0 = I, x0 = 0.
 */
static void check_controller(cfg_ctx *x, const yt_node *ctl);

static void lti_read(const cfg_reading *r)
{
    cfg_ctx *x = r->x;
    const yt_node *const *sec = r->sec;
    eilc_lti_settings *ls = r->pc->settings;
    eilc_filter_spec *f = r->pc->filter;
    const eilc_estimator_type t = (eilc_estimator_type)r->pc->estimator;
    /* a filter measures y (needs Cy) and has Q, R, P0, x0; without one z is measured */
    const bool filter = eilc_estimator_has(t, EILC_EST_FILTER), none = eilc_plant_direct(t);
    const char *ename = eilc_estimator_name(t);
    lti_sys P, M;
    memset(&P, 0, sizeof P);
    memset(&M, 0, sizeof M);
    P.sec = "plant";
    P.map = sec[CFG_S_PLANT]; /* a mapping: plant.type lti was found in it */
    M.sec = "model";

    const char *joint_keys[CFG_SECTION_MAX], *plant_keys[CFG_SECTION_MAX];
    const size_t njoint = r->keys_of("flexible_joint", CFG_S_PLANT, joint_keys, CFG_SECTION_MAX);
    const size_t nlti = r->keys_of("lti", CFG_S_PLANT, plant_keys, CFG_SECTION_MAX);
    const cfg_keyhint plant_hint = {"plant.type lti", joint_keys, njoint,
                                    "is a key of plant.type flexible_joint"};
    const cfg_keyhint model_hint = {"plant.type lti", plant_keys, nlti,
                                    "is a key of plant only (the model is the system the "
                                    "estimator and the ILC assume; their noise is estimator.Q "
                                    "and estimator.R)"};
    const cfg_keyhint est_hint = {"plant.type lti", NULL, 0, NULL};

    /* the keys of the three sections; their values are read below, sizes first */
    cfg_values pv, mv, ev;
    r->section(r, CFG_S_PLANT, &plant_hint, &pv);
    const yt_node *msec = sec[CFG_S_MODEL];
    if (msec && msec->kind == YT_MAPPING)
        M.map = msec;
    else if (msec && !yt_is_null(msec))
        M.bad = true; /* not a mapping (reported) */
    r->section(r, CFG_S_MODEL, &model_hint, &mv);
    r->section(r, CFG_S_ESTIMATOR, &est_hint, &ev);
    const yt_node *pm[CFG_NMATS], *mm[CFG_NMATS];
    for (int k = 0; k < CFG_NMATS; k++) {
        pm[k] = cfg_value_of(&pv, mat_spec[k].key)->node;
        mm[k] = cfg_value_of(&mv, mat_spec[k].key)->node;
    }

    read_lti_system(x, &P, pm, NULL, filter);
    const bool model_given_bad = M.bad;
    read_lti_system(x, &M, mm, &P, filter);
    M.bad = M.bad || model_given_bad;

    x->nu = P.bad ? -1 : P.dim[CFG_D_NU];
    x->nz = P.bad ? -1 : P.dim[CFG_D_NZ];
    dim_source(x->nu_src, sizeof x->nu_src, &P, CFG_D_NU, true);
    dim_source(x->nz_src, sizeof x->nz_src, &P, CFG_D_NZ, true);

    read_plant_noise(x, ls, &P, &pv, none, ename);
    if (!filter)
        refuse_filter_keys(x, &ev, ename);
    else
        read_filter_block(x, r, ls, &P, &M, &pv, &ev);

    /* last: the model copied the plant's matrices before the plant's are moved */
    build_lti(x, &P, &ls->plant);
    build_lti(x, &M, &ls->model);
    lti_sys_free(&P);
    lti_sys_free(&M);
    /* the filter's block is sized by the model */
    if (filter) {
        f->nx = ls->model.nx;
        f->nw = ls->model.nw;
        f->ny = ls->model.ny;
    }
    check_controller(x, sec[CFG_S_CONTROLLER]);
}

/* The sizes of the matrices: the plant's for plant keys, the model's for the model's (and,
 * through the filter's block, the estimator's); v is on y, or on z when z is measured. */
static int lti_key_dim(const eilc_plant_config *pc, const cfg_key *k, int d)
{
    const eilc_lti_settings *ls = pc->settings;
    const eilc_lti_matrices *m = k->section == CFG_S_PLANT ? &ls->plant : &ls->model;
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
        return eilc_plant_direct((eilc_estimator_type)pc->estimator) ? ls->plant.nz : ls->plant.ny;
    }
}

extern const eilc_plant_ops eilc_plant_lti_ops;

const eilc_plant_class eilc_plant_lti = {
    .offers = EILC_CAN_LINEAR | EILC_CAN_DIRECT,
    .keys = lti_keys,
    .nkeys = sizeof lti_keys / sizeof lti_keys[0],
    .settings_size = sizeof(eilc_lti_settings),
    .read = lti_read,
    .key_dim = lti_key_dim,
    .ops = &eilc_plant_lti_ops,
};

static void check_controller(cfg_ctx *x, const yt_node *ctl)
{
    if (ctl && !yt_is_null(ctl) && !(ctl->kind == YT_MAPPING && ctl->n == 0))
        cfg_report_value(x, ctl, "controller",
                         "not used with plant.type lti: the system S includes any controller "
                         "(write the closed loop in plant.A, Bu, ...); leave the section out");
}
