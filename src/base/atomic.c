/* Output files that never destroy anything: atomic writes, the table of temporaries a signal
 * handler removes, stale temporaries, file identity, the output locks (atomic.h). */
/* realpath() is X/Open's */
#define _XOPEN_SOURCE 700

#include "base/atomic.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- the table of files to remove when a signal ends the process ---------------------------- */

/* A fixed table, so that a signal handler can read it: an entry is free (0), being filled (1),
 * live (2), or taken by the handler (3), which then removes the file and ends the process. The
 * path is written before the entry turns live and is not touched again until it is free. A path
 * longer than an entry is not remembered (its file is then only removed on the normal path). */
#define SLOTS     32
#define SLOT_PATH 4096
enum { SLOT_FREE, SLOT_FILLING, SLOT_LIVE, SLOT_HANDLER };
static _Atomic int slot_state[SLOTS];
static char slot_path[SLOTS][SLOT_PATH];

/* Remember path; returns 1 + the entry, or 0 if none is free. */
static int remember(const char *path)
{
    size_t n = strlen(path);
    if (n >= SLOT_PATH)
        return 0;
    for (int i = 0; i < SLOTS; i++) {
        int expect = SLOT_FREE;
        if (atomic_compare_exchange_strong(&slot_state[i], &expect, SLOT_FILLING)) {
            memcpy(slot_path[i], path, n + 1);
            atomic_store(&slot_state[i], SLOT_LIVE);
            return i + 1;
        }
    }
    return 0;
}

/* Forget entry slot - 1 (0: none). If the signal handler has taken it, it is about to end the
 * process: wait for that rather than reuse the entry under it. */
static void forget(int slot)
{
    if (slot <= 0)
        return;
    int expect = SLOT_LIVE;
    if (!atomic_compare_exchange_strong(&slot_state[slot - 1], &expect, SLOT_FREE))
        for (;;)
            pause();
}

void eilc_atomic_remove_all(void)
{
    for (int i = 0; i < SLOTS; i++) {
        int expect = SLOT_LIVE;
        if (atomic_compare_exchange_strong(&slot_state[i], &expect, SLOT_HANDLER))
            unlink(slot_path[i]);
    }
}

/* ---- targets, identity ------------------------------------------------------------------------ */

char *eilc_atomic_target(const char *path)
{
    struct stat st;
    if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
        char *real = realpath(path, NULL);
        if (real)
            return real;
    }
    return strdup(path);
}

/* The folder of path ("." when it has none) and its last component, split in a copy. */
static char *split_path(const char *path, const char **dir, const char **base)
{
    char *copy = strdup(path);
    if (!copy)
        return NULL;
    char *slash = strrchr(copy, '/');
    if (!slash) {
        *dir = ".";
        *base = copy;
    } else {
        *slash = '\0';
        *dir = slash == copy ? "/" : copy;
        *base = slash + 1;
    }
    return copy;
}

eilc_status eilc_file_id_of(eilc_file_id *id, const char *path)
{
    memset(id, 0, sizeof *id);
    struct stat st;
    if (stat(path, &st) == 0) {
        id->exists = true;
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        return EILC_OK;
    }
    const char *dir, *base;
    char *copy = split_path(path, &dir, &base);
    if (!copy)
        return EILC_ERR_NOMEM;
    char *real = realpath(dir, NULL);
    eilc_status code = EILC_OK;
    if (real) {
        size_t n = strlen(real) + strlen(base) + 2;
        if ((id->canonical = malloc(n)))
            snprintf(id->canonical, n, "%s/%s", real, base);
        else
            code = EILC_ERR_NOMEM;
    } else if (errno == ENOMEM) {
        code = EILC_ERR_NOMEM;
    }
    free(real);
    free(copy);
    return code;
}

void eilc_file_id_free(eilc_file_id *id)
{
    free(id->canonical);
    memset(id, 0, sizeof *id);
}

