/* The keys a refusal to resume names (src/batch/keydiff.c): the leaves of two effective texts
 * compared by their --set paths — a mapping's key, a case's key, a case's estimator's key, a
 * matrix row; a key one text lacks; the keys left out of the hash (montecarlo.runs, output.*);
 * the cut after max_lines. test_cli checks the refusal of the real binary end to end. */
#include "testutil.h"

#include <stdio.h>
#include <string.h>

#include "batch/keydiff.h"

static const char was[] = "# eilc 0.1.0 effective configuration\n"
                          "# config-hash: 0123456789abcdef\n"
                          "plant:\n"
                          "  type: lti\n"
                          "  A:\n"
                          "    - [1, 0.01]\n"
                          "    - [0, 1]\n"
                          "  x0: [0, 0]\n"
                          "ilc:\n"
                          "  lambda: 1\n"
                          "  Wu: 0.1\n"
                          "montecarlo:\n"
                          "  runs: 100\n"
                          "  seed: 1\n"
                          "cases:\n"
                          "  - name: \"a: b\"\n"
                          "    Wu: 0.1\n"
                          "  - name: kf\n"
                          "    Wu: 0.01\n"
                          "    estimator:\n"
                          "      type: ukf\n"
                          "      kappa: 0\n"
                          "output:\n"
                          "  csv: \"results/x.csv\"\n";

static void test_same_text_no_key(void **state)
{
    (void)state;
    char buf[1024];
    assert_int_equal(eilc_keydiff(was, was, "x.effective.yaml", 10, buf, sizeof buf), 0);
    assert_string_equal(buf, "");
}

static void test_each_kind_of_path(void **state)
{
    (void)state;
    char now[sizeof was + 256];
    /* a row of A, a section's key, a case's key, a case's estimator's key, a key added, a key
     * removed, and the unhashed keys changed (not listed) */
    snprintf(now, sizeof now, "%s", was);
    char *p;
    p = strstr(now, "    - [0, 1]");
    memcpy(p, "    - [0, 2]", 12);
    p = strstr(now, "  lambda: 1\n");
    memcpy(p, "  lambda: 3\n", 12);
    p = strstr(now, "    Wu: 0.01\n");
    memcpy(p, "    Wu: 0.50\n", 13);
    p = strstr(now, "      kappa: 0\n");
    memmove(p, p + strlen("      kappa: 0\n"), strlen(p + strlen("      kappa: 0\n")) + 1);
    p = strstr(now, "  runs: 100\n");
    memcpy(p, "  runs: 200\n", 12);
    p = strstr(now, "  csv: \"results/x.csv\"\n");
    strcpy(p, "  csv: \"other.csv\"\n  trajectories: t.csv\nsampling:\n  N: 50\n");
    char buf[2048];
    int n = eilc_keydiff(was, now, "E", 10, buf, sizeof buf);
    printf("%s\n", buf);
    assert_int_equal(n, 5);
    assert_string_equal(buf, "  plant.A[1]: [0, 1] in E, [0, 2] now\n"
                             "  ilc.lambda: 1 in E, 3 now\n"
                             "  cases[1].Wu: 0.01 in E, 0.50 now\n"
                             "  sampling.N: (not set) in E, 50 now\n"
                             "  cases[1].estimator.kappa: 0 in E, (not set) now");
    /* the cut: two lines, then the count of the rest */
    n = eilc_keydiff(was, now, "E", 2, buf, sizeof buf);
    assert_int_equal(n, 5);
    assert_string_equal(buf, "  plant.A[1]: [0, 1] in E, [0, 2] now\n"
                             "  ilc.lambda: 1 in E, 3 now\n"
                             "  ... and 3 more");
    /* a buffer too small is cut, NUL-terminated */
    char small[20];
    assert_int_equal(eilc_keydiff(was, now, "E", 10, small, sizeof small), 5);
    assert_int_equal(strlen(small), sizeof small - 1);
}

/* A case's name that holds ": " is one value; cases keep their index after a nested mapping. */
static void test_case_names_and_indices(void **state)
{
    (void)state;
    char now[sizeof was + 64];
    snprintf(now, sizeof now, "%s", was);
    char *p = strstr(now, "\"a: b\"");
    memcpy(p, "\"a: c\"", 6);
    char buf[512];
    assert_int_equal(eilc_keydiff(was, now, "E", 10, buf, sizeof buf), 1);
    assert_string_equal(buf, "  cases[0].name: \"a: b\" in E, \"a: c\" now");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_text_no_key),
        cmocka_unit_test(test_each_kind_of_path),
        cmocka_unit_test(test_case_names_and_indices),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
