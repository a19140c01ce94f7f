/* A YAML node tree with marks, built from libyaml's event stream (see yamltree.h). */
#include "base/yamltree.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

/* An anchor: its name and the node it names, in the tree being built (not owned). The anchors
 * are a hash table (open addressing, at most half full): a document may hold as many anchors
 * and aliases as it has nodes, and a linear search for each alias would make a file of a few
 * MiB cost minutes. A name defined again names the newer node from there on (YAML 1.2 §3.2.2.2:
 * an alias refers to the most recent anchor of that name). */
typedef struct {
    char *name; ///< NULL: a free slot
    const yt_node *node;
} yt_anchor;

typedef struct {
    yt_node *node;
    yt_node *pending_key; ///< mappings: key read, value not yet (owned until paired)
    char *anchor;         ///< anchor to register when the collection ends (owned)
} yt_frame;

typedef struct {
    const char *origin;
    bool positions;
    yt_node *root;
    yt_frame stack[YT_MAX_DEPTH];
    size_t depth;
    yt_anchor *anchors; ///< capanchors slots (a power of two), nanchors used
    size_t nanchors, capanchors;
    size_t nnodes; ///< nodes in the tree, aliases expanded
    size_t bytes;  ///< what they take (node_bytes), aliases expanded
    yt_error *e;
} yt_builder;

static yt_mark mark_of(const yt_builder *b, yaml_mark_t m)
{
    yt_mark out = {b->origin, 0, 0};
    if (b->positions) {
        out.line = (int)m.line + 1;
        out.column = (int)m.column + 1;
    }
    return out;
}

