/*
 * The plugin loader against damaged files (issue 24): glibc's dynamic loader trusts the file it
 * maps, so eilc checks it first (plants/plugin_elf.h). Here, on the libraries this build makes
 * (the example plugins and the variants of tests/plugins/oscillator.c):
 *   - every one is accepted as it is;
 *   - every one cut short at every length 0 .. size - 1 is refused, with the length its
 *     headers need and the length it has ("the file has N bytes");
 *   - a library whose last segment lies past the end of the file (its section table intact, or
 *     removed), a section table cut, a file of text, a 32-bit, big-endian, other-machine,
 *     executable or object ELF file: each refused with its own message;
 *   - damaged tables the loader would follow (a relocation that writes outside the library or
 *     into its dynamic section, a symbol index past the table, a GNU hash table without buckets,
 *     a version index no record defines, a version need of a library not needed, a dynamic
 *     section without its end, an initialiser array entry not relocated, DT_INIT outside the
 *     code, segments out of order, the headers and tables in an execute-only segment, a string
 *     table past the segments, a relocation entry of another size, DT_RELACOUNT counting a
 *     relocation that is not relative, DT_PLTREL without DT_JMPREL): each refused;
 *   - each of these files through eilc_plugin_open (the loader that dlopens what the check
 *     accepts): refused with "not a loadable shared library", the process not crashed (before
 *     the check, a file cut short crashed dlopen with SIGBUS);
 *   - after dlopen: a descriptor whose state_names is one byte off is refused before it is
 *     read; dlopen's reason quoting a needed library's name with a control character reaches
 *     the message with '?' in its place.
 */
#include "testutil.h"

#include <elf.h>
#include <link.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plants/plugin/plugin_elf.h"
#include "plants/plugin/plugin_load.h"

typedef ElfW(Ehdr) Ehdr;
typedef ElfW(Phdr) Phdr;
typedef ElfW(Dyn) Dyn;
typedef ElfW(Rela) Rela;

static const char *const variants[] = {"good", "wrong_jac", "bad_abi", "bad_sizes", "no_symbol",
                                       "no_f", "nan", "bad_default", "bad_name", "log_clash",
                                       "misbehave", "integrator"};
static const char *const examples[] = {"flexible_joint", "pendulum", "two_link_flexible"};

typedef struct {
    unsigned char *b;
    size_t n;
} image;

static image read_lib(const char *dir, const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/lib%s.so", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot open %s", path);
    fseek(f, 0, SEEK_END);
    const long n = ftell(f);
    rewind(f);
    image im = {.b = malloc((size_t)n), .n = (size_t)n};
    assert_non_null(im.b);
    assert_int_equal(fread(im.b, 1, im.n, f), im.n);
    fclose(f);
    return im;
}

static image good(void)
{
    return read_lib(EILC_TEST_PLUGIN_DIR, "oscillator_good");
}

/* The check refuses img[0..n) with a message holding want (and, through the loader from a
 * file, with "not a loadable shared library" or want). */
static void refused(const unsigned char *img, size_t n, const char *want, const char *what)
{
    char why[512] = "";
    if (eilc_plugin_elf_check(img, n, why, sizeof why))
        fail_msg("%s: accepted", what);
    if (!strstr(why, want))
        fail_msg("%s: '%s' not in '%s'", what, want, why);
    char path[600];
    snprintf(path, sizeof path, "%s/damaged.so", tu_temp_dir());
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(img, 1, n, f), n);
    fclose(f);
    eilc_plugin_lib lib;
    char lwhy[600] = "";
    if (eilc_plugin_open(path, &lib, lwhy, sizeof lwhy))
        fail_msg("%s: loaded", what);
    if (!strstr(lwhy, "not a loadable shared library") && !strstr(lwhy, "not a shared library"))
        fail_msg("%s: the loader says '%s'", what, lwhy);
    assert_null(lib.handle);
}

