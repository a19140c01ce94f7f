/* The keys whose values differ between two effective configurations (keydiff.h). */
#include "batch/keydiff.h"

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the nesting of a text: a frame per open mapping key or list item */
#define DEPTH_MAX 32
#define PATH_MAX_LEN 512

typedef struct {
    char *path;        /* the leaf's path, "cases[1].Wu" (owned) */
    const char *value; /* into the text's copy, NUL-terminated there */
    bool matched;
} leaf;

typedef struct {
    char *text; /* the copy the values point into */
    leaf *v;
    int n, cap;
} leaves;

typedef struct {
    int indent;      /* the column of its key (of the '-' for a list item) */
    size_t path_len; /* the path up to and with it */
    int items;       /* the list items under it so far */
} frame;

static void leaves_free(leaves *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->v[i].path);
    free(l->v);
    free(l->text);
}

/* montecarlo.runs and output.* do not determine the numbers (CFG_UNHASHED in cfg_keys.c) */
static bool unhashed(const char *path)
{
    return !strcmp(path, "montecarlo.runs") || !strncmp(path, "output.", 7);
}

static int add_leaf(leaves *l, const char *path, const char *value)
{
    if (unhashed(path))
        return 0;
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 64;
        leaf *v = realloc(l->v, (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        l->v = v;
        l->cap = cap;
    }
    char *p = malloc(strlen(path) + 1);
    if (!p)
        return -1;
    strcpy(p, path);
    l->v[l->n++] = (leaf){p, value, false};
    return 0;
}

/* Read the leaves of an effective text: a line `KEY: VALUE` is a leaf, `KEY:` opens a mapping or
 * a list, `- ` an item of the innermost list (a mapping's first key may follow on its line). */
static int parse(const char *src, leaves *l)
{
    memset(l, 0, sizeof *l);
    size_t len = strlen(src);
    if (!(l->text = malloc(len + 1)))
        return -1;
    memcpy(l->text, src, len + 1);
    frame st[DEPTH_MAX];
    int depth = 0;
    char path[PATH_MAX_LEN] = "";
    for (char *line = l->text; line && *line;) {
        char *next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        int indent = (int)strspn(line, " ");
        char *rest = line + indent;
        if (*rest == '\0' || *rest == '#') {
            line = next;
            continue;
        }
        const bool item = rest[0] == '-' && (rest[1] == ' ' || rest[1] == '\0');
        /* the frames at this column or deeper are closed by this line */
        while (depth > 0 && st[depth - 1].indent >= indent)
            depth--;
        path[depth > 0 ? st[depth - 1].path_len : 0] = '\0';
        if (item) {
            /* an item of the list whose key is the innermost frame */
            int k = depth > 0 ? st[depth - 1].items++ : 0;
            size_t pl = strlen(path);
            snprintf(path + pl, sizeof path - pl, "[%d]", k);
            if (depth < DEPTH_MAX)
                st[depth++] = (frame){indent, strlen(path), 0};
            rest += rest[1] ? 2 : 1;
            indent += 2;
        }
        /* KEY: VALUE, KEY: (a section), or a value of its own (a matrix row) */
        char *colon = strstr(rest, ": ");
        const size_t rl = strlen(rest);
        const bool section = !colon && rl > 0 && rest[rl - 1] == ':' && rest[0] != '[';
        const bool keyed = colon && rest[0] != '[' && rest[0] != '{' && rest[0] != '"';
        if (section || keyed) {
            if (section)
                rest[rl - 1] = '\0';
            else
                *colon = '\0';
            size_t pl = strlen(path);
            snprintf(path + pl, sizeof path - pl, "%s%s", pl ? "." : "", rest);
            if (section) {
                if (depth < DEPTH_MAX)
                    st[depth++] = (frame){indent, strlen(path), 0};
            } else if (add_leaf(l, path, colon + 2) != 0) {
                return -1;
            }
        } else if (add_leaf(l, path, rest) != 0) {
            return -1;
        }
        line = next;
    }
    return 0;
}

static const leaf *find(leaves *l, const char *path)
{
    for (int i = 0; i < l->n; i++)
        if (!l->v[i].matched && !strcmp(l->v[i].path, path))
            return &l->v[i];
    return NULL;
}

/* Append a line of the listing (the count goes on past max_lines). */
static void listing(char *buf, size_t cap, size_t *o, int *n, int max_lines, const char *path,
                    const char *was, const char *now, const char *where)
{
    if ((*n)++ >= max_lines || *o >= cap)
        return;
    int w = snprintf(buf + *o, cap - *o, "%s  %s: %s in %s, %s now", *o ? "\n" : "", path,
                     was ? was : "(not set)", where, now ? now : "(not set)");
    *o = w < 0 ? cap : *o + (size_t)w >= cap ? cap : *o + (size_t)w;
}

int eilc_keydiff(const char *was, const char *now, const char *where, int max_lines, char *buf,
                 size_t cap)
{
    leaves a = {0}, b = {0};
    if (cap > 0)
        buf[0] = '\0';
    if (parse(was, &a) != 0 || parse(now, &b) != 0) {
        leaves_free(&a);
        leaves_free(&b);
        return -1;
    }
    size_t o = 0;
    int n = 0;
    for (int i = 0; i < b.n; i++) {
        leaf *x = (leaf *)find(&a, b.v[i].path);
        if (x)
            x->matched = true;
        if (!x || strcmp(x->value, b.v[i].value) != 0)
            listing(buf, cap, &o, &n, max_lines, b.v[i].path, x ? x->value : NULL, b.v[i].value,
                    where);
    }
    for (int i = 0; i < a.n; i++)
        if (!a.v[i].matched)
            listing(buf, cap, &o, &n, max_lines, a.v[i].path, a.v[i].value, NULL, where);
    if (n > max_lines && o < cap)
        snprintf(buf + o, cap - o, "\n  ... and %d more", n - max_lines);
    leaves_free(&a);
    leaves_free(&b);
    return n;
}
