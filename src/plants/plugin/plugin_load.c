/* Loading a plugin plant (plugin_load.h): exactly the path given, never a directory search. */
#include "plants/plugin/plugin_load.h"

#include <dlfcn.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static bool fail(char *why, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, cap, fmt, ap);
    va_end(ap);
    return false;
}

/* A name of a state, input, measurement, output or parameter: 1..63 letters, digits and '_',
 * so that it stands in a CSV column and a message as it is. */
static bool name_ok(const char *s)
{
    size_t n = 0;
    for (; s && s[n]; n++)
        if (!((s[n] >= 'a' && s[n] <= 'z') || (s[n] >= 'A' && s[n] <= 'Z') ||
              (s[n] >= '0' && s[n] <= '9') || s[n] == '_'))
            return false;
    return n >= 1 && n <= 63;
}

/* A list of n names. */
static bool names_ok(const char *const *names, int n, const char *what, char *why, size_t cap)
{
    if (!names)
        return fail(why, cap, "the descriptor has no %s (NULL)", what);
    for (int i = 0; i < n; i++)
        if (!name_ok(names[i]))
            return fail(why, cap,
                        "the descriptor's %s[%d] is missing or not a name (1 to 63 letters, "
                        "digits and '_')",
                        what, i);
    return true;
}

/* Everything eilc relies on in the descriptor, before any function of it is called. */
static bool descriptor_ok(const eilc_plugin *d, char *why, size_t cap)
{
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
    if (!d->name || !d->name[0])
        return fail(why, cap, "the descriptor has no name");
    if (!names_ok(d->state_names, d->nx, "state_names", why, cap) ||
        !names_ok(d->input_names, d->ntau, "input_names", why, cap) ||
        !names_ok(d->meas_names, d->ny, "meas_names", why, cap) ||
        !names_ok(d->output_names, d->nz, "output_names", why, cap))
        return false;
    if (d->np > 0 && !d->params)
        return fail(why, cap, "np = %d but the descriptor has no params (NULL)", d->np);
    for (int i = 0; i < d->np; i++) {
        const eilc_plugin_param *p = &d->params[i];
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
    return true;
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
    FILE *f = fopen(path, "rb");
    if (!f)
        return fail(why, cap, "cannot load the plugin: %s", strerror(errno));
    unsigned char magic[4] = {0};
    size_t got = fread(magic, 1, 4, f);
    fclose(f);
    if (got != 4 || memcmp(magic, "\177ELF", 4) != 0)
        return fail(why, cap, "not a shared library (no ELF header); build it with "
                              "`cc -shared -fPIC`");
    dlerror();
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        return fail(why, cap, "not a loadable shared library: %s", e ? e : "dlopen failed");
    }
    dlerror();
    const eilc_plugin *d = (const eilc_plugin *)dlsym(h, EILC_PLUGIN_SYMBOL);
    if (!d) {
        /* an older or newer interface exports another version's symbol */
        dlclose(h);
        return fail(why, cap,
                    "missing symbol '%s': not an eilc plugin of ABI version %d (a plugin exports "
                    "`const eilc_plugin %s`, include/eilc/plugin.h)",
                    EILC_PLUGIN_SYMBOL, EILC_PLUGIN_ABI_VERSION, EILC_PLUGIN_SYMBOL);
    }
    if (!descriptor_ok(d, why, cap)) {
        dlclose(h);
        return false;
    }
    lib->path = strdup(path);
    if (!lib->path) {
        dlclose(h);
        return fail(why, cap, "out of memory");
    }
    lib->handle = h;
    lib->d = d;
    return true;
}

void eilc_plugin_close(eilc_plugin_lib *lib)
{
    if (lib->handle)
        dlclose(lib->handle);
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