static void test_accepts_what_the_build_makes(void **state)
{
    (void)state;
    char why[512];
    for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
        char name[64];
        snprintf(name, sizeof name, "oscillator_%s", variants[i]);
        image im = read_lib(EILC_TEST_PLUGIN_DIR, name);
        if (!eilc_plugin_elf_check(im.b, im.n, why, sizeof why))
            fail_msg("%s refused: %s", name, why);
        free(im.b);
    }
    for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++) {
        image im = read_lib(EILC_EXAMPLE_PLUGIN_DIR, examples[i]);
        if (!eilc_plugin_elf_check(im.b, im.n, why, sizeof why))
            fail_msg("%s refused: %s", examples[i], why);
        free(im.b);
    }
}

/* Every length short of the whole file: refused, and the message says how long it is. */
static void all_prefixes(const image *im, const char *name)
{
    char why[512], has[64];
    for (size_t n = 0; n < im->n; n++) {
        if (eilc_plugin_elf_check(im->b, n, why, sizeof why))
            fail_msg("%s cut at %zu bytes: accepted", name, n);
        if (n < 4) {
            if (!strstr(why, "no ELF header"))
                fail_msg("%s cut at %zu: %s", name, n, why);
            continue;
        }
        snprintf(has, sizeof has, "the file has %zu", n);
        if (!strstr(why, "cut short") || !strstr(why, has))
            fail_msg("%s cut at %zu bytes: %s", name, n, why);
    }
}

static void test_every_truncation(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
        char name[64];
        snprintf(name, sizeof name, "oscillator_%s", variants[i]);
        image im = read_lib(EILC_TEST_PLUGIN_DIR, name);
        all_prefixes(&im, name);
        free(im.b);
    }
    for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++) {
        image im = read_lib(EILC_EXAMPLE_PLUGIN_DIR, examples[i]);
        all_prefixes(&im, examples[i]);
        free(im.b);
    }
    /* and through the loader, from files, at a few lengths (the ELF header, the program
     * headers, inside a segment, inside the section table) */
    image im = good();
    const size_t cuts[] = {0, 3, 15, 63, 64, 300, 4000, 12000, im.n - 100, im.n - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        char what[64];
        snprintf(what, sizeof what, "cut at %zu", cuts[i]);
        refused(im.b, cuts[i], cuts[i] < 4 ? "no ELF header" : "cut short", what);
    }
    free(im.b);
}

static Ehdr ehdr(const image *im)
{
    Ehdr h;
    memcpy(&h, im->b, sizeof h);
    return h;
}

static Phdr phdr(const image *im, int i)
{
    Phdr p;
    memcpy(&p, im->b + ehdr(im).e_phoff + (size_t)i * sizeof p, sizeof p);
    return p;
}

static void set_phdr(image *im, int i, const Phdr *p)
{
    memcpy(im->b + ehdr(im).e_phoff + (size_t)i * sizeof *p, p, sizeof *p);
}

/* The index of the last program header of type t (-1 if none). */
static int last_of(const image *im, unsigned t)
{
    int k = -1;
    for (int i = 0; i < ehdr(im).e_phnum; i++)
        if (phdr(im, i).p_type == t)
            k = i;
    return k;
}

/* The file offset of virtual address va (through the PT_LOAD holding it). */
static size_t offset_of(const image *im, uint64_t va)
{
    for (int i = 0; i < ehdr(im).e_phnum; i++) {
        const Phdr p = phdr(im, i);
        if (p.p_type == PT_LOAD && va >= p.p_vaddr && va < p.p_vaddr + p.p_filesz)
            return p.p_offset + (va - p.p_vaddr);
    }
    fail_msg("no segment holds 0x%llx", (unsigned long long)va);
    return 0;
}

