/*
 * The learning laws' and the constraints' configuration keys (ilc.law, kp, kd, lead, beta,
 * q_filter, constraints): what each stores, the rules of each with its location, a law's keys
 * refused with another law, a case's mappings replacing the section's whole, and the effective
 * file: it leaves out what the default law does not use, loads back to the same hash, and the
 * hash tells the laws and the bounds apart.
 */
#include "testutil.h"

#include "config/config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The joint, short (N = 100); `ilc` and `cases` come from the test. */
static const char *const HEAD = "sampling: {N: 100}\nmontecarlo: {runs: 1}\n";

/* A two-input, two-output LTI plant (for the gains' and the bounds' sizes). */
static const char *const MIMO =
    "plant:\n  type: lti\n  A: [[0.9, 0], [0.1, 0.8]]\n  Bu: [[1, 0], [0, 1]]\n"
    "  Cy: [[1, 0], [0, 1]]\n  Cz: [[1, 0], [0, 1]]\n  process_noise_cov: [0.0, 0.0]\n"
    "  measurement_noise_cov: [1.0e-4, 1.0e-4]\nestimator: {type: kf}\n"
    "sampling: {N: 50}\nreference: {amplitude: [0.5, 0.2], fir_length: 10}\nmontecarlo: {runs: 1}\n";

static eilc_status load_text(eilc_config *c, const char *head, const char *body, eilc_error *err)
{
    char text[8192];
    snprintf(text, sizeof text, "%s%s", head, body);
    return eilc_config_load(c, tu_write_temp("laws.yaml", text), NULL, 0, err);
}

static void load_ok(eilc_config *c, const char *head, const char *body)
{
    eilc_error err = EILC_ERROR_INIT;
    if (load_text(c, head, body, &err) != EILC_OK)
        fail_msg("did not load:\n%s%s\n%s", head, body, eilc_error_text(&err));
    eilc_error_free(&err);
}

/* Loading fails with a message that contains every one of want[] (NULL-terminated). */
static void load_fails(const char *head, const char *body, const char *const *want)
{
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(load_text(&c, head, body, &err), EILC_ERR_CONFIG);
    const char *msg = eilc_error_text(&err);
    for (int i = 0; want[i]; i++)
        if (!strstr(msg, want[i]))
            fail_msg("the message of\n%s\nlacks '%s':\n%s", body, want[i], msg);
    eilc_error_free(&err);
}

#define FAILS(head, body, ...) load_fails(head, body, (const char *const[]){__VA_ARGS__, NULL})

/* The effective file of c, in a malloc'd string. */
static char *effective(const eilc_config *c)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    assert_non_null(f);
    assert_int_equal(eilc_config_write_effective(c, f), EILC_OK);
    fclose(f);
    return text;
}

/* Does what appear in text after anchor? */
__attribute__((noinline)) static bool after(const char *text, const char *anchor,
                                             const char *what)
{
    const char *at = strstr(text, anchor);
    return at && strstr(at, what);
}

/* c's effective file loads back to the same hash. */
static void round_trip(const eilc_config *c)
{
    char *text = effective(c);
    eilc_config back;
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_config_load(&back, tu_write_temp("effective.yaml", text), NULL, 0, &err) != EILC_OK)
        fail_msg("the effective file does not load:\n%s\n%s", text, eilc_error_text(&err));
    assert_true(eilc_config_hash(&back) == eilc_config_hash(c));
    eilc_config_free(&back);
    eilc_error_free(&err);
    free(text);
}

/* ------------------------------------------------------------------------------------------ */

