/* The memory this process may still use: MemAvailable, the memory cgroup, RLIMIT_AS and
 * RLIMIT_DATA (sysmem.h). */
#include "base/sysmem.h"

#include <errno.h>
#include <inttypes.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* a cgroup v1 "no limit" is PAGE_COUNTER_MAX pages, about 2^63: anything above 2^62 is none */
#define NO_LIMIT ((uint64_t)1 << 62)

/* The number after "KEY" on a line of a file of "KEY value" lines (scale: its unit in bytes);
 * false if the file or the key is missing. */
static bool read_keyed(const char *path, const char *key, uint64_t scale, uint64_t *out)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    char line[512];
    size_t n = strlen(key);
    bool found = false;
    while (!found && fgets(line, sizeof line, f))
        if (strncmp(line, key, n) == 0 && (line[n] == ' ' || line[n] == '\t' || line[n] == ':')) {
            char *end;
            errno = 0;
            unsigned long long v = strtoull(line + n + (line[n] == ':'), &end, 10);
            found = errno == 0 && end != line + n;
            *out = (uint64_t)v * scale;
        }
    fclose(f);
    return found;
}

/* The first line of a file as a number; "max" is none (NO_LIMIT). */
static bool read_number(const char *path, uint64_t *out)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    char line[64];
    bool ok = fgets(line, sizeof line, f) != NULL;
    fclose(f);
    if (!ok)
        return false;
    if (strncmp(line, "max", 3) == 0) {
        *out = NO_LIMIT;
        return true;
    }
    char *end;
    errno = 0;
    unsigned long long v = strtoull(line, &end, 10);
    *out = (uint64_t)v;
    return errno == 0 && end != line;
}

/* ---- the memory cgroup ------------------------------------------------------------------------ */

/* The cgroup file systems that hold the memory controller, from mountinfo: v2 (cgroup2) and v1
 * (cgroup with the memory option), each with its mount point and the root it shows. */
typedef struct {
    char mount[256], root[256];
    bool found;
} cg_mount;

static void find_mounts(const char *mountinfo, cg_mount *v1, cg_mount *v2)
{
    memset(v1, 0, sizeof *v1);
    memset(v2, 0, sizeof *v2);
    FILE *f = fopen(mountinfo, "r");
    if (!f)
        return;
    char line[2048];
    while (fgets(line, sizeof line, f)) {
        /* ID PARENT MAJ:MIN ROOT MOUNT OPTIONS [OPTIONAL...] - FSTYPE SOURCE SUPER */
        char root[256], mount[256], fstype[64], super[512];
        const char *dash = strstr(line, " - ");
        if (!dash || sscanf(line, "%*s %*s %*s %255s %255s", root, mount) != 2 ||
            sscanf(dash + 3, "%63s %*s %511s", fstype, super) != 2)
            continue;
        cg_mount *m = NULL;
        if (!strcmp(fstype, "cgroup2"))
            m = v2;
        else if (!strcmp(fstype, "cgroup"))
            for (char *save = NULL, *o = strtok_r(super, ",", &save); o && !m;
                 o = strtok_r(NULL, ",", &save))
                if (!strcmp(o, "memory"))
                    m = v1;
        if (m && !m->found) {
            snprintf(m->mount, sizeof m->mount, "%s", mount);
            snprintf(m->root, sizeof m->root, "%s", root);
            m->found = true;
        }
    }
    fclose(f);
}

