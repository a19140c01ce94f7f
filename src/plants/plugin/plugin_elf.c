/* The checks of a plugin's ELF file before dlopen (plugin_elf.h). What glibc's dynamic loader
 * reads of a shared library, in the order it reads it (System V gABI, "Object Files" and
 * "Program Loading and Dynamic Linking"; the GNU hash table and symbol versions of the LSB):
 *   1. the ELF header, its class, byte order, type and machine;
 *   2. the extents: headers, segments and sections inside the file (a file cut short);
 *   3. the program headers: the PT_LOAD segments it maps (in ascending, disjoint order of
 *      address), and the segments it reads inside them (dynamic section, notes, TLS image,
 *      RELRO, PT_PHDR);
 *   4. the dynamic section: the entries glibc dereferences without looking (an entry size, a
 *      table's size), the string table and the strings it names;
 *   5. the hash tables (which give the number of symbols), the symbols, the versions;
 *   6. the relocations: where each writes (inside a writable segment), which symbol it names;
 *   7. the initialisers and finalisers glibc calls: inside an executable segment.
 * Every address is a virtual address of the library (glibc adds the load address); a table is
 * read from the bytes of the file that the PT_LOAD segment holding it maps there. */
#include "plants/plugin/plugin_elf.h"

#include <elf.h>
#include <inttypes.h>
#include <link.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef ElfW(Ehdr) Ehdr;
typedef ElfW(Phdr) Phdr;
typedef ElfW(Shdr) Shdr;
typedef ElfW(Dyn) Dyn;
typedef ElfW(Sym) Sym;
typedef ElfW(Rela) Rela;
typedef ElfW(Rel) Rel;
typedef ElfW(Addr) Addr;

#ifndef PT_GNU_PROPERTY
#define PT_GNU_PROPERTY 0x6474e553
#endif
#ifndef DT_RELRSZ
#define DT_RELRSZ 35
#define DT_RELR 36
#define DT_RELRENT 37
#endif

/* This process: the class, byte order and machine of the libraries it can load, whether its
 * relocations carry addends (RELA) and the relocation types checked by kind. An unlisted
 * machine is not compared, and its relocation types are not told apart. */
#if __ELF_NATIVE_CLASS == 64
#define HOST_CLASS ELFCLASS64
#else
#define HOST_CLASS ELFCLASS32
#endif
#if __ELF_NATIVE_CLASS == 64
#define ST_TYPE_(i) ELF64_ST_TYPE(i)
#define R_SYM_(i) ELF64_R_SYM(i)
#define R_TYPE_(i) ELF64_R_TYPE(i)
#else
#define ST_TYPE_(i) ELF32_ST_TYPE(i)
#define R_SYM_(i) ELF32_R_SYM(i)
#define R_TYPE_(i) ELF32_R_TYPE(i)
#endif
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define HOST_DATA ELFDATA2LSB
#else
#define HOST_DATA ELFDATA2MSB
#endif
#if defined(__x86_64__)
#define HOST_MACHINE EM_X86_64
#define HOST_RELA 1
#define R_RELATIVE_ R_X86_64_RELATIVE
#define R_IRELATIVE_ R_X86_64_IRELATIVE
#define R_COPY_ R_X86_64_COPY
#elif defined(__aarch64__)
#define HOST_MACHINE EM_AARCH64
#define HOST_RELA 1
#define R_RELATIVE_ R_AARCH64_RELATIVE
#define R_IRELATIVE_ R_AARCH64_IRELATIVE
#define R_COPY_ R_AARCH64_COPY
#elif defined(__i386__)
#define HOST_MACHINE EM_386
#define HOST_RELA 0
#define R_RELATIVE_ R_386_RELATIVE
#define R_IRELATIVE_ R_386_IRELATIVE
#define R_COPY_ R_386_COPY
#else
#define HOST_MACHINE EM_NONE
#define HOST_RELA 1
#define R_RELATIVE_ (-1L)
#define R_IRELATIVE_ (-1L)
#define R_COPY_ (-1L)
#endif

enum {
    MAX_PHNUM = 256,          /* program headers read (a shared library has about 10) */
    MAX_LOADS = 64,           /* PT_LOAD segments (a shared library has 2 to 5) */
    MAX_NOTE = 1 << 16,       /* bytes of a note segment (glibc copies one onto its stack) */
    MAX_TLS_ALIGN = 1 << 16,  /* alignment of the TLS block */
    MAX_TABLES = 256,         /* tables remembered apart (a library has about 12) */
};

/* The dynamic section's entries that the checks use. */
enum {
    T_STRTAB, T_STRSZ, T_SYMTAB, T_SYMENT, T_HASH, T_GNU_HASH, T_RELA, T_RELASZ, T_RELAENT,
    T_RELACOUNT, T_REL, T_RELSZ, T_RELENT, T_RELCOUNT, T_JMPREL, T_PLTRELSZ, T_PLTREL, T_RELR,
    T_RELRSZ, T_RELRENT, T_VERSYM, T_VERNEED, T_VERDEF, T_INIT, T_FINI, T_INIT_ARRAY,
    T_INIT_ARRAYSZ, T_FINI_ARRAY, T_FINI_ARRAYSZ, T_PREINIT_ARRAY, T_PLTGOT, T_FLAGS, T_TEXTREL,
    T_COUNT
};

static const struct {
    int64_t tag;
    int slot;
} dyn_tags[] = {
    {DT_STRTAB, T_STRTAB}, {DT_STRSZ, T_STRSZ}, {DT_SYMTAB, T_SYMTAB}, {DT_SYMENT, T_SYMENT},
    {DT_HASH, T_HASH}, {DT_GNU_HASH, T_GNU_HASH}, {DT_RELA, T_RELA}, {DT_RELASZ, T_RELASZ},
    {DT_RELAENT, T_RELAENT}, {DT_RELACOUNT, T_RELACOUNT}, {DT_REL, T_REL}, {DT_RELSZ, T_RELSZ},
    {DT_RELENT, T_RELENT}, {DT_RELCOUNT, T_RELCOUNT}, {DT_JMPREL, T_JMPREL},
    {DT_PLTRELSZ, T_PLTRELSZ}, {DT_PLTREL, T_PLTREL}, {DT_RELR, T_RELR}, {DT_RELRSZ, T_RELRSZ},
    {DT_RELRENT, T_RELRENT}, {DT_VERSYM, T_VERSYM}, {DT_VERNEED, T_VERNEED},
    {DT_VERDEF, T_VERDEF}, {DT_INIT, T_INIT}, {DT_FINI, T_FINI}, {DT_INIT_ARRAY, T_INIT_ARRAY},
    {DT_INIT_ARRAYSZ, T_INIT_ARRAYSZ}, {DT_FINI_ARRAY, T_FINI_ARRAY},
    {DT_FINI_ARRAYSZ, T_FINI_ARRAYSZ}, {DT_PREINIT_ARRAY, T_PREINIT_ARRAY},
    {DT_PLTGOT, T_PLTGOT}, {DT_FLAGS, T_FLAGS}, {DT_TEXTREL, T_TEXTREL},
};

