/*
 * libFuzzer target for the plugin loader (plants/plugin_elf.c, plants/plugin_load.c) on ELF
 * files, seeded with the libraries of the example plugins and of tests/plugins/oscillator.c,
 * cut short and patched (tools/fuzz.sh).
 *
 * In this process, the check of the bytes (coverage, ASan, UBSan): it accepts, or refuses with
 * one line of text. What it accepts is loaded in a child process (fork): eilc_plugin_open of
 * the file (which checks it again, dlopens it and checks its descriptor), then
 * eilc_plugin_close. The library's initialisers and finalisers are its own code, which no check
 * of a file can judge (eilc's crash guard reports what they do, cli/crash.h; where they point is
 * checked in this process): the child loads a copy whose DT_INIT, DT_FINI and arrays are
 * switched off (their tags changed to DT_VALRNGLO, which glibc ignores), so that what runs there
 * is the dynamic loader and eilc. The child's end tells what happened:
 *   exit 0       loaded (and unloaded);
 *   exit 10      refused by the loader, with a message (the child checks it is one line);
 *   exit 11      the library's own code faulted (an IFUNC resolver, which the loader calls: the
 *                program counter inside the file's mapping, or nowhere mapped);
 *   exit 12      the library's own code called exit();
 * anything else is a finding, and the target aborts (libFuzzer keeps the input): a signal with
 * the program counter in the dynamic loader, the C library or eilc (a structure the check let
 * through, which the loader followed off the library), a refusal without a message, a
 * sanitizer's report, or a load that does not end within 10 s.
 */
#define _GNU_SOURCE /* REG_RIP, on_exit */
#include "fuzz_common.h"

#include "plants/plugin/plugin_elf.h"
#include "plants/plugin/plugin_load.h"

#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <link.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <ucontext.h>
#include <unistd.h>

enum { LOADED = 0, REFUSED = 10, OWN_CODE = 11, OWN_EXIT = 12 };

static const char *lib_path; /* the file the child loads */

/* The program counter of a signal's context, 0 where this target does not know the machine. */
static uintptr_t pc_of(const void *uc)
{
    const ucontext_t *u = uc;
#if defined(__x86_64__)
    return (uintptr_t)u->uc_mcontext.gregs[REG_RIP];
#elif defined(__aarch64__)
    return (uintptr_t)u->uc_mcontext.pc;
#else
    (void)u;
    return 0;
#endif
}

/* Is pc in a mapping of the library's file, or in no mapping (/proc/self/maps, read with
 * read(2): async-signal-safe)? */
static int own_code(uintptr_t pc)
{
    static char maps[1 << 16];
    int fd = open("/proc/self/maps", O_RDONLY);
    if (fd < 0)
        return 0;
    size_t n = 0;
    ssize_t r;
    while (n < sizeof maps - 1 && (r = read(fd, maps + n, sizeof maps - 1 - n)) > 0)
        n += (size_t)r;
    close(fd);
    maps[n] = '\0';
    int mapped = 0;
    for (char *line = maps; *line;) {
        char *end = strchr(line, '\n');
        if (end)
            *end = '\0';
        char *dash;
        const uintptr_t lo = (uintptr_t)strtoull(line, &dash, 16);
        const uintptr_t hi = (uintptr_t)strtoull(dash + 1, NULL, 16);
        if (pc >= lo && pc < hi) {
            mapped = 1;
            if (strstr(line, lib_path))
                return 1;
        }
        if (!end)
            break;
        line = end + 1;
    }
    return !mapped;
}

static void on_fault(int sig, siginfo_t *si, void *uc)
{
    (void)si;
    const uintptr_t pc = pc_of(uc);
    if (pc && own_code(pc))
        _exit(OWN_CODE);
    signal(sig, SIG_DFL);
    raise(sig); /* pending until the handler returns: the child dies of it */
}

static void on_child_exit(int status, void *arg)
{
    (void)status;
    (void)arg;
    _exit(OWN_EXIT);
}

static _Noreturn void child(int out)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_fault;
    sa.sa_flags = SA_SIGINFO;
    const int sigs[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGTRAP, SIGSYS};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++)
        sigaction(sigs[i], &sa, NULL);
    on_exit(on_child_exit, NULL);
    alarm(10);
    eilc_plugin_lib lib;
    char why[600] = "";
    if (!eilc_plugin_open(lib_path, &lib, why, sizeof why)) {
        ssize_t w = write(out, why, strlen(why));
        (void)w;
        _exit(REFUSED);
    }
    eilc_plugin_close(&lib);
    _exit(LOADED);
}

/* The image with its initialisers and finalisers switched off, for the child (the check
 * accepted it: its headers and dynamic section lie inside the file). */
