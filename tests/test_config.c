/*
 * The configuration module (config.h): defaults against docs/definition.md §1, loading, inheritance of the
 * ilc section by the cases, command-line overrides, the effective configuration round trip and
 * one test per validation rule.
 *
 * The rule tests are data: every file in tests/configs/bad/ starts with
 *     # expect: <substring> | <substring> | ...
 * and must be rejected with EILC_ERR_CONFIG and a message containing every substring. Each file
 * is its own cmocka test (group "config_bad_files"), so the same files can be run through the
 * real binary by a later test. Every file in tests/configs/good/ must load.
 */
#include "testutil.h"
#include "testcfg.h"

#include "config/config.h"
#include "experiment/experiment.h"

#include <dirent.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PAPER_YAML EILC_SOURCE_DIR "/configs/paper.yaml"
#define BAD_DIR    EILC_TEST_DATA_DIR "/configs/bad"
#define GOOD_DIR   EILC_TEST_DATA_DIR "/configs/good"

/* ------------------------------------------------------------------------------------------ */
/* Helpers                                                                                     */

#ifndef EILC_VERSION
#define EILC_VERSION "unknown"
#endif

static char *copy_string(const char *s)
{
    char *d = malloc(strlen(s) + 1);
    assert_non_null(d);
    strcpy(d, s);
    return d;
}

static void assert_contains(const char *text, const char *part)
{
    if (!strstr(text, part))
        fail_msg("expected the message to contain\n  [%s]\nbut it is\n  [%s]", part, text);
}

/* Exactly equal, bit for bit (so 0 and -0 differ, and NaN fails). */
static void assert_same_double(double a, double b, const char *what)
{
    if (memcmp(&a, &b, sizeof a) != 0)
        fail_msg("%s: %.17g != %.17g", what, a, b);
}

static void assert_same_string(const char *a, const char *b, const char *what)
{
    if (!a || !b) {
        if (a != b)
            fail_msg("%s: %s != %s", what, a ? a : "(null)", b ? b : "(null)");
        return;
    }
    if (strcmp(a, b) != 0)
        fail_msg("%s: \"%s\" != \"%s\"", what, a, b);
}

static void assert_same_case(const eilc_case *a, const eilc_case *b, const char *what)
{
    char w[256];
    snprintf(w, sizeof w, "%s.name", what);
    assert_same_string(a->name, b->name, w);
    snprintf(w, sizeof w, "%s.Wu", what);
    assert_same_double(a->Wu.value, b->Wu.value, w);
    snprintf(w, sizeof w, "%s.lambda", what);
    assert_same_double(a->lambda, b->lambda, w);
    snprintf(w, sizeof w, "%s.We", what);
    assert_same_double(a->We.value, b->We.value, w);
    assert_int_equal(a->Wu.dim, b->Wu.dim);
    assert_int_equal(a->We.dim, b->We.dim);
    for (int i = 0; i < EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX; i++) {
        snprintf(w, sizeof w, "%s.Wu.mat[%d]", what, i);
        assert_same_double(a->Wu.mat[i], b->Wu.mat[i], w);
        snprintf(w, sizeof w, "%s.We.mat[%d]", what, i);
        assert_same_double(a->We.mat[i], b->We.mat[i], w);
    }
    assert_int_equal(a->weighting, b->weighting);
    assert_int_equal(a->scale_weights, b->scale_weights);
    assert_int_equal(a->solver, b->solver);
}

/* n doubles equal bit for bit; both NULL is equal. */
static void assert_same_doubles(const double *a, const double *b, size_t n, const char *what)
{
    if (!a || !b) {
        if (a != b)
            fail_msg("%s: one is NULL, the other not", what);
        return;
    }
    for (size_t i = 0; i < n; i++) {
        char w[128];
        snprintf(w, sizeof w, "%s[%zu]", what, i);
        assert_same_double(a[i], b[i], w);
    }
}

static void assert_same_joint(const eilc_joint_params *a, const eilc_joint_params *b)
{
    assert_same_double(a->Jm, b->Jm, "Jm");
    assert_same_double(a->Ja, b->Ja, "Ja");
    assert_same_double(a->k1, b->k1, "k1");
    assert_same_double(a->k3, b->k3, "k3");
    assert_same_double(a->d, b->d, "d");
    assert_same_double(a->fv, b->fv, "fv");
    assert_same_double(a->fc, b->fc, "fc");
    assert_same_double(a->mu_k, b->mu_k, "mu_k");
    assert_same_double(a->alpha, b->alpha, "alpha");
    assert_same_double(a->beta, b->beta, "beta");
    assert_same_double(a->arm_length, b->arm_length, "arm_length");
    assert_same_double(a->gear_ratio, b->gear_ratio, "gear_ratio");
}

/* The ten matrices with their sizes (the struct's own rules: ny = 0 leaves Cy, Dyu, Dyr). */
static void assert_same_lti(const eilc_lti_matrices *a, const eilc_lti_matrices *b)
{
    assert_int_equal(a->nx, b->nx);
    assert_int_equal(a->nu, b->nu);
    assert_int_equal(a->ny, b->ny);
    assert_int_equal(a->nz, b->nz);
    assert_int_equal(a->nw, b->nw);
    size_t nx = (size_t)a->nx, nu = (size_t)a->nu, ny = (size_t)a->ny, nz = (size_t)a->nz,
           nw = (size_t)a->nw;
    assert_same_doubles(a->A, b->A, nx * nx, "A");
    assert_same_doubles(a->Bu, b->Bu, nx * nu, "Bu");
    assert_same_doubles(a->Br, b->Br, nx * nz, "Br");
    assert_same_doubles(a->G, b->G, nx * nw, "G");
    assert_same_doubles(a->Cy, b->Cy, ny * nx, "Cy");
    assert_same_doubles(a->Dyu, b->Dyu, ny * nu, "Dyu");
    assert_same_doubles(a->Dyr, b->Dyr, ny * nz, "Dyr");
    assert_same_doubles(a->Cz, b->Cz, nz * nx, "Cz");
    assert_same_doubles(a->Dzu, b->Dzu, nz * nu, "Dzu");
    assert_same_doubles(a->Dzr, b->Dzr, nz * nz, "Dzr");
}

/* Every field of two configurations equal (the source only if with_source): the plant type's
 * settings as its module declares them, the filter's block by its sizes, the rest. */
static void assert_same_config(const eilc_config *a, const eilc_config *b, int with_source)
{
    if (with_source)
        assert_same_string(a->source, b->source, "source");
    assert_int_equal(a->plant_type, b->plant_type);
    if (a->plant_type == EILC_PLANT_LTI) {
        const eilc_lti_settings *la = tu_lti(a), *lb = tu_lti(b);
        assert_same_lti(&la->plant, &lb->plant);
        assert_same_lti(&la->model, &lb->model);
        size_t nx = (size_t)la->plant.nx, nw = (size_t)la->plant.nw;
        size_t nv = (size_t)(a->estimator.type == EILC_ESTIMATOR_NONE ? la->plant.nz
                                                                      : la->plant.ny);
        assert_same_doubles(la->process_cov, lb->process_cov, nw * nw, "plant.process_noise_cov");
        assert_same_doubles(la->meas_cov, lb->meas_cov, nv * nv, "plant.measurement_noise_cov");
        assert_same_doubles(la->x0, lb->x0, nx, "plant.x0");
    } else if (a->plant_type == EILC_PLANT_FLEXIBLE_JOINT) {
        const eilc_joint_settings *ja = tu_joint(a), *jb = tu_joint(b);
        assert_same_joint(&ja->plant, &jb->plant);
        assert_same_joint(&ja->model, &jb->model);
        assert_same_double(ja->process_noise_var, jb->process_noise_var, "process_noise_var");
        for (int i = 0; i < 2; i++)
            assert_same_double(ja->measurement_noise_var[i], jb->measurement_noise_var[i],
                               "measurement_noise_var");
        for (int i = 0; i < 4; i++)
            assert_same_double(ja->x0[i], jb->x0[i], "plant.x0");
        assert_same_double(ja->kp, jb->kp, "kp");
    }
    /* the filter's block */
    assert_int_equal(a->filter.nx, b->filter.nx);
    assert_int_equal(a->filter.nw, b->filter.nw);
    assert_int_equal(a->filter.ny, b->filter.ny);
    const size_t mx = (size_t)a->filter.nx, mw = (size_t)a->filter.nw, my = (size_t)a->filter.ny;
    assert_same_doubles(a->filter.Q, b->filter.Q, mw * mw, "estimator.Q");
    assert_same_doubles(a->filter.R, b->filter.R, my * my, "estimator.R");
    assert_same_doubles(a->filter.P0, b->filter.P0, mx * mx, "estimator.P0");
    assert_same_doubles(a->filter.x0, b->filter.x0, mx, "estimator.x0");
    assert_int_equal(a->amplitude.n, b->amplitude.n);
    assert_same_doubles(a->amplitude.list, b->amplitude.list, (size_t)a->amplitude.n, "amplitudes");
    assert_same_string(a->reference_file.path, b->reference_file.path, "reference_file");
    assert_int_equal(a->reference_file.n, b->reference_file.n);
    assert_same_doubles(a->reference_file.data, b->reference_file.data, a->reference_file.n,
                        "reference_data");
    assert_same_double(a->Ts, b->Ts, "Ts");
    assert_int_equal(a->N, b->N);
    assert_same_double(a->amplitude.value, b->amplitude.value, "amplitude");
    assert_int_equal(a->fir_length, b->fir_length);
    assert_int_equal(a->fir_passes, b->fir_passes);
    assert_int_equal(a->estimator.type, b->estimator.type);
    assert_int_equal(a->estimator.smoother, b->estimator.smoother);
    assert_memory_equal(a->estimator.own.bytes, b->estimator.own.bytes,
                        eilc_estimator_get((eilc_estimator_type)a->estimator.type)->ops->own_size);
    assert_int_equal(a->iterations, b->iterations);
    assert_same_case(&a->ilc, &b->ilc, "ilc");
    assert_int_equal(a->runs, b->runs);
    assert_true(a->seed == b->seed);
    assert_int_equal(a->ncases, b->ncases);
    for (int i = 0; i < a->ncases; i++) {
        char w[32];
        snprintf(w, sizeof w, "cases[%d]", i);
        assert_same_case(&a->cases[i], &b->cases[i], w);
    }
    assert_same_string(a->csv_path, b->csv_path, "csv_path");
    assert_same_string(a->trajectories_path, b->trajectories_path, "trajectories_path");
}

