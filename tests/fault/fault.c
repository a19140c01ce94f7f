/*
 * Fault injection, SQLite-style (tests/fault/sweep.sh): linked into `eilc-fault` only, with GNU
 * ld's --wrap, so that exactly eilc's own calls are diverted here — the references in eilc's
 * objects, not the calls libyaml, OpenBLAS or the C library make inside themselves.
 *
 * Four classes of call are counted, each on its own, from 1:
 *   alloc   malloc, calloc, realloc, strdup, aligned_alloc
 *   write   fwrite, fputs, fputc, fprintf, vfprintf, printf, fflush, fclose, write, pwrite —
 *           on a file open for writing (a stream with a descriptor), not on stderr, whose
 *           failure nothing can report, nor on a memory stream (open_memstream: not a file)
 *   rename  rename
 *   sync    fsync, fdatasync
 *
 *   EILC_FAULT=CLASS:N        the N-th call of CLASS fails as the real one would: NULL and ENOMEM
 *                             for an allocation; ENOSPC and the stream's error indicator set
 *                             for a write (fclose still closes); EIO for a rename or a sync
 *   EILC_FAULT=CLASS:N:hang   the N-th call never returns (a hung NFS server, a library stuck in
 *                             a loop): for the signal handling and the watchdog
 *   EILC_FAULT_COUNT=FILE     at exit, write "CLASS COUNT SITES" per class to FILE: the calls a
 *                             run makes (the range the sweep goes over) and from how many places
 *                             in eilc's code (distinct return addresses)
 *   EILC_FAULT_BACKTRACE=1    print the stack of the call that fails (to find it in the code)
 *   EILC_FAULT_NOLOCKS=1      flock fails with ENOLCK, as on a file system without locks
 *
 * One fault per process: the calls after it succeed again (a transient failure: the error paths
 * must cope with what succeeds after them too). Counters are atomic; the sweep runs one job, so
 * that the N-th call is the same call every time.
 */
#include <errno.h>
#include <execinfo.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

enum { C_ALLOC, C_WRITE, C_RENAME, C_SYNC, NCLASSES };
static const char *const class_names[NCLASSES] = {"alloc", "write", "rename", "sync"};

static _Atomic long calls[NCLASSES];

/* the call sites seen, per class (while counting) */
#define MAX_SITES 2048
static void *sites[NCLASSES][MAX_SITES];
static int nsites[NCLASSES];
static atomic_flag sites_lock = ATOMIC_FLAG_INIT;
static int fault_class = -1;
static long fault_at;
static bool fault_hang, fault_backtrace;
static const char *count_file;

size_t __real_fwrite(const void *p, size_t size, size_t n, FILE *f);
int __real_fclose(FILE *f);

/* The counts, written with the real calls (this file's own calls are wrapped too). */
static void write_counts(void)
{
    char text[256];
    size_t n = 0;
    for (int c = 0; c < NCLASSES; c++)
        n += (size_t)snprintf(text + n, sizeof text - n, "%s %ld %d\n", class_names[c],
                              atomic_load(&calls[c]), nsites[c]);
    FILE *f = fopen(count_file, "w");
    if (!f)
        return;
    __real_fwrite(text, 1, n, f);
    __real_fclose(f);
}

/* Read EILC_FAULT and EILC_FAULT_COUNT before main (a constructor: the first allocation may come
 * before anything else runs). */
__attribute__((constructor)) static void fault_setup(void)
{
    const char *spec = getenv("EILC_FAULT");
    if (spec && *spec) {
        char name[16] = "", mode[16] = "";
        long n = 0;
        if (sscanf(spec, "%15[a-z]:%ld:%15s", name, &n, mode) < 2 || n < 1) {
            fprintf(stderr, "fault: EILC_FAULT='%s': expected CLASS:N[:hang]\n", spec);
            _exit(125);
        }
        for (int c = 0; c < NCLASSES; c++)
            if (!strcmp(name, class_names[c]))
                fault_class = c;
        if (fault_class < 0 || (mode[0] && strcmp(mode, "hang"))) {
            fprintf(stderr, "fault: EILC_FAULT='%s': unknown class or mode\n", spec);
            _exit(125);
        }
        fault_at = n;
        fault_hang = mode[0] != '\0';
        fault_backtrace = getenv("EILC_FAULT_BACKTRACE") != NULL;
    }
    count_file = getenv("EILC_FAULT_COUNT");
    if (count_file && !*count_file)
        count_file = NULL;
    if (count_file)
        atexit(write_counts);
}

/* Remember the call site of a call of class c. */
static void remember_site(int c, void *site)
{
    while (atomic_flag_test_and_set(&sites_lock)) {
    }
    int i = 0;
    while (i < nsites[c] && sites[c][i] != site)
        i++;
    if (i == nsites[c] && i < MAX_SITES)
        sites[c][nsites[c]++] = site;
    atomic_flag_clear(&sites_lock);
}

/* Count a call of class c from site; true if it is the one to fail (a hang does not return). */
static bool hit_at(int c, void *site)
{
    long n = atomic_fetch_add(&calls[c], 1) + 1;
    if (count_file)
        remember_site(c, site);
    if (c != fault_class || n != fault_at)
        return false;
    if (fault_backtrace) {
        void *frames[32];
        int depth = backtrace(frames, 32);
        backtrace_symbols_fd(frames, depth, STDERR_FILENO);
    }
    if (fault_hang)
        for (;;)
            pause();
    return true;
}

