/**
 * @file cfg_schema.h
 * @brief The configuration's schema (private to the loader): one table with every key — its
 *        path, the plant types that have it, its type, where it is stored, its default, unit,
 *        allowed values and meaning — and what the table drives: reading a section's keys and
 *        filling the defaults. The effective file, the hash and the keys table of
 *        docs/configuration.md (config_write.c) iterate the same table, so a key that is read is
 *        also written and hashed.
 *
 * Rows stand in the order in which messages list a section's allowed keys (section by
 * section, in the order of the top level's allowed keys). The effective file orders the
 * sections by cfg_sections[].write_rank and writes a row marked `after` right after that key.
 *
 * Keys of a custom type (CFG_PLANT_TYPE and below) are read by their section readers (the
 * LTI matrices, whose sizes come from one another; the amplitude; reference.file; the two
 * types, read first), but declared, written and hashed here like every other key.
 */
#ifndef EILC_CFG_SCHEMA_H
#define EILC_CFG_SCHEMA_H

#include "config/cfg_base.h"
#include "config/config.h"

/* ------------------------------------------------------------------------------------------ */
/* Sections                                                                                    */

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
    CFG_NSECTIONS,              ///< the top level's sections, in the order messages list them
    CFG_S_CASE = CFG_NSECTIONS, ///< an item of `cases`
} cfg_section;

typedef struct {
    const char *name;  ///< as written in the file; "cases[]" for an item of cases
    const char *where; ///< in "allowed keys in WHERE"
    int write_rank;    ///< the effective file's order of the top-level sections
} cfg_section_info;

extern const cfg_section_info cfg_sections[CFG_NSECTIONS + 1];

/* ------------------------------------------------------------------------------------------ */
/* Keys                                                                                        */

typedef enum {
    CFG_DOUBLE,   ///< double with a range
    CFG_INTEGER,  ///< long in [lo, hi]
    CFG_SEED,     ///< uint64_t in [lo, hi]
    CFG_LIST,     ///< `len` doubles, each with a range
    CFG_BOOL,     ///< bool
    CFG_ENUM,     ///< one of `names`, stored in the enum type `target`
    CFG_NAME,     ///< case name (char *, owned)
    CFG_PATH,     ///< file path, required (char *, owned)
    CFG_OPT_PATH, ///< file path or null (char *, owned, NULL: not requested)
    CFG_WEIGHT,   ///< Wu or We of a case: a number with a range, or a symmetric matrix
    /* read by the section readers themselves */
    CFG_PLANT_TYPE,     ///< eilc_plant_type, by the plant registry (plant.h)
    CFG_ESTIMATOR_TYPE, ///< eilc_estimator_type, by the estimator registry (estimator.h)
    CFG_MODEL_TYPE,     ///< must repeat plant.type; not stored
    CFG_AMPLITUDE,      ///< a number (double at offset), or a list of nz (amplitudes)
    CFG_FILE,           ///< reference.file: a path (char *) and the numbers read from it
    CFG_MATRIX,         ///< rdim x cdim (double *, NULL when a dimension is 0)
    CFG_SYMMETRIC,      ///< rdim x rdim symmetric, semidefinite (R_NONNEGATIVE) or definite
    CFG_VECTOR,         ///< rdim doubles (double *)
    CFG_CASES,          ///< the list of cases (eilc_config.cases)
    CFG_CASE_ESTIMATOR, ///< a case's own estimator: type and the ukf/pf keys (cfg_estimators.c)
    CFG_PLUGIN_LIB,     ///< plant.library of a plugin: a path (char *), the library loaded
    CFG_PARAMS,         ///< a plugin's parameters by name (double *, np values)
    CFG_NOTE            ///< not a key: a row of the keys table for keys marked CFG_GROUPED
} cfg_type;

typedef enum { T_NONE, T_WEIGHTING, T_SOLVER, T_SMOOTHER, T_RESAMPLING, T_INJECTION } cfg_enum_target;

/* The dimensions of an LTI system; CFG_D_NV is the size of the plant's noise v: ny, or nz when
 * z is measured directly (cfg_z_measured). */
enum { CFG_D_NX, CFG_D_NU, CFG_D_NY, CFG_D_NZ, CFG_D_NW, CFG_NDIMS, CFG_D_NV = CFG_NDIMS };
extern const char *const cfg_dim_names[CFG_NDIMS];

enum {
    CFG_UNHASHED = 1u << 0, ///< does not determine the numbers: left out of the hash
    CFG_GROUPED = 1u << 1,  ///< no row of its own in the keys table (a CFG_NOTE row tells it)
    CFG_UNLISTED = 1u << 2, ///< not in the allowed-keys lists of messages (model.type)
    CFG_STEP = 1u << 3,     ///< describes the built-in step: not with reference.file
    CFG_INHERITS = 1u << 4, ///< defaults to the double at `from` (the model: the plant's value)
    /** an enumeration written (and hashed) only when it is not at its default: a key added
     *  after results were recorded, whose default keeps the old behaviour, so that the old
     *  effective files and config hashes stay valid (estimator.smoother) */
    CFG_IF_SET = 1u << 5,
    /** a key of the estimator section that a case's own estimator (cases[].estimator) may set
     *  too, whatever its type (estimator.smoother; the keys of one type carry their
     *  `estimators` mask instead) */
    CFG_PER_CASE = 1u << 6
};