/* What each key stores, and what a case inherits of them. */
static void test_values(void **state)
{
    (void)state;
    eilc_config c;
    load_ok(&c, HEAD,
            "ilc: {law: pd, kp: 0.7, kd: 0.2, lead: 2, q_filter: {cutoff: 25}}\n"
            "cases:\n  - {name: a}\n  - {name: b, law: gradient, beta: 0.3, q_filter: null}\n"
            "  - {name: c, law: norm_optimal, constraints: {u_min: -1, u_max: 2, du_max: 40,"
            " z_max: 0.3}}\n");
    const eilc_case *a = &c.cases[0], *b = &c.cases[1], *k = &c.cases[2];
    assert_int_equal(a->law, EILC_LAW_PD);
    assert_true(a->kp.rows == 0 && a->kp.value == 0.7 && a->kd.value == 0.2 && a->lead == 2);
    assert_true(a->q_filter.enabled && a->q_filter.cutoff == 25.0);
    assert_int_equal(b->law, EILC_LAW_GRADIENT);
    assert_true(b->beta.value == 0.3 && !b->q_filter.enabled); /* null: no filter */
    assert_int_equal(k->law, EILC_LAW_NORM_OPTIMAL);
    assert_true(k->has_constraints && k->q_filter.enabled); /* q_filter inherited */
    assert_true(k->u_min.given && k->u_min.v[0] == -1.0 && k->u_max.v[0] == 2.0);
    assert_true(k->du_max.given && k->du_max.v[0] == 40.0 && k->z_max.v[0] == 0.3);
    assert_false(k->z_min.given);
    round_trip(&c);
    eilc_config_free(&c);

    /* lists of nu and nz, matrix gains of nu x nz */
    load_ok(&c, MIMO,
            "ilc:\n  law: pd\n  kp: [[0.5, 0], [0.1, 0.4]]\ncases:\n  - {name: p}\n"
            "  - {name: n, law: norm_optimal, constraints: {u_max: [1, 2], z_min: [-1, -2]}}\n");
    assert_true(c.cases[0].kp.rows == 2 && c.cases[0].kp.cols == 2);
    assert_true(c.cases[0].kp.M[1] == 0.1 && c.cases[0].kp.M[2] == 0.0); /* column-major */
    assert_true(c.cases[1].u_max.n == 2 && c.cases[1].u_max.v[1] == 2.0);
    assert_true(c.cases[1].z_min.n == 2 && c.cases[1].z_min.v[1] == -2.0);
    round_trip(&c);
    eilc_config_free(&c);
}

/* A law's keys with another law, and each rule, with their locations. */
static void test_rules(void **state)
{
    (void)state;
    FAILS(HEAD, "ilc: {kp: 0.5}\n", "laws.yaml:3:", "ilc.kp", "a key of law pd",
          "not used with law norm_optimal");
    FAILS(HEAD, "ilc: {law: pd, Wu: 0.2}\n", "ilc.Wu", "a key of law norm_optimal",
          "not used with law pd");
    FAILS(HEAD, "cases: [{name: a, law: gradient, lambda: 2, beta: 1}]\n", "cases[0].lambda",
          "a key of law norm_optimal");
    FAILS(HEAD, "ilc: {law: pd, constraints: {u_max: 1}}\n", "ilc.constraints",
          "a key of law norm_optimal");
    FAILS(HEAD, "ilc: {law: gradient}\n", "ilc.beta", "required with law gradient");
    FAILS(HEAD, "cases: [{name: g, law: gradient}]\n", "cases[0].beta",
          "required with law gradient");
    FAILS(HEAD, "ilc: {law: pd, lead: 100}\n", "ilc.lead", "must be below sampling.N = 100");
    FAILS(HEAD, "ilc: {law: sliding}\n", "ilc.law", "sliding");
    FAILS(HEAD, "ilc: {q_filter: {cutoff: 0}}\n", "ilc.q_filter.cutoff", "> 0");
    FAILS(HEAD, "ilc: {q_filter: {cutof: 3}}\n", "ilc.q_filter.cutof", "unknown key",
          "allowed keys in q_filter: cutoff");
    FAILS(HEAD, "ilc: {constraints: {u_min: 1, u_max: 0.5}}\n", "ilc.constraints.u_max",
          "below u_min", "0.5 < 1");
    FAILS(HEAD, "ilc: {constraints: {du_max: 0}}\n", "ilc.constraints.du_max", "> 0");
    FAILS(HEAD, "ilc: {constraints: {z_max: 1, method: clip}}\n", "ilc.constraints.z_max",
          "cannot be met by clipping");
    FAILS(HEAD, "ilc: {constraints: {u_max: 1, method: cut}}\n", "ilc.constraints.method",
          "cut");
    FAILS(HEAD, "ilc: {constraints: {z_max: .inf}}\n", "ilc.constraints.z_max");
    FAILS(HEAD, "ilc: {constraints: {u_max: [1, 2]}}\n", "ilc.constraints.u_max", "has 2 entries",
          "list of nu = 1");
    FAILS(HEAD, "cases: [{name: a, constraints: {umax: 1}}]\n", "cases[0].constraints.umax",
          "unknown key", "u_max");
    FAILS(MIMO, "ilc: {law: pd, kp: 0.5}\ncases: [{name: a, law: pd, kp: [[1, 2]]}]\n",
          "cases[0].kp", "is 1 x 2", "nu x nz = 2 x 2");
    FAILS(MIMO, "ilc: {constraints: {z_max: [1, 2, 3]}}\n", "ilc.constraints.z_max",
          "list of nz = 2");
    FAILS(MIMO, "ilc: {constraints: {u_min: [0, 3], u_max: [1, 2]}}\n", "ilc.constraints.u_max",
          "in component 2", "2 < 3");
}