/* The file offset of the dynamic entry with tag t (its value in *v), or 0. */
static size_t dyn_entry(const image *im, int64_t t, uint64_t *v)
{
    const Phdr d = phdr(im, last_of(im, PT_DYNAMIC));
    for (size_t o = d.p_offset; o + sizeof(Dyn) <= d.p_offset + d.p_filesz; o += sizeof(Dyn)) {
        Dyn e;
        memcpy(&e, im->b + o, sizeof e);
        if (e.d_tag == t) {
            if (v)
                *v = e.d_un.d_val;
            return o;
        }
        if (e.d_tag == DT_NULL)
            break;
    }
    return 0;
}

static void set_dyn_value(image *im, int64_t t, uint64_t v)
{
    const size_t o = dyn_entry(im, t, NULL);
    assert_true(o != 0);
    Dyn e;
    memcpy(&e, im->b + o, sizeof e);
    e.d_un.d_val = v;
    memcpy(im->b + o, &e, sizeof e);
}

static void test_segments_past_the_end(void **state)
{
    (void)state;
    image im = good();
    const int last = last_of(&im, PT_LOAD);
    assert_true(last >= 0);
    /* the last segment claims 64 KiB more of the file than there is; the section table intact */
    Phdr p = phdr(&im, last);
    p.p_filesz += 1 << 16;
    p.p_memsz += 1 << 16;
    set_phdr(&im, last, &p);
    char want[96];
    snprintf(want, sizeof want, "its segment %d (PT_LOAD) ends at byte %llu", last,
             (unsigned long long)(p.p_offset + p.p_filesz));
    refused(im.b, im.n, want, "the last segment past the end");
    free(im.b);
    /* the section table removed, the file cut inside the last segment's bytes */
    im = good();
    Ehdr h = ehdr(&im);
    h.e_shoff = 0;
    h.e_shnum = 0;
    h.e_shstrndx = 0;
    memcpy(im.b, &h, sizeof h);
    p = phdr(&im, last);
    refused(im.b, p.p_offset + p.p_filesz - 8, "(PT_LOAD) ends at byte",
            "no section table, cut inside a segment");
    /* but whole up to its last segment, that file is a library */
    char why[512];
    if (!eilc_plugin_elf_check(im.b, p.p_offset + p.p_filesz, why, sizeof why))
        fail_msg("without a section table: %s", why);
    free(im.b);
}

static void test_section_table_cut(void **state)
{
    (void)state;
    image im = good();
    const Ehdr h = ehdr(&im);
    char want[96];
    snprintf(want, sizeof want, "its section header table ends at byte %llu",
             (unsigned long long)(h.e_shoff + (uint64_t)h.e_shnum * h.e_shentsize));
    refused(im.b, h.e_shoff + 10, want, "the section table cut");
    /* a section table that starts past the end */
    Ehdr g = h;
    g.e_shoff = im.n + 4096;
    memcpy(im.b, &g, sizeof g);
    refused(im.b, im.n, "its section header table ends", "the section table past the end");
    free(im.b);
}

static void test_other_files(void **state)
{
    (void)state;
    static const char text[] = "plant: {type: plugin}\n";
    refused((const unsigned char *)text, sizeof text - 1, "not a shared library (no ELF header)",
            "a text file");
    image im = good();
    im.b[EI_CLASS] = ELFCLASS32;
    refused(im.b, im.n, "a 32-bit ELF file (ELFCLASS32)", "32-bit");
    free(im.b);
    im = good();
    im.b[EI_DATA] = ELFDATA2MSB;
    refused(im.b, im.n, "the other byte order (big-endian)", "big-endian");
    free(im.b);
    im = good();
    Ehdr h = ehdr(&im);
#if defined(__aarch64__)
    h.e_machine = EM_X86_64;
    const char *other = "built for x86-64 (e_machine 62)";
#else
    h.e_machine = EM_AARCH64;
    const char *other = "built for AArch64 (e_machine 183)";
#endif
    memcpy(im.b, &h, sizeof h);
    refused(im.b, im.n, other, "another machine");
    free(im.b);
    im = good();
    h = ehdr(&im);
    h.e_type = ET_EXEC;
    memcpy(im.b, &h, sizeof h);
    refused(im.b, im.n, "an executable, not a shared library", "an executable");
    h.e_type = ET_REL;
    memcpy(im.b, &h, sizeof h);
    refused(im.b, im.n, "an object file (.o), not a shared library", "an object file");
    free(im.b);
}

