/**
 * @file cfg_base.h
 * @brief The configuration loader's toolbox: the message collector, how values are shown in
 *        messages, the scalar readers, key checking with did-you-mean, and where each key was
 *        given.
 *
 * It knows no key, no plant and no estimator: the rows' machinery (cfg_rows.h), the plants'
 * and the configuration's readers stand on it, and it calls none of them.
 *
 * Every problem is one message "LOCATION: key.path: VALUE: what is allowed" (STYLE.md practice
 * 6), collected in a cfg_ctx and handed out sorted by position (cfg_flush_messages), so that
 * all problems of a file are reported at once, in file order.
 */
#ifndef EILC_CFG_BASE_H
#define EILC_CFG_BASE_H

#include "base/yamltree.h"
#include "eilc/error.h"
#include "schema/cfg_key.h"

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
    /* where each key given got its value (cfg_record_origin), handed to the configuration when
     * it loads */
    struct eilc_config_origin *origins;
    int norigins;
} cfg_ctx;

/** Where one key got its value (eilc_config_origin). */
struct eilc_config_origin {
    char *key;  ///< dotted path, e.g. "estimator.type", "cases[1].Wu" (owns text's block too)
    char *text; ///< "FILE:LINE:COL: estimator.type: VALUE", as configuration messages start
};

/** Remember in x where key got its value, "LOC: KEY: VALUE" as a message about it would start
 *  (for eilc_config_origin()). */
void cfg_record_origin(cfg_ctx *x, const char *key, const yt_node *n);

/** Free n origins (NULL is fine). */
void cfg_free_origins(struct eilc_config_origin *o, int n);

/** "LOC: PATH: VALUE: message"; path and value may be NULL (left out). */
void cfg_report_mark(cfg_ctx *x, yt_mark m, const char *path, const char *value, const char *fmt,
                     ...) CFG_PRINTF(5, 6);
/** A problem with a node's value: "LOC: PATH: VALUE: message" (VALUE as cfg_show_value). */
void cfg_report_value(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
/** A problem with a (list) value, shown in flow style: "LOC: PATH: [[0], [1]]: message". */
void cfg_report_flow(cfg_ctx *x, const yt_node *n, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);
/** A problem with a key itself: "LOC: PATH: message". */
void cfg_report_key(cfg_ctx *x, const yt_node *key, const char *path, const char *fmt, ...)
    CFG_PRINTF(4, 5);

/** Hand the collected messages to err in position order (at most EILC_ERROR_MSG_MAX bytes of
 *  whole lines; the last says how many were left out, naming origin) and free them. */
void cfg_flush_messages(cfg_ctx *x, eilc_error *err, const char *origin);
/** Free the collected messages unread (out of memory: that is the one thing reported). */
void cfg_drop_messages(cfg_ctx *x);

/* ------------------------------------------------------------------------------------------ */
/* Values in messages                                                                          */

/** A character YAML carries as it is in a double-quoted scalar or a comment. */
bool cfg_yaml_plain_char(uint32_t c);
/** A scalar as written (quoted ones in double quotes, escaped), or a collection's summary
 *  ("[list of 3]", "{mapping}"). */
void cfg_show_value(char *buf, size_t cap, const yt_node *n);
/** A value in YAML flow style, e.g. [[0], [1], [2]]; cut with "..." when long. */
void cfg_show_flow(char *buf, size_t cap, const yt_node *n);
/** A matrix (column-major, rows x cols) as [[a, b], [c, d]]. */
void cfg_show_matrix(char *buf, size_t cap, const double *v, int rows, int cols);
/** Shortest "%.Ng" that reads back to the same double (N = 15..17), in one of a ring of 16
 *  buffers, so that one printf may format several numbers. */
const char *cfg_num(double v);
/** path + "." + key (key alone at the top level), truncated to PATH_CAP. */
void cfg_child_path(char *out, const char *path, const char *key);
/** path + "[i]", truncated to PATH_CAP. */
void cfg_item_path(char *out, const char *path, size_t i);

/* ------------------------------------------------------------------------------------------ */
/* Scalars                                                                                     */

/** What a string is, for its rules and messages. */
typedef enum {
    CFG_STR_NAME,    ///< case name: non-empty, <= CASE_NAME_MAX bytes, no control characters
    CFG_STR_PATH,    ///< file path, required
    CFG_STR_OPT_PATH ///< file path, null/~/empty for "not requested"
} cfg_string_kind;

bool cfg_equal_nocase(const char *a, const char *b);
/** .nan, NaN, -.inf, +Infinity, ... in any case. */
bool cfg_is_nonfinite_word(const char *s);
/** [+-] digits [. digits] [e [+-] digits], with at least one mantissa digit. */
bool cfg_is_decimal_number(const char *s);
/** "a list", "a mapping", "null", "a scalar" or "a quoted string". */
const char *cfg_kind_desc(const yt_node *n);

/* Each reader reports what is wrong (and returns false) or stores the value. */
bool cfg_read_double(cfg_ctx *x, const yt_node *n, const char *path, cfg_range range, double *out);
bool cfg_read_integer(cfg_ctx *x, const yt_node *n, const char *path, long long lo, long long hi,
                      long long *out);
bool cfg_read_bool(cfg_ctx *x, const yt_node *n, const char *path, bool *out);
/** One of names[0..nnames); *out its index. */
bool cfg_read_enum(cfg_ctx *x, const yt_node *n, const char *path, const char *const *names,
                   size_t nnames, int *out);
/** On success *out is a new string (NULL: an optional path not requested). */
bool cfg_read_string(cfg_ctx *x, const yt_node *n, const char *path, cfg_string_kind kind,
                     char **out);

/* ------------------------------------------------------------------------------------------ */
/* Keys                                                                                        */

/** words joined by ", ". */
void cfg_join_words(char *out, size_t cap, const char *const *words, size_t n);
/** " (did you mean 'x'?)" for the allowed word nearest to word, or "". */
void cfg_did_you_mean(char *out, size_t cap, const char *word, const char *const *allowed,
                      size_t n);

/** What an unknown-key message adds for sections whose keys depend on plant.type. */
typedef struct {
    const char *type_note;    ///< e.g. "plant.type lti": "unknown key for plant.type lti; ..."
    const char *const *other; ///< keys that belong elsewhere (NULL: none)
    size_t nother;
    const char *other_note; ///< "is a key of plant.type lti", said of a key in `other`
} cfg_keyhint;

/**
 * Check the keys of a mapping against `allowed`: every key a scalar, no key twice, no unknown
 * key (with a near-miss suggestion). values[i] is the value of allowed[i] or NULL. `where`
 * names the mapping in "allowed keys in WHERE"; h (may be NULL) adds to unknown-key messages.
 */
void cfg_check_keys(cfg_ctx *x, const yt_node *map, const char *path, const char *where,
                    const char *const *allowed, size_t nallowed, const yt_node **values,
                    const cfg_keyhint *h);
/** The value of `key` in a mapping (its first occurrence), NULL if absent or not a mapping. */
const yt_node *cfg_find_key(const yt_node *map, const char *key);


/** An input file named in the configuration (reference.file, plant.library): relative to the
 *  configuration file's folder (config; the working directory when NULL), made absolute so that
 *  the effective configuration, written elsewhere, names the same file. NULL when out of memory
 *  (x->nomem). */
char *cfg_resolve_input(cfg_ctx *x, const char *config, const char *p);

#endif
