/**
 * @file plugin_elf.h
 * @brief The checks of a plugin's file before dlopen: what the dynamic loader reads of an ELF
 *        shared library lies inside the file and inside the library's own memory.
 *
 * glibc's dynamic loader trusts the file it maps: a library cut short (a copy that stopped, a
 * build still being written) is mapped past the end of the file and the first access raises
 * SIGBUS inside dlopen; a damaged table (a relocation that writes outside the library, a hash
 * chain that does not end, a symbol index past the symbol table) crashes or hangs it. The
 * check reads the whole file as bytes and refuses, with a message, every file whose headers,
 * segments, dynamic section, hash tables, symbols, versions, relocations and initialisers do
 * not hold together, before a byte of it is mapped. The code of the library (its constructors,
 * its functions) is not checked: it is the plugin's own, and eilc's crash guard reports what it
 * does (plugin_guard.h).
 */
#ifndef EILC_PLUGIN_ELF_H
#define EILC_PLUGIN_ELF_H

#include <stdbool.h>
#include <stddef.h>

/**
 * Check the image of a file, img[0..size) (the caller's, not kept): an ELF shared library of
 * this process's class, byte order and machine, every extent its headers give inside the
 * file, and every address the dynamic loader follows inside the library's segments. Returns
 * true if dlopen may be given the file; else false with a sentence in why (cap bytes) that
 * says what is wrong (a file cut short states the length its headers need and the length it
 * has).
 */
bool eilc_plugin_elf_check(const unsigned char *img, size_t size, char *why, size_t cap);

#endif
