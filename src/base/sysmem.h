/**
 * @file sysmem.h
 * @brief How much memory this process may still use, from every limit that can stop it: the
 *        memory the system has available (MemAvailable), the memory cgroup it runs in (a
 *        container's or a Slurm job's `--mem`: the tightest limit from its own group up, minus
 *        what the groups use), and the address space left under `ulimit -v` (RLIMIT_AS) and
 *        RLIMIT_DATA, which count reservations (thread stacks, malloc arenas, OpenBLAS's
 *        buffers) that never become resident.
 */
#ifndef EILC_SYSMEM_H
#define EILC_SYSMEM_H

#include <stdbool.h>
#include <stddef.h>

/** Where the figures are read (NULL members: the running system's files and limits). Tests
 *  give a tree of files of their own. */
typedef struct {
    const char *meminfo;   ///< /proc/meminfo (MemAvailable)
    const char *status;    ///< /proc/self/status (VmSize, VmData)
    const char *cgroup;    ///< /proc/self/cgroup
    const char *mountinfo; ///< /proc/self/mountinfo (where the cgroup file systems are)
    bool fixed_rlimits;    ///< use as_limit and data_limit below instead of getrlimit()
    size_t as_limit;       ///< RLIMIT_AS (SIZE_MAX: none), with fixed_rlimits
    size_t data_limit;     ///< RLIMIT_DATA (SIZE_MAX: none), with fixed_rlimits
} eilc_sysmem_sources;

/** The two budgets a run is checked against. 0 means not known (not checked). */
typedef struct {
    size_t memory;         ///< bytes the process may still fill: the smaller of MemAvailable
                           ///< and the cgroup's room (0: neither is known)
    char memory_from[640]; ///< which one, for messages ("available memory (MemAvailable)",
                           ///< "the cgroup limit FILE (N bytes, M in use)")
    size_t address_space;  ///< bytes of address space left under RLIMIT_AS / RLIMIT_DATA
                           ///< (0: no such limit)
    char address_from[160]; ///< which one ("the address-space limit (ulimit -v: N bytes, M in
                            ///< use)")
} eilc_memory_budget;

/** Read the budgets of this process (src NULL: the system's). Never fails: what cannot be
 *  read is not known. */
void eilc_sysmem_budget(eilc_memory_budget *b, const eilc_sysmem_sources *src);

/**
 * Address space OpenBLAS reserves for each thread that calls a level-3 routine or LAPACK
 * (blas_memory_alloc: BUFFER_SIZE = 32 << 22 plus a page, Debian's 0.3.21 on x86-64), also for
 * each of its own server threads. The buffer is reserved whole but touched only in part, so it
 * counts against RLIMIT_AS, not against the memory budget. Under RLIMIT_AS a buffer that does
 * not fit makes OpenBLAS 0.3.21 retry its mmap for ever (fixed upstream in later releases):
 * what must fit is checked before the first call.
 */
#define EILC_OPENBLAS_BUFFER_BYTES (((size_t)32 << 22) + 4096)

/** What the program itself needs of the address space besides a command's own memory: its
 *  stdio buffers, libyaml's parse, a plugin library, the error messages (measured: under
 *  20 MB). */
#define EILC_PROGRAM_SLACK_BYTES ((size_t)32 << 20)

/** Is there room under b's address-space limit for OpenBLAS's first buffer and the program
 *  (EILC_OPENBLAS_BUFFER_BYTES + EILC_PROGRAM_SLACK_BYTES)? True when there is no limit. */
bool eilc_sysmem_blas_fits(const eilc_memory_budget *b);

/**
 * The check every command that calls OpenBLAS makes before its first call: no room for its
 * buffer (eilc_sysmem_blas_fits false) and OpenBLAS 0.3.21 would retry its mmap for ever.
 * Writes into msg (cap bytes) the one-line refusal "LIMIT leaves N bytes of address space, but
 * OpenBLAS reserves M ...: raise the limit by at least K bytes" and returns false; true when it
 * fits (msg untouched).
 */
bool eilc_sysmem_blas_check(const eilc_memory_budget *b, char *msg, size_t cap);

/** Address space glibc reserves for a thread's malloc arena (HEAP_MAX_SIZE on 64-bit). */
#define EILC_MALLOC_ARENA_BYTES ((size_t)64 << 20)

/** The stack a new thread gets (the default pthread attributes), plus its guard page. */
size_t eilc_sysmem_thread_stack(void);

#endif
