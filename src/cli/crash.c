/* The guard against a plugin that does not return (crash.h). Everything that runs once the
 * process is ending is async-signal-safe: the message is formatted into a buffer on the stack by
 * the small writers below and written with write(2); the temporaries are removed by
 * eilc_atomic_remove_all; the process ends with the C library's _exit. */
#define _GNU_SOURCE /* on_exit, RTLD_NEXT, syscall */
#include "cli/crash.h"

#include <dlfcn.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "base/atomic.h"
#include "eilc/plugin.h"
#include "plants/plugin/plugin_guard.h"

/* the signals a fault of a plugin's code raises (and abort's) */
static const int fatal[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS, SIGABRT};
enum { NFATAL = sizeof fatal / sizeof fatal[0] };
static struct sigaction before[NFATAL]; /* their dispositions before the guard's */

static char note[4400];
static volatile sig_atomic_t note_len = 0;
static atomic_flag ending = ATOMIC_FLAG_INIT; /* one thread reports; any other waits for _exit */

/* the C library's _exit and pthread_exit (the next definitions after this executable's) */
static void (*libc_exit)(int);
static void (*libc_pthread_exit)(void *);

void eilc_crash_exit(int status)
{
    if (libc_exit)
        libc_exit(status);
    syscall(SYS_exit_group, status);
    for (;;)
        pause();
}

/* A line being written, cut at its capacity. */
typedef struct {
    char b[8192];
    size_t n;
} line;

static void put(line *l, const char *s)
{
    while (s && *s && l->n < sizeof l->b)
        l->b[l->n++] = *s++;
}

static void put_int(line *l, long v)
{
    char d[24];
    int k = 0;
    unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
    do
        d[k++] = (char)('0' + u % 10);
    while ((u /= 10) != 0 && k < 22);
    if (v < 0)
        d[k++] = '-';
    while (k > 0 && l->n < sizeof l->b)
        l->b[l->n++] = d[--k];
}

static void put_hex(line *l, uintptr_t v)
{
    char d[2 * sizeof v];
    int k = 0;
    do
        d[k++] = "0123456789abcdef"[v & 15];
    while ((v >>= 4) != 0 && k < (int)sizeof d);
    put(l, "0x");
    while (k > 0 && l->n < sizeof l->b)
        l->b[l->n++] = d[--k];
}

/* What a thread did inside a plugin: the verb ("crashed", "called exit"), its status in
 * parentheses (with_status), and the reason: text, an address (with_addr), more text, the
 * process that sent the signal (sender > 0). Small, so that the callers keep it on their stack
 * (or constant: a thread that pthread_exit unwound leaves the stale frames of a sanitizer). */
typedef struct {
    const char *verb;
    bool with_status;
    long status;
    const char *why;
    bool with_addr;
    uintptr_t addr;
    const char *why_after;
    long sender;
} event;

static const char must_return[] =
    "a plugin's functions must return to eilc (include/eilc/plugin.h)";

/* End the process for what the thread did inside the plugin code its marker names. The line is
 * written into static memory: one thread gets here (the others wait for the end). */
static _Noreturn void end_for_plugin(const event *ev)
{
    static line l;
    if (atomic_flag_test_and_set(&ending))
        for (;;) /* another thread reports and ends the process */
            pause();
    const int phase = eilc_plugin_here.phase;
    const char *fn = eilc_plugin_here.fn;
    /* a call: the name in eilc's copy of the descriptor (the library's own memory may be gone:
     * a file cut short while mapped faults on every page past its new end) */
    const void *who = eilc_plugin_here.who;
    const char *name = phase == EILC_PLUGIN_CALL ? (who ? ((const eilc_plugin *)who)->name : NULL)
                                                 : (const char *)who;
    l.n = 0;
    put(&l, phase == EILC_PLUGIN_CALL ? "eilc: the plugin '" : "eilc: the plugin library ");
    put(&l, name ? name : "?");
    put(&l, phase == EILC_PLUGIN_CALL ? "' " : " ");
    put(&l, ev->verb);
    if (ev->with_status) {
        put(&l, "(");
        put_int(&l, ev->status);
        put(&l, ")");
    }
    if (phase == EILC_PLUGIN_CALL) {
        put(&l, " in its function ");
        put(&l, fn);
    } else if (phase == EILC_PLUGIN_UNLOADING) {
        put(&l, " while eilc unloaded it (in dlclose: its finalisers)");
    } else if (fn && !strcmp(fn, "dlopen")) {
        put(&l, " while eilc loaded it (in dlopen: its initialisers, or those of a library it "
                "needs)");
    } else {
        put(&l, " while eilc read its descriptor");
    }
    put(&l, ": ");
    put(&l, ev->why);
    if (ev->with_addr)
        put_hex(&l, ev->addr);
    put(&l, ev->why_after);
    if (ev->sender > 0) {
        put(&l, "; sent by process ");
        put_int(&l, ev->sender);
    }
    put(&l, phase == EILC_PLUGIN_LOADING ? "\neilc: configuration error: the plugin cannot be "
                                           "loaded (plant.library)"
                                         : "\neilc: stopped by a failure inside the plugin");
    if (note_len > 0) {
        put(&l, "; ");
        put(&l, note);
    }
    put(&l, "\n");
    eilc_atomic_remove_all(); /* the temporaries and locks; a run's journal stays */
    for (size_t o = 0; o < l.n;) {
        const ssize_t w = write(STDERR_FILENO, l.b + o, l.n - o);
        if (w <= 0)
            break;
        o += (size_t)w;
    }
    eilc_crash_exit(phase == EILC_PLUGIN_LOADING ? 2 : 1);
}

