/*
 * Command-line overrides (cfg_override.h): `--set PATH=VALUE` parsed into key segments
 * (`a.b[2].c`) and VALUE's own YAML tree spliced into the document before it is interpreted,
 * so that an override is checked exactly like the file and its problems name the override.
 */
#include "config/cfg_override.h"

#include <stdio.h>
#include <string.h>

typedef struct {
    const char *name; ///< key segment (not NUL-terminated: namelen), or NULL for an index
    size_t namelen;
    long index; ///< 0-based list index
} cfg_segment;

/* Split "a.b[2].c" into segments; false (and a message) if malformed. */
static bool parse_path(cfg_ctx *x, yt_mark at, const char *path, size_t len, cfg_segment *seg,
                       size_t *nseg)
{
    size_t i = 0, n = 0;
    while (i < len) {
        if (n == MAX_PATH_SEGMENTS) {
            cfg_report_mark(x, at, NULL, NULL, "key path has more than %d parts",
                            MAX_PATH_SEGMENTS);
            return false;
        }
        if (path[i] == '[') {
            size_t j = i + 1;
            long v = 0;
            while (j < len && path[j] >= '0' && path[j] <= '9' && v < 100000000)
                v = 10 * v + (path[j++] - '0');
            if (j == i + 1 || j >= len || path[j] != ']' || n == 0) {
                cfg_report_mark(x, at, NULL, NULL,
                                "malformed key path '%.*s': expected KEY or KEY[INDEX] parts "
                                "separated by '.', e.g. cases[1].Wu",
                                (int)len, path);
                return false;
            }
            seg[n++] = (cfg_segment){NULL, 0, v};
            i = j + 1;
        } else {
            size_t j = i;
            while (j < len && path[j] != '.' && path[j] != '[' && path[j] != ']')
                j++;
            if (j == i) {
                cfg_report_mark(x, at, NULL, NULL,
                                "malformed key path '%.*s': empty key (expected KEY or KEY[INDEX] "
                                "parts separated by '.', e.g. cases[1].Wu)",
                                (int)len, path);
                return false;
            }
            seg[n++] = (cfg_segment){path + i, j - i, 0};
            i = j;
        }
        if (i < len && path[i] == '.') {
            i++;
            if (i == len || path[i] == '[' || path[i] == '.') {
                cfg_report_mark(x, at, NULL, NULL,
                                "malformed key path '%.*s': expected a key after '.'", (int)len,
                                path);
                return false;
            }
        } else if (i < len && path[i] != '[') {
            cfg_report_mark(x, at, NULL, NULL, "malformed key path '%.*s': unexpected '%c'",
                            (int)len, path, path[i]);
            return false;
        }
    }
    *nseg = n;
    return true;
}

static void segment_path(char *out, const cfg_segment *seg, size_t upto)
{
    size_t o = 0;
    out[0] = '\0';
    for (size_t i = 0; i <= upto && o < PATH_CAP; i++) {
        if (seg[i].name)
            o += (size_t)snprintf(out + o, PATH_CAP - o, "%s%.*s", i ? "." : "",
                                  (int)seg[i].namelen, seg[i].name);
        else
            o += (size_t)snprintf(out + o, PATH_CAP - o, "[%ld]", seg[i].index);
    }
}

/* Parse VALUE as YAML; an empty VALUE is null. NULL (and a message) if malformed. */
static yt_node *parse_override_value(cfg_ctx *x, yt_mark at, const char *path, const char *value)
{
    yt_node *v = NULL;
    yt_error e;
    yt_result r = yt_parse(value, strlen(value), at.origin, false, &v, &e);
    if (r == YT_EMPTY)
        v = yt_new_scalar("", 0, true, at);
    else if (r == YT_NOMEM)
        v = NULL;
    else if (r != YT_OK) {
        cfg_report_mark(x, at, path, NULL, "malformed YAML value '%s': %s", value, e.msg);
        return NULL;
    }
    if (!v)
        x->nomem = true;
    return v;
}