/* The entries whose value is an offset into the string table. */
static const int64_t string_tags[] = {DT_NEEDED, DT_SONAME,    DT_RPATH,  DT_RUNPATH,
                                      DT_AUXILIARY, DT_FILTER, DT_CONFIG, DT_DEPAUDIT,
                                      DT_AUDIT};

typedef struct {
    const unsigned char *img;
    uint64_t size;
    Ehdr eh;
    Phdr load[MAX_LOADS];
    int nload;
    const unsigned char *dyn; /* the dynamic section's entries (ndyn, before DT_NULL) */
    uint64_t ndyn;
    uint64_t tables[MAX_TABLES][2]; /* [va, end) of each table the loader reads (table_at) */
    int ntables;
    bool tables_full; /* more than MAX_TABLES apart */
    uint64_t v[T_COUNT]; /* the entries' values */
    bool has[T_COUNT];
    const char *strtab; /* v[T_STRSZ] bytes, the last one NUL */
    uint64_t nsyms;     /* by the hash tables */
    char *why;
    size_t cap;
} elf;

static bool fail(elf *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->why, e->cap, fmt, ap);
    va_end(ap);
    for (char *c = e->why; e->cap > 0 && *c; c++) /* a name from the file may hold any byte */
        if ((unsigned char)*c < 0x20 || *c == 0x7f)
            *c = '?';
    return false;
}

/* [off, off + len) inside [0, size), without overflow. */
static bool within(uint64_t off, uint64_t len, uint64_t size)
{
    return off <= size && len <= size - off;
}

/* The PT_LOAD segment holding [va, va + len) whole, with every flag in need: in its memory, or
 * (file) in the part of it the file gives. NULL if none. */
static const Phdr *segment_of(const elf *e, uint64_t va, uint64_t len, bool file, uint32_t need)
{
    for (int i = 0; i < e->nload; i++) {
        const Phdr *p = &e->load[i];
        if ((p->p_flags & need) == need && va >= p->p_vaddr &&
            within(va - p->p_vaddr, len, file ? p->p_filesz : p->p_memsz))
            return p;
    }
    return NULL;
}

/* The file's bytes that the library has at [va, va + len), or NULL if a readable segment does
 * not give them all (an execute-only segment faults on a read, where the CPU has protection
 * keys). */
static const unsigned char *bytes_at(const elf *e, uint64_t va, uint64_t len)
{
    const Phdr *p = segment_of(e, va, len, true, PF_R);
    return p ? e->img + p->p_offset + (va - p->p_vaddr) : NULL;
}

/* The bytes from va to the end of its segment's file part (*avail of them), or NULL. */
static const unsigned char *bytes_from(const elf *e, uint64_t va, uint64_t *avail)
{
    const Phdr *p = segment_of(e, va, 0, true, PF_R);
    if (!p || va - p->p_vaddr >= p->p_filesz)
        return NULL;
    *avail = p->p_filesz - (va - p->p_vaddr);
    return e->img + p->p_offset + (va - p->p_vaddr);
}

/* A word the dynamic loader writes while relocating, at va: inside a writable segment, and in
 * none of the tables it reads (which may be writable: patchelf moves them to a writable segment
 * of its own), nor in the dynamic section (writable, and read again after relocation:
 * DT_INIT_ARRAYSZ by the initialisers' call, DT_FINI_ARRAYSZ at dlclose). */
static bool writable_word(const elf *e, uint64_t va)
{
    if (!segment_of(e, va, sizeof(Addr), false, PF_W))
        return false;
    for (int i = 0; i < e->ntables; i++)
        if (va + sizeof(Addr) > e->tables[i][0] && va < e->tables[i][1])
            return false;
    return true;
}

/* A table the dynamic loader reads (strings, symbols, hash tables, versions, relocations): the
 * bytes at [va, va + len), remembered so that no relocation may write into them. NULL if a
 * segment does not give them all. */
static const unsigned char *table_at(elf *e, uint64_t va, uint64_t len)
{
    const unsigned char *b = bytes_at(e, va, len);
    if (!b || len == 0)
        return b;
    for (int i = 0; i < e->ntables; i++) /* within, or next to, one already remembered */
        if (va <= e->tables[i][1] && va + len >= e->tables[i][0]) {
            e->tables[i][0] = va < e->tables[i][0] ? va : e->tables[i][0];
            e->tables[i][1] = va + len > e->tables[i][1] ? va + len : e->tables[i][1];
            return b;
        }
    if (e->ntables == MAX_TABLES) {
        e->tables_full = true;
        return b;
    }
    e->tables[e->ntables][0] = va;
    e->tables[e->ntables++][1] = va + len;
    return b;
}

