/**
 * @file input.h
 * @brief The files eilc reads: only regular files, of a bounded size, a line at a time within a
 *        bound — the configuration, reference.file, results CSVs, journals and effective files.
 *
 * A FIFO, a terminal or a device such as /dev/zero has no end a reader could wait for, and a
 * directory no text: they are refused by what they are (opened without blocking, so a FIFO
 * with no writer does not hang eilc), told apart by fstat on the descriptor that was opened, so
 * that what was checked is what is read. A reader bounds its lines as well: a file may grow after
 * it is opened, and files of /proc say size 0.
 */
#ifndef EILC_INPUT_H
#define EILC_INPUT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

typedef enum {
    EILC_INPUT_OK,
    EILC_INPUT_CANNOT_OPEN, ///< open failed: errno says why
    EILC_INPUT_NOT_REGULAR, ///< a directory, FIFO, device or socket: kind names it
    EILC_INPUT_TOO_LARGE    ///< larger than max_bytes: *bytes is its size
} eilc_input_status;

/** No bound on the size for eilc_input_open (a results CSV: its lines are bounded instead). */
#define EILC_INPUT_ANY_SIZE (-1LL)

/**
 * Open path for reading ("rb") if it is a regular file of at most max_bytes (or of any size:
 * EILC_INPUT_ANY_SIZE). On EILC_INPUT_OK *f is the open stream (the caller closes it) and *bytes
 * its size; otherwise *f is NULL and *kind (NOT_REGULAR) is e.g. "a directory" or "a character
 * device", *bytes (TOO_LARGE) the size, errno (CANNOT_OPEN) the reason.
 */
eilc_input_status eilc_input_open(const char *path, long long max_bytes, FILE **f,
                                  const char **kind, long long *bytes);

/** One line read by eilc_input_line. */
typedef struct {
    long long len; ///< its bytes, without the newline (may exceed what the buffer kept)
    bool ended;    ///< it ended with a newline (false: the file's last bytes, cut short)
    bool nul;      ///< it holds a NUL byte (not text)
} eilc_input_line_info;

/**
 * Read the next line of f into buf: its first cap - 1 bytes and a NUL (the rest of a longer line
 * is read and dropped: the caller sees len >= cap). False at the end of the file.
 */
bool eilc_input_line(FILE *f, char *buf, size_t cap, eilc_input_line_info *info);

/** An input file of a run, named for messages: its path and what it is ("the configuration
 *  file", "reference.file", "plant.library"). No output may be one of them. */
typedef struct eilc_input_file {
    const char *path;
    const char *what;
} eilc_input_file;

#endif
