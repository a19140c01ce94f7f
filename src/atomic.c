/* Atomic output files (atomic.h). */
#include "eilc/atomic.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

eilc_status eilc_atomic_open(eilc_atomic_file *af, const char *path, eilc_error *err)
{
    memset(af, 0, sizeof *af);
    af->path = strdup(path);
    size_t n = strlen(path) + 32;
    af->tmp = malloc(n);
    if (!af->path || !af->tmp) {
        free(af->path);
        free(af->tmp);
        memset(af, 0, sizeof *af);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    snprintf(af->tmp, n, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(af->tmp);
    if (fd < 0) {
        int e = errno;
        free(af->tmp);
        af->tmp = NULL;
        eilc_atomic_abort(af);
        return eilc_error_set(err, EILC_ERR_IO, "cannot create a file next to %s: %s", path,
                              strerror(e));
    }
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

eilc_status eilc_atomic_commit(eilc_atomic_file *af, eilc_error *err)
{
    FILE *f = af->f;
    af->f = NULL;
    int e = 0;
    if (fflush(f) != 0 || ferror(f))
        e = errno ? errno : EIO;
    if (!e && fsync(fileno(f)) != 0 && errno != EINVAL)
        e = errno;
    if (fclose(f) != 0 && !e)
        e = errno ? errno : EIO;
    if (!e && rename(af->tmp, af->path) != 0)
        e = errno;
    if (e) {
        eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", af->path, strerror(e));
        eilc_atomic_abort(af);
        return EILC_ERR_IO;
    }
    free(af->tmp);
    af->tmp = NULL;
    free(af->path);
    af->path = NULL;
    return EILC_OK;
}

void eilc_atomic_abort(eilc_atomic_file *af)
{
    if (af->f)
        fclose(af->f);
    if (af->tmp)
        unlink(af->tmp);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
}
