/* Loading a plugin plant (plugin_load.h): exactly the path given, never a directory search; the
 * file checked before dlopen (plugin_elf.h), the descriptor's memory before it is read. */
#define _GNU_SOURCE /* dl_iterate_phdr */
#include "plants/plugin/plugin_load.h"

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <link.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "plants/plugin/plugin_elf.h"
#include "plants/plugin/plugin_guard.h"

/* the largest file read as a plugin (its image is read whole before dlopen) */
#define PLUGIN_FILE_MAX ((off_t)1 << 30)

static bool fail(char *why, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, cap, fmt, ap);
    va_end(ap);
    return false;
}

/* ---- the memory of the loaded libraries ------------------------------------------------------ */

/* A PT_LOAD segment of a loaded object, where it is in memory, and its flags (PF_R, PF_X). */
typedef struct {
    uintptr_t lo, hi;
    unsigned flags;
} mem_range;

/* The segments of every loaded object (dl_iterate_phdr), to tell whether a pointer that the
 * descriptor holds can be followed: the descriptor, its names and its parameters are static data
 * of the library (or of a library it links), its functions their code. */
typedef struct {
    mem_range *r;
    size_t n, cap;
} mem_map;

static int count_ranges(struct dl_phdr_info *info, size_t size, void *data)
{
    (void)size;
    *(size_t *)data += info->dlpi_phnum;
    return 0;
}

static int add_ranges(struct dl_phdr_info *info, size_t size, void *data)
{
    (void)size;
    mem_map *m = data;
    for (size_t i = 0; i < info->dlpi_phnum && m->n < m->cap; i++) {
        const ElfW(Phdr) *p = &info->dlpi_phdr[i];
        if (p->p_type == PT_LOAD && p->p_memsz > 0)
            m->r[m->n++] = (mem_range){.lo = (uintptr_t)(info->dlpi_addr + p->p_vaddr),
                                       .hi = (uintptr_t)(info->dlpi_addr + p->p_vaddr + p->p_memsz),
                                       .flags = p->p_flags};
    }
    return 0;
}

static bool mem_map_read(mem_map *m)
{
    size_t n = 0;
    dl_iterate_phdr(count_ranges, &n);
    m->cap = n + 16;
    m->n = 0;
    m->r = malloc(m->cap * sizeof m->r[0]);
    if (!m->r)
        return false;
    dl_iterate_phdr(add_ranges, m);
    return true;
}

/* The range with the flags need holding p, or NULL. */
static const mem_range *range_of(const mem_map *m, const void *p, unsigned need)
{
    const uintptr_t a = (uintptr_t)p;
    for (size_t i = 0; i < m->n; i++)
        if (a >= m->r[i].lo && a < m->r[i].hi && (m->r[i].flags & need) == need)
            return &m->r[i];
    return NULL;
}

/* [p, p + len) readable (inside one readable segment), and p aligned for its type (align). */
static bool readable(const mem_map *m, const void *p, size_t len, size_t align)
{
    const mem_range *r = range_of(m, p, PF_R);
    return r && len <= r->hi - (uintptr_t)p && (uintptr_t)p % align == 0;
}

/* The string s readable up to its NUL, or up to max bytes (a name longer is refused by its
 * check). */
static bool string_readable(const mem_map *m, const char *s, size_t max)
{
    const mem_range *r = range_of(m, s, PF_R);
    if (!r)
        return false;
    size_t i = 0;
    for (; i < max && (uintptr_t)s + i < r->hi; i++)
        if (s[i] == '\0')
            return true;
    return i == max;
}

/* ---- the descriptor -------------------------------------------------------------------------- */

/* A name of a state, input, measurement, output or parameter: 1..63 letters, digits and '_',
 * so that it stands in a CSV column and a message as it is. */