static uint32_t u32_at(const unsigned char *p)
{
    uint32_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

static const char *machine_name(unsigned m)
{
    switch (m) {
    case EM_386: return "x86 (32-bit)";
    case EM_X86_64: return "x86-64";
    case EM_AARCH64: return "AArch64";
    case EM_ARM: return "ARM (32-bit)";
    case EM_PPC: return "PowerPC";
    case EM_PPC64: return "PowerPC64";
    case EM_S390: return "S/390";
    case EM_MIPS: return "MIPS";
    case EM_SPARCV9: return "SPARC V9";
    case EM_RISCV: return "RISC-V";
#ifdef EM_LOONGARCH
    case EM_LOONGARCH: return "LoongArch";
#endif
    default: return "another machine";
    }
}

/* 1. The identification and the header: a shared library of this process's kind. */
static bool check_header(elf *e)
{
    const unsigned char *id = e->img;
    if (e->size < SELFMAG || memcmp(id, ELFMAG, SELFMAG) != 0)
        return fail(e, "not a shared library (no ELF header)");
    if (e->size < EI_NIDENT)
        return fail(e,
                    "the file is cut short (a truncated copy, or a build still being written?): "
                    "its ELF identification needs %d bytes, the file has %" PRIu64,
                    EI_NIDENT, e->size);
    if (id[EI_CLASS] != HOST_CLASS) {
        const int bits = HOST_CLASS == ELFCLASS64 ? 64 : 32;
        if (id[EI_CLASS] == ELFCLASS32 || id[EI_CLASS] == ELFCLASS64)
            return fail(e,
                        "a %d-bit ELF file (ELFCLASS%d): this eilc is a %d-bit program and "
                        "loads %d-bit libraries only (build the plugin with this machine's "
                        "compiler)",
                        96 - bits, 96 - bits, bits, bits);
        return fail(e, "an ELF file of unknown class %d", id[EI_CLASS]);
    }
    if (id[EI_DATA] != HOST_DATA)
        return fail(e, "an ELF file of the other byte order (%s): this machine is %s",
                    id[EI_DATA] == ELFDATA2MSB ? "big-endian" : "unknown",
                    HOST_DATA == ELFDATA2LSB ? "little-endian" : "big-endian");
    if (id[EI_VERSION] != EV_CURRENT)
        return fail(e, "an ELF file of identification version %d (known: %d)", id[EI_VERSION],
                    EV_CURRENT);
    if (e->size < sizeof(Ehdr))
        return fail(e,
                    "the file is cut short (a truncated copy, or a build still being written?): "
                    "its ELF header needs %zu bytes, the file has %" PRIu64,
                    sizeof(Ehdr), e->size);
    memcpy(&e->eh, e->img, sizeof e->eh);
    const Ehdr *h = &e->eh;
    if (h->e_type != ET_DYN)
        return fail(e, "%s, not a shared library (build it with `cc -shared -fPIC`)",
                    h->e_type == ET_EXEC   ? "an executable"
                    : h->e_type == ET_REL  ? "an object file (.o)"
                    : h->e_type == ET_CORE ? "a core dump"
                                           : "an ELF file of unknown type");
    if (HOST_MACHINE != EM_NONE && h->e_machine != HOST_MACHINE)
        return fail(e,
                    "built for %s (e_machine %u); this eilc runs on %s (e_machine %u): build the "
                    "plugin on this machine",
                    machine_name(h->e_machine), (unsigned)h->e_machine, machine_name(HOST_MACHINE),
                    (unsigned)HOST_MACHINE);
    if (h->e_version != EV_CURRENT)
        return fail(e, "an ELF file of version %u (known: %d)", (unsigned)h->e_version,
                    EV_CURRENT);
    if (h->e_phentsize != sizeof(Phdr))
        return fail(e, "a damaged ELF file: program headers of %u bytes (expected %zu)",
                    (unsigned)h->e_phentsize, sizeof(Phdr));
    if (h->e_phnum == 0 || h->e_phnum > MAX_PHNUM)
        return fail(e, "a damaged ELF file: %u program headers (a library has 1 to %d)",
                    (unsigned)h->e_phnum, MAX_PHNUM);
    if (h->e_shoff != 0 && h->e_shentsize != sizeof(Shdr))
        return fail(e, "a damaged ELF file: section headers of %u bytes (expected %zu)",
                    (unsigned)h->e_shentsize, sizeof(Shdr));
    return true;
}

static Phdr phdr(const elf *e, int i)
{
    Phdr p;
    memcpy(&p, e->img + e->eh.e_phoff + (size_t)i * sizeof p, sizeof p);
    return p;
}

/* 2. Every extent in the file: the program headers, the bytes each segment takes from the file,
 * the section header table and each section. A file shorter than one of them is cut short. */
static bool check_extent(elf *e)
{
    const Ehdr *h = &e->eh;
    const uint64_t phsize = (uint64_t)h->e_phnum * sizeof(Phdr);
    char what[64] = "its program headers";
    uint64_t need = 0;
    if (h->e_phoff > UINT64_MAX - phsize)
        return fail(e, "a damaged ELF file: its program headers lie past any file");
    need = h->e_phoff + phsize;
    if (need <= e->size)
        for (int i = 0; i < h->e_phnum; i++) {
            const Phdr p = phdr(e, i);
            if (p.p_type == PT_NULL || p.p_filesz == 0)
                continue;
            if (p.p_offset > UINT64_MAX - p.p_filesz)
                return fail(e, "a damaged ELF file: segment %d lies past any file", i);
            if (p.p_offset + p.p_filesz > need) {
                need = p.p_offset + p.p_filesz;
                snprintf(what, sizeof what, "its segment %d (%s)", i,
                         p.p_type == PT_LOAD ? "PT_LOAD" : "not PT_LOAD");
            }
        }
    if (h->e_shoff != 0 && need <= e->size) {
        const uint64_t n = h->e_shnum ? h->e_shnum : 1, shsize = n * sizeof(Shdr);
        if (h->e_shoff > UINT64_MAX - shsize)
            return fail(e, "a damaged ELF file: its section headers lie past any file");
        if (h->e_shoff + shsize > need) {
            need = h->e_shoff + shsize;
            snprintf(what, sizeof what, "its section header table");
        }
        for (uint64_t i = 1; i < h->e_shnum && need <= e->size; i++) {
            Shdr s;
            memcpy(&s, e->img + h->e_shoff + i * sizeof s, sizeof s);
            if (s.sh_type == SHT_NOBITS || s.sh_type == SHT_NULL || s.sh_size == 0)
                continue;
            if (s.sh_offset > UINT64_MAX - s.sh_size)
                return fail(e, "a damaged ELF file: section %" PRIu64 " lies past any file", i);
            if (s.sh_offset + s.sh_size > need) {
                need = s.sh_offset + s.sh_size;
                snprintf(what, sizeof what, "its section %" PRIu64, i);
            }
        }
    }
    if (need > e->size)
        return fail(e,
                    "the file is cut short (a truncated copy, or a build still being written?): "
                    "%s end%s at byte %" PRIu64 ", the file has %" PRIu64 " bytes",
                    what, strncmp(what, "its program headers", 19) ? "s" : "", need, e->size);
    return true;
}

/* The notes of a PT_NOTE or PT_GNU_PROPERTY segment, walked as glibc walks them: each whole
 * inside the segment. */
static bool check_notes(elf *e, int i, const Phdr *p)
{
    const uint64_t len = p->p_filesz > p->p_memsz ? p->p_filesz : p->p_memsz;
    if (len > MAX_NOTE)
        return fail(e, "a damaged ELF file: note segment %d of %" PRIu64 " bytes (at most %d)", i,
                    len, MAX_NOTE);
    const unsigned char *b = bytes_at(e, p->p_vaddr, len);
    if (!b)
        return fail(e,
                    "a damaged ELF file: note segment %d lies outside the file's readable "
                    "segments",
                    i);
    const uint64_t align = p->p_align == 8 ? 8 : 4;
    uint64_t off = 0;
    while (len - off >= sizeof(ElfW(Nhdr))) {
        ElfW(Nhdr) n;
        memcpy(&n, b + off, sizeof n);
        /* the descriptor follows the header and the name, each padded to align */
        const uint64_t desc = (sizeof n + n.n_namesz + align - 1) / align * align;
        const uint64_t next = (desc + n.n_descsz + align - 1) / align * align;
        if (!within(off + desc, n.n_descsz, len))
            return fail(e, "a damaged ELF file: a note of segment %d runs past its end", i);
        off += next;
        if (off > len)
            break;
    }
    return true;
}

/* 3. The program headers: the PT_LOAD segments glibc maps, and the segments it reads inside
 * them. */
static bool check_segments(elf *e)
{
    const Ehdr *h = &e->eh;
    int ndynamic = 0;
    for (int i = 0; i < h->e_phnum; i++) {
        const Phdr p = phdr(e, i);
        if (p.p_type != PT_LOAD)
            continue;
        if (e->nload == MAX_LOADS)
            return fail(e, "a damaged ELF file: more than %d PT_LOAD segments", MAX_LOADS);
        if (p.p_filesz > p.p_memsz)
            return fail(e,
                        "a damaged ELF file: segment %d has %" PRIu64 " bytes in the file but "
                        "%" PRIu64 " in memory",
                        i, (uint64_t)p.p_filesz, (uint64_t)p.p_memsz);
        if (p.p_vaddr > UINT64_MAX - p.p_memsz)
            return fail(e, "a damaged ELF file: segment %d lies past any address", i);
        /* glibc reserves the span from the first segment to the end of the last, then maps
         * each at its place in it: out of order, one would land outside the reservation */
        if (e->nload > 0) {
            const Phdr *q = &e->load[e->nload - 1];
            if (p.p_vaddr < q->p_vaddr + q->p_memsz)
                return fail(e,
                            "a damaged ELF file: its PT_LOAD segments are not in ascending, "
                            "disjoint order of address (segment %d)",
                            i);
        }
        e->load[e->nload++] = p;
    }
    if (e->nload == 0)
        return fail(e, "a damaged ELF file: no loadable segment (PT_LOAD)");
    for (int i = 0; i < h->e_phnum; i++) {
        const Phdr p = phdr(e, i);
        switch (p.p_type) {
        case PT_DYNAMIC:
            ndynamic++;
            if (p.p_filesz < sizeof(Dyn) || !bytes_at(e, p.p_vaddr, p.p_filesz))
                return fail(e,
                            "a damaged ELF file: its dynamic section (segment %d) lies outside "
                            "the file's segments",
                            i);
            e->dyn = bytes_at(e, p.p_vaddr, p.p_filesz);
            e->ndyn = p.p_filesz / sizeof(Dyn);
            e->tables[e->ntables][0] = p.p_vaddr;
            e->tables[e->ntables++][1] =
                p.p_vaddr + (p.p_memsz > p.p_filesz ? p.p_memsz : p.p_filesz);
            break;
        case PT_NOTE:
        case PT_GNU_PROPERTY:
            if (!check_notes(e, i, &p))
                return false;
            break;
        case PT_TLS:
            if (p.p_memsz == 0)
                break;
            if (p.p_filesz > p.p_memsz || !bytes_at(e, p.p_vaddr, p.p_filesz))
                return fail(e, "a damaged ELF file: its TLS image (segment %d) lies outside the "
                               "file's readable segments",
                            i);
            if (p.p_align == 0 || (p.p_align & (p.p_align - 1)) || p.p_align > MAX_TLS_ALIGN)
                return fail(e,
                            "a damaged ELF file: TLS alignment %" PRIu64
                            " (a power of two up to %d)",
                            (uint64_t)p.p_align, MAX_TLS_ALIGN);
            break;
        case PT_GNU_RELRO: {
            /* made read-only after relocation, in whole pages: pages of the library's own
             * memory (a linker may round the range up to the end of its last page) */
            const Phdr *last = &e->load[e->nload - 1];
            const uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE),
                           end = last->p_vaddr + last->p_memsz;
            if (p.p_vaddr < e->load[0].p_vaddr || p.p_vaddr > end ||
                p.p_memsz > (end + page - 1) / page * page - p.p_vaddr)
                return fail(e, "a damaged ELF file: its RELRO range (segment %d) is not inside "
                               "the library's memory",
                            i);
            break;
        }
        case PT_PHDR: {
            /* where dl_iterate_phdr and the unwinder find the program headers in memory */
            const uint64_t n = (uint64_t)h->e_phnum * sizeof(Phdr);
            const unsigned char *b = bytes_at(e, p.p_vaddr, n);
            if (!b || memcmp(b, e->img + h->e_phoff, n) != 0)
                return fail(e, "a damaged ELF file: its PT_PHDR (segment %d) does not hold the "
                               "program headers",
                            i);
            break;
        }
        default:
            break;
        }
    }
    if (ndynamic != 1)
        return fail(e, "a damaged ELF file: %d dynamic sections (a shared library has one)",
                    ndynamic);
    /* without PT_PHDR glibc reads the program headers where the first PT_LOAD that maps their
     * file offset (in whole pages) puts them: that segment must be readable */
    const uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE);
    const uint64_t phend = h->e_phoff + (uint64_t)h->e_phnum * sizeof(Phdr);
    for (int i = 0; i < e->nload; i++) {
        const Phdr *p = &e->load[i];
        const uint64_t mapoff = p->p_offset / page * page;
        const uint64_t mapstart = p->p_vaddr / page * page;
        const uint64_t mapend = (p->p_vaddr + p->p_filesz + page - 1) / page * page;
        if (mapoff <= h->e_phoff && mapend - mapstart + mapoff >= phend) {
            if (!(p->p_flags & PF_R))
                return fail(e, "a damaged ELF file: its program headers are in a segment that "
                               "cannot be read");
            break;
        }
    }
    return true;
}

