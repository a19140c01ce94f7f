/**
 * @file cfg_rows.h
 * @brief What the rows of the schema drive (cfg_key.h): reading a section's keys, the defaults,
 *        freeing what a key owns, writing a key's value into the effective file or the hash,
 *        and the cells of the keys table.
 *
 * The machinery takes the rows it works on and a view (where each base's struct is), so it
 * knows neither the configuration's struct nor any plant or estimator: the configuration
 * (config/) assembles the rows of a configuration from the plant-independent table, the plant
 * type's and the estimators', and makes the view.
 */
#ifndef EILC_CFG_ROWS_H
#define EILC_CFG_ROWS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "schema/cfg_base.h"
#include "schema/cfg_key.h"
#include "ilc/law.h"

/* ------------------------------------------------------------------------------------------ */
/* Values of the generic types                                                                 */

/** Largest nu or nz for matrix-valued Wu and We (a scalar weight applies to any size). */
#define EILC_WEIGHT_DIM_MAX 8

/** Wu or We of a case (CFG_WEIGHT). */
typedef struct {
    double value; ///< the multiple of the identity when dim == 0; else 0
    int dim;      ///< 0: a number; else nu (Wu) or nz (We), and mat holds the matrix
    /** symmetric, column-major and packed: entry (i, j) at j * dim + i (leading dimension dim,
     *  not EILC_WEIGHT_DIM_MAX); zero when dim == 0 */
    double mat[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
} eilc_weight;

/** reference.amplitude (CFG_AMPLITUDE): a number, or one per component of z. */
typedef struct {
    double value; ///< the number; for a list its first entry
    int n;        ///< 0: a number (every component of z); else the list's length (nz)
    double *list; ///< owned, n entries when a list is given
} eilc_amplitude;

/** Largest list of a bound (CFG_BOUND): the largest nu or nz of any plant type. */
#define EILC_BOUND_DIM_MAX DIM_MAX

/** A bound of the update (CFG_BOUND): absent, a number for every component, or a list. */
typedef struct {
    bool given;                   ///< false: absent (no bound)
    int n;                        ///< 0: the number v[0] for every component; else the list's
                                  ///< length (nu or nz)
    double v[EILC_BOUND_DIM_MAX]; ///< the number, or the list
} eilc_bound;

/** An input file of numbers (CFG_FILE: reference.file): where it is and what it holds. */
typedef struct {
    char *path;   ///< owned; NULL unless given: resolved against the configuration's folder and
                  ///< made absolute
    double *data; ///< owned; the numbers read (n of them)
    size_t n;     ///< how many: the effective file's hash covers all of them
} eilc_data_file;

/* ------------------------------------------------------------------------------------------ */
/* Sections, paths and views                                                                   */

typedef struct {
    const char *name;  ///< as written in the file; "cases[]" for an item of cases
    const char *where; ///< in "allowed keys in WHERE"
    int write_rank;    ///< the effective file's order of the top-level sections
} cfg_section_info;

extern const cfg_section_info cfg_sections[CFG_NALLSECTIONS];
extern const char *const cfg_dim_names[CFG_NDIMS];

/** Where the rows of one configuration find their values: the struct of each base (NULL: not
 *  there, e.g. no estimator settings), the sizes of its matrices, and the estimator type whose
 *  own keys base[CFG_IN_EST_OWN] holds. */
typedef struct {
    void *base[CFG_NBASES];
    /** Dimension d (CFG_D_*) of the system row k describes; NULL when no row is a matrix. */
    int (*dim)(const void *ctx, const cfg_key *k, int d);
    const void *ctx; ///< passed to dim
    int estimator;   ///< the type of the estimator spec in base[CFG_IN_ESTIMATOR]
    int law;         ///< the learning law of base[CFG_IN_CASE] (-1: not known: every law's keys)
} cfg_view;

/** Where row k's value is in v (NULL when its base is not there). */
void *cfg_key_ptr(const cfg_key *k, const cfg_view *v);

/** The key's path as in messages: "plant.Jm", "cases", "cases[].Wu". */
void cfg_key_path(char *out, size_t cap, const cfg_key *k);

/** Rows and columns of matrix (or vector: columns 1, symmetric: rows) row k in v. */
void cfg_key_size(const cfg_key *k, const cfg_view *v, int *rows, int *cols);

/* ------------------------------------------------------------------------------------------ */
/* Reading                                                                                     */

enum { CFG_SECTION_MAX = 24 }; ///< keys in one section for one plant type

/** What reading a section found for one of its keys. */
typedef struct {
    const cfg_key *key;
    const yt_node *node; ///< the value given (NULL: not given, the default stays)
    bool ok;             ///< the value was valid (true when not given)
} cfg_value;

typedef struct {
    size_t n;
    cfg_value v[CFG_SECTION_MAX];
} cfg_values;

/** Called for a key given in a section whose `estimators` mask does not hold v->estimator
 *  (a key of another estimator type): the caller's rule reports it. */
typedef void (*cfg_other_estimator_fn)(cfg_ctx *x, const cfg_key *k, const yt_node *n,
                                       const char *path, int estimator);

/**
 * Read section s (map: its value; NULL or null: empty) at `path` ("plant", "cases[2]"), whose
 * keys are keys[0..n) in the allowed-keys order: check its keys (h: what unknown-key messages
 * add, may be NULL), read and store every key of a type up to CFG_WEIGHT where v says, and
 * record where each key but the two types (recorded when they are read first) was given. Keys
 * of other types are only found: their readers take them from out. other (may be NULL) is told
 * of keys of another estimator type.
 */
void cfg_read_section(cfg_ctx *x, const yt_node *map, cfg_section s, const cfg_key *const *keys,
                      size_t n, const char *path, const cfg_view *v, const cfg_keyhint *h,
                      cfg_other_estimator_fn other, cfg_values *out);

/** What cfg_read_section() found for `key` (NULL: not a key of the section). */
const cfg_value *cfg_value_of(const cfg_values *v, const char *key);

/* ------------------------------------------------------------------------------------------ */
/* Defaults and what a key owns                                                                */

/** Store row k's default, as its table writes it, at p; false if the text does not read as
 *  k's type. Rows that inherit, matrices (their readers fill them), files, cases, names and
 *  paths store nothing and return true. */
bool cfg_store_default(const cfg_key *k, void *p);

/** A CFG_INHERITS row takes the double at k->from of the same struct (base). */
void cfg_inherit(const cfg_key *k, void *base);

/** Free what row k's value at p owns (a string, a matrix, a vector, the storage of a
 *  CFG_INDIRECT row) and clear it; nothing for plain values. */
void cfg_free_value(const cfg_key *k, void *p);

/* ------------------------------------------------------------------------------------------ */
/* Writing                                                                                     */

/** Where written text goes: a stream, or (hash != NULL) straight into an FNV-1a hash, so that
 *  the hash needs no memory and cannot fail. */
typedef struct {
    FILE *out;
    uint64_t *hash;
    bool failed;
} cfg_writer;

void cfg_put(cfg_writer *w, const char *fmt, ...) CFG_PRINTF(2, 3);
/** A YAML double-quoted string that reads back to the same bytes. */
void cfg_put_string(cfg_writer *w, const char *s);
/** Text in a comment: what YAML cannot carry there as it is becomes '?'. */
void cfg_put_comment_text(cfg_writer *w, const char *s);
/** `LEAD KEY: [a, b, ...]` */
void cfg_put_list(cfg_writer *w, const char *lead, const char *key, const double *v, int n);
/** A rows x cols matrix (column-major) as a block list of flow rows under `key`. */
void cfg_put_matrix(cfg_writer *w, const char *lead, const char *indent, const char *key,
                    const double *v, int rows, int cols);
/** FNV-1a 64 of text, continuing from h (start: CFG_FNV_OFFSET). */
uint64_t cfg_fnv1a(uint64_t h, const char *text, size_t len);
#define CFG_FNV_OFFSET 0xcbf29ce484222325ULL

/** Is row k of a generic type at its written default? (CFG_IF_SET rows are written only when
 *  not.) */
bool cfg_at_default(const cfg_key *k, const cfg_view *v);

/**
 * Row k's line(s) for the types the machinery knows (numbers, lists, booleans, enumerations
 * and the two types by their names, strings and paths, weights, matrices, vectors): lead
 * before the key, indent for the lines under it. Returns false (nothing written) for the
 * other types, which their owners write.
 */
bool cfg_put_value(cfg_writer *w, const cfg_key *k, const cfg_view *v, const char *lead,
                   const char *indent);

/* ------------------------------------------------------------------------------------------ */
/* The keys table                                                                              */

/** What row k allows, from its type and range (or as the row says). */
void cfg_put_allowed(cfg_writer *w, const cfg_key *k);
/** Its default as the table shows it (enumerations and the types in backticks). */
void cfg_put_default(cfg_writer *w, const cfg_key *k);
void cfg_put_unit(cfg_writer *w, const cfg_key *k);
void cfg_put_help(cfg_writer *w, const cfg_key *k);
/** " TEXT |", or " |" for an empty cell, as the keys tables write them, TEXT by text(w, k). */
void cfg_put_cell(cfg_writer *w, const cfg_key *k,
                  void (*text)(cfg_writer *, const cfg_key *));

#endif
