/* The help of every command and the man page, against the table the parsers read
 * (src/cli/commands.c), so that an option without help fails here:
 * - `eilc COMMAND --help` exits 0, starts with its synopsis and lists every row of the table
 *   (its names, its value and its one-line meaning), and every row is in the synopsis;
 * - `eilc help COMMAND` and `eilc COMMAND -h` print exactly that; `eilc --help` and `eilc help`
 *   list every command;
 * - the parser takes every row (with a value of its kind, the parse gets past it), and no
 *   source file of the command line compares an argument with an option name the table does
 *   not have (an option parsed outside the table would have no help);
 * - the man page written at build time names every command and option, renders without a
 *   warning (groff -ww) and its text holds every option's meaning. */
#include "testutil.h"

#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"

#define BIN EILC_BINARY

static char out[1 << 17], other[1 << 17];

/* text with every run of blanks and line ends made one blank (the printer wraps lines) */
static void squeeze(char *text)
{
    char *w = text;
    bool blank = false;
    for (const char *r = text; *r; r++) {
        if (isspace((unsigned char)*r)) {
            blank = true;
            continue;
        }
        if (blank && w != text)
            *w++ = ' ';
        blank = false;
        *w++ = *r;
    }
    *w = '\0';
}

static void expect_in(const char *text, const char *what, const char *cmd, const char *where)
{
    if (!strstr(text, what))
        fail_msg("eilc %s: '%s' is not in %s", cmd, what, where);
}

static void test_every_command_lists_every_option(void **state)
{
    (void)state;
    int commands = 0, options = 0;
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++, commands++) {
        int rc = tu_run(out, sizeof out, "%s %s --help", BIN, c->name);
        if (rc != 0)
            fail_msg("eilc %s --help: exit %d:\n%s", c->name, rc, out);
        char head[64];
        snprintf(head, sizeof head, "usage: eilc %s ", c->name);
        if (strncmp(out, head, strlen(head)) != 0)
            fail_msg("eilc %s --help does not begin with '%s':\n%s", c->name, head, out);
        /* eilc help NAME and NAME -h: the same bytes */
        assert_int_equal(tu_run(other, sizeof other, "%s help %s", BIN, c->name), 0);
        assert_string_equal(other, out);
        assert_int_equal(tu_run(other, sizeof other, "%s %s -h", BIN, c->name), 0);
        assert_string_equal(other, out);
        char synopsis[2048];
        snprintf(synopsis, sizeof synopsis, "%s", c->synopsis);
        squeeze(out);
        for (const eilc_cli_option *o = c->options; o->name; o++, options++) {
            /* a one-line meaning of some substance */
            assert_non_null(o->help);
            if (strlen(o->help) < 12 || strchr(o->help, '\n'))
                fail_msg("eilc %s %s: the help '%s' is not one line of text", c->name, o->name,
                         o->help);
            char words[256];
            snprintf(words, sizeof words, "%s%s%s%s%s", o->alias ? o->alias : "",
                     o->alias ? ", " : "", o->name, o->value ? " " : "",
                     o->value ? o->value : "");
            expect_in(out, words, c->name, "its --help");
            char help[1024];
            snprintf(help, sizeof help, "%s", o->help);
            squeeze(help);
            expect_in(out, help, c->name, "its --help");
            if (!strstr(synopsis, o->name) && !(o->alias && strstr(synopsis, o->alias)))
                fail_msg("eilc %s: the synopsis '%s' does not show %s", c->name, c->synopsis,
                         o->name);
        }
        expect_in(out, "-h, --help", c->name, "its --help");
    }
    assert_true(commands >= 9);
    assert_true(options >= 30);
    /* the command list */
    assert_int_equal(tu_run(out, sizeof out, "%s --help", BIN), 0);
    assert_int_equal(tu_run(other, sizeof other, "%s help", BIN), 0);
    assert_string_equal(other, out);
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++) {
        char line[128];
        snprintf(line, sizeof line, "\n  %s ", c->name);
        expect_in(out, line, "--help", "the command list");
        snprintf(line, sizeof line, "eilc %s ", c->name);
        expect_in(out, line, "--help", "the synopses");
    }
    /* a command that is not there, and help of one */
    assert_int_equal(tu_run(out, sizeof out, "%s help frobnicate", BIN), 2);
    expect_in(out, "unknown command 'frobnicate'", "help frobnicate", "the message");
    assert_int_equal(tu_run(out, sizeof out, "%s help run step", BIN), 2);
}

/* A value the row's kind takes. */
static const char *value_for(const eilc_cli_option *o)
{
    switch (o->kind) {
    case EILC_CLI_LIST:
        return "k=1";
    case EILC_CLI_STRING:
        return "some.csv";
    case EILC_CLI_LONG: { /* the range's lower end, or 1 */
        static char v[32];
        snprintf(v, sizeof v, "%ld", o->lo > 1 ? o->lo : 1);
        return v;
    }
    default: /* an integer or a number that every DOUBLE and OWN row takes */
        return "1";
    }
}

