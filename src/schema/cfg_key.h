/**
 * @file cfg_key.h
 * @brief One row of the configuration's schema: a key — its section, its type, where its value
 *        is stored, its range, default, unit, allowed values and meaning.
 *
 * The rows of a configuration come from several tables: the plant-independent keys
 * (config/cfg_keys.c), each plant type's own (its module under plants/, next to the settings
 * struct the offsets point into) and each estimator's own (its module under estimators/). A
 * row says which of these structs its offset points into (cfg_base); the reader, the defaults,
 * the effective file, the hash, the keys table and the frees all follow from the rows
 * (cfg_rows.h), so a key is one row where its value lives.
 *
 * This header is data only: no function, and nothing of the configuration above it.
 */
#ifndef EILC_CFG_KEY_H
#define EILC_CFG_KEY_H

#include <stdbool.h>
#include <stddef.h>

/** The sections of a configuration file, in the order messages list them; CFG_S_CASE is an
 *  item of `cases`; the sections after it are mappings within a section. */
typedef enum {
    CFG_S_PLANT,
    CFG_S_CONTROLLER,
    CFG_S_SAMPLING,
    CFG_S_REFERENCE,
    CFG_S_ESTIMATOR,
    CFG_S_MODEL,
    CFG_S_ILC,
    CFG_S_MONTECARLO,
    CFG_S_CASES,
    CFG_S_OUTPUT,
    CFG_S_LOG,                  ///< the machine's files: eilc step and simulate (cfg_log.h)
    CFG_NSECTIONS,              ///< the top level's sections
    CFG_S_CASE = CFG_NSECTIONS, ///< an item of `cases`
    /* mappings inside the ilc section and a case (a CFG_MAPPING row names its section) */
    CFG_S_CONSTRAINTS, ///< ilc.constraints, cases[].constraints: bounds of the update
    CFG_S_QFILTER,     ///< ilc.q_filter, cases[].q_filter: the Q filter of a learning law
    CFG_NALLSECTIONS
} cfg_section;

/** Ranges of numbers. */
typedef enum { R_ANY, R_POSITIVE, R_NONNEGATIVE, R_UNIT } cfg_range;

typedef enum {
    CFG_DOUBLE,   ///< double with a range
    CFG_INTEGER,  ///< long in [lo, hi]
    CFG_SEED,     ///< uint64_t in [lo, hi]
    CFG_LIST,     ///< `len` doubles, each with a range
    CFG_BOOL,     ///< bool
    CFG_ENUM,     ///< one of `names`, stored as its index (an int-sized enum)
    CFG_NAME,     ///< case name (char *, owned)
    CFG_PATH,     ///< file path, required (char *, owned)
    CFG_OPT_PATH, ///< file path or null (char *, owned, NULL: not requested)
    CFG_GAIN,     ///< a gain of a learning law (eilc_law_gain): a number (times the identity),
                  ///< or an rdim x cdim matrix
    CFG_BOUND,    ///< a bound of the update (eilc_bound): a number (every component) or a list
                  ///< of rdim numbers, each finite and in the row's range; absent by default
    CFG_WEIGHT,   ///< Wu or We of a case (eilc_weight): a number with a range, or a symmetric
                  ///< rdim x rdim matrix (rdim CFG_D_NU: PSD, CFG_D_NZ: PD)
    /* read by the section readers themselves; written, hashed and freed from the row */
    CFG_PLANT_TYPE,     ///< the plant registry's index (names: the registry's)
    CFG_ESTIMATOR_TYPE, ///< the estimator registry's index (names: the registry's)
    CFG_MODEL_TYPE,     ///< must repeat plant.type; not stored
    CFG_AMPLITUDE,      ///< a number, or a list of nz (eilc_amplitude)
    CFG_FILE,           ///< reference.file: a path and the numbers read from it (eilc_data_file)
    CFG_MATRIX,         ///< rdim x cdim (double *, owned, NULL when a dimension is 0)
    CFG_SYMMETRIC,      ///< rdim x rdim symmetric, semidefinite (R_NONNEGATIVE) or definite
    CFG_VECTOR,         ///< rdim doubles (double *, owned)
    CFG_CASES,          ///< the list of cases
    CFG_CASE_ESTIMATOR, ///< a case's own estimator: type and that type's keys
    CFG_MAPPING,        ///< a mapping of the rows of section `sub` (offset: a bool, given)
    CFG_CUSTOM,         ///< a plant's own kind of value: its class reads, writes and frees it
    CFG_NOTE,           ///< not a key: a row of the keys table for keys marked CFG_GROUPED
    CFG_SPLICE,         ///< not a key: where the plant's (or the estimators') rows stand
    CFG_LOG_COLUMNS     ///< log.columns: eilc's column names to a file's (eilc_log_format)
} cfg_type;