static Dyn dyn(const elf *e, uint64_t i)
{
    Dyn d;
    memcpy(&d, e->dyn + i * sizeof d, sizeof d);
    return d;
}

/* 4. The dynamic section: its values, what glibc asserts or dereferences of them unchecked, the
 * string table and the strings it names. */
static bool check_dynamic(elf *e)
{
    uint64_t n = 0;
    while (n < e->ndyn && dyn(e, n).d_tag != DT_NULL)
        n++;
    if (n == e->ndyn)
        return fail(e, "a damaged ELF file: its dynamic section has no end (DT_NULL)");
    e->ndyn = n;
    for (uint64_t i = 0; i < n; i++) {
        const Dyn d = dyn(e, i);
        for (size_t k = 0; k < sizeof dyn_tags / sizeof dyn_tags[0]; k++)
            if (d.d_tag == dyn_tags[k].tag) {
                e->v[dyn_tags[k].slot] = d.d_un.d_val; /* the last one counts, as in glibc */
                e->has[dyn_tags[k].slot] = true;
            }
    }
    const uint64_t *v = e->v;
    const bool *has = e->has;
    if (!has[T_STRTAB] || !has[T_SYMTAB] || !has[T_STRSZ] || v[T_STRSZ] == 0)
        return fail(e, "a damaged ELF file: its dynamic section lacks the string or the symbol "
                       "table (DT_STRTAB, DT_STRSZ, DT_SYMTAB)");
    if (has[T_SYMENT] && v[T_SYMENT] != sizeof(Sym))
        return fail(e, "a damaged ELF file: symbols of %" PRIu64 " bytes (expected %zu)",
                    v[T_SYMENT], sizeof(Sym));
    if (!has[T_HASH] && !has[T_GNU_HASH])
        return fail(e, "a damaged ELF file: no symbol hash table (DT_HASH or DT_GNU_HASH)");
    const int64_t own = HOST_RELA ? DT_RELA : DT_REL, other = HOST_RELA ? DT_REL : DT_RELA;
    if (has[HOST_RELA ? T_REL : T_RELA] || (has[T_PLTREL] && (int64_t)v[T_PLTREL] != own))
        return fail(e,
                    "a damaged ELF file: relocations of the other kind (%s) than this machine's "
                    "(%s)",
                    other == DT_RELA ? "DT_RELA" : "DT_REL", own == DT_RELA ? "DT_RELA" : "DT_REL");
    const size_t relent = HOST_RELA ? sizeof(Rela) : sizeof(Rel);
    const int t_rel = HOST_RELA ? T_RELA : T_REL, t_relsz = HOST_RELA ? T_RELASZ : T_RELSZ,
              t_relent = HOST_RELA ? T_RELAENT : T_RELENT;
    if (has[t_rel] && (!has[t_relsz] || !has[t_relent] || v[t_relent] != relent))
        return fail(e, "a damaged ELF file: its relocation table lacks its size or has entries "
                       "of another size");
    /* glibc takes DT_PLTREL for the sign of DT_JMPREL and DT_PLTRELSZ */
    if ((has[T_JMPREL] || has[T_PLTREL]) && (!has[T_JMPREL] || !has[T_PLTRELSZ] || !has[T_PLTREL]))
        return fail(e, "a damaged ELF file: its PLT relocations lack their table, size or kind "
                       "(DT_JMPREL, DT_PLTRELSZ, DT_PLTREL)");
    if (has[T_RELR] && (!has[T_RELRSZ] || !has[T_RELRENT] || v[T_RELRENT] != sizeof(Addr)))
        return fail(e, "a damaged ELF file: its relative relocations (DT_RELR) lack their size "
                       "or have entries of another size");
    if (has[T_TEXTREL] || (has[T_FLAGS] && (v[T_FLAGS] & DF_TEXTREL)))
        return fail(e, "text relocations (DT_TEXTREL): build the plugin with -fPIC");
    if (has[T_PREINIT_ARRAY])
        return fail(e, "a damaged ELF file: a shared library with DT_PREINIT_ARRAY");
    if ((has[T_INIT_ARRAY] && !has[T_INIT_ARRAYSZ]) || (has[T_FINI_ARRAY] && !has[T_FINI_ARRAYSZ]))
        return fail(e, "a damaged ELF file: its initialiser or finaliser array lacks its size");
    const unsigned char *s = table_at(e, v[T_STRTAB], v[T_STRSZ]);
    if (!s)
        return fail(e, "a damaged ELF file: its string table lies outside the file's readable "
                       "segments");
    if (s[v[T_STRSZ] - 1] != '\0')
        return fail(e, "a damaged ELF file: its string table does not end with NUL");
    e->strtab = (const char *)s;
    for (uint64_t i = 0; i < n; i++) {
        const Dyn d = dyn(e, i);
        for (size_t k = 0; k < sizeof string_tags / sizeof string_tags[0]; k++)
            if (d.d_tag == string_tags[k] && d.d_un.d_val >= v[T_STRSZ])
                return fail(e,
                            "a damaged ELF file: dynamic entry %" PRIu64
                            " names a string past the string table",
                            i);
    }
    return true;
}