/* Load; the status must be EILC_OK (else fail with the message). */
/* Write c's effective configuration to path. */
static void write_effective_file(const eilc_config *c, const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(eilc_config_write_effective(c, f), EILC_OK);
    assert_int_equal(fclose(f), 0);
}

static void load_ok(eilc_config *c, const char *path, const char *const *ov, int nov)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    eilc_status st = eilc_config_load(c, path, ov, nov, &err);
    if (st != EILC_OK)
        fail_msg("loading %s failed (%d):\n%s", path ? path : "(no file)", st, eilc_error_text(&err));
    assert_int_equal(err.code, EILC_OK);
    assert_string_equal(eilc_error_text(&err), "");
    eilc_error_free(&err);
}

/* Load; the status must be EILC_ERR_CONFIG, the message is left in err. */
static void load_fails(const char *path, const char *const *ov, int nov, eilc_error *err)
{
    eilc_config c;
    eilc_error_clear(err);
    eilc_status st = eilc_config_load(&c, path, ov, nov, err);
    if (st != EILC_ERR_CONFIG)
        fail_msg("expected EILC_ERR_CONFIG, got %d; message:\n%s", st, eilc_error_text(err));
    assert_int_equal(err->code, EILC_ERR_CONFIG);
    /* c is left freed */
    assert_null(c.cases);
    assert_int_equal(c.ncases, 0);
    assert_null(c.csv_path);
    assert_null(c.source);
}

static int count_lines(const char *s)
{
    int n = *s ? 1 : 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* ------------------------------------------------------------------------------------------ */
/* Defaults                                                                                    */

/* docs/definition.md §1 table, §3 (ilc defaults), and the brief's schema defaults. */
static void test_defaults_match_spec(void **state)
{
    (void)state;
    eilc_config c;
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    assert_int_equal(c.plant_type, EILC_PLANT_FLEXIBLE_JOINT);
    assert_true(tu_joint(&c)->plant.Jm == 5.0e-3);
    assert_true(tu_joint(&c)->plant.Ja == 0.042);
    assert_true(tu_joint(&c)->plant.k1 == 16.7);
    assert_true(tu_joint(&c)->plant.k3 == 1.5e4);
    assert_true(tu_joint(&c)->plant.d == 0.1);
    assert_true(tu_joint(&c)->plant.fv == 6.0e-3);
    assert_true(tu_joint(&c)->plant.fc == 0.01);
    assert_true(tu_joint(&c)->plant.mu_k == 0.5);
    assert_true(tu_joint(&c)->plant.alpha == 100.0);
    assert_true(tu_joint(&c)->plant.beta == 10.0);
    assert_true(tu_joint(&c)->plant.arm_length == 1.53);
    assert_true(tu_joint(&c)->plant.gear_ratio == 220.0);
    assert_true(tu_joint(&c)->process_noise_var == 1.0e-6);
    assert_true(tu_joint(&c)->measurement_noise_var[0] == 1.0e-4);
    assert_true(tu_joint(&c)->measurement_noise_var[1] == 1.0e-4);
    for (int i = 0; i < 4; i++) {
        assert_true(tu_joint(&c)->x0[i] == 0.0);
        assert_true(c.filter.x0[i] == 0.0);
        assert_true(c.filter.P0[5 * (i)] == 1.0e-4);
    }
    assert_true(tu_joint(&c)->kp == 1.0);
    assert_true(c.Ts == 1.0e-3);
    assert_int_equal(c.N, 1000);
    assert_true(c.amplitude.value == 0.25);
    assert_int_equal(c.fir_length, 100);
    assert_int_equal(c.fir_passes, 4);
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_EKF);
    assert_true(c.filter.Q[0] == 1.0e-6);
    assert_true(c.filter.R[3 * (0)] == 1.0e-4);
    assert_true(c.filter.R[3 * (1)] == 1.0e-4);
    assert_int_equal(c.iterations, 100);
    assert_null(c.ilc.name);
    assert_true(c.ilc.Wu.value == 0.1);
    assert_true(c.ilc.lambda == 1.0);
    assert_int_equal(c.ilc.weighting, EILC_WEIGHTING_COVARIANCE);
    assert_true(c.ilc.scale_weights);
    assert_int_equal(c.ilc.solver, EILC_SOLVER_RICCATI); /* O(N); the lifted solve to 1e-10 */
    assert_int_equal(c.runs, 100);
    assert_true(c.seed == 1);
    assert_int_equal(c.ncases, 1);
    assert_string_equal(c.cases[0].name, "default");
    assert_true(c.cases[0].Wu.value == 0.1);
    assert_true(c.cases[0].lambda == 1.0);
    assert_int_equal(c.cases[0].weighting, EILC_WEIGHTING_COVARIANCE);
    assert_true(c.cases[0].scale_weights);
    assert_int_equal(c.cases[0].solver, EILC_SOLVER_RICCATI);
    assert_string_equal(c.csv_path, "results/default.csv");
    assert_null(c.trajectories_path);
    assert_string_equal(c.source, "");
    eilc_config_free(&c);
}

/* Loading no file and no overrides is the defaults. */
static void test_load_without_file_is_defaults(void **state)
{
    (void)state;
    eilc_config d, c;
    assert_int_equal(eilc_config_defaults(&d), EILC_OK);
    load_ok(&c, NULL, NULL, 0);
    assert_same_config(&c, &d, 1);
    eilc_config_free(&c);
    eilc_config_free(&d);
}

static void test_free_is_safe_and_reusable(void **state)
{
    (void)state;
    eilc_config c;
    memset(&c, 0, sizeof c);
    eilc_config_free(&c); /* zeroed */
    eilc_config_free(NULL);
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    eilc_config_free(&c);
    assert_null(c.cases);
    assert_null(c.csv_path);
    eilc_config_free(&c); /* twice */
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    assert_string_equal(c.cases[0].name, "default");
    eilc_config_free(&c);

    /* half filled: a name without the rest */
    memset(&c, 0, sizeof c);
    c.csv_path = malloc(4);
    c.cases = calloc(2, sizeof *c.cases);
    c.ncases = 2;
    c.cases[1].name = malloc(3);
    eilc_config_free(&c);
    assert_null(c.cases);
}

static void test_enum_names(void **state)
{
    (void)state;
    assert_string_equal(eilc_solver_name(EILC_SOLVER_LIFTED), "lifted");
    assert_string_equal(eilc_solver_name(EILC_SOLVER_RICCATI), "riccati");
    assert_string_equal(eilc_weighting_name(EILC_WEIGHTING_COVARIANCE), "covariance");
    assert_string_equal(eilc_weighting_name(EILC_WEIGHTING_IDENTITY), "identity");
    assert_string_equal(eilc_solver_name((eilc_solver)7), "unknown");
    assert_string_equal(eilc_weighting_name((eilc_weighting)7), "unknown");
}

/* ------------------------------------------------------------------------------------------ */
/* Loading files                                                                               */

/* configs/paper.yaml: the five cases of the paper's Table 1. */
static void test_paper_yaml(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        double Wu, lambda;
    } table1[] = {{"Test 1", 0.1, 1},
                  {"Test 2", 0.01, 1},
                  {"Test 3", 1, 1},
                  {"Test 4", 0.1, 0.1},
                  {"Test 5", 0.1, 10}};
    eilc_config c;
    load_ok(&c, PAPER_YAML, NULL, 0);
    assert_int_equal(c.ncases, 5);
    for (int i = 0; i < 5; i++) {
        assert_string_equal(c.cases[i].name, table1[i].name);
        assert_true(c.cases[i].Wu.value == table1[i].Wu);
        assert_true(c.cases[i].lambda == table1[i].lambda);
        assert_int_equal(c.cases[i].weighting, EILC_WEIGHTING_COVARIANCE);
        assert_true(c.cases[i].scale_weights);
        assert_int_equal(c.cases[i].solver, EILC_SOLVER_RICCATI); /* paper.yaml's choice */
    }
    assert_int_equal(c.runs, 100);
    assert_true(c.seed == 1);
    assert_int_equal(c.iterations, 100);
    assert_int_equal(c.N, 1000);
    assert_true(c.Ts == 1.0e-3);
    assert_true(c.filter.Q[0] == 1.0e-6);
    assert_true(c.filter.P0[5 * (3)] == 1.0e-4);
    assert_string_equal(c.csv_path, "results/paper.csv");
    assert_null(c.trajectories_path);
    assert_string_equal(c.source, PAPER_YAML);
    /* what paper.yaml leaves out has the docs/definition.md §1 defaults */
    assert_true(tu_joint(&c)->plant.k3 == 1.5e4);
    assert_true(tu_joint(&c)->kp == 1.0);
    eilc_config_free(&c);
}

/* {} is valid: the defaults, with the CSV named after the file. */
static void test_empty_mapping_gives_defaults(void **state)
{
    (void)state;
    eilc_config c, d;
    load_ok(&c, GOOD_DIR "/empty_mapping.yaml", NULL, 0);
    assert_int_equal(eilc_config_defaults(&d), EILC_OK);
    free(d.csv_path);
    d.csv_path = copy_string("results/empty_mapping.csv");
    assert_same_config(&c, &d, 0);
    assert_string_equal(c.source, GOOD_DIR "/empty_mapping.yaml");
    eilc_config_free(&c);
    eilc_config_free(&d);

    load_ok(&c, GOOD_DIR "/null_sections.yaml", NULL, 0);
    assert_int_equal(eilc_config_defaults(&d), EILC_OK);
    free(d.csv_path);
    d.csv_path = copy_string("results/null_sections.csv");
    assert_same_config(&c, &d, 0);
    eilc_config_free(&c);
    eilc_config_free(&d);
}