/** The struct a row's offset points into. */
typedef enum {
    CFG_IN_CONFIG,    ///< the configuration (eilc_config)
    CFG_IN_CASE,      ///< a case, or the ilc section's defaults for every case (eilc_case)
    CFG_IN_PLANT,     ///< the plant type's settings (its class's struct)
    CFG_IN_FILTER,    ///< what a filter assumes, sized by the model (eilc_filter_spec)
    CFG_IN_ESTIMATOR, ///< the estimator section's, or a case's own, eilc_estimator_spec
    CFG_IN_EST_OWN,   ///< that spec's settings: the struct of the estimator type owning the row
    CFG_NBASES
} cfg_base;

/** The dimensions of a system; CFG_D_NV is the size of the plant's measurement noise v (ny,
 *  or nz when z is measured directly). */
enum { CFG_D_NX, CFG_D_NU, CFG_D_NY, CFG_D_NZ, CFG_D_NW, CFG_NDIMS, CFG_D_NV = CFG_NDIMS };

/** What a CFG_SPLICE row splices in. */
enum { CFG_SPLICE_PLANT = 1, CFG_SPLICE_ESTIMATORS = 2 };

enum {
    CFG_UNHASHED = 1u << 0, ///< does not determine the numbers: left out of the hash
    CFG_GROUPED = 1u << 1,  ///< no row of its own in the keys table (a CFG_NOTE row tells it)
    CFG_UNLISTED = 1u << 2, ///< not in the allowed-keys lists of messages (model.type)
    CFG_STEP = 1u << 3,     ///< describes the built-in step: not with reference.file
    CFG_INHERITS = 1u << 4, ///< defaults to the double at `from` of the same struct (the
                            ///< model: the plant's value)
    /** written (and hashed) only when it is not at its default: a key added after results
     *  were recorded, whose default keeps the old behaviour, so that the old effective files
     *  and config hashes stay valid (estimator.smoother) */
    CFG_IF_SET = 1u << 5,
    /** a key of the estimator section that a case's own estimator (cases[].estimator) may set
     *  too, whatever its type (estimator.smoother; the keys of one type carry `estimators`) */
    CFG_PER_CASE = 1u << 6,
    /** the offset holds a double * to owned storage: CFG_DOUBLE its first entry, CFG_LIST its
     *  first `len` entries (estimator.Q, R, P0, x0 of the joint, in the filter's matrices) */
    CFG_INDIRECT = 1u << 7,
    /** with CFG_INDIRECT and CFG_LIST: the list is the diagonal of a len x len matrix */
    CFG_DIAGONAL = 1u << 8,
    /** a filter's assumption (estimator.Q, R, P0, x0): used only with an estimator that runs
     *  a filter */
    CFG_FILTER_KEY = 1u << 9,
    /** no default: where its law uses it, it must be given (a number is NaN until then) */
    CFG_REQUIRED = 1u << 10
};

/** One key. Rows stand in the order in which messages list a section's allowed keys; the
 *  effective file writes a section's rows in that order, a row marked `after` right after
 *  that key. */
typedef struct cfg_key {
    const char *key;     ///< within its section; NULL: the section itself (cases)
    cfg_section section; ///< CFG_S_CASE: a key of each item of cases
    cfg_base base;       ///< the struct `offset` points into
    /** 0: any estimator; else 1 << type of each estimator.type that has it (an estimator's
     *  own keys: written, hashed and accepted only with that type) */
    unsigned estimators;
    /** 0: any learning law; else 1 << law of each ilc.law that has it (a law's own keys:
     *  written, hashed and accepted only with that law) */
    unsigned laws;
    cfg_type type;
    size_t offset;   ///< where it is stored, in the struct of `base`
    cfg_range range; ///< numbers, lists, weights; symmetric: R_POSITIVE = definite
    long long lo, hi;
    int len;                  ///< lists
    const char *const *names; ///< enumerations and the two types: the names by index
    size_t nnames;
    int rdim, cdim; ///< matrices, vectors and weights (CFG_D_*)
    size_t from;    ///< CFG_INHERITS
    unsigned flags;
    int splice;        ///< CFG_SPLICE rows: CFG_SPLICE_*
    cfg_section sub;   ///< CFG_MAPPING rows: the section of its keys
    const char *after; ///< written right after this key of its section (NULL: in table order)
    /* the keys table: default (as written; for types and enumerations from the registries and
     * `names`), unit, what is allowed (NULL: from type and range) and meaning */
    const char *def, *unit, *allowed, *help;
} cfg_key;

#endif