static bool name_ok(const char *s)
{
    size_t n = 0;
    for (; s && n < 64 && s[n]; n++)
        if (!((s[n] >= 'a' && s[n] <= 'z') || (s[n] >= 'A' && s[n] <= 'Z') ||
              (s[n] >= '0' && s[n] <= '9') || s[n] == '_'))
            return false;
    return n >= 1 && n <= 63;
}

static const char outside[] =
    "points outside the memory of the loaded libraries, or is not aligned for its type";

/* A list of n names. */
static bool names_ok(const mem_map *m, const char *const *names, int n, const char *what,
                     char *why, size_t cap)
{
    if (!names)
        return fail(why, cap, "the descriptor has no %s (NULL)", what);
    if (!readable(m, names, (size_t)n * sizeof names[0], _Alignof(const char *)))
        return fail(why, cap, "the descriptor's %s %s", what, outside);
    for (int i = 0; i < n; i++) {
        if (names[i] && !string_readable(m, names[i], 64))
            return fail(why, cap, "the descriptor's %s[%d] %s", what, i, outside);
        if (!name_ok(names[i]))
            return fail(why, cap,
                        "the descriptor's %s[%d] is missing or not a name (1 to 63 letters, "
                        "digits and '_')",
                        what, i);
    }
    return true;
}

/* Everything eilc relies on in the descriptor, before any function of it is called: each
 * pointer it holds is followed only once the memory it points at is known to be there. */