void cfg_apply_override(cfg_ctx *x, yt_node *root, const char *text, const char *origin)
{
    yt_mark at = {origin, 0, 0};
    const char *eq = strchr(text, '=');
    if (!eq) {
        cfg_report_mark(x, at, NULL, NULL,
                        "expected KEY.PATH=VALUE (e.g. ilc.lambda=1 or cases[1].Wu=0.5)");
        return;
    }
    size_t plen = (size_t)(eq - text);
    if (plen == 0) {
        cfg_report_mark(x, at, NULL, NULL, "empty key path before '='");
        return;
    }
    cfg_segment seg[MAX_PATH_SEGMENTS];
    size_t nseg;
    if (!parse_path(x, at, text, plen, seg, &nseg))
        return;
    char full[PATH_CAP];
    segment_path(full, seg, nseg - 1);
    yt_node *value = parse_override_value(x, at, full, eq + 1);
    if (!value)
        return;

    yt_node **slot = NULL; /* where the current node is held */
    yt_node *cur = root;
    for (size_t s = 0; s < nseg; s++) {
        char here[PATH_CAP], before[PATH_CAP];
        segment_path(here, seg, s);
        if (s > 0)
            segment_path(before, seg, s - 1);
        else
            snprintf(before, sizeof before, "(top level)");
        bool last = s + 1 == nseg;
        char shown[4 * VALUE_SHOWN + 16];
        cfg_show_value(shown, sizeof shown, cur);

        if (seg[s].name) {
            if (slot && yt_is_null(cur)) {
                /* `controller:` with nothing under it: becomes a mapping */
                yt_node *m = yt_new_collection(YT_MAPPING, cur->mark);
                if (!m)
                    goto nomem;
                yt_free(cur);
                *slot = cur = m;
            }
            if (cur->kind != YT_MAPPING) {
                cfg_report_mark(x, at, before, shown, "is %s, so it has no key '%.*s'",
                                cur->kind == YT_SEQUENCE ? "a list (use [INDEX] to pick an item)"
                                                         : "a scalar",
                                (int)seg[s].namelen, seg[s].name);
                goto fail;
            }
            yt_pair *pair = NULL;
            for (size_t i = 0; i < cur->n && !pair; i++) {
                const yt_node *k = cur->pairs[i].key;
                if (k->kind == YT_SCALAR && k->len == seg[s].namelen &&
                    memcmp(k->text, seg[s].name, k->len) == 0)
                    pair = &cur->pairs[i];
            }
            if (!pair) {
                if (!last && !seg[s + 1].name) {
                    cfg_report_mark(x, at, here, NULL,
                                    "not in the configuration, so it has no item [%ld]",
                                    seg[s + 1].index);
                    goto fail;
                }
                yt_node *k = yt_new_scalar(seg[s].name, seg[s].namelen, true, at);
                yt_node *v = last ? value : yt_new_collection(YT_MAPPING, at);
                if (!k || !v || !yt_append_pair(cur, k, v)) {
                    yt_free(k);
                    if (v != value)
                        yt_free(v);
                    goto nomem;
                }
                if (last)
                    return; /* value now in the tree */
                pair = &cur->pairs[cur->n - 1];
            }
            slot = &pair->value;
        } else {
            if (cur->kind != YT_SEQUENCE) {
                cfg_report_mark(x, at, before, shown, "is %s, not a list; cannot take item [%ld]",
                                yt_is_null(cur)           ? "null"
                                : cur->kind == YT_MAPPING ? "a mapping"
                                                          : "a scalar",
                                seg[s].index);
                goto fail;
            }
            if ((size_t)seg[s].index >= cur->n) {
                cfg_report_mark(x, at, here, NULL,
                                "index out of range: %s has %zu item%s (indices start at 0)",
                                before, cur->n, cur->n == 1 ? "" : "s");
                goto fail;
            }
            slot = &cur->items[seg[s].index];
        }
        if (last) {
            yt_free(*slot);
            *slot = value;
            return;
        }
        cur = *slot;
    }
    return;
nomem:
    x->nomem = true;
fail:
    yt_free(value);
}