/* tests/configs/good/full.yaml sets every key to a non-default value. */
static void test_full_yaml_every_key(void **state)
{
    (void)state;
    eilc_config c;
    load_ok(&c, GOOD_DIR "/full.yaml", NULL, 0);
    assert_true(tu_joint(&c)->plant.Jm == 4.0e-3);
    assert_true(tu_joint(&c)->plant.Ja == 0.05);
    assert_true(tu_joint(&c)->plant.k1 == 20);
    assert_true(tu_joint(&c)->plant.k3 == 1.0e4);
    assert_true(tu_joint(&c)->plant.d == 0.2);
    assert_true(tu_joint(&c)->plant.fv == 0.007);
    assert_true(tu_joint(&c)->plant.fc == 0.02);
    assert_true(tu_joint(&c)->plant.mu_k == 0.25);
    assert_true(tu_joint(&c)->plant.alpha == 50);
    assert_true(tu_joint(&c)->plant.beta == 5);
    assert_true(tu_joint(&c)->plant.arm_length == 1.25);
    assert_true(tu_joint(&c)->plant.gear_ratio == 100);
    assert_true(tu_joint(&c)->process_noise_var == 2.0e-6);
    assert_true(tu_joint(&c)->measurement_noise_var[0] == 2.0e-4);
    assert_true(tu_joint(&c)->measurement_noise_var[1] == 3.0e-4);
    assert_true(tu_joint(&c)->x0[0] == 0.1 && tu_joint(&c)->x0[1] == 0.2);
    assert_true(tu_joint(&c)->x0[2] == -0.3 && tu_joint(&c)->x0[3] == 0.4);
    assert_true(tu_joint(&c)->kp == 2.5);
    assert_true(c.Ts == 5.0e-4);
    assert_int_equal(c.N, 2000);
    assert_true(c.amplitude.value == -0.5);
    assert_int_equal(c.fir_length, 50);
    assert_int_equal(c.fir_passes, 0);
    assert_true(c.filter.Q[0] == 3.0e-6);
    assert_true(c.filter.R[3 * (0)] == 4.0e-4 && c.filter.R[3 * (1)] == 5.0e-4);
    assert_true(c.filter.P0[5 * (0)] == 1.0e-3 && c.filter.P0[5 * (1)] == 2.0e-3);
    assert_true(c.filter.P0[5 * (2)] == 3.0e-3 && c.filter.P0[5 * (3)] == 4.0e-3);
    assert_true(c.filter.x0[0] == -0.1 && c.filter.x0[1] == -0.2);
    assert_true(c.filter.x0[2] == 0.3 && c.filter.x0[3] == -0.4);
    assert_int_equal(c.iterations, 7);
    assert_true(c.ilc.Wu.value == 0.5);
    assert_true(c.ilc.lambda == 2);
    assert_int_equal(c.ilc.weighting, EILC_WEIGHTING_IDENTITY);
    assert_false(c.ilc.scale_weights);
    assert_int_equal(c.ilc.solver, EILC_SOLVER_RICCATI);
    assert_int_equal(c.runs, 3);
    assert_true(c.seed == UINT64_C(9223372036854775807));
    assert_int_equal(c.ncases, 3);
    /* case 1 inherits everything from ilc */
    assert_string_equal(c.cases[0].name, "Inherits everything");
    assert_true(c.cases[0].Wu.value == 0.5);
    assert_true(c.cases[0].lambda == 2);
    assert_int_equal(c.cases[0].weighting, EILC_WEIGHTING_IDENTITY);
    assert_false(c.cases[0].scale_weights);
    assert_int_equal(c.cases[0].solver, EILC_SOLVER_RICCATI);
    /* case 2 sets everything */
    assert_string_equal(c.cases[1].name, "Own values");
    assert_true(c.cases[1].Wu.value == 0);
    assert_true(c.cases[1].lambda == 0.25);
    assert_int_equal(c.cases[1].weighting, EILC_WEIGHTING_COVARIANCE);
    assert_true(c.cases[1].scale_weights);
    assert_int_equal(c.cases[1].solver, EILC_SOLVER_LIFTED);
    /* case 3: no name, lambda with a sign */
    assert_string_equal(c.cases[2].name, "case3");
    assert_true(c.cases[2].Wu.value == 0.5);
    assert_true(c.cases[2].lambda == 3);
    assert_string_equal(c.csv_path, "out/full.csv");
    assert_string_equal(c.trajectories_path, "out/full-traj.csv");
    eilc_config_free(&c);
}

static void test_anchors_and_aliases(void **state)
{
    (void)state;
    eilc_config c;
    load_ok(&c, GOOD_DIR "/anchors.yaml", NULL, 0);
    assert_true(c.filter.R[3 * (0)] == 2.0e-4 && c.filter.R[3 * (1)] == 2.0e-4);
    assert_true(tu_joint(&c)->measurement_noise_var[0] == 2.0e-4 && tu_joint(&c)->measurement_noise_var[1] == 2.0e-4);
    assert_string_equal(c.cases[0].name, "Test A");
    assert_string_equal(c.csv_path, "Test A");
    eilc_config_free(&c);
}

/* What a case leaves out comes from the ilc section, wherever ilc is in the file. */
static void test_inheritance_from_ilc(void **state)
{
    (void)state;
    const char *path = tu_write_temp("inherit.yaml", "cases:\n"
                                                     "  - {name: a}\n"
                                                     "  - {name: b, lambda: 3, solver: lifted}\n"
                                                     "  - {Wu: 0, scale_weights: on}\n"
                                                     "ilc:\n"
                                                     "  Wu: 0.5\n"
                                                     "  lambda: 2\n"
                                                     "  weighting: identity\n"
                                                     "  scale_weights: Off\n"
                                                     "  solver: riccati\n");
    eilc_config c;
    load_ok(&c, path, NULL, 0);
    assert_int_equal(c.ncases, 3);
    assert_string_equal(c.cases[0].name, "a");
    assert_true(c.cases[0].Wu.value == 0.5);
    assert_true(c.cases[0].lambda == 2);
    assert_int_equal(c.cases[0].weighting, EILC_WEIGHTING_IDENTITY);
    assert_false(c.cases[0].scale_weights);
    assert_int_equal(c.cases[0].solver, EILC_SOLVER_RICCATI);
    assert_string_equal(c.cases[1].name, "b");
    assert_true(c.cases[1].Wu.value == 0.5);
    assert_true(c.cases[1].lambda == 3);
    assert_int_equal(c.cases[1].solver, EILC_SOLVER_LIFTED);
    assert_int_equal(c.cases[1].weighting, EILC_WEIGHTING_IDENTITY);
    assert_string_equal(c.cases[2].name, "case3");
    assert_true(c.cases[2].Wu.value == 0);
    assert_true(c.cases[2].lambda == 2);
    assert_true(c.cases[2].scale_weights);
    assert_string_equal(c.csv_path, "results/inherit.csv");
    eilc_config_free(&c);
}

/* Without `cases`: one case "default" with the ilc section's values. */
static void test_default_case_from_ilc(void **state)
{
    (void)state;
    const char *path = tu_write_temp("solo.yml", "ilc: {Wu: 0.25, lambda: 4, solver: riccati}\n");
    eilc_config c;
    load_ok(&c, path, NULL, 0);
    assert_int_equal(c.ncases, 1);
    assert_string_equal(c.cases[0].name, "default");
    assert_true(c.cases[0].Wu.value == 0.25);
    assert_true(c.cases[0].lambda == 4);
    assert_int_equal(c.cases[0].solver, EILC_SOLVER_RICCATI);
    assert_int_equal(c.cases[0].weighting, EILC_WEIGHTING_COVARIANCE);
    assert_string_equal(c.csv_path, "results/solo.csv"); /* .yml stripped */
    eilc_config_free(&c);
}

static void test_scalar_forms(void **state)
{
    (void)state;
    const char *path =
        tu_write_temp("forms.yaml", "plant: {Jm: 5e-3, Ja: .5, k1: 3., k3: +1E+4, fv: 0}\n"
                                    "sampling: {N: +300}\n"
                                    "montecarlo: {seed: 0, runs: 1}\n"
                                    "ilc: {scale_weights: NO, iterations: 0}\n"
                                    "cases: [{name: 12, scale_weights: True}]\n"
                                    "output: {csv: 'a b.csv', trajectories: ~}\n");
    eilc_config c;
    load_ok(&c, path, NULL, 0);
    assert_true(tu_joint(&c)->plant.Jm == 5e-3);
    assert_true(tu_joint(&c)->plant.Ja == 0.5);
    assert_true(tu_joint(&c)->plant.k1 == 3.0);
    assert_true(tu_joint(&c)->plant.k3 == 1e4);
    assert_true(tu_joint(&c)->plant.fv == 0);
    assert_int_equal(c.N, 300);
    assert_true(c.seed == 0);
    assert_int_equal(c.runs, 1);
    assert_int_equal(c.iterations, 0);
    assert_false(c.ilc.scale_weights);
    assert_string_equal(c.cases[0].name, "12");
    assert_true(c.cases[0].scale_weights);
    assert_string_equal(c.csv_path, "a b.csv");
    assert_null(c.trajectories_path);
    eilc_config_free(&c);
}

static void test_missing_file(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    load_fails("/nonexistent/dir/experiment.yaml", NULL, 0, &err);
    assert_contains(eilc_error_text(&err), "/nonexistent/dir/experiment.yaml");
    assert_contains(eilc_error_text(&err), "cannot open");
    assert_contains(eilc_error_text(&err), "No such file or directory");
    assert_int_equal(eilc_exit_status(err.code), 2);
    eilc_error_free(&err);
}

static void test_unreadable_file(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    eilc_error err = EILC_ERROR_INIT;
    load_fails(dir, NULL, 0, &err);
    assert_contains(eilc_error_text(&err), dir);
    assert_contains(eilc_error_text(&err), "cannot read");
    assert_contains(eilc_error_text(&err), "it is a directory, not a regular file");
    eilc_error_free(&err);
}

/* Every problem is reported, one line each, in file order. */
static void test_all_problems_reported_in_order(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    load_fails(BAD_DIR "/multiple_errors.yaml", NULL, 0, &err);
    assert_int_equal(count_lines(eilc_error_text(&err)), 5);
    const char *p1 = strstr(eilc_error_text(&err), ":3:7: plant.Jm");
    const char *p2 = strstr(eilc_error_text(&err), ":5:6: sampling.N");
    const char *p3 = strstr(eilc_error_text(&err), ":7:3: ilc.lamda");
    const char *p4 = strstr(eilc_error_text(&err), ":8:11: ilc.solver");
    const char *p5 = strstr(eilc_error_text(&err), ":11:9: montecarlo.runs");
    assert_non_null(p1);
    assert_true(p1 < p2 && p2 < p3 && p3 < p4 && p4 < p5);
    eilc_error_free(&err);
}

