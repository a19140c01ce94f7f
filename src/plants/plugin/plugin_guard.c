/* Where a thread is inside a plugin (plugin_guard.h): the marker, and each thread's one-time
 * setup for the front end's crash guard. */
#define _DEFAULT_SOURCE /* sigaltstack, stack_t */
#include "plants/plugin/plugin_guard.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>

_Thread_local eilc_plugin_where eilc_plugin_here;

/* the alternate signal stack a thread gets: the guard's handler formats a line and removes the
 * temporaries; the sanitizers' handlers, to which it passes what is not a plugin's, want more */
enum { ALT_STACK_BYTES = 1 << 16 };

static atomic_bool armed;
static void (*thread_end)(void);
static pthread_key_t key;
static pthread_once_t key_once = PTHREAD_ONCE_INIT;
static bool key_made;
static char no_stack; /* the key's value of a thread whose alternate stack is not ours */
/* the thread's own alternate stack (also held here, so that a leak checker sees it in use) */
static _Thread_local void *alt_stack;

/* A thread ends (returns from its start routine, or calls pthread_exit): inside a plugin, the
 * front end reports it; the thread's alternate stack, if it is ours, is released. */
static void thread_ends(void *value)
{
    if (eilc_plugin_here.phase != EILC_PLUGIN_OUTSIDE && thread_end)
        thread_end();
    if (value && value != &no_stack) {
        stack_t off = {.ss_flags = SS_DISABLE};
        sigaltstack(&off, NULL);
        free(value);
        alt_stack = NULL;
    }
}

static void make_key(void)
{
    key_made = pthread_key_create(&key, thread_ends) == 0;
}

void eilc_plugin_guard_thread_init(void)
{
    eilc_plugin_here.ready = 1;
    if (!atomic_load(&armed))
        return;
    /* an alternate stack, unless the thread has one (the sanitizers give each thread theirs) */
    void *mine = &no_stack;
    stack_t old;
    if (sigaltstack(NULL, &old) == 0 && (old.ss_flags & SS_DISABLE)) {
        stack_t ss = {.ss_sp = malloc(ALT_STACK_BYTES), .ss_size = ALT_STACK_BYTES};
        if (ss.ss_sp && sigaltstack(&ss, NULL) == 0)
            mine = alt_stack = ss.ss_sp;
        else
            free(ss.ss_sp);
    }
    pthread_once(&key_once, make_key);
    if (key_made)
        pthread_setspecific(key, mine);
}

void eilc_plugin_guard_arm(void (*on_thread_end)(void))
{
    thread_end = on_thread_end;
    atomic_store(&armed, true);
}