static void set_error(yt_error *e, yt_mark mark, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static void set_error(yt_error *e, yt_mark mark, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->mark = mark;
}

yt_node *yt_new_scalar(const char *text, size_t len, bool plain, yt_mark mark)
{
    yt_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->text = malloc(len + 1);
    if (!n->text) {
        free(n);
        return NULL;
    }
    if (len > 0)
        memcpy(n->text, text, len);
    n->text[len] = '\0';
    n->len = len;
    n->kind = YT_SCALAR;
    n->plain = plain;
    n->mark = mark;
    return n;
}

yt_node *yt_new_collection(yt_kind kind, yt_mark mark)
{
    yt_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->kind = kind;
    n->mark = mark;
    return n;
}

/* Make room for one more item or pair. */
static bool grow(yt_node *c)
{
    if (c->n < c->cap)
        return true;
    size_t cap = c->cap ? 2 * c->cap : 4;
    if (c->kind == YT_SEQUENCE) {
        yt_node **items = realloc(c->items, cap * sizeof *items);
        if (!items)
            return false;
        c->items = items;
    } else {
        yt_pair *pairs = realloc(c->pairs, cap * sizeof *pairs);
        if (!pairs)
            return false;
        c->pairs = pairs;
    }
    c->cap = cap;
    return true;
}

bool yt_append_item(yt_node *seq, yt_node *item)
{
    if (seq->kind != YT_SEQUENCE || !grow(seq))
        return false;
    seq->items[seq->n++] = item;
    return true;
}

bool yt_append_pair(yt_node *map, yt_node *key, yt_node *value)
{
    if (map->kind != YT_MAPPING || !grow(map))
        return false;
    map->pairs[map->n].key = key;
    map->pairs[map->n].value = value;
    map->n++;
    return true;
}

bool yt_is_null(const yt_node *node)
{
    if (!node || node->kind != YT_SCALAR || !node->plain)
        return false;
    static const char *const nulls[] = {"", "~", "null", "Null", "NULL"};
    for (size_t i = 0; i < sizeof nulls / sizeof nulls[0]; i++)
        if (strcmp(node->text, nulls[i]) == 0 && node->len == strlen(nulls[i]))
            return true;
    return false;
}

void yt_free(yt_node *node)
{
    if (!node)
        return;
    free(node->text);
    for (size_t i = 0; i < node->n; i++) {
        if (node->kind == YT_SEQUENCE) {
            yt_free(node->items[i]);
        } else {
            yt_free(node->pairs[i].key);
            yt_free(node->pairs[i].value);
        }
    }
    free(node->items);
    free(node->pairs);
    free(node);
}

/* What a node of len bytes of text takes in the tree: its struct, its text and its slot in the
 * collection that holds it, with the slack of that array's doubling (a slot is at most one
 * yt_pair, the array at most twice what it holds). */
static size_t node_bytes(size_t len)
{
    return sizeof(yt_node) + 2 * sizeof(yt_pair) + len + 1;
}

/* Count a new node of len bytes of text against the limits, before it is allocated: the
 * number of nodes and, since one alias can copy a scalar of megabytes, their size in bytes. */
static yt_result count_node(yt_builder *b, yt_mark mark, size_t len)
{
    if (++b->nnodes > YT_MAX_NODES) {
        set_error(b->e, mark, "more than %d nodes (alias expansion?)", YT_MAX_NODES);
        return YT_LIMIT;
    }
    size_t add = node_bytes(len);
    if (len > YT_MAX_BYTES || b->bytes + add > YT_MAX_BYTES) {
        set_error(b->e, mark,
                  "the document, its aliases expanded, takes more than %d MiB; a configuration "
                  "takes a few KiB (aliases that copy large nodes many times?)",
                  (int)(YT_MAX_BYTES >> 20));
        return YT_LIMIT;
    }
    b->bytes += add;
    return YT_OK;
}

/* Deep copy of an anchored node for an alias; depth is the nesting level of the copy. */
static yt_result copy_node(yt_builder *b, const yt_node *src, size_t depth, yt_mark at,
                           yt_node **out)
{
    *out = NULL;
    if (depth > YT_MAX_DEPTH) {
        set_error(b->e, at, "nesting deeper than %d levels (through an alias)", YT_MAX_DEPTH);
        return YT_LIMIT;
    }
    yt_result r = count_node(b, at, src->len);
    if (r != YT_OK)
        return r;
    yt_node *n = src->kind == YT_SCALAR ? yt_new_scalar(src->text, src->len, src->plain, src->mark)
                                        : yt_new_collection(src->kind, src->mark);
    if (!n)
        return YT_NOMEM;
    for (size_t i = 0; i < src->n; i++) {
        if (src->kind == YT_SEQUENCE) {
            yt_node *item;
            r = copy_node(b, src->items[i], depth + 1, at, &item);
            if (r == YT_OK && !yt_append_item(n, item)) {
                yt_free(item);
                r = YT_NOMEM;
            }
        } else {
            yt_node *k = NULL, *v = NULL;
            r = copy_node(b, src->pairs[i].key, depth + 1, at, &k);
            if (r == YT_OK)
                r = copy_node(b, src->pairs[i].value, depth + 1, at, &v);
            if (r == YT_OK && !yt_append_pair(n, k, v))
                r = YT_NOMEM;
            if (r != YT_OK) {
                yt_free(k);
                yt_free(v);
            }
        }
        if (r != YT_OK) {
            yt_free(n);
            return r;
        }
    }
    *out = n;
    return YT_OK;
}

/* FNV-1a of an anchor's name. */
static size_t anchor_hash(const char *name)
{
    uint64_t h = 14695981039346656037u;
    for (const unsigned char *p = (const unsigned char *)name; *p; p++)
        h = (h ^ *p) * 1099511628211u;
    return (size_t)h;
}

/* The slot of name in the table: where it is, or the free slot where it would go. */
static yt_anchor *anchor_slot(yt_anchor *table, size_t cap, const char *name)
{
    size_t i = anchor_hash(name) & (cap - 1);
    while (table[i].name && strcmp(table[i].name, name) != 0)
        i = (i + 1) & (cap - 1);
    return &table[i];
}

/* The node an alias names, NULL if no anchor has that name (yet). */
static const yt_node *find_anchor(const yt_builder *b, const char *name)
{
    return b->capanchors ? anchor_slot(b->anchors, b->capanchors, name)->node : NULL;
}

/* Register name (taken over) for node; a name defined before names node from now on. */
static yt_result add_anchor(yt_builder *b, char *name, const yt_node *node)
{
    if (2 * (b->nanchors + 1) > b->capanchors) {
        size_t cap = b->capanchors ? 2 * b->capanchors : 16;
        yt_anchor *t = calloc(cap, sizeof *t);
        if (!t) {
            free(name);
            return YT_NOMEM;
        }
        for (size_t i = 0; i < b->capanchors; i++)
            if (b->anchors[i].name)
                *anchor_slot(t, cap, b->anchors[i].name) = b->anchors[i];
        free(b->anchors);
        b->anchors = t;
        b->capanchors = cap;
    }
    yt_anchor *a = anchor_slot(b->anchors, b->capanchors, name);
    if (a->name) {
        free(name); /* redefined */
    } else {
        a->name = name;
        b->nanchors++;
    }
    a->node = node;
    return YT_OK;
}

static char *dup_anchor(const yaml_char_t *anchor, bool *nomem)
{
    if (!anchor)
        return NULL;
    char *s = malloc(strlen((const char *)anchor) + 1);
    if (!s)
        *nomem = true;
    else
        strcpy(s, (const char *)anchor);
    return s;
}

/* Put a complete (or just started) node where the open collection expects it. */
static yt_result attach(yt_builder *b, yt_node *node)
{
    if (b->depth == 0) {
        b->root = node;
        return YT_OK;
    }
    yt_frame *top = &b->stack[b->depth - 1];
    if (top->node->kind == YT_SEQUENCE) {
        if (!yt_append_item(top->node, node))
            goto nomem;
    } else if (!top->pending_key) {
        top->pending_key = node;
    } else {
        if (!yt_append_pair(top->node, top->pending_key, node))
            goto nomem;
        top->pending_key = NULL;
    }
    return YT_OK;
nomem:
    yt_free(node);
    return YT_NOMEM;
}

static yt_result on_event(yt_builder *b, const yaml_event_t *ev, int *ndocs)
{
    yt_mark mark = mark_of(b, ev->start_mark);
    yt_result r = YT_OK;
    bool nomem = false;
    switch (ev->type) {
    case YAML_DOCUMENT_START_EVENT:
        if (++*ndocs > 1) {
            set_error(b->e, mark,
                      "multiple YAML documents: a second one starts here; the configuration "
                      "must be one document");
            return YT_MULTIPLE;
        }
        return YT_OK;
    case YAML_ALIAS_EVENT: {
        const char *name = (const char *)ev->data.alias.anchor;
        const yt_node *target = find_anchor(b, name);
        if (!target) {
            set_error(b->e, mark, "undefined alias '*%s'", name);
            return YT_SYNTAX;
        }
        yt_node *copy;
        r = copy_node(b, target, b->depth + 1, mark, &copy);
        if (r != YT_OK)
            return r;
        return attach(b, copy);
    }
    case YAML_SCALAR_EVENT: {
        if ((r = count_node(b, mark, ev->data.scalar.length)) != YT_OK)
            return r;
        const char *tag = (const char *)ev->data.scalar.tag;
        bool plain = ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE &&
                     !(tag && (strcmp(tag, "tag:yaml.org,2002:str") == 0 || strcmp(tag, "!") == 0));
        yt_node *n =
            yt_new_scalar((const char *)ev->data.scalar.value, ev->data.scalar.length, plain, mark);
        if (!n)
            return YT_NOMEM;
        if ((r = attach(b, n)) != YT_OK)
            return r;
        char *anchor = dup_anchor(ev->data.scalar.anchor, &nomem);
        if (nomem)
            return YT_NOMEM;
        return anchor ? add_anchor(b, anchor, n) : YT_OK;
    }
    case YAML_SEQUENCE_START_EVENT:
    case YAML_MAPPING_START_EVENT: {
        if (b->depth == YT_MAX_DEPTH) {
            set_error(b->e, mark, "nesting deeper than %d levels", YT_MAX_DEPTH);
            return YT_LIMIT;
        }
        if ((r = count_node(b, mark, 0)) != YT_OK)
            return r;
        bool seq = ev->type == YAML_SEQUENCE_START_EVENT;
        const yaml_char_t *a = seq ? ev->data.sequence_start.anchor : ev->data.mapping_start.anchor;
        char *anchor = dup_anchor(a, &nomem);
        if (nomem)
            return YT_NOMEM;
        yt_node *n = yt_new_collection(seq ? YT_SEQUENCE : YT_MAPPING, mark);
        if (!n) {
            free(anchor);
            return YT_NOMEM;
        }
        if ((r = attach(b, n)) != YT_OK) {
            free(anchor);
            return r;
        }
        b->stack[b->depth].node = n;
        b->stack[b->depth].pending_key = NULL;
        b->stack[b->depth].anchor = anchor;
        b->depth++;
        return YT_OK;
    }
    case YAML_SEQUENCE_END_EVENT:
    case YAML_MAPPING_END_EVENT: {
        yt_frame *top = &b->stack[--b->depth];
        char *anchor = top->anchor;
        top->anchor = NULL;
        return anchor ? add_anchor(b, anchor, top->node) : YT_OK;
    }
    default: /* stream start/end, document end */
        return YT_OK;
    }
}

/* Line and column (1-based, in bytes) of a byte offset: reader errors carry only the offset. */
static yt_mark mark_at_offset(const yt_builder *b, const char *text, size_t len, size_t offset)
{
    yt_mark m = {b->origin, 0, 0};
    if (!b->positions)
        return m;
    m.line = 1;
    m.column = 1;
    for (size_t i = 0; i < offset && i < len; i++) {
        if (text[i] == '\n') {
            m.line++;
            m.column = 1;
        } else {
            m.column++;
        }
    }
    return m;
}

/* libyaml's error, as "problem (context at line L, column C)". */
static yt_result parser_error(const yt_builder *b, const yaml_parser_t *p, const char *text,
                              size_t len)
{
    yt_error *e = b->e;
    if (p->error == YAML_MEMORY_ERROR)
        return YT_NOMEM;
    const char *problem = p->problem ? p->problem : "unknown problem";
    if (p->error == YAML_READER_ERROR) {
        if (p->problem_value != -1)
            snprintf(e->msg, sizeof e->msg, "invalid input: %s (#%X at byte %zu)", problem,
                     (unsigned)p->problem_value, p->problem_offset);
        else
            snprintf(e->msg, sizeof e->msg, "invalid input: %s (at byte %zu)", problem,
                     p->problem_offset);
        e->mark = mark_at_offset(b, text, len, p->problem_offset);
        return YT_SYNTAX;
    }
    e->mark = mark_of(b, p->problem_mark);
    if (p->context && b->positions)
        snprintf(e->msg, sizeof e->msg, "%s (%s at line %d, column %d)", problem, p->context,
                 (int)p->context_mark.line + 1, (int)p->context_mark.column + 1);
    else if (p->context)
        snprintf(e->msg, sizeof e->msg, "%s (%s)", problem, p->context);
    else
        snprintf(e->msg, sizeof e->msg, "%s", problem);
    return YT_SYNTAX;
}

yt_result yt_parse(const char *text, size_t len, const char *origin, bool positions, yt_node **root,
                   yt_error *e)
{
    *root = NULL;
    e->msg[0] = '\0';
    e->mark = (yt_mark){origin, positions ? 1 : 0, positions ? 1 : 0};

    yt_builder *b = calloc(1, sizeof *b);
    if (!b)
        return YT_NOMEM;
    b->origin = origin;
    b->positions = positions;
    b->e = e;

    yaml_parser_t p;
    if (!yaml_parser_initialize(&p)) {
        free(b);
        return YT_NOMEM;
    }
    yaml_parser_set_input_string(&p, (const unsigned char *)text, len);

    yt_result r = YT_OK;
    int ndocs = 0;
    for (bool done = false; !done && r == YT_OK;) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&p, &ev)) {
            r = parser_error(b, &p, text, len);
            break;
        }
        r = on_event(b, &ev, &ndocs);
        done = ev.type == YAML_STREAM_END_EVENT;
        yaml_event_delete(&ev);
    }
    yaml_parser_delete(&p);

    if (r == YT_OK && !b->root) {
        snprintf(e->msg, sizeof e->msg, "no YAML document");
        r = YT_EMPTY;
    }
    for (size_t i = 0; i < b->depth; i++) {
        yt_free(b->stack[i].pending_key);
        free(b->stack[i].anchor);
    }
    for (size_t i = 0; i < b->capanchors; i++)
        free(b->anchors[i].name);
    free(b->anchors);
    if (r == YT_OK)
        *root = b->root;
    else
        yt_free(b->root);
    if (r == YT_NOMEM)
        snprintf(e->msg, sizeof e->msg, "out of memory");
    free(b);
    return r;
}
