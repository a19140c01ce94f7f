/*
 * The matrices of the configuration and the LTI plant (config_internal.h): matrices, symmetric
 * (semi)definite matrices and vectors as YAML lists, the weights Wu and We of a case, the
 * plant.type lti sections plant, model and estimator (the sizes nx, nu, ny, nz, nw come from
 * the matrices themselves, read_lti_system), estimator.type and the stationary filter check,
 * and the reference (amplitude list and reference.file). Symmetric matrices are checked with
 * LAPACK through linalg.h (dsyev eigenvalues for semidefinite, dpotrf for definite).
 */
#include "config_internal.h"

#include "eilc/dare.h"
#include "eilc/linalg.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ------------------------------------------------------------------------------------------ */
/* Matrices                                                                                    */

/* A matrix as read: column-major rows x cols values (owned) and where it was written. */
typedef struct {
    const yt_node *node; ///< the value (NULL: not given)
    bool ok;             ///< read without a problem
    bool from_plant;     ///< model: not in the model section, the plant's value is used
    int rows, cols;
    double *v;
} cfg_mat;

static const char *rows_word(int n)
{
    return n == 1 ? "row" : "rows";
}

static const char *cols_word(int n)
{
    return n == 1 ? "column" : "columns";
}

static const char *entries_word(int n)
{
    return n == 1 ? "entry" : "entries";
}

/*
 * A matrix: a list of rows, each a list of numbers (a 1 x 1 matrix may also be a number).
 * Each dimension 1..DIM_MAX. On success m->v holds the values column-major (owned).
 */
static bool read_matrix(cfg_ctx *x, const yt_node *n, const char *path, cfg_mat *m)
{
    static const char what[] = "a matrix: a list of rows, each a list of numbers, e.g. [[1, 0], "
                               "[0, 1]]";
    m->rows = m->cols = 0;
    m->v = NULL;
    if (n->kind == YT_SCALAR) {
        if (yt_is_null(n)) {
            cfg_report_value(x, n, path, "a value is required (%s)", what);
            return false;
        }
        double v;
        if (!cfg_read_double(x, n, path, R_ANY, &v))
            return false;
        if (!(m->v = malloc(sizeof *m->v))) {
            x->nomem = true;
            return false;
        }
        m->v[0] = v;
        m->rows = m->cols = 1;
        return true;
    }
    if (n->kind == YT_MAPPING) {
        cfg_report_value(x, n, path, "expected %s, got a mapping", what);
        return false;
    }
    if (n->n == 0) {
        cfg_report_value(x, n, path, "empty matrix; expected %s (each dimension 1..%d)", what,
                         DIM_MAX);
        return false;
    }
    bool flat = true;
    for (size_t i = 0; i < n->n; i++)
        flat = flat && n->items[i]->kind == YT_SCALAR;
    if (flat) {
        cfg_report_flow(x, n, path,
                        "expected a matrix (a list of rows), got a flat list; write [[a, b]] for a "
                        "row or [[a], [b]] for a column");
        return false;
    }
    if (n->n > DIM_MAX) {
        cfg_report_value(x, n, path, "has %zu rows; each dimension must be 1..%d", n->n, DIM_MAX);
        return false;
    }
    size_t cols = 0, first = 0;
    for (size_t i = 0; i < n->n && cols == 0; i++) {
        const yt_node *r = n->items[i];
        if (r->kind == YT_SEQUENCE && r->n > 0 && r->n <= DIM_MAX) {
            cols = r->n;
            first = i;
        }
    }
    double *v = cols ? calloc(n->n * cols, sizeof *v) : NULL;
    if (cols && !v) {
        x->nomem = true;
        return false;
    }
    bool ok = true;
    for (size_t i = 0; i < n->n; i++) {
        const yt_node *r = n->items[i];
        char rpath[PATH_CAP];
        cfg_item_path(rpath, path, i);
        if (r->kind != YT_SEQUENCE) {
            cfg_report_value(x, r, rpath,
                             "expected a row (a list of numbers), got %s; a matrix is %s",
                             cfg_kind_desc(r), "a list of rows");
            ok = false;
            continue;
        }
        if (r->n == 0) {
            cfg_report_value(x, r, rpath, "empty row; each dimension must be 1..%d", DIM_MAX);
            ok = false;
            continue;
        }
        if (r->n > DIM_MAX) {
            cfg_report_value(x, r, rpath, "has %zu entries; each dimension must be 1..%d", r->n,
                             DIM_MAX);
            ok = false;
            continue;
        }
        if (r->n != cols) {
            cfg_report_flow(x, r, rpath,
                            "has %zu %s, but row %zu has %zu; every row of a matrix has the same "
                            "length",
                            r->n, entries_word((int)r->n), first, cols);
            ok = false;
            continue;
        }
        for (size_t j = 0; j < r->n; j++) {
            char ipath[PATH_CAP];
            cfg_item_path(ipath, rpath, j);
            ok = cfg_read_double(x, r->items[j], ipath, R_ANY, &v[j * n->n + i]) && ok;
        }
    }
    if (!ok) {
        free(v);
        return false;
    }
    m->v = v;
    m->rows = (int)n->n;
    m->cols = (int)cols;
    return true;
}

typedef enum { SYM_PSD, SYM_PD } cfg_definite;

