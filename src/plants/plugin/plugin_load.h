/**
 * @file plugin_load.h
 * @brief Loading a plugin plant (plugin.h): dlopen of exactly the path given, the descriptor
 *        symbol, and the checks of its version, sizes, names, parameters and functions.
 */
#ifndef EILC_PLUGIN_LOAD_H
#define EILC_PLUGIN_LOAD_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/error.h"
#include "eilc/plugin.h"

/** A loaded plugin; the descriptor lives as long as the library stays open. */
typedef struct eilc_plugin_lib {
    void *handle;          ///< dlopen's handle (NULL: not loaded)
    const eilc_plugin *d;  ///< the checked descriptor: eilc's copy, with its names and
                           ///< parameters (owned; its functions are the library's)
    char *path;            ///< the path loaded (owned)
} eilc_plugin_lib;

/**
 * Load the shared library at path (which must contain a '/': resolved by the caller, so that
 * dlopen never searches a directory) and check its descriptor. On failure lib is left closed
 * and the reason is in why (cap bytes): the file is missing or unreadable, is not a shared
 * library, lacks the symbol EILC_PLUGIN_SYMBOL, has another ABI version, sizes or parameter
 * counts out of range, missing names or functions, a parameter whose default is outside its
 * range. Returns true on success.
 */
bool eilc_plugin_open(const char *path, eilc_plugin_lib *lib, char *why, size_t cap);

/** Close the library (safe on a zeroed or closed one). */
void eilc_plugin_close(eilc_plugin_lib *lib);

/** The index of parameter `name` in d, or -1. */
int eilc_plugin_param_index(const eilc_plugin *d, const char *name);

#endif
