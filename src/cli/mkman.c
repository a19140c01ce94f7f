/* mkman OUT: write the man page eilc(1) from the command table (commands.h) to OUT. Run by the
 * build (CMakeLists.txt), so that the page and `eilc COMMAND --help` are one text. */
#include <stdio.h>
#include <string.h>
#include <errno.h>

#include "cli/commands.h"

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: mkman OUT.1\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "w");
    if (!f) {
        fprintf(stderr, "mkman: cannot create %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    eilc_cli_write_man(f, EILC_VERSION);
    if (ferror(f) | (fclose(f) != 0)) {
        fprintf(stderr, "mkman: cannot write %s\n", argv[1]);
        remove(argv[1]);
        return 1;
    }
    return 0;
}