static bool descriptor_ok(const mem_map *m, const eilc_plugin *d, char *why, size_t cap)
{
    if (!readable(m, d, sizeof *d, _Alignof(eilc_plugin)))
        return fail(why, cap, "the symbol '%s' %s: not a descriptor", EILC_PLUGIN_SYMBOL, outside);
    if (d->abi_version != EILC_PLUGIN_ABI_VERSION)
        return fail(why, cap,
                    "ABI version mismatch: the plugin is built for version %d of plugin.h, this "
                    "eilc implements version %d (rebuild the plugin against this eilc's "
                    "include/eilc/plugin.h)",
                    d->abi_version, EILC_PLUGIN_ABI_VERSION);
    const struct {
        const char *name;
        int v;
    } dims[] = {{"nx", d->nx}, {"ntau", d->ntau}, {"ny", d->ny}, {"nz", d->nz}, {"nw", d->nw}};
    for (size_t i = 0; i < sizeof dims / sizeof dims[0]; i++)
        if (dims[i].v < 1 || dims[i].v > EILC_PLUGIN_DIM_MAX)
            return fail(why, cap, "size out of range: %s = %d, allowed 1 .. %d", dims[i].name,
                        dims[i].v, EILC_PLUGIN_DIM_MAX);
    if (d->np < 0 || d->np > EILC_PLUGIN_PARAM_MAX)
        return fail(why, cap, "size out of range: np = %d, allowed 0 .. %d", d->np,
                    EILC_PLUGIN_PARAM_MAX);
    if (d->name && !string_readable(m, d->name, SIZE_MAX))
        return fail(why, cap, "the descriptor's name %s", outside);
    if (!d->name || !d->name[0])
        return fail(why, cap, "the descriptor has no name");
    if (!names_ok(m, d->state_names, d->nx, "state_names", why, cap) ||
        !names_ok(m, d->input_names, d->ntau, "input_names", why, cap) ||
        !names_ok(m, d->meas_names, d->ny, "meas_names", why, cap) ||
        !names_ok(m, d->output_names, d->nz, "output_names", why, cap))
        return false;
    if (d->np > 0 && !d->params)
        return fail(why, cap, "np = %d but the descriptor has no params (NULL)", d->np);
    if (d->np > 0 &&
        !readable(m, d->params, (size_t)d->np * sizeof d->params[0], _Alignof(eilc_plugin_param)))
        return fail(why, cap, "the descriptor's params %s", outside);
    for (int i = 0; i < d->np; i++) {
        const eilc_plugin_param *p = &d->params[i];
        if ((p->name && !string_readable(m, p->name, 64)) ||
            (p->unit && !string_readable(m, p->unit, SIZE_MAX)) ||
            (p->help && !string_readable(m, p->help, SIZE_MAX)))
            return fail(why, cap, "parameter %d: its name, unit or help %s", i, outside);
        if (!name_ok(p->name))
            return fail(why, cap,
                        "parameter %d has no name or not a name (1 to 63 letters, digits and "
                        "'_')",
                        i);
        for (int j = 0; j < i; j++)
            if (!strcmp(d->params[j].name, p->name))
                return fail(why, cap, "parameter '%s' is declared twice", p->name);
        if (isnan(p->lo) || isnan(p->hi) || p->lo > p->hi || !isfinite(p->def) ||
            p->def < p->lo || p->def > p->hi)
            return fail(why, cap, "parameter '%s': default %g is not in its range [%g, %g]",
                        p->name, p->def, p->lo, p->hi);
    }
    if (d->time != EILC_PLUGIN_DISCRETE && d->time != EILC_PLUGIN_CONTINUOUS)
        return fail(why, cap, "time = %d: neither EILC_PLUGIN_DISCRETE nor EILC_PLUGIN_CONTINUOUS",
                    d->time);
    if (d->time == EILC_PLUGIN_CONTINUOUS && d->integrator != EILC_PLUGIN_EULER &&
        d->integrator != EILC_PLUGIN_RK4)
        return fail(why, cap, "integrator = %d: neither EILC_PLUGIN_EULER nor EILC_PLUGIN_RK4",
                    d->integrator);
    if (d->time == EILC_PLUGIN_CONTINUOUS && d->integrator == EILC_PLUGIN_RK4 &&
        (d->substeps < 1 || d->substeps > 1000))
        return fail(why, cap, "substeps = %d, allowed 1 .. 1000 with RK4", d->substeps);
    if (!d->f || !d->h || !d->g)
        return fail(why, cap, "the descriptor lacks the required function %s",
                    !d->f ? "f" : !d->h ? "h" : "g");
    /* every function given: inside the code of a loaded library (C converts no function
     * pointer to an address: its bytes are the address on the machines dlopen runs on) */
    const struct {
        const char *name;
        const void *p;
        size_t n;
    } fns[] = {{"f", &d->f, sizeof d->f},       {"h", &d->h, sizeof d->h},
               {"g", &d->g, sizeof d->g},       {"f_x", &d->f_x, sizeof d->f_x},
               {"f_tau", &d->f_tau, sizeof d->f_tau}, {"f_w", &d->f_w, sizeof d->f_w},
               {"h_x", &d->h_x, sizeof d->h_x}, {"g_x", &d->g_x, sizeof d->g_x},
               {"check", &d->check, sizeof d->check}};
    for (size_t i = 0; i < sizeof fns / sizeof fns[0]; i++) {
        uintptr_t a = 0;
        memcpy(&a, fns[i].p, fns[i].n < sizeof a ? fns[i].n : sizeof a);
        if (a && !range_of(m, (const void *)a, PF_X))
            return fail(why, cap,
                        "the descriptor's function %s points outside the code of the loaded "
                        "libraries",
                        fns[i].name);
    }
    return true;
}

/* The descriptor d (checked) copied into one block of eilc's memory with its names and
 * parameters, so that eilc reads only the copy: a library whose file is cut short while it is
 * mapped (a copy over it, a build rewriting it in place) faults on every page past the file's new
 * end, and then faults only inside its own functions, where the crash guard names it. NULL when
 * out of memory. */