bool eilc_file_id_same(const eilc_file_id *a, const eilc_file_id *b)
{
    if (a->exists || b->exists)
        return a->exists && b->exists && a->dev == b->dev && a->ino == b->ino;
    return a->canonical && b->canonical && strcmp(a->canonical, b->canonical) == 0;
}

/* ---- atomic files ----------------------------------------------------------------------------- */

eilc_status eilc_atomic_open(eilc_atomic_file *af, const char *path, eilc_error *err)
{
    memset(af, 0, sizeof *af);
    af->path = eilc_atomic_target(path);
    size_t n = af->path ? strlen(af->path) + 32 : 0;
    af->tmp = af->path ? malloc(n) : NULL;
    if (!af->path || !af->tmp) {
        free(af->path);
        free(af->tmp);
        memset(af, 0, sizeof *af);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    snprintf(af->tmp, n, "%s.tmp.XXXXXX", af->path);
    int fd = mkstemp(af->tmp);
    if (fd < 0) {
        int e = errno;
        free(af->tmp);
        af->tmp = NULL;
        eilc_atomic_abort(af);
        return eilc_error_set(err, EILC_ERR_IO, "cannot create a file next to %s: %s", path,
                              strerror(e));
    }
    af->slot = remember(af->tmp);
    /* mkstemp creates the file 0600; give it the mode a plain fopen would (0666 & ~umask) */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    af->f = fdopen(fd, "w");
    if (!af->f) {
        int e = errno;
        close(fd);
        eilc_atomic_abort(af);
        return eilc_error_set(err, EILC_ERR_IO, "cannot open %s: %s", path, strerror(e));
    }
    return EILC_OK;
}

/* A failure of a finished or half-finished file: the message, the temporary removed. */
static eilc_status failed(eilc_atomic_file *af, int e, eilc_error *err)
{
    eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", af->path, strerror(e));
    eilc_atomic_abort(af);
    return EILC_ERR_IO;
}

eilc_status eilc_atomic_finish(eilc_atomic_file *af, eilc_error *err)
{
    FILE *f = af->f;
    af->f = NULL;
    int e = 0;
    errno = 0;
    if (fflush(f) != 0 || ferror(f))
        e = errno ? errno : EIO;
    if (!e && fsync(fileno(f)) != 0 && errno != EINVAL)
        e = errno;
    if (fclose(f) != 0 && !e)
        e = errno ? errno : EIO;
    return e ? failed(af, e, err) : EILC_OK;
}

eilc_status eilc_atomic_publish(eilc_atomic_file *af, eilc_error *err)
{
    if (rename(af->tmp, af->path) != 0)
        return failed(af, errno, err);
    forget(af->slot);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
    return EILC_OK;
}

eilc_status eilc_atomic_sync_folder(const char *path, eilc_error *err)
{
    char *target = eilc_atomic_target(path);
    const char *dir, *base;
    char *copy = target ? split_path(target, &dir, &base) : NULL;
    int fd = copy ? open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC) : -1;
    int e = fd < 0 ? (copy ? errno : ENOMEM) : 0;
    if (fd >= 0 && fsync(fd) != 0 && errno != EINVAL)
        e = errno;
    if (fd >= 0)
        close(fd);
    free(copy);
    free(target);
    if (e)
        return eilc_error_set(err, EILC_ERR_IO,
                              "%s is in place, but its folder could not be synced to the disk: %s",
                              path, strerror(e));
    return EILC_OK;
}

eilc_status eilc_atomic_commit(eilc_atomic_file *af, eilc_error *err)
{
    char *path = af->path ? strdup(af->path) : NULL;
    eilc_status st = path ? eilc_atomic_finish(af, err)
                          : eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    if (st == EILC_OK)
        st = eilc_atomic_publish(af, err);
    if (st == EILC_OK)
        st = eilc_atomic_sync_folder(path, err);
    if (!path)
        eilc_atomic_abort(af);
    free(path);
    return st;
}