/* Near misses only: no suggestion for a key far from every allowed one. */
static void test_no_suggestion_for_far_keys(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    load_fails(BAD_DIR "/unknown_key_far.yaml", NULL, 0, &err);
    assert_contains(eilc_error_text(&err), "plant.gravity: unknown key; allowed keys in plant:");
    assert_null(strstr(eilc_error_text(&err), "did you mean"));

    const char *ov[] = {"plant.q=1", "plant.JM=1", "sampling.n=5", "ilc.lambada=1"};
    load_fails(NULL, ov, 4, &err);
    assert_int_equal(count_lines(eilc_error_text(&err)), 4);
    assert_contains(eilc_error_text(&err), "--set plant.q=1: plant.q: unknown key; allowed");
    assert_contains(eilc_error_text(&err), "plant.JM: unknown key (did you mean 'Jm'?)");
    assert_contains(eilc_error_text(&err), "sampling.n: unknown key (did you mean 'N'?)");
    assert_contains(eilc_error_text(&err), "ilc.lambada: unknown key (did you mean 'lambda'?)");
    eilc_error_free(&err);
}

/* err may be NULL; the status still says what happened. */
static void test_null_error_record(void **state)
{
    (void)state;
    eilc_config c;
    assert_int_equal(eilc_config_load(&c, BAD_DIR "/n_too_small.yaml", NULL, 0, NULL),
                     EILC_ERR_CONFIG);
    assert_int_equal(eilc_config_load(&c, PAPER_YAML, NULL, 0, NULL), EILC_OK);
    eilc_config_free(&c);
}

/* ------------------------------------------------------------------------------------------ */
/* Overrides                                                                                   */

static void test_override_lambda_inherited(void **state)
{
    (void)state;
    const char *path = tu_write_temp("ov.yaml", "cases:\n"
                                                "  - {name: a, Wu: 0.2}\n"
                                                "  - {name: b, Wu: 0.3, lambda: 0.5}\n");
    const char *ov[] = {"ilc.lambda=10"};
    eilc_config c;
    load_ok(&c, path, ov, 1);
    assert_true(c.ilc.lambda == 10);
    assert_true(c.cases[0].lambda == 10);  /* does not set lambda: inherits the override */
    assert_true(c.cases[1].lambda == 0.5); /* sets it */
    assert_true(c.cases[0].Wu.value == 0.2);
    eilc_config_free(&c);
}

static void test_override_case_item_and_lists(void **state)
{
    (void)state;
    const char *ov[] = {"cases[0].Wu=0.5",      "estimator.R=[1e-3, 2e-3]",
                        "estimator.P0[1]=5e-4", "cases[1].name=\"Test 2b\"",
                        "ilc.solver=lifted",    "montecarlo.runs=7",
                        "montecarlo.seed=42"};
    eilc_config c;
    load_ok(&c, PAPER_YAML, ov, (int)(sizeof ov / sizeof ov[0]));
    assert_true(c.cases[0].Wu.value == 0.5);
    assert_true(c.cases[0].lambda == 1);
    assert_string_equal(c.cases[0].name, "Test 1");
    assert_true(c.cases[1].Wu.value == 0.01);
    assert_string_equal(c.cases[1].name, "Test 2b");
    assert_true(c.filter.R[3 * (0)] == 1e-3 && c.filter.R[3 * (1)] == 2e-3);
    assert_true(c.filter.P0[5 * (0)] == 1e-4 && c.filter.P0[5 * (1)] == 5e-4 && c.filter.P0[5 * (2)] == 1e-4);
    /* paper.yaml sets solver in ilc, the cases inherit it: so does the override */
    for (int i = 0; i < 5; i++)
        assert_int_equal(c.cases[i].solver, EILC_SOLVER_LIFTED);
    assert_int_equal(c.runs, 7);
    assert_true(c.seed == 42);
    eilc_config_free(&c);
}

/* Missing sections are created; later overrides win; a null section becomes a mapping. */
static void test_override_creates_sections(void **state)
{
    (void)state;
    const char *ov[] = {"controller.kp=2", "output.trajectories=traj.csv", "sampling.N=500",
                        "sampling.N=600"};
    eilc_config c;
    load_ok(&c, PAPER_YAML, ov, 4);
    assert_true(tu_joint(&c)->kp == 2);
    assert_string_equal(c.trajectories_path, "traj.csv");
    assert_int_equal(c.N, 600);
    assert_true(c.Ts == 1.0e-3); /* the rest of sampling kept */
    eilc_config_free(&c);

    load_ok(&c, NULL, ov, 4);
    assert_true(tu_joint(&c)->kp == 2);
    assert_int_equal(c.N, 600);
    assert_string_equal(c.csv_path, "results/default.csv");
    assert_string_equal(c.source, "");
    eilc_config_free(&c);

    const char *path = tu_write_temp("nullsec.yaml", "controller:\nplant: {Jm: 1}\n");
    const char *ov2[] = {"controller.kp=3", "output.trajectories="};
    load_ok(&c, path, ov2, 2);
    assert_true(tu_joint(&c)->kp == 3);
    assert_true(tu_joint(&c)->plant.Jm == 1);
    assert_null(c.trajectories_path);
    eilc_config_free(&c);
}

/* VALUE is YAML: a mapping replaces a case, a list replaces the cases. */
static void test_override_collections(void **state)
{
    (void)state;
    const char *ov[] = {"cases[2]={name: x, Wu: 1}"};
    eilc_config c;
    load_ok(&c, PAPER_YAML, ov, 1);
    assert_int_equal(c.ncases, 5);
    assert_string_equal(c.cases[2].name, "x");
    assert_true(c.cases[2].Wu.value == 1);
    assert_true(c.cases[2].lambda == 1.0); /* from ilc (default) */
    eilc_config_free(&c);

    const char *ov2[] = {"cases=[{name: only, lambda: 0.5}]"};
    load_ok(&c, PAPER_YAML, ov2, 1);
    assert_int_equal(c.ncases, 1);
    assert_string_equal(c.cases[0].name, "only");
    assert_true(c.cases[0].lambda == 0.5);
    assert_true(c.cases[0].Wu.value == 0.1);
    eilc_config_free(&c);
}

