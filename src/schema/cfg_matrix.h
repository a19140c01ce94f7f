/**
 * @file cfg_matrix.h
 * @brief Matrices in the configuration (private to the loader's toolbox): matrices as YAML
 *        lists of rows, symmetric (semi)definite matrices, vectors, and the weights of a case.
 *
 * Values are column-major; each dimension is 1..DIM_MAX. Readers report what is wrong
 * (cfg_base.h) and return false, or give the values in a new allocation the caller owns.
 */
#ifndef EILC_CFG_MATRIX_H
#define EILC_CFG_MATRIX_H

#include "schema/cfg_base.h"

/** A matrix as read: column-major rows x cols values (owned) and where it was written. */
typedef struct {
    const yt_node *node; ///< the value (NULL: not given)
    bool ok;             ///< read without a problem
    bool from_plant;     ///< model: not in the model section, the plant's value is used
    int rows, cols;
    double *v;
} cfg_mat;

typedef enum { CFG_PSD, CFG_PD } cfg_definite;

/** "row"/"rows", "column"/"columns", "entry"/"entries" for a count n. */
const char *cfg_rows_word(int n);
const char *cfg_cols_word(int n);
const char *cfg_entries_word(int n);

/** A matrix: a list of rows, each a list of numbers (a 1 x 1 matrix may also be a number). On
 *  success m->v holds the values column-major (owned). */
bool cfg_read_matrix(cfg_ctx *x, const yt_node *n, const char *path, cfg_mat *m);

/** Positive definite: Cholesky (LAPACK dpotrf) of a copy succeeds. *pivot (may be NULL): the
 *  failing column. */
bool cfg_is_positive_definite(cfg_ctx *x, int n, const double *a, int *pivot);

/**
 * A symmetric n x n matrix: a list of rows, a flat list (the diagonal) or, for 1 x 1, a number.
 * dim: the required size (-1: unknown, any size); why: what requires it, e.g. "G is 2 x 3, so
 * Q must be nw x nw = 3 x 3". On success *out (owned) holds it, *nout n.
 */
bool cfg_read_sym(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                  cfg_definite def, double **out, int *nout);

/** A vector of dim numbers (a number when dim is 1; dim -1: any length); why: what requires
 *  dim. On success *out (owned) holds it, *nout its length. */
bool cfg_read_vector(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                     double **out, int *nout);


#endif