eilc_status eilc_atomic_commit_set(eilc_atomic_file *const *files, int n, int *published,
                                   eilc_error *err)
{
    enum { SET_MAX = 8 };
    char *targets[SET_MAX] = {NULL};
    int renamed = 0;
    eilc_status st = n <= SET_MAX ? EILC_OK
                                  : eilc_error_set(err, EILC_ERR_BUG, "a set of %d files", n);
    /* the final paths, for the folders synced after the renames (publish forgets them) */
    for (int i = 0; i < n && st == EILC_OK; i++)
        if (!(targets[i] = strdup(files[i]->path)))
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    /* every file on the disk under its temporary name before any rename */
    for (int i = 0; i < n && st == EILC_OK; i++)
        st = eilc_atomic_finish(files[i], err);
    for (int i = 0; i < n && st == EILC_OK; i++)
        if ((st = eilc_atomic_publish(files[i], err)) == EILC_OK)
            renamed++;
    for (int i = 0; i < n && st == EILC_OK; i++)
        st = eilc_atomic_sync_folder(targets[i], err);
    for (int i = 0; i < n; i++)
        eilc_atomic_abort(files[i]); /* those not renamed: closed, their temporaries removed */
    for (int i = 0; i < SET_MAX; i++)
        free(targets[i]);
    if (published)
        *published = renamed;
    return st;
}

void eilc_atomic_abort(eilc_atomic_file *af)
{
    if (af->f)
        fclose(af->f);
    if (af->tmp)
        unlink(af->tmp);
    forget(af->slot);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
}

/* ---- stale temporaries ------------------------------------------------------------------------ */

/* name is base + ".tmp." + the six characters mkstemp puts there */
static bool is_temporary_of(const char *name, const char *base)
{
    size_t n = strlen(base);
    if (strncmp(name, base, n) != 0 || strncmp(name + n, ".tmp.", 5) != 0)
        return false;
    const char *x = name + n + 5;
    size_t i = 0;
    for (; x[i]; i++)
        if (!((x[i] >= 'a' && x[i] <= 'z') || (x[i] >= 'A' && x[i] <= 'Z') ||
              (x[i] >= '0' && x[i] <= '9')))
            return false;
    return i == 6;
}

bool eilc_atomic_is_temporary_of(const char *path, const char *output)
{
    char *target = eilc_atomic_target(output);
    const char *tdir, *tbase, *pdir, *pbase;
    char *tcopy = target ? split_path(target, &tdir, &tbase) : NULL;
    char *pcopy = split_path(path, &pdir, &pbase);
    bool same = false;
    if (tcopy && pcopy && is_temporary_of(pbase, tbase)) {
        char *a = realpath(tdir, NULL), *b = realpath(pdir, NULL);
        same = a && b && strcmp(a, b) == 0;
        free(a);
        free(b);
    }
    free(tcopy);
    free(pcopy);
    free(target);
    return same;
}

int eilc_atomic_remove_stale(const char *path)
{
    char *target = eilc_atomic_target(path);
    const char *dir, *base;
    char *copy = target ? split_path(target, &dir, &base) : NULL;
    DIR *d = copy ? opendir(dir) : NULL;
    int removed = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL)
        if (is_temporary_of(e->d_name, base) && unlinkat(dirfd(d), e->d_name, 0) == 0)
            removed++;
    if (d)
        closedir(d);
    free(copy);
    free(target);
    return removed;
}

/* ---- locks ------------------------------------------------------------------------------------ */

/* "pid N on HOST" of the lock file's holder, from what it wrote there ("" if nothing). */
static void read_holder(int fd, char *buf, size_t cap)
{
    ssize_t n = pread(fd, buf, cap - 1, 0);
    buf[n > 0 ? n : 0] = '\0';
    buf[strcspn(buf, "\n")] = '\0';
}

char *eilc_output_lock_path(const char *path)
{
    char *target = eilc_atomic_target(path);
    size_t n = target ? strlen(target) + sizeof ".lock" : 0;
    char *lock = target ? malloc(n) : NULL;
    if (lock)
        snprintf(lock, n, "%s.lock", target);
    free(target);
    return lock;
}