/* The first RELA entry whose offset is va (its file offset), or 0. */
static size_t rela_at(const image *im, uint64_t va)
{
    uint64_t rela = 0, size = 0;
    assert_true(dyn_entry(im, DT_RELA, &rela) && dyn_entry(im, DT_RELASZ, &size));
    for (size_t o = offset_of(im, rela); o < offset_of(im, rela) + size; o += sizeof(Rela)) {
        Rela r;
        memcpy(&r, im->b + o, sizeof r);
        if (r.r_offset == va)
            return o;
    }
    return 0;
}

static void test_damaged_tables(void **state)
{
    (void)state;
    image im = good();
    uint64_t v = 0;
    Rela r;
    /* a relocation that writes into the read-only first segment (at 0x10) */
    assert_true(dyn_entry(&im, DT_RELA, &v));
    const size_t r0 = offset_of(&im, v);
    memcpy(&r, im.b + r0, sizeof r);
    r.r_offset = 0x10;
    memcpy(im.b + r0, &r, sizeof r);
    refused(im.b, im.n, "writes at 0x10, outside the library's writable segments",
            "a relocation outside");
    free(im.b);
    /* a relocation that writes into the dynamic section (writable, and read again after the
     * relocations: a DT_RELR word there crashed the initialisers' call, found by the fuzz
     * target plugin) */
    im = good();
    memcpy(&r, im.b + r0, sizeof r);
    r.r_offset = phdr(&im, last_of(&im, PT_DYNAMIC)).p_vaddr + 3 * sizeof(Dyn);
    memcpy(im.b + r0, &r, sizeof r);
    refused(im.b, im.n, "or into its dynamic section", "a relocation into .dynamic");
    free(im.b);
    /* a relocation naming symbol 100000 */
    im = good();
    memcpy(&r, im.b + r0, sizeof r);
    r.r_info = ELF64_R_INFO(100000, ELF64_R_TYPE(r.r_info));
    memcpy(im.b + r0, &r, sizeof r);
    refused(im.b, im.n, "its symbol table (100001 symbols", "a symbol past the table");
    free(im.b);
    /* a GNU hash table without buckets (glibc divides by their count) */
    im = good();
    assert_true(dyn_entry(&im, DT_GNU_HASH, &v));
    memset(im.b + offset_of(&im, v), 0, 4);
    refused(im.b, im.n, "GNU hash table has no bucket", "no bucket");
    free(im.b);
    /* a version index that no record defines (glibc indexes its array of versions with it) */
    im = good();
    assert_true(dyn_entry(&im, DT_VERSYM, &v));
    const uint16_t x = 77;
    memcpy(im.b + offset_of(&im, v) + 2, &x, sizeof x);
    refused(im.b, im.n, "has version 77, which no record defines", "version index");
    free(im.b);
    /* a version need of a library not in DT_NEEDED (glibc asserts it is loaded) */
    im = good();
    assert_true(dyn_entry(&im, DT_VERNEED, &v));
    ElfW(Verneed) vn;
    memcpy(&vn, im.b + offset_of(&im, v), sizeof vn);
    vn.vn_file += 3; /* "libm.so.6" -> "m.so.6" */
    memcpy(im.b + offset_of(&im, v), &vn, sizeof vn);
    refused(im.b, im.n, "of a library it does not need", "version need");
    free(im.b);
    /* the dynamic section without its DT_NULL */
    im = good();
    {
        const Phdr d = phdr(&im, last_of(&im, PT_DYNAMIC));
        for (size_t o = d.p_offset; o + sizeof(Dyn) <= d.p_offset + d.p_filesz; o += sizeof(Dyn)) {
            Dyn e;
            memcpy(&e, im.b + o, sizeof e);
            if (e.d_tag == DT_NULL) {
                e.d_tag = DT_DEBUG;
                memcpy(im.b + o, &e, sizeof e);
            }
        }
    }
    refused(im.b, im.n, "no end (DT_NULL)", "no DT_NULL");
    free(im.b);
    /* the initialiser array's entry not relocated (its relocation moved to the finaliser's) */
    im = good();
    uint64_t init = 0, fini = 0;
    assert_true(dyn_entry(&im, DT_INIT_ARRAY, &init) && dyn_entry(&im, DT_FINI_ARRAY, &fini));
    const size_t ri = rela_at(&im, init);
    assert_true(ri != 0);
    memcpy(&r, im.b + ri, sizeof r);
    r.r_offset = fini;
    memcpy(im.b + ri, &r, sizeof r);
    refused(im.b, im.n, "entry 0 of its initialiser array is not relocated", "init array");
    free(im.b);
    /* DT_INIT in the read-only data */
    im = good();
    set_dyn_value(&im, DT_INIT, 0x10);
    refused(im.b, im.n, "its DT_INIT is not in an executable segment", "DT_INIT");
    free(im.b);
    /* the PT_LOAD segments out of order */
    im = good();
    {
        int a = -1, b = -1;
        for (int i = 0; i < ehdr(&im).e_phnum; i++) {
            if (phdr(&im, i).p_type != PT_LOAD)
                continue;
            if (a < 0)
                a = i;
            else if (b < 0)
                b = i;
        }
        Phdr pa = phdr(&im, a), pb = phdr(&im, b);
        set_phdr(&im, a, &pb);
        set_phdr(&im, b, &pa);
    }
    refused(im.b, im.n, "not in ascending, disjoint order", "segments out of order");
    free(im.b);
    /* the first segment (headers, tables) execute-only: where the CPU has protection keys such
     * a page faults on a read (glibc reads the program headers there: found by the fuzz target
     * plugin) */
    im = good();
    {
        Phdr p0 = phdr(&im, 0);
        assert_int_equal(p0.p_type, PT_LOAD);
        p0.p_flags = PF_X;
        set_phdr(&im, 0, &p0);
    }
    refused(im.b, im.n, "readable segments", "execute-only headers");
    free(im.b);
    /* the string table's size past its segment */
    im = good();
    set_dyn_value(&im, DT_STRSZ, 1 << 20);
    refused(im.b, im.n, "its string table lies outside the file's readable segments", "DT_STRSZ");
    free(im.b);
    /* DT_RELACOUNT counting a relocation that is not relative (glibc asserts it is, and ends
     * the process with status 127: found by the fuzz target plugin) */
    im = good();
    assert_true(dyn_entry(&im, DT_RELACOUNT, &v));
    set_dyn_value(&im, DT_RELACOUNT, v + 1);
    refused(im.b, im.n, "is counted as relative (DT_RELACOUNT) but is not", "DT_RELACOUNT");
    free(im.b);
    /* DT_PLTREL without DT_JMPREL (glibc reads the table DT_PLTREL's presence announces:
     * found by the fuzz target plugin) */
    im = good();
    {
        const size_t o = dyn_entry(&im, DT_JMPREL, NULL);
        assert_true(o != 0);
        Dyn e;
        memcpy(&e, im.b + o, sizeof e);
        e.d_tag = 0x0009000000000017; /* a tag glibc ignores */
        memcpy(im.b + o, &e, sizeof e);
    }
    refused(im.b, im.n, "lack their table, size or kind", "DT_PLTREL without DT_JMPREL");
    free(im.b);
    /* relocation entries of another size (glibc asserts DT_RELAENT) */
    im = good();
    set_dyn_value(&im, DT_RELAENT, 16);
    refused(im.b, im.n, "entries of another size", "DT_RELAENT");
    free(im.b);
}

