/**
 * @file config_internal.h
 * @brief What the parts of the configuration loader share (private to the config module).
 *
 * config.c holds the enumerations, the messages, the scalar readers, the schema tables, the
 * whole document, the overrides and loading; config_lti.c the matrices, the LTI plant and the
 * reference; config_write.c the effective configuration and its hash. This header has the
 * context that collects the messages, the types of the schema, the matrix and key tables of
 * plant.type lti, and the functions one part calls in another (each documented where it is
 * defined).
 */
#ifndef EILC_CONFIG_INTERNAL_H
#define EILC_CONFIG_INTERNAL_H

#include "eilc/config.h"
#include "eilc/utf8.h"
#include "yamltree.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

enum {
    CASE_NAME_MAX = 200,       ///< bytes in a case name
    MAX_CASES = 10000,         ///< entries in `cases`
    MAX_FILE_BYTES = 16 << 20, ///< a configuration is a few hundred bytes
    MAX_PATH_SEGMENTS = 32,    ///< in an override path
    PATH_CAP = 320,            ///< a key path as printed (longer paths are truncated)
    VALUE_SHOWN = 80,          ///< bytes of an offending value shown in a message
    DIM_MAX = 64               ///< largest nx, nu, ny, nz, nw of an LTI plant
};

#if defined(__GNUC__)
#define CFG_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CFG_PRINTF(a, b)
#endif

/* ------------------------------------------------------------------------------------------ */
/* Messages                                                                                    */

typedef struct {
    char *text;
    int group; ///< 0: has a file position, 1: from an override or without position
    int line, column;
    size_t seq; ///< order of detection, to keep the sort stable
} cfg_message;

typedef struct {
    cfg_message *msgs;
    size_t n, cap;
    bool nomem;
    /* sizes of u and z for the weights Wu, We and the amplitude (-1: unknown, the plant is
     * invalid), and where they come from, for messages ("plant.Bu is 2 x 1") */
    int nu, nz;
    char nu_src[96], nz_src[96];
} cfg_ctx;

/* ------------------------------------------------------------------------------------------ */
/* The schema                                                                                  */

typedef enum { R_ANY, R_POSITIVE, R_NONNEGATIVE, R_UNIT } cfg_range;

typedef enum {
    F_DOUBLE,  ///< double with a range
    F_INTEGER, ///< long in [lo, hi]
    F_SEED,    ///< uint64_t in [lo, hi]
    F_LIST,    ///< `len` doubles, each with a range
    F_BOOL,
    F_ENUM,     ///< one of `names`, stored in the enum type `target`
    F_NAME,     ///< case name: non-empty, <= CASE_NAME_MAX bytes, no control characters
    F_PATH,     ///< file path, required
    F_OPT_PATH, ///< file path, null/~/empty for "not requested"
    F_WEIGHT,   ///< Wu or We of a case: a number (with a range) or a symmetric matrix
    F_SKIP      ///< an allowed key whose value is read apart (plant.type, reference.file ...)
} cfg_type;

typedef enum { T_NONE, T_PLANT, T_ESTIMATOR, T_WEIGHTING, T_SOLVER } cfg_enum_target;

typedef struct {
    const char *key;
    cfg_type type;
    bool in_case; ///< offset is into an eilc_case (else into the eilc_config)
    size_t offset;
    cfg_range range;
    long long lo, hi;
    int len;
    const char *const *names;
    size_t nnames;
    cfg_enum_target target;
} cfg_field;

enum { MAX_FIELDS = 16 };

/* the top-level sections, in the order of `sections` (config.c) */
enum {
    S_PLANT,
    S_CONTROLLER,
    S_SAMPLING,
    S_REFERENCE,
    S_ESTIMATOR,
    S_MODEL,
    S_ILC,
    S_MONTECARLO,
    S_CASES,
    S_OUTPUT,
    NSECTIONS
};