typedef struct {
    const char *key;     ///< within its section; NULL: the section itself (cases)
    cfg_section section; ///< CFG_S_CASE: a key of each item of cases
    unsigned plants;     ///< EILC_PLANT_BIT of each plant type that has the key
    unsigned estimators; ///< 0: any estimator; else 1 << type of each estimator.type that has it
    cfg_type type;
    bool in_case;    ///< stored in an eilc_case (the ilc section's or a case's)
    size_t offset;   ///< where it is stored, in the eilc_case or the eilc_config
    cfg_range range; ///< numbers, lists, weights; symmetric: R_POSITIVE = definite
    long long lo, hi;
    int len;                  ///< lists
    const char *const *names; ///< enumerations
    size_t nnames;
    cfg_enum_target target;
    int rdim, cdim; ///< matrices and vectors (CFG_D_*)
    size_t from;    ///< CFG_INHERITS
    unsigned flags;
    const char *after; ///< written right after this key of its section (NULL: in table order)
    /* the keys table: default (as written; for types and enumerations from the registries and
     * `names`), unit, what is allowed (NULL: from type and range) and meaning */
    const char *def, *unit, *allowed, *help;
} cfg_key;

extern const cfg_key cfg_schema[];
extern const size_t cfg_nschema;

/* The matrices of the system S, eq. (23)-(24): X(name, rows, columns, default, meaning) */
#define CFG_LTI_MATRICES(X)                                                                        \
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
    CFG_LTI_MATRICES(CFG_X_MATRIX_ENUM)
#undef CFG_X_MATRIX_ENUM
        CFG_NMATS
};

/** The key's path as in messages: "plant.Jm", "cases", "cases[].Wu". */
void cfg_key_path(char *out, size_t cap, const cfg_key *k);
bool cfg_key_applies(const cfg_key *k, eilc_plant_type p);
/** The keys of section s for plant type p in the allowed-keys order (no CFG_NOTE or
 *  CFG_UNLISTED rows), into out (at most max); returns the count. */
size_t cfg_section_keys(cfg_section s, eilc_plant_type p, const cfg_key **out, size_t max);
/** The same keys' names. */
size_t cfg_section_names(cfg_section s, eilc_plant_type p, const char **out, size_t max);
/** The key `key` of section s for plant type p (NULL if there is none). */
const cfg_key *cfg_schema_find(cfg_section s, eilc_plant_type p, const char *key);

/** Where k is stored in c (kase: the case of an in_case key; NULL for the ilc section's). */
void *cfg_key_ptr(const cfg_key *k, eilc_config *c, eilc_case *kase);
const void *cfg_key_cptr(const cfg_key *k, const eilc_config *c, const eilc_case *kase);
/** Dimension d (CFG_D_*) of the system k belongs to in c: the plant's for plant keys, the
 *  model's for model and estimator keys. */
int cfg_key_dim(const cfg_key *k, const eilc_config *c, int d);

/* ------------------------------------------------------------------------------------------ */
/* What the table drives                                                                       */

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

/**
 * Read section s (map: its value; NULL or null: empty) for plant type p at `path` ("plant",
 * "cases[2]"): check its keys (h: what unknown-key messages add, may be NULL), read and store
 * every key of a type up to CFG_WEIGHT into c or kase (in_case keys), and record where each
 * key but the two types (recorded when they are read first) was given. Keys of custom types
 * are only found: their readers take them from out.
 */
void cfg_read_section(cfg_ctx *x, const yt_node *map, cfg_section s, eilc_plant_type p,
                      const char *path, eilc_config *c, eilc_case *kase, const cfg_keyhint *h,
                      cfg_values *out);
/** What cfg_read_section() found for `key` (NULL: not a key of the section, a bug). */
const cfg_value *cfg_value_of(const cfg_values *v, const char *key);

/** The keys of section s (plant type p) that default to another key's value take it now (the
 *  joint's model: the plant's values as read). */
void cfg_schema_inherit(cfg_section s, eilc_plant_type p, eilc_config *c);

/** results/<name of the configuration file without .yaml/.yml>.csv ("default" without a
 *  file): output.csv's default. NULL when out of memory. */
char *cfg_default_csv_path(const char *file);

/** Fill c (zeroed) with every key's default from the table: the first plant type, its first
 *  estimator, one case "default" with the ilc section's values. EILC_ERR_BUG if a default in
 *  the table does not read as its type. */
eilc_status cfg_schema_defaults(eilc_config *c);

/** Dimension d (CFG_D_*) of c's loaded plugin (plant.type plugin): nx, ntau (CFG_D_NU), ny
 *  (and CFG_D_NV), nz, nw; 0 without a plugin. */
int cfg_plugin_dim(const eilc_config *c, int d);

#endif
