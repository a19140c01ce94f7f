/*
 * The files eilc reads (input.h): regular files of a bounded size only, told apart from the
 * other kinds of file by fstat on the descriptor that was opened, so that what was checked is
 * what is read; lines read within a bound.
 */
#include "base/input.h"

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

eilc_input_status eilc_input_open(const char *path, long long max_bytes, FILE **f,
                                  const char **kind, long long *bytes)
{
    *f = NULL;
    *kind = NULL;
    *bytes = 0;
    /* O_NONBLOCK: opening a FIFO for reading would wait for a writer */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return EILC_INPUT_CANNOT_OPEN;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        errno = e;
        return EILC_INPUT_CANNOT_OPEN;
    }
    if (!S_ISREG(st.st_mode)) {
        *kind = file_kind(st.st_mode);
        close(fd);
        return EILC_INPUT_NOT_REGULAR;
    }
    *bytes = (long long)st.st_size;
    if (max_bytes != EILC_INPUT_ANY_SIZE && *bytes > max_bytes) {
        close(fd);
        return EILC_INPUT_TOO_LARGE;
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
        return EILC_INPUT_CANNOT_OPEN;
    }
    return EILC_INPUT_OK;
}

bool eilc_input_line(FILE *f, char *buf, size_t cap, eilc_input_line_info *info)
{
    info->len = 0;
    info->ended = false;
    info->nul = false;
    size_t n = 0;
    int ch = EOF;
    flockfile(f);
    while ((ch = getc_unlocked(f)) != EOF && ch != '\n') {
        if (ch == '\0')
            info->nul = true;
        if (n + 1 < cap)
            buf[n++] = (char)ch;
        info->len++;
    }
    funlockfile(f);
    if (cap > 0)
        buf[n] = '\0';
    info->ended = ch == '\n';
    return info->ended || info->len > 0;
}