eilc_status eilc_output_lock_take(eilc_output_lock *l, const char *path, const char *what,
                                  eilc_error *err)
{
    memset(l, 0, sizeof *l);
    if (!(l->path = eilc_output_lock_path(path)))
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    /* a device, a FIFO or a folder is not opened at all (opening a device can act on it) */
    struct stat held, named;
    if (lstat(l->path, &named) == 0 && !S_ISREG(named.st_mode)) {
        eilc_error_set(err, EILC_ERR_CONFIG,
                       "%s '%s': its lock file %s exists and is not a regular file", what, path,
                       l->path);
        free(l->path);
        memset(l, 0, sizeof *l);
        return EILC_ERR_CONFIG;
    }
    /* A holder removes the lock file before it releases the lock; whoever opened that file
     * in between locks a file no longer under the name, sees so, and tries again. */
    for (;;) {
        l->fd = open(l->path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
        if (l->fd < 0) {
            int e = errno;
            eilc_status code = e == ELOOP ? EILC_ERR_CONFIG : EILC_ERR_IO;
            eilc_error_set(err, code, "%s '%s': cannot create its lock file %s: %s", what, path,
                           l->path, e == ELOOP ? "it is a symbolic link" : strerror(e));
            free(l->path);
            memset(l, 0, sizeof *l);
            return code;
        }
        if (fstat(l->fd, &held) != 0 || !S_ISREG(held.st_mode)) {
            eilc_error_set(err, EILC_ERR_CONFIG,
                           "%s '%s': its lock file %s exists and is not a regular file", what,
                           path, l->path);
            close(l->fd);
            free(l->path);
            memset(l, 0, sizeof *l);
            return EILC_ERR_CONFIG;
        }
        if (flock(l->fd, LOCK_EX | LOCK_NB) != 0) {
            int e = errno;
            if (e == ENOLCK || e == ENOSYS || e == EOPNOTSUPP || e == EINVAL) {
                /* a file system without locks (Lustre without -o flock, NFS without lockd):
                 * written without; a mixed pair is still refused by its hashes */
                close(l->fd);
                unlink(l->path);
                free(l->path);
                memset(l, 0, sizeof *l);
                l->unsupported = e;
                return EILC_OK;
            }
            char holder[128];
            read_holder(l->fd, holder, sizeof holder);
            if (e == EWOULDBLOCK)
                eilc_error_set(err, EILC_ERR_CONFIG,
                               "%s '%s' is being written by another eilc (%s; it holds %s): "
                               "wait for it to end, or choose another output",
                               what, path, holder[0] ? holder : "its pid is not known yet",
                               l->path);
            else
                eilc_error_set(err, EILC_ERR_IO, "%s '%s': cannot lock %s: %s", what, path,
                               l->path, strerror(e));
            close(l->fd);
            free(l->path);
            memset(l, 0, sizeof *l);
            return e == EWOULDBLOCK ? EILC_ERR_CONFIG : EILC_ERR_IO;
        }
        if (stat(l->path, &named) == 0 && named.st_dev == held.st_dev &&
            named.st_ino == held.st_ino)
            break;
        close(l->fd);
    }
    l->slot = remember(l->path);
    /* who holds it, for the message of a writer refused (a courtesy: not checked) */
    char host[256] = "";
    if (gethostname(host, sizeof host - 1) != 0)
        host[0] = '\0';
    char line[320];
    int len = snprintf(line, sizeof line, "pid %ld on %s\n", (long)getpid(),
                       host[0] ? host : "this host");
    if (ftruncate(l->fd, 0) == 0 && len > 0) {
        ssize_t w = pwrite(l->fd, line, (size_t)len, 0);
        (void)w;
    }
    return EILC_OK;
}

void eilc_output_lock_release(eilc_output_lock *l)
{
    if (!l->path)
        return;
    unlink(l->path); /* while still held: see eilc_output_lock_take */
    forget(l->slot);
    close(l->fd);
    free(l->path);
    memset(l, 0, sizeof *l);
}