/* The address of the dynamic symbol name (0 if none). */
static uint64_t symbol_value(const image *im, const char *name)
{
    uint64_t symtab = 0, strtab = 0, strsz = 0;
    assert_true(dyn_entry(im, DT_SYMTAB, &symtab) && dyn_entry(im, DT_STRTAB, &strtab) &&
                dyn_entry(im, DT_STRSZ, &strsz));
    const size_t so = offset_of(im, symtab), to = offset_of(im, strtab);
    for (size_t o = so; o + sizeof(ElfW(Sym)) <= to; o += sizeof(ElfW(Sym))) {
        ElfW(Sym) y;
        memcpy(&y, im->b + o, sizeof y);
        if (y.st_name < strsz && !strcmp((const char *)im->b + to + y.st_name, name))
            return y.st_value;
    }
    return 0;
}

/* After dlopen: what the loader checks of the descriptor, and of dlopen's reason. */
static void test_descriptor_and_messages(void **state)
{
    (void)state;
    char path[600], why[600];
    eilc_plugin_lib lib;
    /* the descriptor's state_names one byte off (its relocation's addend + 1): refused before
     * it is read as an array of pointers */
    image im = good();
    const uint64_t d = symbol_value(&im, "eilc_plugin_v1");
    assert_true(d != 0);
    const size_t ri = rela_at(&im, d + offsetof(eilc_plugin, state_names));
    assert_true(ri != 0);
    Rela r;
    memcpy(&r, im.b + ri, sizeof r);
    r.r_addend += 1;
    memcpy(im.b + ri, &r, sizeof r);
    snprintf(path, sizeof path, "%s/misaligned.so", tu_temp_dir());
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(im.b, 1, im.n, f), im.n);
    fclose(f);
    assert_false(eilc_plugin_open(path, &lib, why, sizeof why));
    if (!strstr(why, "state_names points outside the memory of the loaded libraries, or is not "
                     "aligned"))
        fail_msg("misaligned state_names: %s", why);
    free(im.b);
    /* a needed library's name with a control character: dlopen quotes it, eilc's message has
     * '?' in its place */
    im = good();
    uint64_t strtab = 0, needed = 0;
    assert_true(dyn_entry(&im, DT_STRTAB, &strtab) && dyn_entry(&im, DT_NEEDED, &needed));
    /* the first needed library is libm.so.6 in a plain build and libasan.so.8 in a sanitizer
     * build: the expected name is the file's own with '?' in the changed byte's place */
    char *name = (char *)im.b + offset_of(&im, strtab) + needed;
    char expect[64];
    snprintf(expect, sizeof expect, "%s", name);
    assert_true(strlen(expect) > 3);
    expect[2] = '?';
    name[2] = '\033';
    snprintf(path, sizeof path, "%s/escape.so", tu_temp_dir());
    f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(im.b, 1, im.n, f), im.n);
    fclose(f);
    assert_false(eilc_plugin_open(path, &lib, why, sizeof why));
    for (const char *c = why; *c; c++)
        if ((unsigned char)*c < 0x20)
            fail_msg("a control character in: %s", why);
    if (!strstr(why, expect))
        fail_msg("the needed library's name not quoted with '?' (%s): %s", expect, why);
    free(im.b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accepts_what_the_build_makes),
        cmocka_unit_test(test_every_truncation),
        cmocka_unit_test(test_segments_past_the_end),
        cmocka_unit_test(test_section_table_cut),
        cmocka_unit_test(test_other_files),
        cmocka_unit_test(test_damaged_tables),
        cmocka_unit_test(test_descriptor_and_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
