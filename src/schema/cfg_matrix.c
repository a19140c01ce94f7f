/*
 * Matrices in the configuration (cfg_matrix.h): a matrix as a YAML list of rows, a symmetric
 * (semi)definite matrix (also as its diagonal or, 1 x 1, a number), a vector, and the weights
 * Wu and We of a case. Part of the loader's toolbox: no section or key is known here but the
 * weights' names. Symmetric matrices are checked with LAPACK through linalg.h (dsyev
 * eigenvalues for semidefinite, dpotrf for definite).
 */
#include "schema/cfg_matrix.h"

#include "math/linalg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *cfg_rows_word(int n)
{
    return n == 1 ? "row" : "rows";
}

const char *cfg_cols_word(int n)
{
    return n == 1 ? "column" : "columns";
}

const char *cfg_entries_word(int n)
{
    return n == 1 ? "entry" : "entries";
}

/*
 * A matrix: a list of rows, each a list of numbers (a 1 x 1 matrix may also be a number).
 * Each dimension 1..DIM_MAX. On success m->v holds the values column-major (owned).
 */
bool cfg_read_matrix(cfg_ctx *x, const yt_node *n, const char *path, cfg_mat *m)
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
                            r->n, cfg_entries_word((int)r->n), first, cols);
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
bool cfg_read_sym(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                  cfg_definite def, double **out, int *nout)
{
    *out = NULL;
    const cfg_range range = def == CFG_PD ? R_POSITIVE : R_NONNEGATIVE;
    const char *definite = def == CFG_PD ? "positive definite" : "positive semidefinite";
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
                            cfg_entries_word((int)n->n), why, dim, dim == 1 ? "number" : "numbers");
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
    if (!cfg_read_matrix(x, n, path, &m))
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
    if (ok && def == CFG_PSD && k > 1) {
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
    } else if (ok && def == CFG_PD) {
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
bool cfg_read_vector(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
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
        cfg_report_flow(x, n, path, "has %zu %s; %s", n->n, cfg_entries_word((int)n->n), why);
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