/* What an unknown-key message adds for sections whose keys depend on plant.type. */
typedef struct {
    const char *type_note;    ///< e.g. "plant.type lti": "unknown key for plant.type lti; ..."
    const char *const *other; ///< keys that belong elsewhere (NULL: none)
    size_t nother;
    const char *other_note; ///< "is a key of plant.type lti", said of a key in `other`
} cfg_keyhint;

/* in the order of eilc_plant_type and eilc_estimator_type */
extern const char *const cfg_plant_types[];
extern const char *const cfg_estimator_types[];
extern const size_t cfg_nestimator_types;
/* The estimators of each plant type (SPEC.md §2 and issue 6). */
extern const eilc_estimator_type cfg_joint_estimators[3];
extern const eilc_estimator_type cfg_lti_estimators[3];
/* plant.type flexible_joint */
extern const cfg_field cfg_plant_fields[];
extern const size_t cfg_nplant_fields;

/* ------------------------------------------------------------------------------------------ */
/* The LTI plant (config_lti.c)                                                                */

enum { M_A, M_BU, M_BR, M_G, M_CY, M_DYU, M_DYR, M_CZ, M_DZU, M_DZR, NMATS };
enum { D_NX, D_NU, D_NY, D_NZ, D_NW, NDIMS };

/* A matrix's key and the dimensions of its rows and columns (D_*). */
typedef struct {
    const char *key;
    int rdim, cdim;
} cfg_matrix_spec;

extern const cfg_matrix_spec cfg_mat_spec[NMATS];

/* the keys of plant, and of estimator, for plant.type lti */
enum { LP_TYPE, LP_MAT0, LP_WCOV = LP_MAT0 + NMATS, LP_VCOV, LP_X0, NLP };
enum { LE_TYPE, LE_Q, LE_R, LE_P0, LE_X0, NLE };
extern const char *const cfg_lti_plant_keys[NLP];

/* ------------------------------------------------------------------------------------------ */
/* Shared functions                                                                            */

/* config.c: messages */
bool cfg_yaml_plain_char(uint32_t c);
void cfg_report_mark(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                     ...) CFG_PRINTF(5, 6);
void cfg_report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
void cfg_report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
const char *cfg_num(double v);
void cfg_show_flow(char *buf, size_t cap, const yt_node *n);
void cfg_show_matrix(char *buf, size_t cap, const double *v, int rows, int cols);
void cfg_item_path(char *out, const char *path, size_t i);

/* config.c: scalars, near misses, mappings */
bool cfg_is_nonfinite_word(const char *s);
bool cfg_is_decimal_number(const char *s);
const char *cfg_kind_desc(const yt_node *n);
bool cfg_read_double(cfg_ctx *x, const yt_node *n, const char *path, cfg_range range, double *out);
void cfg_join_words(char *out, size_t cap, const char *const *words, size_t n);
void cfg_did_you_mean(char *out, size_t cap, const char *word, const char *const *allowed,
                      size_t n);
void cfg_check_keys_hint(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                         const char *const *allowed, size_t nallowed, const yt_node **values,
                         const cfg_keyhint *h);

/* config_lti.c: matrices */
bool cfg_is_positive_definite(cfg_ctx *x, int n, const double *a, int *pivot);
bool cfg_read_weight(cfg_ctx *x, const yt_node *n, const char *path, bool u, eilc_case *k);

/* config_lti.c: the LTI plant, its model and the estimator */
double **cfg_lti_slot(eilc_lti_matrices *s, int k);
void cfg_check_stationary_filter(cfg_ctx *x, const yt_node *etype, const eilc_config *c);
void cfg_read_lti(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const yt_node *etype,
                  bool etype_ok);
bool cfg_read_estimator_type(cfg_ctx *x, const yt_node *n, eilc_config *c);

/* config_lti.c: the reference */
void cfg_read_amplitude(cfg_ctx *x, const yt_node *n, eilc_config *c);
char *cfg_resolve_input(cfg_ctx *x, const char *config, const char *p);
void cfg_read_reference_csv(cfg_ctx *x, const yt_node *at, const char *path, long N, int nz,
                            double **out);

#endif
