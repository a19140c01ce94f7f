/**
 * @file cfg_file.h
 * @brief The files the loader reads (private to the loader's toolbox): the configuration file
 *        and reference.file. Only a regular file of a bounded size is read.
 *
 * A FIFO, a terminal or a device such as /dev/zero has no end the loader could wait for, and a
 * directory no text: they are refused by what they are (opened without blocking, so a FIFO
 * with no writer does not hang the loader), before anything is read. The caller bounds what it
 * reads as well: a file may grow after it is opened, and files of /proc say size 0.
 */
#ifndef EILC_CFG_FILE_H
#define EILC_CFG_FILE_H

#include <stddef.h>
#include <stdio.h>

typedef enum {
    CFG_FILE_OK,
    CFG_FILE_CANNOT_OPEN, ///< open failed: errno says why
    CFG_FILE_NOT_REGULAR, ///< a directory, FIFO, device or socket: kind names it
    CFG_FILE_TOO_LARGE    ///< larger than max_bytes: *bytes is its size
} cfg_file_status;

/**
 * Open path for reading ("rb") if it is a regular file of at most max_bytes. On CFG_FILE_OK *f
 * is the open stream (the caller closes it) and *bytes its size; otherwise *f is NULL and
 * *kind (NOT_REGULAR) is e.g. "a directory" or "a character device", *bytes (TOO_LARGE) the
 * size, errno (CANNOT_OPEN) the reason.
 */
cfg_file_status cfg_open_input(const char *path, long long max_bytes, FILE **f, const char **kind,
                               long long *bytes);

#endif