/* the wrappers' caller: the call site in eilc */
#define hit(c) hit_at(c, __builtin_return_address(0))

/* ---- allocations ---------------------------------------------------------------------------- */

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__real_aligned_alloc(size_t align, size_t n);

void *__wrap_malloc(size_t n)
{
    if (hit(C_ALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t size)
{
    if (hit(C_ALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return __real_calloc(n, size);
}

void *__wrap_realloc(void *p, size_t n)
{
    if (hit(C_ALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return __real_realloc(p, n);
}

char *__wrap_strdup(const char *s)
{
    if (hit(C_ALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return __real_strdup(s);
}

void *__wrap_aligned_alloc(size_t align, size_t n)
{
    if (hit(C_ALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return __real_aligned_alloc(align, n);
}

/* ---- writes --------------------------------------------------------------------------------- */

/* glibc's flag of a stream opened for reading only (libio.h, not installed) */
#define NO_WRITES 0x0008

/* A stream whose writes are counted: a file's open for writing, but stderr's (fileno sets
 * errno on a memory stream: the caller's errno is kept) */
static bool counted(FILE *f)
{
    const int e = errno;
    const int fd = fileno(f);
    errno = e;
    return fd >= 0 && fd != STDERR_FILENO && !(f->_flags & NO_WRITES);
}

/* A failed write on f: what the C library does on ENOSPC. */
static void fail_stream(FILE *f)
{
    f->_flags |= _IO_ERR_SEEN; /* glibc: what ferror() reads */
    errno = ENOSPC;
}

int __real_fputs(const char *s, FILE *f);
int __real_fputc(int c, FILE *f);
int __real_vfprintf(FILE *f, const char *fmt, va_list ap);
int __real_fflush(FILE *f);
ssize_t __real_write(int fd, const void *p, size_t n);
ssize_t __real_pwrite(int fd, const void *p, size_t n, off_t at);

size_t __wrap_fwrite(const void *p, size_t size, size_t n, FILE *f)
{
    if (counted(f) && hit(C_WRITE)) {
        fail_stream(f);
        return 0;
    }
    return __real_fwrite(p, size, n, f);
}

int __wrap_fputs(const char *s, FILE *f)
{
    if (counted(f) && hit(C_WRITE)) {
        fail_stream(f);
        return EOF;
    }
    return __real_fputs(s, f);
}

int __wrap_fputc(int c, FILE *f)
{
    if (counted(f) && hit(C_WRITE)) {
        fail_stream(f);
        return EOF;
    }
    return __real_fputc(c, f);
}

/* vfprintf, fprintf and printf, called from site */
static int vfprintf_at(FILE *f, const char *fmt, va_list ap, void *site)
{
    if (counted(f) && hit_at(C_WRITE, site)) {
        fail_stream(f);
        return -1;
    }
    return __real_vfprintf(f, fmt, ap);
}

int __wrap_vfprintf(FILE *f, const char *fmt, va_list ap)
{
    return vfprintf_at(f, fmt, ap, __builtin_return_address(0));
}

int __wrap_fprintf(FILE *f, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = vfprintf_at(f, fmt, ap, __builtin_return_address(0));
    va_end(ap);
    return r;
}

int __wrap_printf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = vfprintf_at(stdout, fmt, ap, __builtin_return_address(0));
    va_end(ap);
    return r;
}

int __wrap_fflush(FILE *f)
{
    if (f && counted(f) && hit(C_WRITE)) {
        fail_stream(f);
        return EOF;
    }
    return __real_fflush(f);
}

int __wrap_fclose(FILE *f)
{
    const bool fail = counted(f) && hit(C_WRITE);
    int r = __real_fclose(f); /* closed either way, as after a real failure */
    if (fail) {
        errno = ENOSPC;
        return EOF;
    }
    return r;
}

ssize_t __wrap_write(int fd, const void *p, size_t n)
{
    if (fd != STDERR_FILENO && hit(C_WRITE)) {
        errno = ENOSPC;
        return -1;
    }
    return __real_write(fd, p, n);
}

ssize_t __wrap_pwrite(int fd, const void *p, size_t n, off_t at)
{
    if (hit(C_WRITE)) {
        errno = ENOSPC;
        return -1;
    }
    return __real_pwrite(fd, p, n, at);
}

/* ---- locks ---------------------------------------------------------------------------------- */

int __real_flock(int fd, int op);

int __wrap_flock(int fd, int op)
{
    const char *nolocks = getenv("EILC_FAULT_NOLOCKS");
    if (nolocks && *nolocks == '1') {
        errno = ENOLCK;
        return -1;
    }
    return __real_flock(fd, op);
}

/* ---- renames and syncs ---------------------------------------------------------------------- */

int __real_rename(const char *from, const char *to);
int __real_fsync(int fd);
int __real_fdatasync(int fd);

int __wrap_rename(const char *from, const char *to)
{
    if (hit(C_RENAME)) {
        errno = EIO;
        return -1;
    }
    return __real_rename(from, to);
}

int __wrap_fsync(int fd)
{
    if (hit(C_SYNC)) {
        errno = EIO;
        return -1;
    }
    return __real_fsync(fd);
}

int __wrap_fdatasync(int fd)
{
    if (hit(C_SYNC)) {
        errno = EIO;
        return -1;
    }
    return __real_fdatasync(fd);
}