/* The System V hash table: buckets and chains inside the file, every index below nchain (the
 * number of symbols), and no chain that runs into another or into itself (glibc would follow
 * it for ever). */
static bool check_sysv_hash(elf *e, uint64_t *nsyms)
{
    const unsigned char *h = table_at(e, e->v[T_HASH], 8);
    if (!h)
        return fail(e, "a damaged ELF file: its hash table lies outside the file's readable "
                       "segments");
    const uint64_t nbucket = u32_at(h), nchain = u32_at(h + 4);
    const unsigned char *t = table_at(e, e->v[T_HASH], 8 + 4 * (nbucket + nchain));
    if (!t || nbucket == 0)
        return fail(e, "a damaged ELF file: its hash table lies outside the file's readable "
                       "segments or "
                       "has no bucket");
    unsigned char *seen = calloc(nchain ? nchain : 1, 1);
    if (!seen)
        return fail(e, "out of memory to check the hash table");
    const unsigned char *chain = t + 8 + 4 * nbucket;
    for (uint64_t b = 0; b < nbucket; b++)
        for (uint64_t i = u32_at(t + 8 + 4 * b); i != 0; i = u32_at(chain + 4 * i)) {
            if (i >= nchain || seen[i]) {
                free(seen);
                return fail(e, "a damaged ELF file: its hash table has a chain past its end or "
                               "into another chain");
            }
            seen[i] = 1;
        }
    free(seen);
    *nsyms = nchain;
    return true;
}

/* The GNU hash table (header, Bloom filter, buckets, chains): glibc divides by the number of
 * buckets, masks with the Bloom words' count less one, and walks a chain from its bucket to the
 * entry whose low bit is set; the number of symbols is the index after the last chain's end. */