static unsigned char *without_initialisers(const uint8_t *data, size_t size)
{
    unsigned char *b = malloc(size);
    if (!b)
        fz_die("out of memory", NULL, NULL);
    memcpy(b, data, size);
    ElfW(Ehdr) h;
    memcpy(&h, b, sizeof h);
    ElfW(Phdr) dyn = {0};
    for (int i = 0; i < h.e_phnum; i++) {
        ElfW(Phdr) p;
        memcpy(&p, b + h.e_phoff + (size_t)i * sizeof p, sizeof p);
        if (p.p_type == PT_DYNAMIC)
            dyn = p;
    }
    /* the file offset of the dynamic section, through the PT_LOAD that maps it (as the loader
     * finds it: by address) */
    size_t off = 0, n = 0;
    for (int i = 0; i < h.e_phnum; i++) {
        ElfW(Phdr) p;
        memcpy(&p, b + h.e_phoff + (size_t)i * sizeof p, sizeof p);
        if (p.p_type == PT_LOAD && dyn.p_vaddr >= p.p_vaddr &&
            dyn.p_vaddr - p.p_vaddr + dyn.p_filesz <= p.p_filesz) {
            off = p.p_offset + (dyn.p_vaddr - p.p_vaddr);
            n = dyn.p_filesz / sizeof(ElfW(Dyn));
        }
    }
    for (size_t i = 0; i < n; i++) {
        ElfW(Dyn) d;
        memcpy(&d, b + off + i * sizeof d, sizeof d);
        if (d.d_tag == DT_NULL)
            break;
        if (d.d_tag == DT_INIT || d.d_tag == DT_FINI || d.d_tag == DT_INIT_ARRAY ||
            d.d_tag == DT_FINI_ARRAY || d.d_tag == DT_INIT_ARRAYSZ || d.d_tag == DT_FINI_ARRAYSZ) {
            d.d_tag = DT_VALRNGLO;
            memcpy(b + off + i * sizeof d, &d, sizeof d);
        }
    }
    return b;
}

/* A refusal's message: one line of text, not empty. */
static void check_message(const char *why, const char *who)
{
    if (!why[0])
        fz_die(who, "refused without a message", NULL);
    for (const char *c = why; *c; c++)
        if (*c == '\n' || (unsigned char)*c < 0x20)
            fz_die(who, "a message with a control character", why);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char why[512] = "", again[512] = "";
    const bool ok = eilc_plugin_elf_check(data, size, why, sizeof why);
    if (eilc_plugin_elf_check(data, size, again, sizeof again) != ok || strcmp(why, again))
        fz_die("the check", "gives another answer the second time", why);
    if (!ok) {
        check_message(why, "the check");
        return 0;
    }
    unsigned char *copy = without_initialisers(data, size);
    char why2[512] = "";
    if (!eilc_plugin_elf_check(copy, size, why2, sizeof why2))
        fz_die("the check", "refuses the copy without initialisers", why2);
    lib_path = fz_put_file(0, "lib.so", copy, size);
    free(copy);
    int p[2];
    if (pipe(p) != 0)
        fz_die("pipe", "failed", NULL);
    fflush(NULL);
    const pid_t pid = fork();
    if (pid < 0)
        fz_die("fork", "failed", NULL);
    if (pid == 0) {
        close(p[0]);
        child(p[1]);
    }
    close(p[1]);
    char msg[600] = "";
    size_t n = 0;
    ssize_t r;
    /* (libFuzzer's timer interrupts a read: EINTR is not the end of the message) */
    while (n < sizeof msg - 1 && ((r = read(p[0], msg + n, sizeof msg - 1 - n)) > 0 ||
                                  (r < 0 && errno == EINTR)))
        n += r > 0 ? (size_t)r : 0;
    msg[n] = '\0';
    close(p[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            fz_die("waitpid", "failed", NULL);
    if (WIFEXITED(status) && WEXITSTATUS(status) == REFUSED) {
        check_message(msg, "the loader");
        return 0;
    }
    if (WIFEXITED(status) &&
        (WEXITSTATUS(status) == LOADED || WEXITSTATUS(status) == OWN_CODE ||
         WEXITSTATUS(status) == OWN_EXIT))
        return 0;
    char what[128];
    if (WIFSIGNALED(status))
        snprintf(what, sizeof what, "the load of a file the check accepted died of signal %d%s",
                 WTERMSIG(status), WTERMSIG(status) == SIGALRM ? " (it did not end in 10 s)" : "");
    else
        snprintf(what, sizeof what, "the load of a file the check accepted ended with status %d",
                 WEXITSTATUS(status));
    fz_die(what, lib_path, msg);
}
