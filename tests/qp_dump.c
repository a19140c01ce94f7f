/* qp_dump DIR: write problems of the constrained update (ilc/qp.h) and both solvers' answers
 * to DIR/NAME.txt (tests/qp_problem_io.h) for tests/qp_reference.py, which solves each with
 * Clarabel and OSQP from PyPI. Not a test by itself (tests/qp_reference.sh runs both). The
 * problems: the flexible joint (N = 120) and a random MIMO LTV system with feedthrough
 * (nu = nz = 2, N = 40), each with u, du, z bounds alone and all together, and inactive
 * bounds. */
#include "testutil.h"

#include <stdio.h>

#include "ilc/qp_lifted.h"
#include "ilc/qp_riccati.h"
#include "fixture_qp.h"
#include "qp_problem_io.h"

static const char *dir;

static void dump(const problem *p, const eilc_qp_problem *q, const char *name)
{
    const long N = p->sys.N;
    const int n = p->sys.n, nu = p->sys.nu, nz = p->sys.nz;
    eilc_qp_riccati_ws rw;
    eilc_qp_lifted_ws lw;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&rw, N, n, nu, nz), EILC_OK);
    assert_int_equal(eilc_qp_lifted_ws_alloc(&lw, N, n, nu, nz), EILC_OK);
    double *ur = eilc_alloc((size_t)N * nu), *ul = eilc_alloc((size_t)N * nu);
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_qp_riccati_solve(&rw, q, &set, ur, NULL, &err) != EILC_OK ||
        eilc_qp_lifted_solve(&lw, q, &set, ul, NULL, &err) != EILC_OK)
        fail_msg("%s: %s", name, eilc_error_text(&err));
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.txt", dir, name);
    const char *names[] = {"riccati", "lifted"};
    const double *ans[] = {ur, ul};
    assert_int_equal(qpio_write(path, q, 2, names, ans), 0);
    eilc_error_free(&err);
    eilc_free(ur);
    eilc_free(ul);
    eilc_qp_riccati_ws_free(&rw);
    eilc_qp_lifted_ws_free(&lw);
}

static void dump_cases(problem *p, const char *name)
{
    const int cases[] = {B_U, B_DU, B_Z, B_U | B_DU | B_Z, B_U | B_DU | B_Z};
    const char *names[] = {"u", "du", "z", "all", "inactive"};
    for (int c = 0; c < 5; c++) {
        bound_store bs;
        eilc_qp_problem q = make_qp(p, cases[c], c == 3 ? 0.1 : c == 4 ? -0.5 : 0.2, &bs);
        char full[64];
        snprintf(full, sizeof full, "%s_%s", name, names[c]);
        dump(p, &q, full);
    }
}

static void write_all(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 120);
    dump_cases(&p, "joint");
    problem_free(&p);
    mimo_problem(&p, 40, 41);
    dump_cases(&p, "mimo");
    problem_free(&p);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: qp_dump DIR\n");
        return 2;
    }
    dir = argv[1];
    const struct CMUnitTest tests[] = {cmocka_unit_test(write_all)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
