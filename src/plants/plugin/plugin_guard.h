/**
 * @file plugin_guard.h
 * @brief Where a thread is inside a plugin: a thread-local marker set around every call of a
 *        plugin's code (its functions, dlopen and dlclose), for the front end's crash guard
 *        (cli/crash.h), which reads it from a signal handler or an exit handler and says which
 *        plugin and which of its functions ended the process.
 *
 * Setting the marker is two stores to thread-local memory (about a nanosecond); it neither
 * allocates nor prints. The first call on a thread also gives the thread an alternate signal
 * stack (so that a stack overflow inside a plugin can still be reported) and registers the
 * thread for a report if it ends inside a plugin (pthread_exit), when the front end asked for
 * it (eilc_plugin_guard_arm). Library code only marks; the front end decides what a crash does.
 */
#ifndef EILC_PLUGIN_GUARD_H
#define EILC_PLUGIN_GUARD_H

#include <stdatomic.h>
#include <stdbool.h>

/** What a thread is doing with a plugin. */
typedef enum {
    EILC_PLUGIN_OUTSIDE = 0, ///< not inside a plugin's code
    EILC_PLUGIN_CALL,        ///< inside one of its functions (who: its descriptor, eilc's copy,
                             ///< plugin_load.h; fn: "f", ...)
    EILC_PLUGIN_LOADING,     ///< inside dlopen or the descriptor's checks (who: the path)
    EILC_PLUGIN_UNLOADING,   ///< inside dlclose (its finalisers; who: the path)
} eilc_plugin_phase;

/** The marker of one thread: volatile, as a signal handler on the thread reads it. */
typedef struct {
    volatile int phase;              ///< eilc_plugin_phase
    const void *volatile who;        ///< the plugin's descriptor, or its library's path
    const char *volatile fn;         ///< the function ("f", "h_x", "check", "dlopen", ...)
    volatile int ready;              ///< the thread's one-time setup is done
} eilc_plugin_where;

/** This thread's marker (for the crash guard; set only through the functions below). */
extern _Thread_local eilc_plugin_where eilc_plugin_here;

/** The thread's one-time setup (called by eilc_plugin_enter on a thread's first call). */
void eilc_plugin_guard_thread_init(void);

/** Mark this thread as inside a plugin's code (phase, who: its descriptor in a call, else its
 *  library's path; function fn); the strings must outlive the call. */
static inline void eilc_plugin_enter(int phase, const void *who, const char *fn)
{
    if (!eilc_plugin_here.ready)
        eilc_plugin_guard_thread_init();
    eilc_plugin_here.who = who;
    eilc_plugin_here.fn = fn;
    eilc_plugin_here.phase = phase;
    atomic_signal_fence(memory_order_seq_cst);
}

/** The thread has left the plugin's code. */
static inline void eilc_plugin_leave(void)
{
    atomic_signal_fence(memory_order_seq_cst);
    eilc_plugin_here.phase = EILC_PLUGIN_OUTSIDE;
}

/** Call a plugin's function, marked: EILC_PLUGIN_CALLED(d, "f", d->f(x, ...)). */
#define EILC_PLUGIN_CALLED(d, fn, call)                                                          \
    do {                                                                                         \
        eilc_plugin_enter(EILC_PLUGIN_CALL, (d), fn);                                            \
        call;                                                                                    \
        eilc_plugin_leave();                                                                     \
    } while (0)

/**
 * The front end's part (cli/crash.c): from now on, each thread's first call gives it an
 * alternate signal stack (unless it has one) and, when it ends inside a plugin, calls
 * on_thread_end (a thread's end by pthread_exit runs the thread's key destructors, and the
 * marker says whether it was inside a plugin). on_thread_end may be NULL.
 */
void eilc_plugin_guard_arm(void (*on_thread_end)(void));

#endif