static eilc_plugin *descriptor_copy(const eilc_plugin *d)
{
    const char *const *lists[4] = {d->state_names, d->input_names, d->meas_names,
                                   d->output_names};
    const int counts[4] = {d->nx, d->ntau, d->ny, d->nz};
    size_t strings = strlen(d->name) + 1, names = 0;
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < counts[k]; i++, names++)
            strings += strlen(lists[k][i]) + 1;
    for (int i = 0; i < d->np; i++) {
        const eilc_plugin_param *p = &d->params[i];
        strings += strlen(p->name) + 1 + (p->unit ? strlen(p->unit) + 1 : 0) +
                   (p->help ? strlen(p->help) + 1 : 0);
    }
    /* the struct, the name lists, the parameters, then the strings (each part's alignment is
     * a multiple of the next one's) */
    const size_t at_names = sizeof(eilc_plugin), at_params = at_names + names * sizeof(char *),
                 at_strings = at_params + (size_t)d->np * sizeof(eilc_plugin_param);
    unsigned char *block = malloc(at_strings + strings);
    if (!block)
        return NULL;
    eilc_plugin *c = (eilc_plugin *)(void *)block;
    const char **list = (const char **)(void *)(block + at_names);
    eilc_plugin_param *params = (eilc_plugin_param *)(void *)(block + at_params);
    char *str = (char *)(block + at_strings);
    *c = *d;
#define COPY_STRING(dst, src)                                                                    \
    do {                                                                                         \
        const size_t n_ = strlen(src) + 1;                                                       \
        memcpy(str, (src), n_);                                                                  \
        (dst) = str;                                                                             \
        str += n_;                                                                               \
    } while (0)
    COPY_STRING(c->name, d->name);
    const char *const **outs[4] = {&c->state_names, &c->input_names, &c->meas_names,
                                   &c->output_names};
    for (int k = 0; k < 4; k++) {
        *outs[k] = list;
        for (int i = 0; i < counts[k]; i++)
            COPY_STRING(*list++, lists[k][i]);
    }
    c->params = d->np > 0 ? params : NULL;
    for (int i = 0; i < d->np; i++) {
        params[i] = d->params[i];
        COPY_STRING(params[i].name, d->params[i].name);
        if (d->params[i].unit)
            COPY_STRING(params[i].unit, d->params[i].unit);
        if (d->params[i].help)
            COPY_STRING(params[i].help, d->params[i].help);
    }
#undef COPY_STRING
    return c;
}

/* ---- the file -------------------------------------------------------------------------------- */

/* The file's bytes (fd open on it, st its status), checked as a shared library for this process
 * (plugin_elf.h). */
static bool file_ok(int fd, const struct stat *st, char *why, size_t cap)
{
    if (st->st_size > PLUGIN_FILE_MAX)
        return fail(why, cap, "not a plugin: larger than %lld bytes", (long long)PLUGIN_FILE_MAX);
    const size_t size = (size_t)st->st_size;
    unsigned char *img = malloc(size ? size : 1);
    if (!img)
        return fail(why, cap, "out of memory to read the plugin (%zu bytes)", size);
    size_t got = 0;
    while (got < size) {
        ssize_t r = pread(fd, img + got, size - got, (off_t)got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0) {
            const int e = r < 0 ? errno : 0;
            free(img);
            return e ? fail(why, cap, "cannot load the plugin: %s", strerror(e))
                     : fail(why, cap,
                            "not a loadable shared library: the file became shorter while eilc "
                            "read it (a build still being written?)");
        }
        got += (size_t)r;
    }
    char detail[400];
    bool ok = true;
    if (size < 4 || memcmp(img, "\177ELF", 4) != 0)
        ok = fail(why, cap, "not a shared library (no ELF header); build it with "
                            "`cc -shared -fPIC`");
    else if (!eilc_plugin_elf_check(img, size, detail, sizeof detail))
        ok = fail(why, cap, "not a loadable shared library: %s", detail);
    free(img);
    return ok;
}

/* dlclose runs the library's finalisers: marked, for the crash guard. */
static void close_marked(void *h, const char *path)
{
    eilc_plugin_enter(EILC_PLUGIN_UNLOADING, path, "dlclose");
    dlclose(h);
    eilc_plugin_leave();
}