/* Bad override paths and values: each names the override and says what is wrong. */
static void test_override_errors(void **state)
{
    (void)state;
    static const struct {
        const char *override;
        const char *expect[3];
    } cases[] = {
        {"ilc.lambda", {"--set ilc.lambda: ", "expected KEY.PATH=VALUE", NULL}},
        {"=1", {"--set =1: ", "empty key path", NULL}},
        {"ilc..lambda=1", {"--set ilc..lambda=1: ", "malformed key path 'ilc..lambda'", NULL}},
        {"ilc.solver.x=1",
         {"--set ilc.solver.x=1: ilc.solver: riccati: ", "is a scalar, so it has no key 'x'",
          NULL}},
        {"ilc[1]=1",
         {"--set ilc[1]=1: ilc: {mapping}: ", "not a list; cannot take item [1]", NULL}},
        {"cases[5].Wu=1",
         {"--set cases[5].Wu=1: cases[5]: ", "index out of range: cases has 5 items",
          "indices start at 0"}},
        {"cases.Wu=1", {"--set cases.Wu=1: cases: [list of 5]: ", "is a list", "no key 'Wu'"}},
        {"estimator.R=[1e-3,",
         {"--set estimator.R=[1e-3,: estimator.R: ", "malformed YAML value '[1e-3,'", NULL}},
        {"ilc.lamda=1",
         {"--set ilc.lamda=1: ilc.lamda: unknown key (did you mean 'lambda'?)",
          "allowed keys in ilc: iterations, Wu, lambda", NULL}},
        {"ilc.lambda=-1", {"--set ilc.lambda=-1: ilc.lambda: -1: must be >= 0", NULL, NULL}},
        {"estimator.R=[1e-3, 0]",
         {"--set estimator.R=[1e-3, 0]: estimator.R[1]: 0: must be > 0", NULL, NULL}},
        {"montecarlo.runs=many",
         {"--set montecarlo.runs=many: montecarlo.runs: many: expected an integer", NULL, NULL}},
        {"sampling.N=\"100\"",
         {"sampling.N: \"100\": expected an integer, got a quoted string", NULL, NULL}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        eilc_error err = EILC_ERROR_INIT;
        const char *ov[] = {cases[i].override};
        load_fails(PAPER_YAML, ov, 1, &err);
        assert_int_equal(count_lines(eilc_error_text(&err)), 1);
        for (int j = 0; j < 3 && cases[i].expect[j]; j++)
            assert_contains(eilc_error_text(&err), cases[i].expect[j]);
        eilc_error_free(&err);
    }

    /* no file: an index into a list that is not there */
    eilc_error err = EILC_ERROR_INIT;
    const char *ov[] = {"cases[0].Wu=0.5"};
    load_fails(NULL, ov, 1, &err);
    assert_contains(eilc_error_text(&err), "--set cases[0].Wu=0.5: cases: not in the configuration, so it "
                             "has no item [0]");

    /* the file's problems and the overrides' are all reported */
    const char *ov2[] = {"ilc.lamda=1", "controller.kp=-2"};
    load_fails(BAD_DIR "/n_too_small.yaml", ov2, 2, &err);
    assert_int_equal(count_lines(eilc_error_text(&err)), 3);
    assert_contains(eilc_error_text(&err), "n_too_small.yaml:3:6: sampling.N: 1: must be >= 2");
    assert_contains(eilc_error_text(&err), "--set ilc.lamda=1: ilc.lamda: unknown key");
    assert_contains(eilc_error_text(&err), "--set controller.kp=-2: controller.kp: -2: must be >= 0");
    eilc_error_free(&err);
}

/* Wu + lambda = 0 after an override, reported at the override. */
static void test_override_weights_zero(void **state)
{
    (void)state;
    const char *ov[] = {"ilc.Wu=0", "ilc.lambda=0"};
    eilc_error err = EILC_ERROR_INIT;
    load_fails(NULL, ov, 2, &err);
    assert_contains(eilc_error_text(&err),
                    "--set ilc.lambda=0: ilc: Wu = 0, lambda = 0: Wu + lambda must be > 0");
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */
/* The effective configuration                                                                 */

static void test_round_trip(void **state)
{
    (void)state;
    const char *ov[] = {"ilc.solver=lifted",
                        "cases[1].lambda=0.3",
                        "cases[3].weighting=identity",
                        "cases[4].scale_weights=false",
                        "estimator.x0=[0.1, -0.2, 1e-300, 3]",
                        "plant.x0=[-0.0, 1.2345678901234567, 0, 2.5e-5]",
                        "output.trajectories=out/t \"q\".csv",
                        "cases[0].name=\"Q\\\"uote\\\\d \\u00e9 #1: x\"",
                        "plant.k3=1.2345678901234567e4",
                        "plant.mu_k=0.1",
                        "controller.kp=0.30000000000000004",
                        "montecarlo.seed=9223372036854775807",
                        "sampling.N=10000000",
                        "reference.fir_passes=0"};
    eilc_config a, b;
    load_ok(&a, PAPER_YAML, ov, (int)(sizeof ov / sizeof ov[0]));
    assert_string_equal(a.cases[0].name, "Q\"uote\\d \xc3\xa9 #1: x");
    assert_string_equal(a.trajectories_path, "out/t \"q\".csv");

    const char *dir = tu_temp_dir();
    char path[4200];
    snprintf(path, sizeof path, "%s/effective.yaml", dir);
    write_effective_file(&a, path);

    char *text = tu_read_file(path);
    assert_non_null(text);
    char head[512];
    snprintf(head, sizeof head,
             "# eilc %s effective configuration\n# source: %s\n# config-hash: %016" PRIx64
             "\nplant:\n",
             EILC_VERSION, PAPER_YAML, eilc_config_hash(&a));
    assert_true(strncmp(text, head, strlen(head)) == 0);
    assert_contains(text, "\n  - name: \"Test 2\"\n    Wu: 0.01\n    lambda: 0.3\n");
    assert_contains(text, "\n  trajectories: \"out/t \\\"q\\\".csv\"\n");
    assert_contains(text, "\n  seed: 9223372036854775807\n");
    free(text);

    load_ok(&b, path, NULL, 0);
    assert_same_config(&b, &a, 0);
    assert_string_equal(b.source, path);
    assert_true(eilc_config_hash(&b) == eilc_config_hash(&a));
    eilc_config_free(&b);
    eilc_config_free(&a);

    /* the defaults, with no trajectories: written as null, read back as NULL */
    assert_int_equal(eilc_config_defaults(&a), EILC_OK);
    write_effective_file(&a, path);
    text = tu_read_file(path);
    assert_contains(text, "\n  trajectories: null\n");
    assert_contains(text, "\n# source: \n");
    free(text);
    load_ok(&b, path, NULL, 0);
    assert_same_config(&b, &a, 0);
    eilc_config_free(&b);
    eilc_config_free(&a);
}

/* A full disk is an I/O error. */
/* The hash covers what determines the numbers, not the number of runs or the output paths. */
static void test_config_hash(void **state)
{
    (void)state;
    eilc_config a, b;
    load_ok(&a, PAPER_YAML, NULL, 0);
    const uint64_t h = eilc_config_hash(&a);
    assert_true(h != 0);
    const char *same[] = {"montecarlo.runs=7", "output.csv=elsewhere.csv",
                          "output.trajectories=t.csv"};
    load_ok(&b, PAPER_YAML, same, 3);
    assert_true(eilc_config_hash(&b) == h);
    eilc_config_free(&b);
    const char *differs[] = {"montecarlo.seed=2", "cases[3].lambda=0.2", "sampling.N=999",
                             "ilc.solver=lifted", "cases[0].name=\"Test one\""};
    for (int i = 0; i < 5; i++) {
        load_ok(&b, PAPER_YAML, &differs[i], 1);
        if (eilc_config_hash(&b) == h)
            fail_msg("--set %s did not change the hash", differs[i]);
        eilc_config_free(&b);
    }
    eilc_config_free(&a);
}

static void test_write_effective_io_error(void **state)
{
    (void)state;
    FILE *f = fopen("/dev/full", "w");
    if (!f)
        skip();
    eilc_config c;
    assert_int_equal(eilc_config_defaults(&c), EILC_OK);
    assert_int_equal(eilc_config_write_effective(&c, f), EILC_ERR_IO);
    fclose(f);
    eilc_config_free(&c);
}

/* ------------------------------------------------------------------------------------------ */
/* plant.type lti, the model section, estimators, matrix weights, the reference (issue 6)     */

/* Entry (i, j) of a column-major matrix with ld rows. */
#define AT(a, ld, i, j) ((a)[(size_t)(j) * (size_t)(ld) + (size_t)(i)])

/* Write text to dir/name; returns the path (static buffer, one of 4). */
static const char *write_in(const char *dir, const char *name, const char *text)
{
    static char paths[4][4200];
    static int next;
    char *p = paths[next++ % 4];
    snprintf(p, sizeof paths[0], "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
    return p;
}

/* Load text (written to a fresh temporary file); must succeed. */
static void load_text(eilc_config *c, const char *text, const char *const *ov, int nov)
{
    load_ok(c, tu_write_temp("lti.yaml", text), ov, nov);
}

/* Load text; must fail with a message containing part. */
static void load_text_fails(const char *text, const char *const *ov, int nov, const char *part)
{
    eilc_error err = EILC_ERROR_INIT;
    load_fails(tu_write_temp("bad.yaml", text), ov, nov, &err);
    assert_contains(eilc_error_text(&err), part);
    eilc_error_free(&err);
}

static const char SISO[] = "plant:\n"
                           "  type: lti\n"
                           "  A: [[0.9, 0.2], [-0.2, 0.7]]\n"
                           "  Bu: [[0.0], [0.1]]\n"
                           "  Cy: [[1.0, 0.5]]\n"
                           "  Cz: [[0.25, 1.0]]\n";

/* Sizes from the matrices, entries column-major, omitted matrices zero, G = I, defaults. */
static void test_lti_plant_matrices(void **state)
{
    (void)state;
    char text[2048];
    snprintf(text, sizeof text,
             "%s"
             "  Dzu: 0.125\n"
             "  process_noise_cov: [1.0e-4, 2.0e-4]\n"
             "  measurement_noise_cov: 3.0e-4\n"
             "  x0: [1, -2]\n",
             SISO);
    eilc_config c;
    load_text(&c, text, NULL, 0);
    const eilc_lti_matrices *p = &tu_lti(&c)->plant;
    assert_int_equal(c.plant_type, EILC_PLANT_LTI);
    assert_int_equal(p->nx, 2);
    assert_int_equal(p->nu, 1);
    assert_int_equal(p->ny, 1);
    assert_int_equal(p->nz, 1);
    assert_int_equal(p->nw, 2);
    /* A = [[0.9, 0.2], [-0.2, 0.7]] column-major */
    assert_true(p->A[0] == 0.9 && p->A[1] == -0.2 && p->A[2] == 0.2 && p->A[3] == 0.7);
    assert_true(AT(p->A, 2, 0, 1) == 0.2);
    assert_true(p->Bu[0] == 0.0 && p->Bu[1] == 0.1);
    assert_true(p->Cy[0] == 1.0 && p->Cy[1] == 0.5);
    assert_true(p->Cz[0] == 0.25 && p->Cz[1] == 1.0);
    assert_true(p->Dzu[0] == 0.125); /* a 1 x 1 matrix as a number */
    /* omitted: zero (allocated), G the identity */
    assert_non_null(p->Br);
    assert_non_null(p->Dyu);
    assert_non_null(p->Dyr);
    assert_non_null(p->Dzr);
    assert_true(p->Br[0] == 0 && p->Br[1] == 0);
    assert_true(p->Dyu[0] == 0 && p->Dyr[0] == 0 && p->Dzr[0] == 0);
    assert_true(p->G[0] == 1 && p->G[1] == 0 && p->G[2] == 0 && p->G[3] == 1);
    /* a flat list is the diagonal; a number a 1 x 1 */
    assert_true(tu_lti(&c)->process_cov[0] == 1.0e-4 && tu_lti(&c)->process_cov[1] == 0);
    assert_true(tu_lti(&c)->process_cov[2] == 0 && tu_lti(&c)->process_cov[3] == 2.0e-4);
    assert_true(tu_lti(&c)->meas_cov[0] == 3.0e-4);
    assert_true(tu_lti(&c)->x0[0] == 1 && tu_lti(&c)->x0[1] == -2);
    /* the estimator: kf by default, Q and R from the plant's noise, P0 = I, x0 = 0 */
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_KF);
    assert_same_doubles(c.filter.Q, tu_lti(&c)->process_cov, 4, "Q");
    assert_true(c.filter.Q != tu_lti(&c)->process_cov); /* own copies */
    assert_true(c.filter.R[0] == 3.0e-4);
    assert_true(c.filter.P0[0] == 1 && c.filter.P0[1] == 0 && c.filter.P0[2] == 0 && c.filter.P0[3] == 1);
    assert_true(c.filter.x0[0] == 0 && c.filter.x0[1] == 0);
    /* without a model section the model is a deep copy of the plant */
    assert_same_lti(&tu_lti(&c)->model, &tu_lti(&c)->plant);
    assert_true(tu_lti(&c)->model.A != tu_lti(&c)->plant.A && tu_lti(&c)->model.G != tu_lti(&c)->plant.G);
    /* the weights: scalars */
    assert_int_equal(c.cases[0].Wu.dim, 0);
    assert_int_equal(c.cases[0].We.dim, 0);
    assert_true(c.cases[0].We.value == 1.0);
    eilc_config_free(&c);

    /* without the plant's noise: plant covariances and x0 zero */
    snprintf(text, sizeof text, "%sestimator: {R: [[2.0e-2]]}\n", SISO);
    load_text(&c, text, NULL, 0);
    assert_true(tu_lti(&c)->process_cov[0] == 0 && tu_lti(&c)->process_cov[3] == 0);
    assert_true(tu_lti(&c)->meas_cov[0] == 0);
    assert_true(tu_lti(&c)->x0[0] == 0 && tu_lti(&c)->x0[1] == 0);
    assert_true(c.filter.Q[0] == 0 && c.filter.Q[3] == 0);
    assert_true(c.filter.R[0] == 2.0e-2);
    eilc_config_free(&c);
}

/* Full covariance matrices: symmetric to 1e-12 (stored as the mean), G with nw != nx. */
static void test_lti_covariances(void **state)
{
    (void)state;
    char text[2048];
    const double off = 0.5 + 1e-14; /* within 1e-12 * max|a| = 2e-12 of 0.5 */
    snprintf(text, sizeof text,
             "%s"
             "  G: [[1, 0, 0.5], [0, 1, 0]]\n"
             "  process_noise_cov: [[2, 0.5, 0], [%.17g, 1, 0], [0, 0, 0]]\n"
             "estimator:\n"
             "  type: stationary_kf\n"
             "  Q: [[1, 0.25, 0], [0.25, 1, 0], [0, 0, 1]]\n"
             "  R: 1.0e-2\n"
             "  P0: [[2, 1], [1, 2]]\n"
             "  x0: [0.5, 0.25]\n",
             SISO, off);
    eilc_config c;
    load_text(&c, text, NULL, 0);
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_STATIONARY_KF);
    assert_int_equal(tu_lti(&c)->plant.nw, 3);
    assert_true(AT(tu_lti(&c)->plant.G, 2, 0, 2) == 0.5);
    const double mean = 0.5 * (0.5 + off);
    assert_same_double(AT(tu_lti(&c)->process_cov, 3, 0, 1), mean, "W(0,1)");
    assert_same_double(AT(tu_lti(&c)->process_cov, 3, 1, 0), mean, "W(1,0)");
    assert_true(AT(tu_lti(&c)->process_cov, 3, 2, 2) == 0); /* semidefinite is fine */
    assert_true(AT(c.filter.Q, 3, 0, 1) == 0.25 && AT(c.filter.Q, 3, 1, 0) == 0.25);
    assert_true(AT(c.filter.P0, 2, 0, 1) == 1 && AT(c.filter.P0, 2, 1, 1) == 2);
    assert_true(c.filter.x0[0] == 0.5 && c.filter.x0[1] == 0.25);
    eilc_config_free(&c);

    /* 1e-11 off is not symmetric */
    snprintf(text, sizeof text,
             "%s  process_noise_cov: [[1, 0.5], [0.50000000001, 1]]\nestimator: {R: 1}\n", SISO);
    load_text_fails(text, NULL, 0,
                    "plant.process_noise_cov: [[1, 0.5], [0.50000000001, 1]]: "
                    "not symmetric: [0][1] = 0.5 but [1][0] = 0.50000000001");
    /* semidefinite Q is fine, a semidefinite R is not */
    snprintf(text, sizeof text, "%sestimator: {Q: [[1, 1], [1, 1]], R: 1}\n", SISO);
    load_text(&c, text, NULL, 0);
    assert_true(c.filter.Q[1] == 1);
    eilc_config_free(&c);
    snprintf(text, sizeof text, "%sestimator: {type: kf}\n", SISO);
    load_text_fails(text, NULL, 0,
                    "estimator.R must be given when the plant's measurement noise "
                    "is zero");
}

/* The model: what it leaves out is the plant's (a deep copy); its nx may differ. */
static void test_lti_model_section(void **state)
{
    (void)state;
    char text[2048];
    snprintf(text, sizeof text, "%smodel:\n  A: [[0.8, 0.2], [-0.2, 0.7]]\nestimator: {R: 1}\n",
             SISO);
    eilc_config c;
    load_text(&c, text, NULL, 0);
    assert_true(tu_lti(&c)->plant.A[0] == 0.9);       /* the plant keeps its own */
    assert_true(tu_lti(&c)->model.A[0] == 0.8); /* the model's */
    assert_true(tu_lti(&c)->model.A[2] == 0.2);
    assert_same_doubles(tu_lti(&c)->model.Bu, tu_lti(&c)->plant.Bu, 2, "model.Bu");
    assert_same_doubles(tu_lti(&c)->model.Cz, tu_lti(&c)->plant.Cz, 2, "model.Cz");
    assert_true(tu_lti(&c)->model.Bu != tu_lti(&c)->plant.Bu);
    assert_true(tu_lti(&c)->model.G[0] == 1 && tu_lti(&c)->model.G[3] == 1);
    eilc_config_free(&c);

    /* a 3-state model of the 2-state plant: the estimator's sizes follow the model */
    snprintf(text, sizeof text,
             "%s"
             "model:\n"
             "  A: [[0.9, 0.2, 0], [-0.2, 0.7, 0], [0, 0, 0.5]]\n"
             "  Bu: [[0], [0.1], [0]]\n"
             "  Cy: [[1, 0.5, 0]]\n"
             "  Cz: [[0.25, 1, 0]]\n"
             "  Dzr: [[0.5]]\n"
             "estimator: {R: 1, Q: [1, 2, 3]}\n",
             SISO);
    load_text(&c, text, NULL, 0);
    assert_int_equal(tu_lti(&c)->plant.nx, 2);
    assert_int_equal(tu_lti(&c)->model.nx, 3);
    assert_int_equal(tu_lti(&c)->model.nw, 3);
    assert_int_equal(tu_lti(&c)->model.nu, 1);
    assert_true(AT(tu_lti(&c)->model.A, 3, 2, 2) == 0.5);
    assert_true(tu_lti(&c)->model.Dzr[0] == 0.5 && tu_lti(&c)->plant.Dzr[0] == 0);
    assert_true(AT(tu_lti(&c)->model.G, 3, 2, 2) == 1); /* the model's own identity */
    assert_true(AT(tu_lti(&c)->model.Br, 3, 2, 0) == 0);
    assert_true(AT(c.filter.Q, 3, 2, 2) == 3);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            assert_true(AT(c.filter.P0, 3, i, j) == (i == j ? 1.0 : 0.0));
    assert_true(c.filter.x0[2] == 0);
    eilc_config_free(&c);

    /* the model's nu must be the plant's */
    snprintf(text, sizeof text, "%smodel: {Bu: [[0, 1], [1, 0]]}\nestimator: {R: 1}\n", SISO);
    load_text_fails(text, NULL, 0, "model.Bu: [[0, 1], [1, 0]]: has 2 columns; plant.Bu is 2 x 1");
}

/* The joint's model section: omitted keys are the plant's; without it, the plant. */
static void test_joint_model_section(void **state)
{
    (void)state;
    eilc_config c;
    load_text(&c, "plant: {Ja: 0.05, k1: 20}\nmodel: {Ja: 0.075}\n", NULL, 0);
    assert_true(tu_joint(&c)->plant.Ja == 0.05);
    assert_true(tu_joint(&c)->model.Ja == 0.075);
    assert_true(tu_joint(&c)->model.k1 == 20);     /* from the plant */
    assert_true(tu_joint(&c)->model.Jm == 5.0e-3); /* the plant's default */
    eilc_config_free(&c);

    const char *ov[] = {"model.Ja=0.063", "estimator.type=oracle", "ilc.weighting=identity"};
    load_ok(&c, PAPER_YAML, ov, 3);
    assert_true(tu_joint(&c)->model.Ja == 0.063);
    assert_true(tu_joint(&c)->plant.Ja == 0.042);
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_ORACLE);
    eilc_config_free(&c);

    load_ok(&c, PAPER_YAML, NULL, 0);
    assert_same_joint(&tu_joint(&c)->model, &tu_joint(&c)->plant);
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_EKF);
    eilc_config_free(&c);
}

