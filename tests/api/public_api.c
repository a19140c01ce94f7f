/* The public API (include/eilc/eilc.h) as an outsider uses it: this file is compiled with
 * include/ alone on its include path (tests/CMakeLists.txt), so it sees nothing private. It
 * loads the paper's configuration with overrides, runs it, and compares every rho, rmse and
 * rmse_est with the CSV `eilc run` writes for the same configuration (bit for bit: the CSV is
 * %.17g), and checks the errors: a bad key is a located EILC_ERR_CONFIG, an empty range of runs
 * EILC_ERR_USAGE, a cell outside the table NaN. */
#include <eilc/eilc.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                                   \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: public_api PAPER.yaml EILC_CSV\n");
        return 2;
    }
    const char *sets[] = {"sampling.N=200", "ilc.iterations=3", "montecarlo.runs=2",
                          "cases=[{name: a, Wu: 0.1, lambda: 1}, {name: b, Wu: 0.01, "
                          "lambda: 1, solver: riccati}]"};
    eilc_error err = EILC_ERROR_INIT;
    eilc_experiment_config *c = NULL;
    eilc_status st = eilc_open(argv[1], sets, 4, &c, &err);
    CHECK(st == EILC_OK, "eilc_open: %s", eilc_error_text(&err));
    if (st != EILC_OK)
        return 1;
    CHECK(eilc_cases(c) == 2, "%d cases", eilc_cases(c));
    CHECK(strcmp(eilc_case_name(c, 1), "b") == 0, "case 1 is %s", eilc_case_name(c, 1));
    CHECK(eilc_case_name(c, 2) == NULL, "a name past the cases");
    CHECK(eilc_iterations(c) == 3 && eilc_runs(c) == 2, "K %ld, runs %ld", eilc_iterations(c),
          eilc_runs(c));

    eilc_rho_table *t = NULL;
    const eilc_run_options o = {.jobs = 2};
    st = eilc_run(c, &o, &t, &err);
    CHECK(st == EILC_OK, "eilc_run: %s", eilc_error_text(&err));
    if (st != EILC_OK)
        return 1;

    /* every row of the CSV equals the table's cell */
    FILE *f = fopen(argv[2], "r");
    CHECK(f != NULL, "cannot open %s", argv[2]);
    char line[512];
    int rows = 0;
    while (f && fgets(line, sizeof line, f)) {
        char name[64];
        long m, k;
        double rho, rmse, est;
        if (line[0] == '#' || sscanf(line, "%63[^,],%ld,%ld,%lf,%lf,%lf", name, &m, &k, &rho, &rmse,
                                     &est) != 6)
            continue;
        const int cs = strcmp(name, "a") == 0 ? 0 : 1;
        CHECK(eilc_table_rho(t, cs, m, k) == rho, "rho %s %ld %ld: %.17g vs %.17g", name, m, k,
              eilc_table_rho(t, cs, m, k), rho);
        CHECK(eilc_table_rmse(t, cs, m, k) == rmse, "rmse %s %ld %ld", name, m, k);
        CHECK(eilc_table_rmse_est(t, cs, m, k) == est, "rmse_est %s %ld %ld", name, m, k);
        rows++;
    }
    if (f)
        fclose(f);
    CHECK(rows == 2 * 2 * 4, "%d rows compared", rows);
    CHECK(isnan(eilc_table_rho(t, 2, 0, 0)) && isnan(eilc_table_rho(t, 0, 2, 0)) &&
              isnan(eilc_table_rho(t, 0, 0, 4)),
          "cells outside the table");
    eilc_table_free(t);

    /* the effective file names the hash */
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    CHECK(m && eilc_write_config(c, m) == EILC_OK, "eilc_write_config");
    if (m)
        fclose(m);
    char want[64];
    snprintf(want, sizeof want, "# config-hash: %016llx",
             (unsigned long long)eilc_config_digest(c));
    CHECK(text && strstr(text, want), "the effective file does not state %s", want);
    free(text);

    /* errors */
    const eilc_run_options empty = {.run0 = 3, .run_end = 3};
    CHECK(eilc_run(c, &empty, &t, &err) == EILC_ERR_USAGE && t == NULL, "an empty range");
    eilc_close(c);
    const char *bad[] = {"ilc.lamda=1"};
    CHECK(eilc_open(argv[1], bad, 1, &c, &err) == EILC_ERR_CONFIG && c == NULL,
          "a misspelt key");
    CHECK(strstr(eilc_error_text(&err), "ilc.lamda") != NULL, "the message names the key: %s",
          eilc_error_text(&err));
    eilc_error_free(&err);
    if (failures == 0)
        printf("public API: %d rows equal eilc run's, errors as documented\n", rows);
    return failures ? 1 : 0;
}