/* Positive definite: Cholesky (LAPACK dpotrf) of a copy succeeds. *pivot: failing column. */
bool cfg_is_positive_definite(cfg_ctx *x, int n, const double *a, int *pivot)
{
    double *t = malloc((size_t)n * (size_t)n * sizeof *t);
    if (!t) {
        x->nomem = true;
        return false;
    }
    memcpy(t, a, (size_t)n * (size_t)n * sizeof *t);
    int col = 0;
    eilc_status st = eilc_dpotrf('L', n, t, n, &col);
    free(t);
    if (pivot)
        *pivot = col;
    return st == EILC_OK;
}

/*
 * A symmetric n x n matrix: a list of rows, a flat list (the diagonal) or, for 1 x 1, a number.
 * dim: the required size (-1: unknown, any size); why: what requires it, e.g. "G is 2 x 3, so
 * Q must be nw x nw = 3 x 3". Checks symmetry (|a_ij - a_ji| <= 1e-12 max|a|; stored exactly
 * symmetric, the mean of the two), the diagonal and semi-/definiteness (eigenvalues >= -1e-12
 * max|a| from LAPACK dsyev; Cholesky by dpotrf). On success *out (owned) holds it, *nout n.
 */
static bool read_sym(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                     cfg_definite def, double **out, int *nout)
{
    *out = NULL;
    const cfg_range range = def == SYM_PD ? R_POSITIVE : R_NONNEGATIVE;
    const char *definite = def == SYM_PD ? "positive definite" : "positive semidefinite";
    if (yt_is_null(n)) {
        cfg_report_value(
            x, n, path,
            "a value is required (a symmetric matrix as a list of rows, its diagonal as "
            "a list of numbers, or a number for a 1 x 1)");
        return false;
    }
    if (n->kind == YT_SCALAR) {
        double v;
        if (!cfg_read_double(x, n, path, range, &v))
            return false;
        if (dim > 1) {
            cfg_report_value(
                x, n, path,
                "is a number; %s: write the matrix (a list of rows) or its diagonal (a "
                "list of %d numbers)",
                why, dim);
            return false;
        }
        if (!(*out = malloc(sizeof **out))) {
            x->nomem = true;
            return false;
        }
        **out = v;
        *nout = 1;
        return true;
    }
    if (n->kind == YT_SEQUENCE && n->n > 0 && n->items[0]->kind == YT_SCALAR) {
        /* a flat list: the diagonal */
        if (n->n > DIM_MAX) {
            cfg_report_value(x, n, path, "has %zu entries; each dimension must be 1..%d", n->n,
                             DIM_MAX);
            return false;
        }
        if (dim >= 0 && n->n != (size_t)dim) {
            cfg_report_flow(x, n, path,
                            "is a diagonal of %zu %s; %s (or its diagonal, a list of %d %s)", n->n,
                            entries_word((int)n->n), why, dim, dim == 1 ? "number" : "numbers");
            return false;
        }
        size_t k = n->n;
        double *a = calloc(k * k, sizeof *a);
        if (!a) {
            x->nomem = true;
            return false;
        }
        bool ok = true;
        for (size_t i = 0; i < k; i++) {
            char ipath[PATH_CAP];
            cfg_item_path(ipath, path, i);
            ok = cfg_read_double(x, n->items[i], ipath, range, &a[i * k + i]) && ok;
        }
        if (!ok) {
            free(a);
            return false;
        }
        *out = a;
        *nout = (int)k;
        return true;
    }
    cfg_mat m;
    if (!read_matrix(x, n, path, &m))
        return false;
    if (m.rows != m.cols || (dim >= 0 && m.rows != dim)) {
        if (dim >= 0)
            cfg_report_flow(x, n, path, "is %d x %d; %s (or its diagonal, a list of %d %s)", m.rows,
                            m.cols, why, dim, dim == 1 ? "number" : "numbers");
        else
            cfg_report_flow(x, n, path, "is %d x %d; must be square", m.rows, m.cols);
        free(m.v);
        return false;
    }
    int k = m.rows;
    double *a = m.v, big = 0.0;
    bool ok = true;
    for (int i = 0; i < k; i++) {
        double d = a[(size_t)i * (size_t)k + (size_t)i];
        if (range == R_POSITIVE ? !(d > 0) : !(d >= 0)) {
            char ipath[PATH_CAP], jpath[PATH_CAP];
            cfg_item_path(ipath, path, (size_t)i);
            cfg_item_path(jpath, ipath, (size_t)i);
            cfg_report_value(x, n->items[i]->items[i], jpath,
                             "must be %s (a diagonal entry of a %s "
                             "matrix)",
                             range == R_POSITIVE ? "> 0" : ">= 0", definite);
            ok = false;
        }
    }
    for (size_t i = 0; i < (size_t)k * (size_t)k; i++)
        big = fabs(a[i]) > big ? fabs(a[i]) : big;
    for (int j = 0; ok && j < k; j++)
        for (int i = j + 1; ok && i < k; i++) {
            double *lo = &a[(size_t)j * (size_t)k + (size_t)i],
                   *up = &a[(size_t)i * (size_t)k + (size_t)j];
            if (fabs(*lo - *up) > 1e-12 * big) {
                cfg_report_flow(
                    x, n, path,
                    "not symmetric: [%d][%d] = %s but [%d][%d] = %s (must be symmetric to "
                    "within 1e-12 of its largest entry)",
                    j, i, cfg_num(*up), i, j, cfg_num(*lo));
                ok = false;
            }
            *lo = *up = 0.5 * (*lo + *up);
        }
    if (ok && def == SYM_PSD && k > 1) {
        double *w = malloc((size_t)k * sizeof *w);
        eilc_status st = w ? eilc_sym_eigenvalues(k, a, w) : EILC_ERR_NOMEM;
        if (st == EILC_ERR_NOMEM) {
            x->nomem = true;
            ok = false;
        } else if (st != EILC_OK) {
            cfg_report_flow(x, n, path, "its eigenvalues could not be computed (LAPACK dsyev: %s)",
                            eilc_strerror(st));
            ok = false;
        } else if (w[0] < -1e-12 * big) {
            cfg_report_flow(x, n, path, "not %s: its smallest eigenvalue is %.3g", definite, w[0]);
            ok = false;
        }
        free(w);
    } else if (ok && def == SYM_PD) {
        int col = 0;
        if (!cfg_is_positive_definite(x, k, a, &col)) {
            if (!x->nomem)
                cfg_report_flow(x, n, path,
                                "not %s (its leading %d x %d block is not; Cholesky fails there)",
                                definite, col, col);
            ok = false;
        }
    }
    if (!ok) {
        free(a);
        return false;
    }
    *out = a;
    *nout = k;
    return true;
}