/* estimator.type none: no y needed, v on z (nz x nz), no estimator matrices. */
static void test_lti_estimator_none(void **state)
{
    (void)state;
    eilc_config c;
    load_text(&c,
              "plant:\n"
              "  type: lti\n"
              "  A: [[0.5]]\n"
              "  Bu: [[1]]\n"
              "  Cz: [[1], [2]]\n"
              "  measurement_noise_cov: [1.0e-4, 2.0e-4]\n"
              "estimator: {type: none}\n"
              "ilc: {weighting: identity}\n",
              NULL, 0);
    assert_int_equal(c.estimator.type, EILC_ESTIMATOR_NONE);
    assert_int_equal(tu_lti(&c)->plant.ny, 0);
    assert_null(tu_lti(&c)->plant.Cy);
    assert_null(tu_lti(&c)->plant.Dyu);
    assert_null(tu_lti(&c)->plant.Dyr);
    assert_int_equal(tu_lti(&c)->plant.nz, 2);
    assert_true(AT(tu_lti(&c)->meas_cov, 2, 1, 1) == 2.0e-4);
    assert_null(c.filter.Q);
    assert_null(c.filter.R);
    assert_null(c.filter.P0);
    assert_null(c.filter.x0);
    eilc_config_free(&c);
}

/* Wu and We: numbers or matrices (column-major), inherited by the cases like the rest. */
static void test_weight_matrices(void **state)
{
    (void)state;
    eilc_config c;
    load_text(&c,
              "plant:\n"
              "  type: lti\n"
              "  A: [[0.5, 0], [0, 0.25]]\n"
              "  Bu: [[1, 0], [0, 1]]\n"
              "  Cy: [[1, 0], [0, 1]]\n"
              "  Cz: [[1, 0], [0, 1]]\n"
              "estimator: {R: [1, 1]}\n"
              "ilc:\n"
              "  Wu: [[0.5, 0.25], [0.25, 1]]\n"
              "  We: [2, 3]\n"
              "  lambda: 0\n"
              "  weighting: identity\n"
              "cases:\n"
              "  - {name: inherits}\n"
              "  - {name: own, Wu: 0.125, We: [[4, 1], [1, 4]], lambda: 1}\n"
              "  - {name: one, We: 5}\n",
              NULL, 0);
    const eilc_case *k = &c.cases[0];
    assert_int_equal(k->Wu.dim, 2);
    assert_true(AT(k->Wu.mat, 2, 0, 0) == 0.5 && AT(k->Wu.mat, 2, 0, 1) == 0.25);
    assert_true(AT(k->Wu.mat, 2, 1, 0) == 0.25 && AT(k->Wu.mat, 2, 1, 1) == 1);
    assert_true(k->Wu.value == 0);
    assert_int_equal(k->We.dim, 2);
    assert_true(AT(k->We.mat, 2, 0, 0) == 2 && AT(k->We.mat, 2, 1, 1) == 3);
    assert_true(AT(k->We.mat, 2, 0, 1) == 0);
    k = &c.cases[1];
    assert_int_equal(k->Wu.dim, 0);
    assert_true(k->Wu.value == 0.125);
    assert_true(k->Wu.mat[0] == 0 && k->Wu.mat[1] == 0); /* no stale matrix behind a number */
    assert_int_equal(k->We.dim, 2);
    assert_true(AT(k->We.mat, 2, 0, 1) == 1 && AT(k->We.mat, 2, 1, 1) == 4);
    k = &c.cases[2];
    assert_int_equal(k->We.dim, 0); /* a number over the inherited matrix */
    assert_true(k->We.value == 5);
    assert_true(k->We.mat[0] == 0);
    assert_int_equal(k->Wu.dim, 2); /* inherited */
    /* copyable by assignment */
    eilc_case copy = c.cases[0];
    assert_true(memcmp(copy.Wu.mat, c.cases[0].Wu.mat, sizeof copy.Wu.mat) == 0);
    eilc_config_free(&c);

    /* the joint: nu = nz = 1, a matrix Wu is 1 x 1 (the number) */
    load_text(&c, "ilc: {Wu: [[0.5]], We: [[2]]}\n", NULL, 0);
    assert_int_equal(c.ilc.Wu.dim, 0);
    assert_int_equal(c.ilc.We.dim, 0);
    assert_true(c.ilc.Wu.value == 0.5 && c.ilc.We.value == 2);
    eilc_config_free(&c);
    load_text_fails("ilc: {Wu: [[1, 0], [0, 1]]}\n", NULL, 0,
                    "ilc.Wu: [[1, 0], [0, 1]]: is 2 x 2; the flexible joint has one input (nu = "
                    "1), so Wu must be a number or nu x nu = 1 x 1");
    /* lambda = 0 needs Wu positive definite */
    load_text_fails("ilc: {Wu: 0, lambda: 0}\n", NULL, 0, "Wu + lambda must be > 0");
}