static void test_the_parser_takes_every_row(void **state)
{
    (void)state;
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++) {
        if (!strcmp(c->name, "help"))
            continue; /* no options */
        for (const eilc_cli_option *o = c->options; o->name; o++) {
            const char *names[2] = {o->name, o->alias};
            for (int n = 0; n < 2 && names[n]; n++) {
                int rc = tu_run(out, sizeof out, "cd /tmp && %s %s %s %s </dev/null", BIN,
                                c->name, names[n], o->value ? value_for(o) : "");
                /* with no operand: the row ends the parse (exit 0: --help-config, config
                 * --keys print their table), or the parse went past it to the operands (exit
                 * 2, with no word about the option) */
                if (rc == 0 && (o->ends || !strcmp(c->name, "config")))
                    continue;
                if (rc != 2 || strstr(out, "unknown option") || strstr(out, "has no handler") ||
                    strstr(out, "needs") || strstr(out, "expected an integer") ||
                    strstr(out, "is not a number") || strstr(out, "is given twice"))
                    fail_msg("eilc %s %s: the parser does not take the row: exit %d:\n%s",
                             c->name, names[n], rc, out);
            }
        }
        /* an option of no command */
        assert_int_equal(tu_run(out, sizeof out, "%s %s --frobnicate", BIN, c->name), 2);
        expect_in(out, "unknown option '--frobnicate'", c->name, "the message");
    }
    /* an option of another command says whose it is */
    assert_int_equal(tu_run(out, sizeof out, "%s analyze x.yaml --resume", BIN), 2);
    expect_in(out, "an option of eilc run", "analyze --resume", "the message");
}

/* Every string literal in src/cli/ that looks like an option ("-x", "--name") is a row of the
 * table, or -h, --help, --version (every command's, and the program's). */
static void test_no_option_outside_the_table(void **state)
{
    (void)state;
    const char *dir = EILC_SOURCE_DIR "/src/cli";
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    int files = 0, literals = 0;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 3 || strcmp(e->d_name + len - 2, ".c") != 0 || !strcmp(e->d_name, "commands.c"))
            continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        char *text = tu_read_file(path);
        assert_non_null(text);
        files++;
        for (char *p = strstr(text, "\"-"); p; p = strstr(p + 1, "\"-")) {
            char *q = p + 1;
            while (*q == '-')
                q++;
            char *name = q;
            while (islower((unsigned char)*q) || isdigit((unsigned char)*q) || *q == '-')
                q++;
            if (*q != '"' || q == name || q - (p + 1) > 40)
                continue; /* not a whole literal of an option */
            char opt[64];
            snprintf(opt, sizeof opt, "%.*s", (int)(q - (p + 1)), p + 1);
            literals++;
            if (!strcmp(opt, "-h") || !strcmp(opt, "--help") || !strcmp(opt, "--version"))
                continue;
            bool found = false;
            for (const eilc_cli_command *c = eilc_cli_commands; c->name && !found; c++)
                found = eilc_cli_option_find(c, opt) != NULL;
            if (!found)
                fail_msg("src/cli/%s compares with \"%s\", which no command's table has (an "
                         "option without help)",
                         e->d_name, opt);
        }
        free(text);
    }
    closedir(d);
    assert_true(files >= 4);
    assert_true(literals >= 3);
}

static void test_man_page(void **state)
{
    (void)state;
    char *man = tu_read_file(EILC_MAN_PAGE);
    if (!man)
        fail_msg("no man page at %s (the build writes it)", EILC_MAN_PAGE);
    assert_non_null(strstr(man, ".TH EILC 1"));
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++) {
        char want[256];
        snprintf(want, sizeof want, ".SS eilc %s\n", c->name);
        expect_in(man, want, c->name, "the man page");
        for (const eilc_cli_option *o = c->options; o->name; o++) {
            /* troff: every '-' is \- */
            char esc[128];
            size_t n = 0;
            for (const char *s = o->name; *s && n + 3 < sizeof esc; s++) {
                if (*s == '-')
                    esc[n++] = '\\';
                esc[n++] = *s;
            }
            esc[n] = '\0';
            snprintf(want, sizeof want, "\\fB%s\\fR", esc);
            expect_in(man, want, c->name, "the man page");
        }
    }
    free(man);
    /* rendered: no warning, and every meaning in its text */
    if (tu_run(NULL, 0, "command -v groff") != 0) {
        printf("groff not installed: the man page's rendering is not checked\n");
        return;
    }
    int rc = tu_run(out, sizeof out, "groff -man -Tutf8 -ww -z '%s'", EILC_MAN_PAGE);
    if (rc != 0 || out[0])
        fail_msg("groff -ww: exit %d:\n%s", rc, out);
    rc = tu_run(out, sizeof out, "groff -man -Tascii -P-c -P-b -P-u -rLL=200n -rHY=0 '%s'",
                EILC_MAN_PAGE);
    assert_int_equal(rc, 0);
    squeeze(out);
    for (const eilc_cli_command *c = eilc_cli_commands; c->name; c++)
        for (const eilc_cli_option *o = c->options; o->name; o++) {
            char help[1024];
            snprintf(help, sizeof help, "%s", o->help);
            squeeze(help);
            expect_in(out, help, c->name, "the rendered man page");
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_command_lists_every_option),
        cmocka_unit_test(test_the_parser_takes_every_row),
        cmocka_unit_test(test_no_option_outside_the_table),
        cmocka_unit_test(test_man_page),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