/* A vector of dim numbers (a number when dim is 1); why: what requires dim. */
static bool read_vector(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                        double **out, int *nout)
{
    *out = NULL;
    if (yt_is_null(n)) {
        cfg_report_value(x, n, path, "a value is required (a list of numbers)");
        return false;
    }
    if (n->kind == YT_SCALAR && dim <= 1) {
        double v;
        if (!cfg_read_double(x, n, path, R_ANY, &v))
            return false;
        if (!(*out = malloc(sizeof **out))) {
            x->nomem = true;
            return false;
        }
        **out = v;
        *nout = 1;
        return true;
    }
    if (n->kind != YT_SEQUENCE) {
        cfg_report_value(x, n, path, "expected a list of %s numbers, got %s",
                         dim >= 0 ? cfg_num(dim) : "nx", cfg_kind_desc(n));
        return false;
    }
    if (n->n == 0 || n->n > DIM_MAX) {
        cfg_report_value(x, n, path, "has %zu entries; each dimension must be 1..%d", n->n,
                         DIM_MAX);
        return false;
    }
    if (dim >= 0 && n->n != (size_t)dim) {
        cfg_report_flow(x, n, path, "has %zu %s; %s", n->n, entries_word((int)n->n), why);
        return false;
    }
    double *v = calloc(n->n, sizeof *v);
    if (!v) {
        x->nomem = true;
        return false;
    }
    bool ok = true;
    for (size_t i = 0; i < n->n; i++) {
        char ipath[PATH_CAP];
        cfg_item_path(ipath, path, i);
        ok = cfg_read_double(x, n->items[i], ipath, R_ANY, &v[i]) && ok;
    }
    if (!ok) {
        free(v);
        return false;
    }
    *out = v;
    *nout = (int)n->n;
    return true;
}

/*
 * Wu or We of a case (u: Wu): a number (Wu >= 0, We > 0) or a symmetric matrix, nu x nu PSD
 * (Wu) or nz x nz PD (We), at most EILC_WEIGHT_DIM_MAX. A 1 x 1 matrix is stored as the number.
 */
bool cfg_read_weight(cfg_ctx *x, const yt_node *n, const char *path, bool u, eilc_case *k)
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
    if (!read_sym(x, n, path, need, why, u ? SYM_PSD : SYM_PD, &a, &got))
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

/* ------------------------------------------------------------------------------------------ */
/* The LTI plant and its model (issue 6; the system S of the paper's eq. (23)-(24), Fig. 1)    */

/* x(t+1) = A x + Bu u + Br r + G w,  y = Cy x + Dyu u + Dyr r + v,  z = Cz x + Dzu u + Dzr r */
const cfg_matrix_spec cfg_mat_spec[NMATS] = {
    {"A", D_NX, D_NX},   {"Bu", D_NX, D_NU},  {"Br", D_NX, D_NZ},  {"G", D_NX, D_NW},
    {"Cy", D_NY, D_NX},  {"Dyu", D_NY, D_NU}, {"Dyr", D_NY, D_NZ}, {"Cz", D_NZ, D_NX},
    {"Dzu", D_NZ, D_NU}, {"Dzr", D_NZ, D_NZ}};
static const char *const dim_names[NDIMS] = {"nx", "nu", "ny", "nz", "nw"};
/* The matrix whose rows (cols false) or columns give each dimension: nx = rows of A, nu =
 * columns of Bu, ny = rows of Cy, nz = rows of Cz, nw = columns of G. */
static const struct {
    int mat;
    bool cols;
} dim_def[NDIMS] = {{M_A, false}, {M_BU, true}, {M_CY, false}, {M_CZ, false}, {M_G, true}};

const char *const cfg_lti_plant_keys[] = {"type",
                                          "A",
                                          "Bu",
                                          "Br",
                                          "G",
                                          "Cy",
                                          "Dyu",
                                          "Dyr",
                                          "Cz",
                                          "Dzu",
                                          "Dzr",
                                          "process_noise_cov",
                                          "measurement_noise_cov",
                                          "x0"};
static const char *const lti_model_keys[NMATS] = {"A",   "Bu",  "Br", "G",   "Cy",
                                                  "Dyu", "Dyr", "Cz", "Dzu", "Dzr"};