/* reference.amplitude as a list of nz numbers. */
static void test_amplitude_list(void **state)
{
    (void)state;
    eilc_config c;
    load_text(&c,
              "plant:\n"
              "  type: lti\n"
              "  A: [[0.5]]\n"
              "  Bu: [[1]]\n"
              "  Cy: [[1]]\n"
              "  Cz: [[1], [-1], [2]]\n"
              "estimator: {R: 1}\n"
              "reference: {amplitude: [0.5, -0.25, 1e-3]}\n",
              NULL, 0);
    assert_int_equal(c.amplitude.n, 3);
    assert_true(c.amplitude.list[0] == 0.5 && c.amplitude.list[1] == -0.25 && c.amplitude.list[2] == 1e-3);
    assert_true(c.amplitude.value == 0.5);
    eilc_config_free(&c);

    load_text(&c, "reference: {amplitude: 0.125}\n", NULL, 0);
    assert_int_equal(c.amplitude.n, 0);
    assert_null(c.amplitude.list);
    assert_true(c.amplitude.value == 0.125);
    eilc_config_free(&c);
}

/* reference.file: resolved against the configuration's folder; with and without a header. */
static void test_reference_file(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char d[2048];
    snprintf(d, sizeof d, "%s", dir);
    write_in(d, "r.csv", "r1, r2\n0,1\n0.5,-1e-3\r\n0.25 , 2\n\n");
    write_in(d, "plain.csv", "1.5\n-2\n3e-300\n");
    char cfg[4200], expect[4200];
    snprintf(cfg, sizeof cfg, "%s",
             write_in(d, "exp.yaml",
                      "plant:\n"
                      "  type: lti\n"
                      "  A: [[0.5]]\n"
                      "  Bu: [[1]]\n"
                      "  Cy: [[1]]\n"
                      "  Cz: [[1], [-1]]\n"
                      "estimator: {R: 1}\n"
                      "sampling: {N: 3}\n"
                      "reference: {file: r.csv}\n"));
    eilc_config c;
    load_ok(&c, cfg, NULL, 0);
    snprintf(expect, sizeof expect, "%s/r.csv", d);
    assert_string_equal(c.reference_file.path, expect);
    static const double r[] = {0, 1, 0.5, -1e-3, 0.25, 2}; /* r(t)_i at t * nz + i */
    for (int i = 0; i < 6; i++)
        assert_same_double(c.reference_file.data[i], r[i], "r");
    eilc_config_free(&c);

    /* the joint (nz = 1), no header; --set names the file, relative to the config's folder */
    char text[256];
    snprintf(text, sizeof text, "sampling: {N: 3}\n");
    snprintf(cfg, sizeof cfg, "%s", write_in(d, "joint.yaml", text));
    const char *ov[] = {"reference.file=plain.csv"};
    load_ok(&c, cfg, ov, 1);
    snprintf(expect, sizeof expect, "%s/plain.csv", d);
    assert_string_equal(c.reference_file.path, expect);
    assert_true(c.reference_file.data[0] == 1.5 && c.reference_file.data[1] == -2);
    assert_true(c.reference_file.data[2] == 3e-300);
    eilc_config_free(&c);

    /* too many rows, a bad number, a missing file */
    eilc_error err = EILC_ERROR_INIT;
    const char *ov2[] = {"reference.file=plain.csv", "sampling.N=2"};
    load_fails(cfg, ov2, 2, &err);
    assert_contains(eilc_error_text(&err), "plain.csv:3: more than sampling.N = 2 rows of samples");
    write_in(d, "bad.csv", "1\n2\n\"3\"\n");
    const char *ov3[] = {"reference.file=bad.csv"};
    load_fails(cfg, ov3, 1, &err);
    assert_contains(eilc_error_text(&err), "--set reference.file=bad.csv: reference.file: bad.csv: ");
    assert_contains(eilc_error_text(&err), "bad.csv:3: column 1: \"\"3\"\": not a number");
    const char *ov4[] = {"reference.file=gone.csv"};
    load_fails(cfg, ov4, 1, &err);
    assert_contains(eilc_error_text(&err), "gone.csv: No such file or directory");

    /* RFC 4180 (eilc_csv_split): a quoted name may hold a comma; a quoted number is text */
    write_in(d, "quoted.csv", "\"r, the step\"\n1\n2\n3\n");
    const char *ov5[] = {"reference.file=quoted.csv"};
    load_ok(&c, cfg, ov5, 1);
    assert_true(c.reference_file.data[0] == 1 && c.reference_file.data[2] == 3);
    eilc_config_free(&c);
    write_in(d, "comma.csv", "1\n\"2,5\"\n3\n");
    const char *ov6[] = {"reference.file=comma.csv"};
    load_fails(cfg, ov6, 1, &err);
    assert_contains(eilc_error_text(&err), "comma.csv:2: column 1: \"\"2,5\"\": not a number");
    write_in(d, "open.csv", "1\n\"2\n3\n");
    const char *ov7[] = {"reference.file=open.csv"};
    load_fails(cfg, ov7, 1, &err);
    assert_contains(eilc_error_text(&err),
                    "open.csv:2: a quoted field is not closed, or text follows its closing quote");
    eilc_error_free(&err);
}

/* The effective file of an LTI configuration with a model and a reference file loads back to
 * the same configuration (every field), with the same hash. */
static void test_lti_round_trip(void **state)
{
    (void)state;
    char d[2048];
    snprintf(d, sizeof d, "%s", tu_temp_dir());
    write_in(d, "r.csv", "a,b\n0.1,0.2\n0.30000000000000004,1e-300\n-0,5\n");
    char cfg[4200];
    snprintf(cfg, sizeof cfg, "%s",
             write_in(d, "exp.yaml",
                      "plant:\n"
                      "  type: lti\n"
                      "  A: [[0.9, 0.1], [0, 0.8]]\n"
                      "  Bu: [[0, 1], [1, 0]]\n"
                      "  Br: [[0.5, 0], [0, 0]]\n"
                      "  G: [[1], [0.5]]\n"
                      "  Cy: [[1, 0], [0, 1], [1, 1]]\n"
                      "  Dyr: [[0, 0], [0, 0], [0.25, 0]]\n"
                      "  Cz: [[1, 0], [0, 1]]\n"
                      "  Dzu: [[0.1, 0], [0, 0]]\n"
                      "  process_noise_cov: 1.0e-6\n"
                      "  measurement_noise_cov: [1.0e-4, 2.0e-4, 3.0e-4]\n"
                      "  x0: [0.1, 0.2]\n"
                      "model:\n"
                      "  A: [[0.95, 0.1, 0], [0, 0.8, 0], [0, 0, 0.1]]\n"
                      "  Bu: [[0, 1], [1, 0], [0, 0]]\n"
                      "  Br: [[0.5, 0], [0, 0], [0, 0]]\n"
                      "  G: [[1], [0.5], [0]]\n"
                      "  Cy: [[1, 0, 0], [0, 1, 0], [1, 1, 0]]\n"
                      "  Cz: [[1, 0, 0], [0, 1, 0.1]]\n"
                      "sampling: {N: 3, Ts: 0.01}\n"
                      "reference: {file: r.csv}\n"
                      "estimator:\n"
                      "  type: stationary_kf\n"
                      "  P0: [1, 2, 3]\n"
                      "  x0: [0, 0, 1]\n"
                      "ilc:\n"
                      "  Wu: [[0.2, 0.1], [0.1, 0.2]]\n"
                      "  We: [[1, 0.5], [0.5, 1]]\n"
                      "cases:\n"
                      "  - {name: a}\n"
                      "  - {name: b, Wu: 0.01, We: 3, lambda: 0.5, weighting: identity}\n"));
    const char *ov[] = {"plant.A[0][1]=0.15", "model.A[2][2]=0.2"};
    eilc_config a, b;
    load_ok(&a, cfg, ov, 2);
    /* --set of a matrix entry */
    assert_true(AT(tu_lti(&a)->plant.A, 2, 0, 1) == 0.15);
    assert_true(AT(tu_lti(&a)->model.A, 3, 2, 2) == 0.2);
    assert_int_equal(tu_lti(&a)->model.nx, 3);
    assert_true(a.filter.Q[0] == 1.0e-6); /* nw = 1 for both */
    assert_true(AT(a.filter.R, 3, 2, 2) == 3.0e-4);
    assert_true(a.reference_file.data[3] == 1e-300);

    /* written in another folder: the reference file's path is absolute */
    char path[4200];
    snprintf(path, sizeof path, "%s/effective.yaml", tu_temp_dir());
    write_effective_file(&a, path);
    char *first = tu_read_file(path);
    assert_contains(first, "\nmodel:\n  A:\n    - [0.95, 0.1, 0]\n");
    assert_contains(first, "\n  Dzr:\n    - [0, 0]\n    - [0, 0]\n"); /* zero-filled, written */
    load_ok(&b, path, NULL, 0);
    assert_same_config(&b, &a, 0);
    assert_true(eilc_config_hash(&b) == eilc_config_hash(&a));
    write_effective_file(&b, path);
    char *second = tu_read_file(path);
    assert_string_equal(strchr(strchr(second, '\n') + 1, '\n'),
                        strchr(strchr(first, '\n') + 1, '\n')); /* all but the source line */
    free(first);
    free(second);
    eilc_config_free(&b);

    /* the hash: the file's numbers count, not where the file is */
    const uint64_t h = eilc_config_hash(&a);
    char d2[2048];
    snprintf(d2, sizeof d2, "%s", tu_temp_dir());
    write_in(d2, "elsewhere.csv", "0.1,0.2\n0.30000000000000004,1e-300\n-0,5\n");
    char rf[4300];
    snprintf(rf, sizeof rf, "reference.file=%s/elsewhere.csv", d2);
    const char *ov2[] = {"plant.A[0][1]=0.15", "model.A[2][2]=0.2", rf};
    load_ok(&b, cfg, ov2, 3);
    assert_true(eilc_config_hash(&b) == h);
    eilc_config_free(&b);
    write_in(d2, "elsewhere.csv", "0.1,0.2\n0.3,1e-300\n-0,5\n");
    load_ok(&b, cfg, ov2, 3);
    assert_true(eilc_config_hash(&b) != h);
    eilc_config_free(&b);
    eilc_config_free(&a);
}

