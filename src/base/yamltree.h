/**
 * @file yamltree.h
 * @brief A small YAML node tree with source positions (private to the config module).
 *
 * libyaml's own document loader keeps marks but loses the scalar style and does not let the
 * caller splice nodes from another parse into a document. This tree is built from libyaml's
 * event stream and keeps, for every node, where it was written (file:line:column, or the text of
 * a command-line override) and whether a scalar was plain or quoted, which is what the
 * configuration checks need to say "expected a number, got a quoted string" at the right place.
 *
 * Aliases are expanded into copies of the anchored node. The tree they make is bounded — in
 * nodes, in bytes and in depth (YT_MAX_*), each counted before it is allocated — so that a
 * "billion laughs" document, or a few thousand aliases of a large scalar, is refused (YT_LIMIT)
 * after at most YT_MAX_BYTES instead of exhausting memory. Merge keys (`<<`) are not
 * interpreted.
 */
#ifndef EILC_YAMLTREE_H
#define EILC_YAMLTREE_H

#include <stdbool.h>
#include <stddef.h>

/** The limits of a tree, aliases expanded. A document without aliases never reaches the bytes
 *  limit: its text is at most 1.5 times the configuration file's 16 MiB (an escape "\L" of two
 *  bytes is the three of U+2028), and YT_MAX_NODES nodes take 29 MB more. */
enum {
    YT_MAX_DEPTH = 200,     ///< nesting levels (the configuration needs 4)
    YT_MAX_NODES = 250000,  ///< nodes (a configuration has a few hundred)
    YT_MAX_BYTES = 64 << 20 ///< bytes of the tree: nodes, their text, their slots
};

typedef enum { YT_SCALAR, YT_SEQUENCE, YT_MAPPING } yt_kind;

/** Where a node was written. line == 0: no position (the node came from an override). */
typedef struct {
    const char *origin; ///< file name or "--set PATH=VALUE"; not owned, outlives the tree
    int line;           ///< 1-based, 0 if none
    int column;         ///< 1-based, 0 if none
} yt_mark;

typedef struct yt_node yt_node;

typedef struct {
    yt_node *key;
    yt_node *value;
} yt_pair;

struct yt_node {
    yt_kind kind;
    yt_mark mark;
    /* scalars */
    char *text; ///< NUL-terminated (may also contain NULs: use len)
    size_t len; ///< bytes in text
    bool plain; ///< plain style and no !!str tag: may be a number, boolean or null
    /* sequences (items) and mappings (pairs) */
    size_t n;
    size_t cap;
    yt_node **items;
    yt_pair *pairs;
};

typedef enum {
    YT_OK,
    YT_EMPTY,    ///< no document at all (empty input or only comments)
    YT_SYNTAX,   ///< libyaml reported an error; see yt_error
    YT_MULTIPLE, ///< more than one document
    YT_LIMIT,    ///< too deep, too many nodes or too many bytes (alias expansion)
    YT_NOMEM
} yt_result;

typedef struct {
    char msg[512]; ///< what is wrong, without a location
    yt_mark mark;  ///< where
} yt_error;

/**
 * Parse one YAML document from text[0..len). origin is stored in every node's mark (the caller
 * keeps it alive as long as the tree); with positions false the marks carry no line/column.
 * On YT_OK *root is the document's root node (free with yt_free); otherwise *root is NULL and
 * e describes the problem (for YT_EMPTY the mark is line 1 column 1).
 */
yt_result yt_parse(const char *text, size_t len, const char *origin, bool positions, yt_node **root,
                   yt_error *e);

/** New nodes (NULL when out of memory). A scalar copies len bytes of text. */
yt_node *yt_new_scalar(const char *text, size_t len, bool plain, yt_mark mark);
yt_node *yt_new_collection(yt_kind kind, yt_mark mark);

/** Append to a sequence / mapping; the collection takes ownership. false when out of memory. */
bool yt_append_item(yt_node *seq, yt_node *item);
bool yt_append_pair(yt_node *map, yt_node *key, yt_node *value);

/** True for the plain scalars YAML reads as null: empty, ~, null, Null, NULL. */
bool yt_is_null(const yt_node *node);

/** Free a node and everything under it (NULL is fine). */
void yt_free(yt_node *node);

#endif
