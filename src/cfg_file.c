/*
 * The files the loader reads (cfg_file.h): regular files of a bounded size only, told apart
 * from the other kinds of file by fstat on the descriptor that was opened, so that what was
 * checked is what is read.
 */
#include "cfg_file.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

/* What a file that is not a regular file is, for a message ("PATH: a FIFO, not a file"). */
static const char *file_kind(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISFIFO(mode))
        return "a FIFO (a pipe)";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a regular file";
}

cfg_file_status cfg_open_input(const char *path, long long max_bytes, FILE **f, const char **kind,
                               long long *bytes)
{
    *f = NULL;
    *kind = NULL;
    *bytes = 0;
    /* O_NONBLOCK: opening a FIFO for reading would wait for a writer */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return CFG_FILE_CANNOT_OPEN;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        errno = e;
        return CFG_FILE_CANNOT_OPEN;
    }
    if (!S_ISREG(st.st_mode)) {
        *kind = file_kind(st.st_mode);
        close(fd);
        return CFG_FILE_NOT_REGULAR;
    }
    *bytes = (long long)st.st_size;
    if (*bytes > max_bytes) {
        close(fd);
        return CFG_FILE_TOO_LARGE;
    }
    /* a regular file ignores O_NONBLOCK; cleared all the same, reads block as usual */
    int flags = fcntl(fd, F_GETFL);
    if (flags != -1)
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    *f = fdopen(fd, "rb");
    if (!*f) {
        int e = errno;
        close(fd);
        errno = e;
        return CFG_FILE_CANNOT_OPEN;
    }
    return CFG_FILE_OK;
}