static bool check_gnu_hash(elf *e, uint64_t *nsyms)
{
    const uint64_t va = e->v[T_GNU_HASH];
    const unsigned char *h = table_at(e, va, 16);
    if (!h)
        return fail(e, "a damaged ELF file: its GNU hash table lies outside the file's readable "
                       "segments");
    const uint64_t nbuckets = u32_at(h), symoffset = u32_at(h + 4), nbloom = u32_at(h + 8),
                   shift = u32_at(h + 12);
    if (nbuckets == 0 || nbloom == 0 || (nbloom & (nbloom - 1)) || shift >= 8 * sizeof(Addr))
        return fail(e, "a damaged ELF file: its GNU hash table has no bucket, or a Bloom filter "
                       "of a size that is not a power of two, or its shift too large");
    const uint64_t head = 16 + nbloom * sizeof(Addr) + 4 * nbuckets;
    const unsigned char *t = table_at(e, va, head);
    if (!t)
        return fail(e, "a damaged ELF file: its GNU hash table lies outside the file's readable "
                       "segments");
    uint64_t top = 0;
    for (uint64_t b = 0; b < nbuckets; b++) {
        const uint64_t i = u32_at(t + 16 + nbloom * sizeof(Addr) + 4 * b);
        if (i != 0 && i < symoffset)
            return fail(e, "a damaged ELF file: a bucket of its GNU hash table points before its "
                           "chains");
        top = i > top ? i : top;
    }
    if (top == 0) {
        *nsyms = symoffset;
        return true;
    }
    /* every chain starts at or below the highest bucket's start: that chain's end is the last */
    uint64_t avail = 0;
    const unsigned char *c = bytes_from(e, va + head + 4 * (top - symoffset), &avail);
    for (uint64_t k = 0; c && 4 * k + 4 <= avail; k++)
        if (u32_at(c + 4 * k) & 1) {
            *nsyms = top + k + 1;
            table_at(e, va, head + 4 * (top + k + 1 - symoffset)); /* header to the last chain */
            return true;
        }
    return fail(e, "a damaged ELF file: a chain of its GNU hash table has no end");
}

/* An entry of a relocation table. */
typedef struct {
    uint64_t offset, sym, type;
    int64_t addend;
} reloc;

static reloc reloc_at(const unsigned char *t, uint64_t i)
{
    reloc r = {0};
#if HOST_RELA
    Rela x;
    memcpy(&x, t + i * sizeof x, sizeof x);
    r.addend = x.r_addend;
#else
    Rel x;
    memcpy(&x, t + i * sizeof x, sizeof x);
#endif
    r.offset = x.r_offset;
    r.sym = R_SYM_(x.r_info);
    r.type = R_TYPE_(x.r_info);
    return r;
}

/* The relocation tables of this machine's kind: (table, size, count of leading relative
 * entries) of DT_RELA or DT_REL, and of DT_JMPREL. */
static int reloc_tables(const elf *e, uint64_t va[2], uint64_t size[2], uint64_t nrel[2])
{
    int n = 0;
    const int t = HOST_RELA ? T_RELA : T_REL, sz = HOST_RELA ? T_RELASZ : T_RELSZ,
              cnt = HOST_RELA ? T_RELACOUNT : T_RELCOUNT;
    if (e->has[t]) {
        va[n] = e->v[t];
        size[n] = e->v[sz];
        nrel[n++] = e->v[cnt];
    }
    if (e->has[T_JMPREL]) {
        va[n] = e->v[T_JMPREL];
        size[n] = e->v[T_PLTRELSZ];
        nrel[n++] = 0;
    }
    return n;
}

/* One more than the highest symbol index the relocations name (their tables inside the file). */
static bool reloc_symbols(elf *e, uint64_t *n)
{
    const size_t ent = HOST_RELA ? sizeof(Rela) : sizeof(Rel);
    uint64_t va[2], size[2], nrel[2];
    *n = 0;
    for (int k = reloc_tables(e, va, size, nrel) - 1; k >= 0; k--) {
        const unsigned char *t = table_at(e, va[k], size[k]);
        if (size[k] % ent || !t)
            return fail(e, "a damaged ELF file: its %s lie outside the file's readable segments",
                        va[k] == e->v[T_JMPREL] && e->has[T_JMPREL] ? "PLT relocations"
                                                                     : "relocations");
        for (uint64_t i = 0; i < size[k] / ent; i++) {
            const reloc r = reloc_at(t, i);
            *n = r.sym + 1 > *n ? r.sym + 1 : *n;
        }
    }
    return true;
}

/* Is this (the string at offset off of the string table) one of the DT_NEEDED names? */
static bool is_needed(const elf *e, uint64_t off)
{
    for (uint64_t i = 0; i < e->ndyn; i++) {
        const Dyn d = dyn(e, i);
        if (d.d_tag == DT_NEEDED && !strcmp(e->strtab + d.d_un.d_val, e->strtab + off))
            return true;
    }
    return false;
}

/* 5. The symbols (their names inside the string table; an IFUNC resolver, which glibc calls,
 * inside an executable segment) and the versions: the records glibc walks,
 * each version index of VERSYM one that its records define (glibc indexes an array of them). */
