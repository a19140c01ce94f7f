/**
 * @file crash.h
 * @brief The command line's guard against a plugin that does not return: a crash (SIGSEGV,
 *        SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS, abort), an exit(), _exit(), _Exit(),
 *        quick_exit() or pthread_exit() inside a plugin's code is a failure with a message that
 *        names the plugin and the function it was in (the thread's marker,
 *        plants/plugin_guard.h).
 *
 * What the guard does then: it removes the process's temporary files and locks
 * (eilc_atomic_remove_all; a run's journal OUT.csv.partial stays, with every completed run),
 * writes one line (and the note, if one is set), and ends the process with status 1 (2 when the
 * library was being loaded: a configuration error at plant.library). A signal or an exit outside
 * a plugin's code is left as it was: the signal's previous disposition (the default, or a
 * sanitizer's report), the exit's status.
 *
 * _exit and _Exit run no handler: the executable defines them (cli.c, through
 * eilc_crash_exit_called) and exports them (src/cli/crash.exports, CMakeLists.txt), so that a
 * plugin's calls bind to them; outside a plugin they are the C library's. So with pthread_exit,
 * which is reported before it unwinds the thread (thrd_exit, bound inside the C library, is
 * seen by the thread's key destructor).
 *
 * What it cannot catch: an exit system call made directly (syscall(SYS_exit_group), inline
 * assembly) or an _exit bound inside a library at its link (-Bsymbolic, a static C library),
 * SIGKILL, a plugin that never returns (the run's watchdog covers a stop that a signal asked
 * for, not a hang without one), a fault on a thread whose stack is exhausted and that has no
 * alternate stack (every thread that calls a plugin gets one), and memory the plugin corrupts
 * without faulting.
 */
#ifndef EILC_CLI_CRASH_H
#define EILC_CLI_CRASH_H

/** Install the guard (once, before any plugin is loaded): the handlers of the fatal signals,
 *  the exit and quick_exit handlers, and the threads' setup (plugin_guard.h). */
void eilc_crash_guard_install(void);

/** End the process at once with status, through the C library's _exit (for a signal handler
 *  of eilc's own, which must not be taken for a plugin's _exit). Async-signal-safe. */
_Noreturn void eilc_crash_exit(int status);

/** The executable's _exit and _Exit (name): inside a plugin, the report; else the C library's
 *  _exit(status). */
_Noreturn void eilc_crash_exit_called(const char *name, int status);

/** The executable's pthread_exit: inside a plugin, the report (before the thread's stack is
 *  unwound); else the C library's pthread_exit(value). */
_Noreturn void eilc_crash_thread_exit_called(void *value);

/** A sentence the guard adds to its message (e.g. where a run's completed runs are), copied;
 *  NULL: none. Not to be called while plugin code may run on another thread. */
void eilc_crash_guard_note(const char *text);

#endif