static const char *const lti_estimator_keys[] = {"type", "Q", "R", "P0", "x0"};

/* One system (plant or model) while it is read. */
typedef struct {
    const char *sec;    ///< "plant" or "model"
    const yt_node *map; ///< the section's mapping (NULL: absent)
    cfg_mat m[NMATS];
    int dim[NDIMS]; ///< -1: unknown (a matrix is missing or invalid)
    bool bad;       ///< a problem was reported: the system is not built
} lti_sys;

double **cfg_lti_slot(eilc_lti_matrices *s, int k)
{
    switch (k) {
    case M_A:
        return &s->A;
    case M_BU:
        return &s->Bu;
    case M_BR:
        return &s->Br;
    case M_G:
        return &s->G;
    case M_CY:
        return &s->Cy;
    case M_DYU:
        return &s->Dyu;
    case M_DYR:
        return &s->Dyr;
    case M_CZ:
        return &s->Cz;
    case M_DZU:
        return &s->Dzu;
    default:
        return &s->Dzr;
    }
}

static void lti_sys_free(lti_sys *s)
{
    for (int k = 0; k < NMATS; k++) {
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
                 cfg_mat_spec[k].key);
    else
        snprintf(buf, cap, "%s", cfg_mat_spec[k].key);
}

/* Where dimension d of s comes from: "A is 2 x 2", "G is omitted (the identity, nw = nx = 2)". */
static void dim_source(char *buf, size_t cap, const lti_sys *s, int d, bool full)
{
    char name[64];
    const cfg_mat *m = &s->m[dim_def[d].mat];
    mat_name(name, sizeof name, s, dim_def[d].mat, full);
    if (d == D_NW && !m->node)
        snprintf(buf, cap, "%s is omitted (the identity, nw = nx = %d)", name, s->dim[D_NX]);
    else if (d == D_NY && !m->node)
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
    const char *key = cfg_mat_spec[k].key;
    char name[64], src[160], path[PATH_CAP], what[64];
    mat_name(name, sizeof name, s, k, full);
    dim_source(src, sizeof src, s, d, full);
    snprintf(path, sizeof path, "%s.%s", s->sec, key);
    snprintf(what, sizeof what, "%s = %d %s", dim_names[d], need,
             cols ? cols_word(need) : rows_word(need));
    const char *have_word = cols ? cols_word(have) : rows_word(have);
    if (!m->from_plant) {
        if (d == D_NY && need == 0)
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
    for (int d = 0; d < NDIMS; d++)
        s->dim[d] = -1;
    for (int k = 0; k < NMATS; k++) {
        cfg_mat *m = &s->m[k];
        char path[PATH_CAP];
        snprintf(path, sizeof path, "%s.%s", s->sec, cfg_mat_spec[k].key);
        if (vals[k]) {
            m->node = vals[k];
            m->ok = read_matrix(x, vals[k], path, m);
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
            {M_A, "the nx x nx state matrix"},
            {M_BU, "the nx x nu input matrix"},
            {M_CZ, "the nz x nx matrix of the controlled output z"},
            {M_CY, "the ny x nx matrix of the measured output y; only estimator.type none "
                   "works without it"},
        };
        for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
            if ((required[i].k == M_CY && !need_cy) || s->m[required[i].k].node)
                continue;
            char path[PATH_CAP];
            snprintf(path, sizeof path, "plant.%s", cfg_mat_spec[required[i].k].key);
            cfg_report_mark(x, s->map->mark, path, NULL, "required for plant.type lti (%s)",
                            required[i].what);
            s->bad = true;
        }
    }

    /* the dimensions */
    cfg_mat *A = &s->m[M_A];
    if (A->node && A->ok) {
        if (A->rows != A->cols) {
            char path[PATH_CAP];
            snprintf(path, sizeof path, "%s.A", s->sec);
            cfg_report_flow(x, A->node, path, "is %d x %d; A must be square (nx x nx)", A->rows,
                            A->cols);
            s->bad = true;
        } else {
            s->dim[D_NX] = A->rows;
        }
    }
    for (int d = D_NU; d < NDIMS; d++) {
        const cfg_mat *m = &s->m[dim_def[d].mat];
        if (m->node) {
            if (m->ok)
                s->dim[d] = dim_def[d].cols ? m->cols : m->rows;
        } else if (d == D_NW) {
            s->dim[d] = s->dim[D_NX];
        } else if (d == D_NY && !need_cy) {
            s->dim[d] = 0;
        }
    }
    if (model) {
        static const int same[] = {D_NU, D_NY, D_NZ};
        for (size_t i = 0; i < sizeof same / sizeof same[0]; i++) {
            int d = same[i], k = dim_def[d].mat;
            if (s->dim[d] < 0 || p->dim[d] < 0 || s->dim[d] == p->dim[d])
                continue;
            char src[160], path[PATH_CAP];
            dim_source(src, sizeof src, p, d, true);
            snprintf(path, sizeof path, "model.%s", cfg_mat_spec[k].key);
            const bool cols = dim_def[d].cols;
            const char *node_text = s->m[k].node ? NULL : "(omitted)";
            if (node_text)
                cfg_report_mark(x, s->map ? s->map->mark : p->m[k].node->mark, path, node_text,
                                "%s is omitted in the model but %s; the model's nu, ny and nz are "
                                "the plant's",
                                cfg_mat_spec[k].key, src);
            else
                cfg_report_flow(x, s->m[k].node, path,
                                "has %d %s; %s, so the model's %s must have %s = %d %s too (the "
                                "model's nu, ny and nz are the plant's; only nx and nw may differ)",
                                cols ? s->m[k].cols : s->m[k].rows,
                                cols ? cols_word(s->m[k].cols) : rows_word(s->m[k].rows), src,
                                cfg_mat_spec[k].key, dim_names[d], p->dim[d],
                                cols ? cols_word(p->dim[d]) : rows_word(p->dim[d]));
            s->dim[d] = -1;
            s->bad = true;
        }
    }
    /* every matrix against them (A's own size is the square check above) */
    for (int k = 0; k < NMATS; k++) {
        const cfg_mat *m = &s->m[k];
        if (!m->node || !m->ok || k == M_A)
            continue;
        const int rd = cfg_mat_spec[k].rdim, cd = cfg_mat_spec[k].cdim;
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
    for (int d = 0; d < NDIMS; d++)
        if (s->dim[d] < 0)
            return false;
    out->nx = s->dim[D_NX];
    out->nu = s->dim[D_NU];
    out->ny = s->dim[D_NY];
    out->nz = s->dim[D_NZ];
    out->nw = s->dim[D_NW];
    for (int k = 0; k < NMATS; k++) {
        const int r = s->dim[cfg_mat_spec[k].rdim], cc = s->dim[cfg_mat_spec[k].cdim];
        double **slot = cfg_lti_slot(out, k);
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
            if (k == M_G)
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

/*
 * plant.type lti: the plant, the model and the estimator (their sizes follow the model).
 * Defaults: plant noise covariances and x0 zero; estimator Q = plant.process_noise_cov,
 * R = plant.measurement_noise_cov, P0 = I, x0 = 0.
 */
/* estimator.type stationary_kf: the filter DARE of the model must have a stabilising solution
 * (solved here once, as the run will; a failure is a property of the configuration). */
void cfg_check_stationary_filter(cfg_ctx *x, const yt_node *etype, const eilc_config *c)
{
    const eilc_lti_matrices *m = &c->lti_model;
    if (!c->lti_Q || !c->lti_R || !m->A || !m->Cy || !m->G)
        return;
    size_t nx = (size_t)m->nx, ny = (size_t)m->ny;
    double *P = malloc(sizeof(double) * (2 * nx * nx + nx * ny));
    eilc_error err = EILC_ERROR_INIT;
    if (!P) {
        x->nomem = true;
        return;
    }
    eilc_dare_info info;
    eilc_status st = eilc_dare_kf(m->nx, m->ny, m->nw, m->A, m->Cy, m->G, c->lti_Q, c->lti_R, P,
                                  P + nx * nx + nx * ny, P + nx * nx, &info, &err);
    free(P);
    if (st == EILC_ERR_NOMEM)
        x->nomem = true;
    else if (st != EILC_OK)
        cfg_report_value(x, etype, "estimator.type",
                         "the model has no stationary Kalman filter (%s); use estimator.type kf",
                         strncmp(eilc_error_text(&err), "eilc_dare_kf: ", 14) == 0
                             ? eilc_error_text(&err) + 14
                             : eilc_error_text(&err));
    eilc_error_free(&err);
}

void cfg_read_lti(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const yt_node *etype,
                  bool etype_ok)
{
    const bool none = c->estimator_type == EILC_ESTIMATOR_NONE;
    lti_sys P, M;
    memset(&P, 0, sizeof P);
    memset(&M, 0, sizeof M);
    P.sec = "plant";
    P.map = sec[S_PLANT]; /* a mapping: plant.type lti was found in it */
    M.sec = "model";

    const char *joint_keys[MAX_FIELDS];
    const size_t njoint = cfg_nplant_fields;
    for (size_t i = 0; i < njoint; i++)
        joint_keys[i] = cfg_plant_fields[i].key;
    const cfg_keyhint plant_hint = {"plant.type lti", joint_keys, njoint,
                                    "is a key of plant.type flexible_joint"};
    const cfg_keyhint model_hint = {"plant.type lti", cfg_lti_plant_keys, NLP,
                                    "is a key of plant only (the model is the system the "
                                    "estimator and the ILC assume; their noise is estimator.Q "
                                    "and estimator.R)"};
    const cfg_keyhint est_hint = {"plant.type lti", NULL, 0, NULL};

    const yt_node *pv[NLP], *mv[NMATS] = {NULL}, *ev[NLE] = {NULL};
    cfg_check_keys_hint(x, P.map, "plant", "plant", cfg_lti_plant_keys, NLP, pv, &plant_hint);
    const yt_node *msec = sec[S_MODEL];
    if (msec && !yt_is_null(msec)) {
        if (msec->kind != YT_MAPPING) {
            char list[256];
            cfg_join_words(list, sizeof list, lti_model_keys, NMATS);
            cfg_report_value(x, msec, "model", "expected a mapping with keys %s, got %s", list,
                             cfg_kind_desc(msec));
            M.bad = true;
        } else {
            M.map = msec;
            cfg_check_keys_hint(x, msec, "model", "model", lti_model_keys, NMATS, mv, &model_hint);
        }
    }
    const yt_node *esec = sec[S_ESTIMATOR];
    if (esec && !yt_is_null(esec)) {
        if (esec->kind != YT_MAPPING)
            cfg_report_value(x, esec, "estimator",
                             "expected a mapping with keys type, Q, R, P0, x0, "
                             "got %s",
                             cfg_kind_desc(esec));
        else
            cfg_check_keys_hint(x, esec, "estimator", "estimator", lti_estimator_keys, NLE, ev,
                                &est_hint);
    }

    read_lti_system(x, &P, pv + LP_MAT0, NULL, !none);
    const bool model_given_bad = M.bad;
    read_lti_system(x, &M, mv, &P, !none);
    M.bad = M.bad || model_given_bad;

    x->nu = P.bad ? -1 : P.dim[D_NU];
    x->nz = P.bad ? -1 : P.dim[D_NZ];
    dim_source(x->nu_src, sizeof x->nu_src, &P, D_NU, true);
    dim_source(x->nz_src, sizeof x->nz_src, &P, D_NZ, true);

    /* the plant's noise and initial state */
    char src[160], why[400];
    int got;
    const int nx = P.bad ? -1 : P.dim[D_NX], nw = P.bad ? -1 : P.dim[D_NW];
    const int nv = P.bad ? -1 : none ? P.dim[D_NZ] : P.dim[D_NY];
    if (pv[LP_WCOV]) {
        dim_source(src, sizeof src, &P, D_NW, false);
        snprintf(why, sizeof why, "%s, so process_noise_cov must be nw x nw = %d x %d", src, nw,
                 nw);
        read_sym(x, pv[LP_WCOV], "plant.process_noise_cov", nw, why, SYM_PSD, &c->lti_process_cov,
                 &got);
    } else if (nw > 0) {
        c->lti_process_cov = zeros(x, (size_t)nw * (size_t)nw);
    }
    if (pv[LP_VCOV]) {
        if (none) {
            dim_source(src, sizeof src, &P, D_NZ, false);
            snprintf(why, sizeof why,
                     "with estimator.type none the noise v is added to z, and %s, so "
                     "measurement_noise_cov must be nz x nz = %d x %d",
                     src, nv, nv);
        } else {
            dim_source(src, sizeof src, &P, D_NY, false);
            snprintf(why, sizeof why, "%s, so measurement_noise_cov must be ny x ny = %d x %d", src,
                     nv, nv);
        }
        read_sym(x, pv[LP_VCOV], "plant.measurement_noise_cov", nv, why, SYM_PSD, &c->lti_meas_cov,
                 &got);
    } else if (nv > 0) {
        c->lti_meas_cov = zeros(x, (size_t)nv * (size_t)nv);
    }
    if (pv[LP_X0]) {
        dim_source(src, sizeof src, &P, D_NX, false);
        snprintf(why, sizeof why, "%s, so x0 must have nx = %d %s", src, nx, entries_word(nx));
        read_vector(x, pv[LP_X0], "plant.x0", nx, why, &c->lti_x0, &got);
    } else if (nx > 0) {
        c->lti_x0 = zeros(x, (size_t)nx);
    }

    /* the estimator, sized by the model */
    const int nxm = M.bad ? -1 : M.dim[D_NX], nwm = M.bad ? -1 : M.dim[D_NW];
    const int nym = M.bad ? -1 : M.dim[D_NY];
    const char *ename = cfg_estimator_types[c->estimator_type];
    if (none) {
        for (int i = LE_Q; i < NLE; i++)
            if (ev[i]) {
                char path[PATH_CAP];
                snprintf(path, sizeof path, "estimator.%s", lti_estimator_keys[i]);
                cfg_report_flow(x, ev[i], path,
                                "not used with estimator.type none (z is measured directly, with "
                                "the noise plant.measurement_noise_cov); leave it out");
            }
    } else {
        if (ev[LE_Q]) {
            dim_source(src, sizeof src, &M, D_NW, true);
            snprintf(why, sizeof why, "%s, so estimator.Q must be nw x nw = %d x %d", src, nwm,
                     nwm);
            read_sym(x, ev[LE_Q], "estimator.Q", nwm, why, SYM_PSD, &c->lti_Q, &got);
        } else if (nwm >= 0 && nw >= 0) {
            if (nwm != nw)
                cfg_report_mark(
                    x, M.map ? M.map->mark : P.map->mark, "estimator.Q", NULL,
                    "required: the model's nw = %d differs from the plant's nw = %d, so "
                    "Q cannot default to plant.process_noise_cov",
                    nwm, nw);
            else if (c->lti_process_cov)
                c->lti_Q = copy_doubles(x, c->lti_process_cov, (size_t)nw * (size_t)nw);
        }
        if (ev[LE_R]) {
            dim_source(src, sizeof src, &M, D_NY, true);
            snprintf(why, sizeof why, "%s, so estimator.R must be ny x ny = %d x %d", src, nym,
                     nym);
            read_sym(x, ev[LE_R], "estimator.R", nym, why, SYM_PD, &c->lti_R, &got);
        } else if (nym > 0 && c->lti_meas_cov) {
            c->lti_R = copy_doubles(x, c->lti_meas_cov, (size_t)nym * (size_t)nym);
            if (c->lti_R && etype_ok && !cfg_is_positive_definite(x, nym, c->lti_R, NULL) &&
                !x->nomem) {
                char value[2 * VALUE_SHOWN + 16];
                cfg_show_matrix(value, sizeof value, c->lti_R, nym, nym);
                const yt_node *at = pv[LP_VCOV] ? pv[LP_VCOV] : etype ? etype : P.map;
                cfg_report_mark(x, at->mark, "estimator.R", value,
                                "not given, so R is plant.measurement_noise_cov, which is not "
                                "positive definite; estimator.type %s needs R positive definite: "
                                "estimator.R must be given when the plant's measurement noise is "
                                "zero (or singular)",
                                ename);
            }
        }
        if (ev[LE_P0]) {
            dim_source(src, sizeof src, &M, D_NX, true);
            snprintf(why, sizeof why, "%s, so estimator.P0 must be nx x nx = %d x %d", src, nxm,
                     nxm);
            read_sym(x, ev[LE_P0], "estimator.P0", nxm, why, SYM_PD, &c->lti_P0, &got);
        } else if (nxm > 0) {
            c->lti_P0 = identity(x, nxm);
        }
        if (ev[LE_X0]) {
            dim_source(src, sizeof src, &M, D_NX, true);
            snprintf(why, sizeof why, "%s, so estimator.x0 must have nx = %d %s", src, nxm,
                     entries_word(nxm));
            read_vector(x, ev[LE_X0], "estimator.x0", nxm, why, &c->lti_xhat0, &got);
        } else if (nxm > 0) {
            c->lti_xhat0 = zeros(x, (size_t)nxm);
        }
    }

    /* last: the model copied the plant's matrices before the plant's are moved */
    build_lti(x, &P, &c->lti);
    build_lti(x, &M, &c->lti_model);
    lti_sys_free(&P);
    lti_sys_free(&M);
}

/* estimator.type: one of this plant type's estimators. */
bool cfg_read_estimator_type(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    const bool lti = c->plant_type == EILC_PLANT_LTI;
    const eilc_estimator_type *allowed = lti ? cfg_lti_estimators : cfg_joint_estimators;
    const char *names[3], *pt = cfg_plant_types[c->plant_type];
    for (int i = 0; i < 3; i++)
        names[i] = cfg_estimator_types[allowed[i]];
    char list[128];
    cfg_join_words(list, sizeof list, names, 3);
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
    for (int i = 0; i < 3; i++)
        if (n->len == strlen(names[i]) && strcmp(n->text, names[i]) == 0) {
            c->estimator_type = allowed[i];
            return true;
        }
    for (size_t i = 0; i < cfg_nestimator_types; i++)
        if (n->len == strlen(cfg_estimator_types[i]) &&
            strcmp(n->text, cfg_estimator_types[i]) == 0) {
            cfg_report_value(x, n, "estimator.type",
                             "an estimator of plant.type %s; allowed values for plant.type %s: %s",
                             lti ? "flexible_joint" : "lti", pt, list);
            return false;
        }
    char hint[128];
    cfg_did_you_mean(hint, sizeof hint, n->text, names, 3);
    cfg_report_value(x, n, "estimator.type",
                     "unknown value%s; allowed values: %s (for plant.type %s)", hint, list, pt);
    return false;
}

/* ------------------------------------------------------------------------------------------ */
/* The reference                                                                               */

/* reference.amplitude: a number, or a list of nz numbers (one per component of z). */
void cfg_read_amplitude(cfg_ctx *x, const yt_node *n, eilc_config *c)
{
    if (n->kind != YT_SEQUENCE) {
        cfg_read_double(x, n, "reference.amplitude", R_ANY, &c->amplitude);
        return;
    }
    char why[256];
    snprintf(why, sizeof why, "%s, so amplitude must be a number or a list of nz = %d numbers",
             x->nz_src, x->nz);
    double *v;
    int got;
    if (!read_vector(x, n, "reference.amplitude", x->nz, why, &v, &got))
        return;
    c->amplitudes = v;
    c->namplitudes = got;
    c->amplitude = v[0];
}

/* The working directory (malloc'd), NULL if it cannot be had. */
static char *current_dir(void)
{
    for (size_t cap = 256; cap <= 65536; cap *= 2) {
        char *buf = malloc(cap);
        if (!buf)
            return NULL;
        if (getcwd(buf, cap))
            return buf;
        free(buf);
        if (errno != ERANGE)
            return NULL;
    }
    return NULL;
}

/* An input file named in the configuration: relative to the configuration file's folder (the
 * working directory without a file), made absolute so that the effective configuration, written
 * elsewhere, names the same file. NULL when out of memory. */
char *cfg_resolve_input(cfg_ctx *x, const char *config, const char *p)
{
    size_t dirlen = 0;
    if (p[0] != '/' && config) {
        const char *slash = strrchr(config, '/');
        if (slash)
            dirlen = (size_t)(slash - config) + 1;
    }
    const bool absolute = p[0] == '/' || (dirlen > 0 && config[0] == '/');
    char *cwd = absolute ? NULL : current_dir();
    size_t len = (cwd ? strlen(cwd) + 1 : 0) + dirlen + strlen(p) + 1;
    char *out = malloc(len);
    if (!out)
        x->nomem = true;
    else
        snprintf(out, len, "%s%s%.*s%s", cwd ? cwd : "", cwd ? "/" : "", (int)dirlen,
                 dirlen ? config : "", p);
    free(cwd);
    return out;
}

static bool is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t')
            return false;
    return true;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    return s;
}

/* A field of the CSV for a message: at most 40 bytes, non-ASCII bytes as '?'. */
static void show_field(char *buf, size_t cap, const char *s)
{
    size_t o = 0;
    for (; *s && o + 4 < cap; s++) {
        if (o == 40) {
            snprintf(buf + o, cap - o, "...");
            return;
        }
        buf[o++] = (unsigned char)*s >= 0x80 ? '?' : *s;
    }
    buf[o] = '\0';
}

/*
 * reference.file: r(t) for t = 0..N-1 from a CSV file, one row per sample, nz comma-separated
 * numbers a row, an optional first line of column names (a first line whose fields are not all
 * numbers). Problems are reported at the `file` key (at), naming the CSV's line and column.
 */
void cfg_read_reference_csv(cfg_ctx *x, const yt_node *at, const char *path, long N, int nz,
                            double **out)
{
    const char *key = "reference.file";
    FILE *f = fopen(path, "rb");
    if (!f) {
        cfg_report_value(x, at, key, "cannot open %s: %s", path, strerror(errno));
        return;
    }
    double *v = NULL;
    size_t cap = 0;
    char *line = NULL;
    size_t lcap = 0;
    long lineno = 0, rows = 0, blank = 0;
    bool header = false, failed = false;
    ssize_t len;
    errno = 0;
    while (!failed && (len = getline(&line, &lcap, f)) >= 0) {
        lineno++;
        size_t n = (size_t)len;
        if (n > 0 && line[n - 1] == '\n')
            n--;
        if (n > 0 && line[n - 1] == '\r')
            n--;
        if (memchr(line, '\0', n)) {
            cfg_report_value(x, at, key, "%s:%ld: contains a NUL byte; not a CSV file of numbers",
                             path, lineno);
            failed = true;
            break;
        }
        line[n] = '\0';
        if (is_blank(line)) {
            if (!blank)
                blank = lineno;
            continue;
        }
        if (blank) {
            cfg_report_value(x, at, key,
                             "%s:%ld: empty line; every row holds nz = %d %s (only the end of the "
                             "file may have empty lines)",
                             path, blank, nz, nz == 1 ? "number" : "numbers");
            failed = true;
            break;
        }
        /* split at commas */
        char *fields[DIM_MAX + 1];
        int nf = 0;
        bool numeric = true;
        for (char *p = line;;) {
            char *comma = strchr(p, ',');
            if (comma)
                *comma = '\0';
            char *t = trim(p);
            if (nf <= DIM_MAX)
                fields[nf] = t;
            nf++;
            numeric = numeric && (cfg_is_decimal_number(t) || cfg_is_nonfinite_word(t));
            if (!comma)
                break;
            p = comma + 1;
        }
        if (lineno == 1 && !numeric) {
            header = true;
            if (nf != nz) {
                cfg_report_value(x, at, key,
                                 "%s:1: the header line names %d %s; expected nz = %d (one column "
                                 "per component of z)",
                                 path, nf, nf == 1 ? "column" : "columns", nz);
                failed = true;
            }
            continue;
        }
        if (nf != nz) {
            cfg_report_value(x, at, key,
                             "%s:%ld: has %d %s; expected nz = %d (one number per component of z)",
                             path, lineno, nf, nf == 1 ? "column" : "columns", nz);
            failed = true;
            break;
        }
        if (rows == N) {
            cfg_report_value(
                x, at, key,
                "%s:%ld: more than sampling.N = %ld rows of samples; the file must have "
                "exactly one row per sample",
                path, lineno, N);
            failed = true;
            break;
        }
        size_t need = (size_t)(rows + 1) * (size_t)nz;
        if (need > cap) {
            size_t ncap = cap ? 2 * cap : 1024;
            if (ncap > (size_t)N * (size_t)nz)
                ncap = (size_t)N * (size_t)nz;
            double *nv = realloc(v, ncap * sizeof *v);
            if (!nv) {
                x->nomem = true;
                failed = true;
                break;
            }
            v = nv;
            cap = ncap;
        }
        for (int i = 0; i < nf && !failed; i++) {
            const char *t = fields[i];
            char shown[64];
            show_field(shown, sizeof shown, t);
            if (cfg_is_nonfinite_word(t)) {
                cfg_report_value(x, at, key,
                                 "%s:%ld: column %d: \"%s\": not a finite number; NaN and infinity "
                                 "are not allowed",
                                 path, lineno, i + 1, shown);
                failed = true;
            } else if (!cfg_is_decimal_number(t)) {
                cfg_report_value(x, at, key, "%s:%ld: column %d: \"%s\": not a number", path,
                                 lineno, i + 1, shown);
                failed = true;
            } else {
                errno = 0;
                double d = strtod(t, NULL);
                if (errno == ERANGE) {
                    cfg_report_value(x, at, key,
                                     "%s:%ld: column %d: \"%s\": does not fit in a double", path,
                                     lineno, i + 1, shown);
                    failed = true;
                }
                v[(size_t)rows * (size_t)nz + (size_t)i] = d;
            }
        }
        rows++;
        errno = 0;
    }
    if (!failed && ferror(f)) {
        cfg_report_value(x, at, key, "cannot read %s: %s", path, strerror(errno ? errno : EIO));
        failed = true;
    } else if (!failed && rows < N) {
        cfg_report_value(x, at, key,
                         "%s: has %ld %s of samples%s; sampling.N = %ld, so the file must have "
                         "exactly %ld rows (one per sample)",
                         path, rows, rows == 1 ? "row" : "rows",
                         header ? " (after a first line of column names)" : "", N, N);
        failed = true;
    }
    free(line);
    fclose(f);
    if (failed)
        free(v);
    else
        *out = v;
}