/* The joint's new keys are written back too: model, estimator type, We. */
static void test_joint_round_trip_new_keys(void **state)
{
    (void)state;
    const char *ov[] = {"model.Ja=0.063", "estimator.type=motor_only", "ilc.weighting=identity",
                        "ilc.We=2.5", "reference.amplitude=[0.5]"};
    eilc_config a, b;
    load_ok(&a, PAPER_YAML, ov, 5);
    assert_int_equal(a.amplitude.n, 1);
    char path[4200];
    snprintf(path, sizeof path, "%s/effective.yaml", tu_temp_dir());
    write_effective_file(&a, path);
    char *text = tu_read_file(path);
    assert_contains(text, "\nmodel:\n  Jm: 0.005\n  Ja: 0.063\n");
    assert_contains(text, "\nestimator:\n  type: motor_only\n");
    assert_contains(text, "\n  We: 2.5\n");
    free(text);
    load_ok(&b, path, NULL, 0);
    assert_same_config(&b, &a, 0);
    assert_true(eilc_config_hash(&b) == eilc_config_hash(&a));
    eilc_config_free(&b);
    eilc_config_free(&a);
}

/* ------------------------------------------------------------------------------------------ */
/* The rule files                                                                              */

/* One file of tests/configs/bad: rejected, and the message has every `# expect:` part. */
/* A rule file breaks a rule of the loader, or one that only the prepare step can check (a
 * model without a stationary Kalman filter, a zero error at k = 0): a configuration error
 * either way, located in the file. */
static void rule_fails(const char *path, eilc_error *err)
{
    eilc_config c;
    eilc_status st = eilc_config_load(&c, path, NULL, 0, err);
    if (st == EILC_OK) {
        eilc_prepared *p = NULL;
        st = eilc_experiment_prepare(&c, &p, err);
        eilc_experiment_prepared_free(p);
        eilc_config_free(&c);
    }
    if (st != EILC_ERR_CONFIG)
        fail_msg("expected EILC_ERR_CONFIG, got %d; message:\n%s", st, eilc_error_text(err));
}

static void test_bad_file(void **state)
{
    const char *path = *state;
    char buf[4096];
    const char *parts[16];
    int nparts = tu_read_expect(path, buf, sizeof buf, parts, 16);
    eilc_error err = EILC_ERROR_INIT;
    rule_fails(path, &err);
    for (int i = 0; i < nparts; i++)
        assert_contains(eilc_error_text(&err), parts[i]);
    /* and the file is named in every line */
    const char *base = strrchr(path, '/') + 1;
    for (const char *p = eilc_error_text(&err); p; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        if (strncmp(p, path, strlen(path)) != 0)
            fail_msg("a line does not start with the file name %s:\n%s", base, eilc_error_text(&err));
    }
    eilc_error_free(&err);
}

static void test_good_file(void **state)
{
    eilc_config c;
    load_ok(&c, *state, NULL, 0);
    assert_true(c.ncases >= 1);
    eilc_config_free(&c);
}

/* The sorted *.yaml files of a directory, as full paths (NULL-terminated, malloc'd). */
static char **list_yaml(const char *dir, size_t *n)
{
    *n = 0;
    DIR *d = opendir(dir);
    if (!d)
        return NULL;
    size_t cap = 1024;
    char **names = calloc(cap + 1, sizeof *names);
    struct dirent *e;
    while (names && (e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".yaml") != 0)
            continue;
        if (*n == cap)
            break;
        size_t sz = strlen(dir) + len + 2;
        names[*n] = malloc(sz);
        snprintf(names[*n], sz, "%s/%s", dir, e->d_name);
        (*n)++;
    }
    closedir(d);
    for (size_t i = 1; i < *n; i++) /* insertion sort: a few dozen names */
        for (size_t j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char *t = names[j];
            names[j] = names[j - 1];
            names[j - 1] = t;
        }
    return names;
}

/* The rule files the brief asks for are all there. */
static void test_rule_files_present(void **state)
{
    (void)state;
    static const char *const required[] = {
        "unknown_key_near_miss", "duplicate_key", "wrong_type_string_for_number",
        "list_wrong_length", "nan_value", "negative_variance", "p0_nonpositive", "n_too_small",
        "fir_length_gt_n", "wu_lambda_zero", "unknown_solver", "unknown_plant_type", "empty_file",
        "not_a_mapping", "unclosed_bracket", "tab_indentation", "duplicate_case_names",
        "empty_cases", "non_integer_n", "number_too_large", "multiple_documents",
        "case_not_a_mapping", "null_value", "wrong_type_scalar_for_list",
        "wrong_type_list_for_scalar", "wrong_type_mapping_for_scalar", "integer_too_large",
        /* issue 6 */
        "lti_bu_rows_mismatch", "lti_a_not_square", "lti_ragged_row", "lti_cy_cols_mismatch",
        "lti_cz_cols_mismatch", "lti_g_rows_mismatch", "lti_br_cols_mismatch",
        "lti_dyu_cols_mismatch", "lti_dyr_rows_mismatch", "lti_dzu_rows_mismatch",
        "lti_dzr_cols_mismatch", "lti_process_cov_size", "lti_meas_cov_size", "lti_x0_length",
        "lti_estimator_q_size", "lti_p0_size", "lti_missing_a", "lti_missing_cy",
        "lti_matrix_flat_list", "lti_empty_matrix", "lti_dimension_too_large",
        "lti_cov_not_symmetric", "lti_negative_variance", "lti_cov_not_psd", "lti_r_not_pd",
        "lti_r_inherited_not_pd", "lti_p0_not_pd", "joint_key_under_lti", "lti_key_under_joint",
        "lti_estimator_on_joint", "joint_estimator_on_lti", "covariance_weighting_none",
        "covariance_weighting_oracle", "covariance_weighting_motor_only", "we_nonpositive",
        "we_not_pd", "wu_matrix_wrong_size", "wu_not_psd", "wu_matrix_lambda_zero",
        "amplitude_list_wrong_length", "reference_file_missing", "reference_file_too_few_rows",
        "reference_file_bad_number", "reference_file_with_amplitude", "model_unknown_key",
        "model_nu_mismatch", "model_inherited_mismatch",
        /* found by the prepare step (issues 10 and 15) */
        "lti_stationary_not_detectable", "reference_zero_error", "reference_file_zero_error",
        /* bounded inputs (issue 15) */
        "alias_expansion_too_large", "reference_file_not_regular", "reference_file_long_line"};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.yaml", BAD_DIR, required[i]);
        char *text = tu_read_file(path);
        if (!text)
            fail_msg("missing rule file %s", path);
        free(text);
    }
}

static int run_directory(const char *group, const char *dir, CMUnitTestFunction f)
{
    size_t n;
    char **paths = list_yaml(dir, &n);
    if (!paths || n == 0) {
        fprintf(stderr, "no *.yaml files in %s\n", dir);
        free(paths);
        return 1;
    }
    struct CMUnitTest *tests = calloc(n, sizeof *tests);
    for (size_t i = 0; i < n; i++) {
        tests[i].name = strrchr(paths[i], '/') + 1;
        tests[i].test_func = f;
        tests[i].initial_state = paths[i];
    }
    int failed = _cmocka_run_group_tests(group, tests, n, NULL, NULL);
    for (size_t i = 0; i < n; i++)
        free(paths[i]);
    free(paths);
    free(tests);
    return failed;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_match_spec),
        cmocka_unit_test(test_load_without_file_is_defaults),
        cmocka_unit_test(test_free_is_safe_and_reusable),
        cmocka_unit_test(test_enum_names),
        cmocka_unit_test(test_paper_yaml),
        cmocka_unit_test(test_empty_mapping_gives_defaults),
        cmocka_unit_test(test_full_yaml_every_key),
        cmocka_unit_test(test_anchors_and_aliases),
        cmocka_unit_test(test_inheritance_from_ilc),
        cmocka_unit_test(test_default_case_from_ilc),
        cmocka_unit_test(test_scalar_forms),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_unreadable_file),
        cmocka_unit_test(test_all_problems_reported_in_order),
        cmocka_unit_test(test_no_suggestion_for_far_keys),
        cmocka_unit_test(test_null_error_record),
        cmocka_unit_test(test_override_lambda_inherited),
        cmocka_unit_test(test_override_case_item_and_lists),
        cmocka_unit_test(test_override_creates_sections),
        cmocka_unit_test(test_override_collections),
        cmocka_unit_test(test_override_errors),
        cmocka_unit_test(test_override_weights_zero),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_config_hash),
        cmocka_unit_test(test_write_effective_io_error),
        cmocka_unit_test(test_rule_files_present),
        cmocka_unit_test(test_lti_plant_matrices),
        cmocka_unit_test(test_lti_covariances),
        cmocka_unit_test(test_lti_model_section),
        cmocka_unit_test(test_joint_model_section),
        cmocka_unit_test(test_lti_estimator_none),
        cmocka_unit_test(test_weight_matrices),
        cmocka_unit_test(test_amplitude_list),
        cmocka_unit_test(test_reference_file),
        cmocka_unit_test(test_lti_round_trip),
        cmocka_unit_test(test_joint_round_trip_new_keys),
    };
    int failed = cmocka_run_group_tests_name("config", tests, NULL, NULL);
    failed += run_directory("config_bad_files", BAD_DIR, test_bad_file);
    failed += run_directory("config_good_files", GOOD_DIR, test_good_file);
    return failed;
}
