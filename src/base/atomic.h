/**
 * @file atomic.h
 * @brief Output files that never destroy anything: written atomically (a temporary file in the
 *        target's folder, checked writes, fsync, then a rename over the final name, so a failed
 *        or interrupted write never leaves a partial file under the final name), only over a
 *        regular file (never over a device, a FIFO or a folder; through a symbolic link to a
 *        regular file, which stays a link), and under an exclusive lock, so that two processes
 *        never write the same output at once.
 *
 * The temporary files and the locks of the process are remembered in a fixed table, so that a
 * signal handler can remove them (eilc_atomic_remove_all) before the process ends at once; a
 * later writer of the same output, holding its lock, removes the temporaries a dead writer left
 * (eilc_atomic_remove_stale).
 */
#ifndef EILC_ATOMIC_H
#define EILC_ATOMIC_H

#include <stdbool.h>
#include <stdio.h>
#include <sys/types.h>

#include "eilc/error.h"

/** A file written under a temporary name and renamed into place on commit. */
typedef struct {
    char *path; ///< final path (owned): the target of a symbolic link given as the path
    char *tmp;  ///< temporary path in the same folder (owned)
    FILE *f;    ///< open for writing while not finished
    int slot;   ///< 1 + its entry in the table of temporaries, 0 for none
} eilc_atomic_file;

/** Where an output named path goes: the file a symbolic link points to (resolved, when the link
 *  resolves), else path itself. Returns a malloc'd string, NULL when out of memory. */
char *eilc_atomic_target(const char *path);

/** Create the temporary file next to path's target (mode 0666 & ~umask). EILC_ERR_IO with the
 *  reason in err on failure. */
eilc_status eilc_atomic_open(eilc_atomic_file *af, const char *path, eilc_error *err);

/** Flush, check for write errors, fsync and close the temporary file: its contents are on the
 *  disk, under the temporary name. On failure the temporary file is removed. */
eilc_status eilc_atomic_finish(eilc_atomic_file *af, eilc_error *err);

/** Rename a finished file into place. On failure the temporary file is removed and the final
 *  name is untouched. */
eilc_status eilc_atomic_publish(eilc_atomic_file *af, eilc_error *err);

/** Sync the folder of path's target, so that the renames into it reach the disk. EILC_ERR_IO
 *  "PATH is in place, but its folder could not be synced to the disk: reason". */
eilc_status eilc_atomic_sync_folder(const char *path, eilc_error *err);

/** eilc_atomic_finish, eilc_atomic_publish, then eilc_atomic_sync_folder. */
eilc_status eilc_atomic_commit(eilc_atomic_file *af, eilc_error *err);

/**
 * Commit files[0..n) as one set: every file finished (eilc_atomic_finish: on the disk under its
 * temporary name) before any is renamed, then each renamed into place in the order given, then
 * the folder of each synced. A failure before the first rename leaves every final name as it
 * was (every temporary removed); only a failing rename itself can leave a part of the set in
 * place. *published (may be NULL) says how many were renamed: files[0..*published) are in place.
 * Every file is closed on return (the failed ones aborted). EILC_ERR_IO naming the file,
 * EILC_ERR_NOMEM.
 */
eilc_status eilc_atomic_commit_set(eilc_atomic_file *const *files, int n, int *published,
                                   eilc_error *err);

/** Close and remove the temporary file (safe to call after commit or on a zeroed struct). */
void eilc_atomic_abort(eilc_atomic_file *af);

/**
 * Async-signal-safe: remove every temporary file of the process not yet renamed into place and
 * every lock file it holds. For a signal handler that then ends the process with _exit().
 */
void eilc_atomic_remove_all(void);

/**
 * Remove the temporary files of the output path (its target's `NAME.tmp.XXXXXX`) that a writer
 * killed before its rename left behind. Only for the holder of the output's lock: a live writer
 * holds the lock, so every such file is a dead one's. Returns how many were removed. A clean-up
 * only: when memory or the folder cannot be had, nothing is removed and nothing else changes.
 */
int eilc_atomic_remove_stale(const char *path);

/** Is path named as a temporary file of the output `output` (its target's `NAME.tmp.XXXXXX`
 *  in the target's folder: what eilc_atomic_remove_stale removes)? By the folder resolved and
 *  the last component as it is (a link of such a name is removed, not followed). False when
 *  out of memory or a folder does not resolve. */
bool eilc_atomic_is_temporary_of(const char *path, const char *output);

/** What a path names, to tell whether two paths are one file. */
typedef struct {
    bool exists;     ///< stat() found it: then dev and ino say which file
    dev_t dev;
    ino_t ino;
    char *canonical; ///< when it does not exist: its folder resolved, then its name (owned;
                     ///< NULL when the folder does not resolve)
} eilc_file_id;

/** Identify path (following symbolic links). EILC_ERR_NOMEM. */
eilc_status eilc_file_id_of(eilc_file_id *id, const char *path);
void eilc_file_id_free(eilc_file_id *id);

/** Are a and b one file: the same device and inode, or the same resolved path? */
bool eilc_file_id_same(const eilc_file_id *a, const eilc_file_id *b);

/** An exclusive lock on an output: the file `TARGET.lock` next to its target, held with flock
 *  for as long as the output is being written. Zero-initialised: not held. */
typedef struct {
    int fd;          ///< the lock file, open (valid when path is set)
    char *path;      ///< the lock file (owned)
    int slot;        ///< 1 + its entry in the table of files to remove on a signal, 0 for none
    int unsupported; ///< the file system has no locks: not held, this errno says why
} eilc_output_lock;

/** The lock file of the output path: its target (eilc_atomic_target) with ".lock" appended
 *  (malloc'd; NULL when out of memory). Taking the lock truncates it and writes the holder into
 *  it, releasing it removes it: a command that locks an output writes this file too. */
char *eilc_output_lock_path(const char *path);

/**
 * Take the lock of the output path. Another process holding it is refused: EILC_ERR_CONFIG
 * "WHAT 'PATH' is being written by another eilc (pid N on HOST; it holds PATH.lock): ...". The
 * lock file records the holder (pid and host). On a file system without locks (ENOLCK, ENOSYS,
 * EOPNOTSUPP, EINVAL) EILC_OK with l->unsupported set and no lock held: the caller says so and
 * writes without (a CSV and an effective file of two runs are still told apart by their
 * hashes). EILC_ERR_IO if the lock file cannot be made or locked otherwise, EILC_ERR_CONFIG if
 * it is not a regular file.
 */
eilc_status eilc_output_lock_take(eilc_output_lock *l, const char *path, const char *what,
                                  eilc_error *err);

/** Remove the lock file and release the lock (safe on a zeroed or released lock). */
void eilc_output_lock_release(eilc_output_lock *l);

#endif