/* The file at path is still the one of st (same file, size and time of change). */
static bool unchanged(const char *path, const struct stat *st)
{
    struct stat now;
    return stat(path, &now) == 0 && now.st_dev == st->st_dev && now.st_ino == st->st_ino &&
           now.st_size == st->st_size && now.st_mtim.tv_sec == st->st_mtim.tv_sec &&
           now.st_mtim.tv_nsec == st->st_mtim.tv_nsec;
}

bool eilc_plugin_open(const char *path, eilc_plugin_lib *lib, char *why, size_t cap)
{
    memset(lib, 0, sizeof lib[0]);
    if (!strchr(path, '/')) /* dlopen would search the library path */
        return fail(why, cap, "not a path (needs a '/'): eilc does not search directories");
    struct stat sb;
    if (stat(path, &sb) != 0)
        return fail(why, cap, "cannot load the plugin: %s", strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return fail(why, cap, "cannot load the plugin: not a regular file");
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return fail(why, cap, "cannot load the plugin: %s", strerror(errno));
    struct stat st;
    bool ok = fstat(fd, &st) == 0 ? file_ok(fd, &st, why, cap)
                                  : fail(why, cap, "cannot load the plugin: %s", strerror(errno));
    close(fd);
    if (!ok)
        return false;
    /* dlopen runs the library's initialisers: the crash guard names the library if they fail */
    dlerror();
    eilc_plugin_enter(EILC_PLUGIN_LOADING, path, "dlopen");
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    eilc_plugin_leave();
    if (!h) {
        const char *e = dlerror();
        fail(why, cap, "not a loadable shared library: %s", e ? e : "dlopen failed");
        /* dlopen's reason quotes names from the file (a needed library's), which may hold any
         * byte: no control character reaches the terminal */
        for (char *c = why; cap > 0 && *c; c++)
            if ((unsigned char)*c < 0x20 || *c == 0x7f)
                *c = '?';
        return false;
    }
    if (!unchanged(path, &st)) {
        close_marked(h, path);
        return fail(why, cap,
                    "the file changed while eilc loaded it (a build still being written?): "
                    "load it again when it is complete");
    }
    dlerror();
    const eilc_plugin *d = (const eilc_plugin *)dlsym(h, EILC_PLUGIN_SYMBOL);
    if (!d) {
        /* an older or newer interface exports another version's symbol */
        close_marked(h, path);
        return fail(why, cap,
                    "missing symbol '%s': not an eilc plugin of ABI version %d (a plugin exports "
                    "`const eilc_plugin %s`, include/eilc/plugin.h)",
                    EILC_PLUGIN_SYMBOL, EILC_PLUGIN_ABI_VERSION, EILC_PLUGIN_SYMBOL);
    }
    mem_map m;
    if (!mem_map_read(&m)) {
        close_marked(h, path);
        return fail(why, cap, "out of memory");
    }
    eilc_plugin_enter(EILC_PLUGIN_LOADING, path, "reading the descriptor");
    ok = descriptor_ok(&m, d, why, cap);
    eilc_plugin *copy = ok ? descriptor_copy(d) : NULL;
    eilc_plugin_leave();
    free(m.r);
    if (!ok) {
        close_marked(h, path);
        return false;
    }
    lib->path = strdup(path);
    if (!lib->path || !copy) {
        free(copy);
        free(lib->path);
        lib->path = NULL;
        close_marked(h, path);
        return fail(why, cap, "out of memory");
    }
    lib->handle = h;
    lib->d = copy;
    return true;
}

void eilc_plugin_close(eilc_plugin_lib *lib)
{
    if (lib->handle)
        close_marked(lib->handle, lib->path ? lib->path : "the plugin");
    free((void *)lib->d); /* eilc's copy (descriptor_copy) */
    free(lib->path);
    memset(lib, 0, sizeof lib[0]);
}

int eilc_plugin_param_index(const eilc_plugin *d, const char *name)
{
    for (int i = 0; i < d->np; i++)
        if (!strcmp(d->params[i].name, name))
            return i;
    return -1;
}
