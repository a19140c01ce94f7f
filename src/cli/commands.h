/**
 * @file commands.h
 * @brief The command line's one source of truth: every command with its synopsis, what it does
 *        and its options, each option with a one-line meaning (commands.c). The parsers take an
 *        option only through this table (eilc_cli_parse), `eilc COMMAND --help` and `eilc help
 *        COMMAND` print it (eilc_cli_print_help), and the man page eilc.1 is written from it at
 *        build time (eilc_cli_write_man, by mkman.c). Adding an option is one row of the table
 *        (with its one-line meaning), the field it fills in the command's arguments below, and
 *        its mention in the command's synopsis: test_help fails on a row without help, a row
 *        the synopsis does not show, or an option compared with outside the table.
 *
 * Front-end code: it prints the usage messages on stderr and the help on the stream given.
 */
#ifndef EILC_CLI_COMMANDS_H
#define EILC_CLI_COMMANDS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "base/sysmem.h"
#include "eilc/error.h"

/** Values of a repeatable option (or the file operands), in the order given. The strings are
 *  argv's (or, in `owned`, the command's own); the array is malloc'd, eilc_cli_list_free frees it. */
typedef struct {
    const char **v;
    int n, cap;
} eilc_cli_list;

/** Append s; EILC_ERR_NOMEM (nothing printed) when the array cannot grow. */
eilc_status eilc_cli_list_add(eilc_cli_list *l, const char *s);

/** Free the array (not the strings). */
void eilc_cli_list_free(eilc_cli_list *l);

/** How the parser stores an option's value in the command's argument struct (at its offset). */
typedef enum {
    EILC_CLI_FLAG,   ///< no value: the int there becomes 1
    EILC_CLI_STRING, ///< a value, given once: the const char * there
    EILC_CLI_LONG,   ///< an integer from lo to hi: the long there
    EILC_CLI_DOUBLE, ///< a finite number >= lo: the double there
    EILC_CLI_LIST,   ///< a value, repeatable: appended to the eilc_cli_list there
    EILC_CLI_OWN     ///< the command's own handler (eilc_cli_handler), told the row
} eilc_cli_kind;

/** One option of a command: a row of the table. */
typedef struct {
    const char *alias; ///< the short form, "-o"; NULL if none
    const char *name;  ///< "--output"; NULL ends a table
    const char *value; ///< the value's name in the help, "OUT.csv"; NULL: the option takes none
    const char *help;  ///< what it does, one line (the printer wraps it)
    eilc_cli_kind kind;
    size_t offset;     ///< where it is stored in the command's argument struct
    long lo, hi;       ///< EILC_CLI_LONG: the range (hi 0: no upper bound); DOUBLE: lo
    const char *needs; ///< the message for a missing value, "-o needs a file name"; NULL: value
    bool ends;         ///< like --help, it ends the parse (--help-config)
} eilc_cli_option;

/** What a command takes besides its options. */
typedef enum {
    EILC_CLI_NO_OPERAND, ///< nothing
    EILC_CLI_ONE,        ///< exactly one (CONFIG.yaml): the const char * at operand_offset
    EILC_CLI_MANY        ///< any number (SHARD.csv...): the eilc_cli_list at operand_offset
} eilc_cli_operands;

/** One command. */
typedef struct {
    const char *name;     ///< "run"; NULL ends the table
    const char *synopsis; ///< its forms after "eilc NAME ", one a line
    const char *summary;  ///< one line, for the command list
    const char *text;     ///< what it does: paragraphs apart by a blank line; a line that begins
                          ///< with two blanks is printed as it is (an example)
    eilc_cli_operands operands;
    const char *operand;   ///< its name, "CONFIG.yaml"
    size_t operand_offset; ///< where it is stored
    const eilc_cli_option *options; ///< the rows; -h/--help is every command's and not listed
} eilc_cli_command;

/** Every command, in the order of the help, ending with a row whose name is NULL. */
extern const eilc_cli_command eilc_cli_commands[];

/** The command called name, or NULL. */
const eilc_cli_command *eilc_cli_command_find(const char *name);

/** Its option called arg (the long name or the alias), or NULL. */
const eilc_cli_option *eilc_cli_option_find(const eilc_cli_command *c, const char *arg);

/** The handler of a command's EILC_CLI_OWN options: args is the argument struct, value the
 *  option's value (NULL for one that takes none). Prints its message (eilc_cli_usage). */
typedef eilc_status (*eilc_cli_handler)(void *args, const eilc_cli_option *o, const char *value);

/**
 * Parse argv[1..argc) of command c (argv[0] is its name) into args by the table: options by
 * their rows, the operands as c says. -h or --help prints the help on stdout and ends the parse
 * with *help set, as does a row marked `ends` (after it is stored). Returns EILC_OK, or
 * EILC_ERR_USAGE / EILC_ERR_NOMEM with the message printed on stderr. The lists it fills are the
 * caller's to free.
 */
eilc_status eilc_cli_parse(const eilc_cli_command *c, int argc, char **argv, void *args,
                           eilc_cli_handler own, bool *help);

/** Print `eilc: NAME: MESSAGE` and `Try 'eilc NAME --help'.` on stderr; EILC_ERR_USAGE. */
eilc_status eilc_cli_usage(const eilc_cli_command *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/** `eilc NAME --help`: the synopsis, what it does, every option with its meaning. */
void eilc_cli_print_help(FILE *out, const eilc_cli_command *c);

/** `eilc --help`: the synopses, the command list, the exit statuses. */
void eilc_cli_print_overview(FILE *out);

/** The man page eilc(1), troff with the man macros, of the same text; version: the program's. */
void eilc_cli_write_man(FILE *out, const char *version);

/* ---- the commands' arguments (what their parsers fill) ------------------------------------- */

/** `eilc run`, `merge` and `analyze`. */
typedef struct {
    const char *config;      ///< CONFIG.yaml
    const char *out;         ///< -o
    int quiet, resume, help_config, keep_going;
    long jobs;               ///< -j (set to the number of cores before the parse)
    long run_begin, run_end; ///< --runs A:B (else 0, 0)
    long of;                 ///< --of TOTAL (else 0)
    eilc_cli_list overrides; ///< --set values and --runs/--seed/--blas-threads/--of as
                             ///< overrides (KEY=VALUE), in the order given
    eilc_cli_list owned;     ///< the override strings made here (malloc'd)
    eilc_cli_list shards;    ///< merge: SHARD.csv...
    const char *frequency;   ///< analyze --frequency OUT.csv (NULL: none)
    long points;             ///< analyze --points M (0: not given)
    eilc_memory_budget budget; ///< not an option: read by the checks before any work
} eilc_run_args;

/** `eilc step`, `simulate` and `evaluate`. */
typedef struct {
    const char *config, *case_name, *trial, *out, *report, *baseline, *input, *truth, *trace;
    long delay, run, iteration;
    eilc_cli_list sets;  ///< --set
    eilc_cli_list files; ///< evaluate: TRUTH0.csv TRUTH1.csv...
} eilc_offline_args;

/** `eilc check-model`. */
typedef struct {
    const char *config;
    double tolerance; ///< set to EILC_CHECK_MODEL_TOL before the parse
    eilc_cli_list sets;
} eilc_check_args;

/** `eilc config`. */
typedef struct {
    int keys;
} eilc_config_args;

#endif