/* The process's group in the hierarchy: v2 "0::PATH", v1 "N:...memory...:PATH". */
static bool find_group(const char *cgroup, bool v2, char *path, size_t cap)
{
    FILE *f = fopen(cgroup, "r");
    if (!f)
        return false;
    char line[2048];
    bool found = false;
    while (!found && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        char *c1 = strchr(line, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (!c2)
            continue;
        *c1 = '\0';
        *c2 = '\0';
        const char *controllers = c1 + 1;
        bool memory = false;
        if (v2)
            memory = !strcmp(line, "0") && controllers[0] == '\0';
        else
            for (const char *p = controllers; *p && !memory; p += strcspn(p, ","), p += *p == ',')
                memory = !strncmp(p, "memory", 6) && (p[6] == ',' || p[6] == '\0');
        if (memory) {
            snprintf(path, cap, "%s", c2 + 1);
            found = true;
        }
    }
    fclose(f);
    return found;
}

/* The tightest room of one hierarchy, from the process's group up to the mount point: limit
 * minus what is used there (its reclaimable page cache, inactive_file, not counted as used). */
static void hierarchy_room(const cg_mount *m, const char *group, bool v2, uint64_t *room,
                           char *from, size_t cap)
{
    const char *rel = group;
    size_t nroot = strlen(m->root);
    if (strcmp(m->root, "/") != 0 && strncmp(group, m->root, nroot) == 0)
        rel = group + nroot;
    char dir[1024];
    snprintf(dir, sizeof dir, "%s%s", m->mount, strcmp(rel, "/") ? rel : "");
    size_t floor = strlen(m->mount);
    for (;;) {
        char p[1100];
        uint64_t limit = NO_LIMIT, used = 0, cache = 0;
        snprintf(p, sizeof p, "%s/%s", dir, v2 ? "memory.max" : "memory.limit_in_bytes");
        bool has = read_number(p, &limit);
        char q[1100];
        snprintf(q, sizeof q, "%s/%s", dir, v2 ? "memory.current" : "memory.usage_in_bytes");
        if (has && limit < NO_LIMIT && read_number(q, &used)) {
            char s[1100];
            snprintf(s, sizeof s, "%s/memory.stat", dir);
            if (!read_keyed(s, v2 ? "inactive_file" : "total_inactive_file", 1, &cache))
                cache = 0;
            uint64_t in_use = used > cache ? used - cache : 0;
            uint64_t r = limit > in_use ? limit - in_use : 0;
            if (r < *room) {
                *room = r;
                snprintf(from, cap, "the memory cgroup limit %.500s (%" PRIu64 " bytes, %" PRIu64
                         " in use)", p, limit, in_use);
            }
        }
        char *slash = strrchr(dir, '/');
        if (!slash || (size_t)(slash - dir) < floor)
            break;
        *slash = '\0';
    }
}

static void cgroup_room(const eilc_sysmem_sources *src, uint64_t *room, char *from, size_t cap)
{
    cg_mount v1, v2;
    find_mounts(src->mountinfo, &v1, &v2);
    char group[1024];
    if (v2.found && find_group(src->cgroup, true, group, sizeof group))
        hierarchy_room(&v2, group, true, room, from, cap);
    if (v1.found && find_group(src->cgroup, false, group, sizeof group))
        hierarchy_room(&v1, group, false, room, from, cap);
}

/* ---- the budgets ------------------------------------------------------------------------------ */

static size_t to_size(uint64_t v)
{
    return v > SIZE_MAX ? SIZE_MAX : (size_t)v;
}

/* A resource limit of this process (SIZE_MAX: none). */
static size_t rlimit_of(int which)
{
    struct rlimit r;
    if (getrlimit(which, &r) != 0 || r.rlim_cur == RLIM_INFINITY)
        return SIZE_MAX;
    return to_size((uint64_t)r.rlim_cur);
}

/* The room under an address-space kind of limit: limit minus what the process maps now. */
static void address_room(eilc_memory_budget *b, size_t limit, const char *status, const char *key,
                         const char *name)
{
    uint64_t used = 0;
    if (limit == SIZE_MAX || !read_keyed(status, key, 1024, &used))
        return;
    size_t room = limit > used ? limit - to_size(used) : 1;
    if (b->address_space == 0 || room < b->address_space) {
        b->address_space = room;
        snprintf(b->address_from, sizeof b->address_from, "%s (%zu bytes, %" PRIu64 " mapped)",
                 name, limit, used);
    }
}

void eilc_sysmem_budget(eilc_memory_budget *b, const eilc_sysmem_sources *src)
{
    const eilc_sysmem_sources sys = {.meminfo = "/proc/meminfo",
                                     .status = "/proc/self/status",
                                     .cgroup = "/proc/self/cgroup",
                                     .mountinfo = "/proc/self/mountinfo"};
    if (!src)
        src = &sys;
    memset(b, 0, sizeof *b);
    uint64_t avail = NO_LIMIT;
    if (read_keyed(src->meminfo, "MemAvailable", 1024, &avail))
        snprintf(b->memory_from, sizeof b->memory_from, "available memory (MemAvailable)");
    cgroup_room(src, &avail, b->memory_from, sizeof b->memory_from);
    if (avail < NO_LIMIT)
        b->memory = avail > 0 ? to_size(avail) : 1;

    const size_t as = src->fixed_rlimits ? src->as_limit : rlimit_of(RLIMIT_AS);
    const size_t data = src->fixed_rlimits ? src->data_limit : rlimit_of(RLIMIT_DATA);
    address_room(b, as, src->status, "VmSize", "the address-space limit (ulimit -v)");
    address_room(b, data, src->status, "VmData", "the data-segment limit (ulimit -d)");
}

size_t eilc_sysmem_thread_stack(void)
{
    pthread_attr_t a;
    size_t stack = 8u << 20, guard = 4096;
    if (pthread_attr_init(&a) == 0) {
        if (pthread_attr_getstacksize(&a, &stack) != 0)
            stack = 8u << 20;
        if (pthread_attr_getguardsize(&a, &guard) != 0)
            guard = 4096;
        pthread_attr_destroy(&a);
    }
    return stack + guard;
}

bool eilc_sysmem_blas_fits(const eilc_memory_budget *b)
{
    const size_t need = EILC_OPENBLAS_BUFFER_BYTES + EILC_PROGRAM_SLACK_BYTES;
    return b->address_space == 0 || b->address_space >= need;
}

bool eilc_sysmem_blas_check(const eilc_memory_budget *b, char *msg, size_t cap)
{
    if (eilc_sysmem_blas_fits(b))
        return true;
    const size_t need = EILC_OPENBLAS_BUFFER_BYTES + EILC_PROGRAM_SLACK_BYTES;
    snprintf(msg, cap,
             "%s leaves %zu bytes of address space, but OpenBLAS reserves %zu for the first "
             "thread that calls it (and OpenBLAS 0.3.21 would retry for ever instead of "
             "failing): raise the limit by at least %zu bytes",
             b->address_from, b->address_space, EILC_OPENBLAS_BUFFER_BYTES,
             need - b->address_space);
    return false;
}