/* A case's mapping replaces the section's whole: what it leaves out is unbounded (unfiltered),
 * and an empty one is written `{}` where it replaces a section's. */
static void test_case_mapping_replaces(void **state)
{
    (void)state;
    eilc_config c;
    load_ok(&c, HEAD,
            "ilc: {constraints: {u_max: 1, du_max: 5}, q_filter: {cutoff: 10}}\n"
            "cases:\n  - {name: inherits}\n  - {name: own, constraints: {u_min: -2}}\n"
            "  - {name: none, constraints: {}, q_filter: {}}\n");
    const eilc_case *in = &c.cases[0], *own = &c.cases[1], *none = &c.cases[2];
    assert_true(in->has_constraints && in->u_max.given && in->du_max.given);
    assert_true(own->has_constraints && own->u_min.given);
    assert_false(own->u_max.given || own->du_max.given); /* replaced, not merged */
    assert_false(none->has_constraints || none->q_filter.enabled);
    char *text = effective(&c);
    assert_true(after(text, "name: \"none\"", "constraints: {}"));
    assert_true(after(text, "name: \"none\"", "q_filter: {}"));
    free(text);
    round_trip(&c);
    eilc_config_free(&c);

    /* with no section mapping, an empty case mapping is the default: not written */
    load_ok(&c, HEAD, "cases: [{name: a, constraints: {}}]\n");
    text = effective(&c);
    assert_null(strstr(text, "constraints"));
    free(text);
    eilc_config_free(&c);
}

/* The effective file of the default law is as before (no law key, no law's keys), the laws and
 * the bounds change the hash, and the keys of the default law are left out of the others'
 * cases. */
static void test_effective_and_hash(void **state)
{
    (void)state;
    eilc_config base, pd, pd2, bound, bound2, clip;
    load_ok(&base, HEAD, "ilc: {iterations: 2}\n");
    char *text = effective(&base);
    static const char *const absent[] = {"law", "kp", "kd", "lead", "beta", "q_filter",
                                         "constraints"};
    for (size_t i = 0; i < sizeof absent / sizeof absent[0]; i++) {
        char key[32];
        snprintf(key, sizeof key, "  %s:", absent[i]);
        if (after(text, "\nilc:", key)) /* (controller.kp is the joint's P gain) */
            fail_msg("the default law's effective file has '%s':\n%s", absent[i], text);
    }
    free(text);
    load_ok(&pd, HEAD, "ilc: {iterations: 2, law: pd, kp: 0.5}\n");
    load_ok(&pd2, HEAD, "ilc: {iterations: 2, law: pd, kp: 0.25}\n");
    load_ok(&bound, HEAD, "ilc: {iterations: 2, constraints: {u_max: 1}}\n");
    load_ok(&bound2, HEAD, "ilc: {iterations: 2, constraints: {u_max: 1, z_min: -3}}\n");
    load_ok(&clip, HEAD, "ilc: {iterations: 2, constraints: {u_max: 1, method: clip}}\n");
    const uint64_t h[6] = {eilc_config_hash(&base),   eilc_config_hash(&pd),
                           eilc_config_hash(&pd2),    eilc_config_hash(&bound),
                           eilc_config_hash(&bound2), eilc_config_hash(&clip)};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < i; j++)
            assert_true(h[i] != h[j]);
    text = effective(&pd);
    assert_non_null(strstr(text, "law: pd"));
    assert_null(strstr(text, "Wu:")); /* norm_optimal's, not pd's */
    assert_null(strstr(text, "weighting:"));
    free(text);
    round_trip(&pd);
    round_trip(&bound2);
    round_trip(&clip);
    eilc_config_free(&clip);
    eilc_config_free(&base);
    eilc_config_free(&pd);
    eilc_config_free(&pd2);
    eilc_config_free(&bound);
    eilc_config_free(&bound2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values),
        cmocka_unit_test(test_rules),
        cmocka_unit_test(test_case_mapping_replaces),
        cmocka_unit_test(test_effective_and_hash),
    };
    return cmocka_run_group_tests_name("ilc_keys", tests, NULL, NULL);
}