static bool check_symbols(elf *e)
{
    uint64_t ns = 0, ng = 0, nr = 0;
    if (e->has[T_HASH] && !check_sysv_hash(e, &ns))
        return false;
    if (e->has[T_GNU_HASH] && !check_gnu_hash(e, &ng))
        return false;
    /* the GNU hash table holds the defined symbols only, at the end of the table: the symbols
     * glibc reads are those its chains reach and those the relocations name */
    if (!reloc_symbols(e, &nr))
        return false;
    e->nsyms = ns > ng ? ns : ng;
    e->nsyms = nr > e->nsyms ? nr : e->nsyms;
    if (e->nsyms > e->size / sizeof(Sym) || !table_at(e, e->v[T_SYMTAB], e->nsyms * sizeof(Sym)))
        return fail(e,
                    "a damaged ELF file: its symbol table (%" PRIu64
                    " symbols by its hash table and relocations) lies outside the file's "
                    "readable segments",
                    e->nsyms);
    const unsigned char *tab = table_at(e, e->v[T_SYMTAB], e->nsyms * sizeof(Sym));
    for (uint64_t i = 0; i < e->nsyms; i++) {
        Sym s;
        memcpy(&s, tab + i * sizeof s, sizeof s);
        if (s.st_name >= e->v[T_STRSZ])
            return fail(e, "a damaged ELF file: symbol %" PRIu64 " has its name past the string "
                           "table",
                        i);
        const char *name = e->strtab + s.st_name;
        if (ST_TYPE_(s.st_info) == STT_GNU_IFUNC && s.st_shndx != SHN_UNDEF &&
            !segment_of(e, s.st_value, 1, false, PF_X))
            return fail(e, "a damaged ELF file: the resolver of symbol '%s' is not in an "
                           "executable segment",
                        name);
    }
    /* versions: the highest index defined or needed */
    uint64_t high = 0;
    if (e->has[T_VERNEED]) {
        uint64_t va = e->v[T_VERNEED];
        for (uint64_t k = 0;; k++) {
            ElfW(Verneed) vn;
            const unsigned char *b = table_at(e, va, sizeof vn);
            if (!b || k > e->size)
                return fail(e, "a damaged ELF file: its version needs lie outside the file's "
                               "readable segments");
            memcpy(&vn, b, sizeof vn);
            if (vn.vn_version != 1 || vn.vn_file >= e->v[T_STRSZ] || !is_needed(e, vn.vn_file))
                return fail(e, "a damaged ELF file: a version need of another record version, "
                               "or of a library it does not need (DT_NEEDED)");
            uint64_t ava = va + vn.vn_aux;
            for (uint64_t j = 0;; j++) {
                ElfW(Vernaux) a;
                const unsigned char *ab = table_at(e, ava, sizeof a);
                if (!ab || j > e->size)
                    return fail(e, "a damaged ELF file: its version needs lie outside the "
                                   "file's readable segments");
                memcpy(&a, ab, sizeof a);
                if (a.vna_name >= e->v[T_STRSZ])
                    return fail(e, "a damaged ELF file: a version name past the string table");
                high = (a.vna_other & 0x7fff) > high ? (a.vna_other & 0x7fff) : high;
                if (a.vna_next == 0)
                    break;
                ava += a.vna_next;
            }
            if (vn.vn_next == 0)
                break;
            va += vn.vn_next;
        }
    }
    if (e->has[T_VERDEF]) {
        uint64_t va = e->v[T_VERDEF];
        for (uint64_t k = 0;; k++) {
            ElfW(Verdef) vd;
            ElfW(Verdaux) a;
            const unsigned char *b = table_at(e, va, sizeof vd), *ab = NULL;
            if (b) {
                memcpy(&vd, b, sizeof vd);
                ab = table_at(e, va + vd.vd_aux, sizeof a);
            }
            if (!b || !ab || k > e->size)
                return fail(e, "a damaged ELF file: its version definitions lie outside the "
                               "file's readable segments");
            memcpy(&a, ab, sizeof a);
            if (vd.vd_version != 1 || a.vda_name >= e->v[T_STRSZ])
                return fail(e, "a damaged ELF file: a version definition of another record "
                               "version, or named past the string table");
            high = (vd.vd_ndx & 0x7fff) > high ? (vd.vd_ndx & 0x7fff) : high;
            if (vd.vd_next == 0)
                break;
            va += vd.vd_next;
        }
    }
    if (high > 0 && !e->has[T_VERSYM])
        return fail(e, "a damaged ELF file: versions without a version table (DT_VERSYM)");
    if (e->has[T_VERSYM]) {
        const unsigned char *vs = table_at(e, e->v[T_VERSYM], 2 * e->nsyms);
        if (!vs || high == 0)
            return fail(e, "a damaged ELF file: its version table lies outside the file's "
                           "readable segments, or has no version records");
        for (uint64_t i = 0; i < e->nsyms; i++) {
            uint16_t x;
            memcpy(&x, vs + 2 * i, sizeof x);
            if ((x & 0x7fff) > high)
                return fail(e,
                            "a damaged ELF file: symbol %" PRIu64
                            " has version %u, which no record defines",
                            i, (unsigned)(x & 0x7fff));
        }
    }
    return true;
}

/* A relocation table (va, size bytes; the first nrelative entries, the count DT_RELACOUNT, are
 * relative, which glibc asserts): each names a symbol of the table
 * and writes inside a writable segment; an IRELATIVE's resolver, which glibc calls, is in an
 * executable segment; a copy relocation (an executable's) is refused. */
static bool check_reloc_table(elf *e, uint64_t va, uint64_t size, uint64_t nrelative,
                              const char *what)
{
    const size_t ent = HOST_RELA ? sizeof(Rela) : sizeof(Rel);
    const unsigned char *t = table_at(e, va, size);
    if (size % ent || !t)
        return fail(e, "a damaged ELF file: its %s lie outside the file's readable segments", what);
    for (uint64_t i = 0; i < size / ent; i++) {
        const reloc r = reloc_at(t, i);
        const bool relative = i < nrelative || (int64_t)r.type == (int64_t)R_RELATIVE_;
        /* glibc asserts that each of the entries DT_RELACOUNT counts is relative */
        if (i < nrelative && R_RELATIVE_ >= 0 && (int64_t)r.type != (int64_t)R_RELATIVE_)
            return fail(e,
                        "a damaged ELF file: %s %" PRIu64
                        " is counted as relative (DT_RELACOUNT) but is not",
                        what, i);
        if (r.sym >= e->nsyms)
            return fail(e,
                        "a damaged ELF file: %s %" PRIu64 " names symbol %" PRIu64
                        ", past the %" PRIu64 " of its table",
                        what, i, r.sym, e->nsyms);
        if (r.type == 0 && !relative) /* R_*_NONE */
            continue;
        if ((int64_t)r.type == (int64_t)R_COPY_)
            return fail(e, "a damaged ELF file: a copy relocation (%s %" PRIu64 "): only "
                           "executables have them",
                        what, i);
        if (!writable_word(e, r.offset))
            return fail(e,
                        "a damaged ELF file: %s %" PRIu64 " writes at 0x%" PRIx64
                        ", outside the library's writable segments or into its dynamic section",
                        what, i, r.offset);
        if ((int64_t)r.type == (int64_t)R_IRELATIVE_ &&
            !segment_of(e, (uint64_t)r.addend, 1, false, PF_X))
            return fail(e, "a damaged ELF file: the resolver of %s %" PRIu64 " is not in an "
                           "executable segment",
                        what, i);
    }
    return true;
}

/* The relative relocations of DT_RELR: an address, then bitmaps of the 63 words after it; each
 * word they name inside a writable segment (glibc adds the load address there). */