static bool inside_plugin(void)
{
    return eilc_plugin_here.phase != EILC_PLUGIN_OUTSIDE;
}

/* A fatal signal: inside a plugin, the report; elsewhere the disposition it had before, at once
 * (a fault is raised again by the instruction that returns to it; a sent signal is raised). */
static void on_fatal(int sig, siginfo_t *si, void *uc)
{
    (void)uc;
    if (!inside_plugin()) {
        for (int i = 0; i < NFATAL; i++)
            if (fatal[i] == sig)
                sigaction(sig, &before[i], NULL);
        if (si->si_code <= 0 || sig == SIGABRT || sig == SIGTRAP || sig == SIGSYS)
            raise(sig); /* pending until this handler returns */
        return;
    }
    event ev = {.verb = "crashed", .why = "", .why_after = ""};
    switch (sig) {
    case SIGSEGV:
        ev.why = "SIGSEGV (an invalid memory access at ";
        ev.with_addr = true;
        ev.why_after = ", or a stack overflow)";
        break;
    case SIGBUS:
        ev.why = "SIGBUS (an access past the end of a mapped file at ";
        ev.with_addr = true;
        ev.why_after = ": was the library, or a file it maps, cut short or rewritten while eilc "
                       "ran?)";
        break;
    case SIGFPE:
        ev.why = "SIGFPE (an arithmetic fault: an integer division by zero?)";
        break;
    case SIGILL:
        ev.why = "SIGILL (an illegal instruction: code built for another processor, or a trap)";
        break;
    case SIGABRT:
        ev.why = "SIGABRT (it called abort(), or one of its assertions failed)";
        break;
    default:
        ev.why = sig == SIGTRAP ? "SIGTRAP (a trap instruction)" : "SIGSYS (a bad system call)";
        break;
    }
    ev.addr = (uintptr_t)si->si_addr;
    if (si->si_code <= 0 && sig != SIGABRT)
        ev.sender = (long)si->si_pid;
    end_for_plugin(&ev);
}

/* exit(status) (glibc runs on_exit's handlers in the thread that called exit). */
static void on_exit_status(int status, void *arg)
{
    (void)arg;
    if (!inside_plugin())
        return;
    const event ev = {.verb = "called exit", .with_status = true, .status = status,
                      .why = must_return, .why_after = ""};
    end_for_plugin(&ev);
}

static void on_quick_exit(void)
{
    static const event ev = {.verb = "called quick_exit()", .why = must_return, .why_after = ""};
    if (inside_plugin())
        end_for_plugin(&ev);
}

void eilc_crash_exit_called(const char *name, int status)
{
    if (inside_plugin()) {
        const event ev = {.verb = name[1] == 'E' ? "called _Exit" : "called _exit",
                          .with_status = true, .status = status, .why = must_return,
                          .why_after = ""};
        end_for_plugin(&ev);
    }
    eilc_crash_exit(status);
}

static const event thread_end = {.verb = "ended its thread (pthread_exit)", .why = must_return,
                                 .why_after = ""};

void eilc_crash_thread_exit_called(void *value)
{
    /* before pthread_exit unwinds the thread's stack */
    if (inside_plugin())
        end_for_plugin(&thread_end);
    if (!libc_pthread_exit) {
        void *next = dlsym(RTLD_NEXT, "pthread_exit");
        memcpy(&libc_pthread_exit, &next, sizeof next);
    }
    libc_pthread_exit(value);
    for (;;)
        pause();
}

/* A thread that ends inside a plugin by another way than pthread_exit (thrd_exit, which glibc
 * binds inside itself): its key destructor sees the marker. */
static void on_thread_end(void)
{
    end_for_plugin(&thread_end);
}

void eilc_crash_guard_install(void)
{
    void *next = dlsym(RTLD_NEXT, "_exit");
    memcpy(&libc_exit, &next, sizeof next);
    next = dlsym(RTLD_NEXT, "pthread_exit");
    memcpy(&libc_pthread_exit, &next, sizeof next);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_fatal;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigfillset(&sa.sa_mask);
    for (int i = 0; i < NFATAL; i++)
        sigaction(fatal[i], &sa, &before[i]);
    on_exit(on_exit_status, NULL);
    at_quick_exit(on_quick_exit);
    eilc_plugin_guard_arm(on_thread_end);
}

void eilc_crash_guard_note(const char *text)
{
    note_len = 0;
    if (!text)
        return;
    const size_t n = strlen(text);
    if (n >= sizeof note)
        return;
    memcpy(note, text, n + 1);
    note_len = (sig_atomic_t)n;
}