static bool check_relr(elf *e)
{
    const unsigned char *t = table_at(e, e->v[T_RELR], e->v[T_RELRSZ]);
    if (e->v[T_RELRSZ] % sizeof(Addr) || !t)
        return fail(e, "a damaged ELF file: its DT_RELR relocations lie outside the file's "
                       "readable segments");
    uint64_t where = 0;
    bool have = false;
    for (uint64_t i = 0; i < e->v[T_RELRSZ] / sizeof(Addr); i++) {
        Addr x;
        memcpy(&x, t + i * sizeof x, sizeof x);
        if (!(x & 1)) {
            where = x;
            have = true;
            if (!writable_word(e, where))
                return fail(e, "a damaged ELF file: a DT_RELR relocation writes outside the "
                               "library's writable segments or into its dynamic section");
            where += sizeof(Addr);
            continue;
        }
        if (!have)
            return fail(e, "a damaged ELF file: its DT_RELR relocations start with a bitmap");
        for (uint64_t k = 0; (x >>= 1) != 0; k++)
            if ((x & 1) && !writable_word(e, where + k * sizeof(Addr)))
                return fail(e, "a damaged ELF file: a DT_RELR relocation writes outside the "
                               "library's writable segments or into its dynamic section");
        where += (8 * sizeof(Addr) - 1) * sizeof(Addr);
    }
    return true;
}

/* The value glibc calls at slot (an entry of an initialiser or finaliser array) once it has
 * relocated the library: DT_RELR first (each time it names the word, the load address is added
 * to the word), then DT_RELA (or DT_REL) and DT_JMPREL in order (the last relocation of the word
 * sets it). 1: a value relative to the library, in *value; 0: a value resolved from a symbol
 * (elsewhere: not checked); -1: not relocated, or DT_RELR's load address added more than once. */
static int relocated_value(const elf *e, uint64_t slot, uint64_t *value)
{
    int got = -1, relr = 0;
    Addr stored = 0;
    const unsigned char *sb = bytes_at(e, slot, sizeof(Addr));
    if (sb)
        memcpy(&stored, sb, sizeof stored);
    if (e->has[T_RELR]) {
        const unsigned char *t = bytes_at(e, e->v[T_RELR], e->v[T_RELRSZ]);
        uint64_t where = 0;
        for (uint64_t i = 0; t && i < e->v[T_RELRSZ] / sizeof(Addr); i++) {
            Addr x;
            memcpy(&x, t + i * sizeof x, sizeof x);
            if (!(x & 1)) {
                relr += x == slot;
                where = x + sizeof(Addr);
                continue;
            }
            for (uint64_t k = 0; (x >>= 1) != 0; k++)
                relr += (x & 1) && where + k * sizeof(Addr) == slot;
            where += (8 * sizeof(Addr) - 1) * sizeof(Addr);
        }
        if (relr == 1 && sb) {
            *value = stored;
            got = 1;
        }
    }
    const size_t ent = HOST_RELA ? sizeof(Rela) : sizeof(Rel);
    uint64_t va[2], size[2], nrel[2];
    const int ntab = reloc_tables(e, va, size, nrel);
    for (int k = 0; k < ntab; k++) {
        const unsigned char *t = bytes_at(e, va[k], size[k]);
        for (uint64_t i = 0; t && i < size[k] / ent; i++) {
            const reloc r = reloc_at(t, i);
            if (r.offset != slot || (r.type == 0 && i >= nrel[k]))
                continue;
            if (i < nrel[k] || (int64_t)r.type == (int64_t)R_RELATIVE_) {
                *value = HOST_RELA ? (uint64_t)r.addend : stored;
                got = 1;
            } else {
                got = 0;
            }
        }
    }
    return got;
}

/* 6 and 7. The relocation tables, and what glibc calls: DT_INIT, DT_FINI and each entry of the
 * initialiser and finaliser arrays (after relocation) inside an executable segment. */
static bool check_relocs_and_initialisers(elf *e)
{
    if (e->tables_full)
        return fail(e, "a damaged ELF file: more than %d tables apart", MAX_TABLES);
    if (HOST_RELA && e->has[T_RELA] &&
        !check_reloc_table(e, e->v[T_RELA], e->v[T_RELASZ], e->v[T_RELACOUNT], "relocation"))
        return false;
    if (!HOST_RELA && e->has[T_REL] &&
        !check_reloc_table(e, e->v[T_REL], e->v[T_RELSZ], e->v[T_RELCOUNT], "relocation"))
        return false;
    if (e->has[T_JMPREL] &&
        !check_reloc_table(e, e->v[T_JMPREL], e->v[T_PLTRELSZ], 0, "PLT relocation"))
        return false;
    if (e->has[T_RELR] && !check_relr(e))
        return false;
    if (e->has[T_PLTGOT] && !segment_of(e, e->v[T_PLTGOT], 3 * sizeof(Addr), false, PF_W))
        return fail(e, "a damaged ELF file: its global offset table (DT_PLTGOT) is not in a "
                       "writable segment");
    const struct {
        int at;
        const char *name;
    } fns[] = {{T_INIT, "DT_INIT"}, {T_FINI, "DT_FINI"}};
    for (int k = 0; k < 2; k++)
        if (e->has[fns[k].at] && !segment_of(e, e->v[fns[k].at], 1, false, PF_X))
            return fail(e, "a damaged ELF file: its %s is not in an executable segment",
                        fns[k].name);
    const struct {
        int at, size;
        const char *name;
    } arrays[] = {{T_INIT_ARRAY, T_INIT_ARRAYSZ, "initialiser"},
                  {T_FINI_ARRAY, T_FINI_ARRAYSZ, "finaliser"}};
    for (int k = 0; k < 2; k++) {
        if (!e->has[arrays[k].at])
            continue;
        const uint64_t va = e->v[arrays[k].at], size = e->v[arrays[k].size];
        if (size % sizeof(Addr) || !segment_of(e, va, size, false, 0))
            return fail(e, "a damaged ELF file: its %s array lies outside the library's segments",
                        arrays[k].name);
        for (uint64_t i = 0; i < size / sizeof(Addr); i++) {
            uint64_t value = 0;
            const int got = relocated_value(e, va + i * sizeof(Addr), &value);
            if (got < 0 || (got > 0 && !segment_of(e, value, 1, false, PF_X)))
                return fail(e,
                            "a damaged ELF file: entry %" PRIu64
                            " of its %s array is not relocated into an executable segment",
                            i, arrays[k].name);
        }
    }
    return true;
}

bool eilc_plugin_elf_check(const unsigned char *img, size_t size, char *why, size_t cap)
{
    elf e;
    memset(&e, 0, sizeof e);
    e.img = img;
    e.size = size;
    e.why = why;
    e.cap = cap;
    return check_header(&e) && check_extent(&e) && check_segments(&e) && check_dynamic(&e) &&
           check_symbols(&e) && check_relocs_and_initialisers(&e);
}
