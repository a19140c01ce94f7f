/* The frequency view of the learning laws (ilc/frequency.h):
 * - closed forms on a first-order plant G = b / (z - a): |G|, arg G, and for norm_optimal
 *   conv = lambda / (w|G|^2 + Wu + lambda), e_inf = Wu / (Wu + w|G|^2),
 *   delta_max = 1 + Wu / (w|G|^2) (1e-13 relative); the summaries recomputed from the points;
 * - the whole view against tests/reference/ref_frequency.py, an independent numpy evaluation of
 *   the formulas from the same matrices (1e-10 relative);
 * - for long trials the lifted contraction factor, the largest singular value of the iteration
 *   matrix Q (I - L T) built column by column from the laws themselves, approaches the view's
 *   largest conv: N = 400, M = 200, within 1e-4 relative for pd and 1e-5 for norm_optimal and
 *   gradient (measured 1.4e-5, 4.3e-5, 7e-7, 1.7e-8, 9e-8), and closer than at N = 200;
 * - the errors: MIMO, a time-varying system, M < 2, N < 3, w <= 0, a law that does not learn;
 * - tools/plot_frequency.py draws a view (a PNG) and refuses a bad CSV (exit 2). */
#include "testutil.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/frequency.h"
#include "ilc/law.h"
#include "ilc/lifted.h"
#include "ilc/qfilter.h"
#include "math/linalg.h"

#define PI 3.14159265358979323846

/* An LTI SISO model as the constant lifted system (strides 0), D NULL when d is 0. */
static eilc_ltv lti(long N, int n, const double *A, const double *B, const double *C,
                    const double *D)
{
    return (eilc_ltv){.N = N, .n = n, .nu = 1, .nz = 1, .A = A, .B = B, .C = C,
                      .D = D && *D != 0.0 ? D : NULL};
}

/* The two plants of the contraction test (Ts = 0.01 s): a biproper one with its zeros 0.778,
 * 0.572 and poles 0.875 +- 0.097j (minimum phase: T is invertible, and its singular values
 * fill the range of |G|), and a strictly proper one (CB = 0.05, poles 0.925 +- 0.076j). */
static const double Ab[4] = {0.9, -0.1, 0.1, 0.85}, Bb[2] = {0.0, 1.0}, Cb[2] = {0.3, 0.4},
                    Db = 1.0;
static const double As[4] = {0.95, -0.08, 0.08, 0.9}, Bs[2] = {0.0, 0.1}, Cs[2] = {1.0, 0.5},
                    Ds = 0.0;
static const double TS = 0.01;

/* A law's defaults with Wu in a slot of its own (the settings point at it). */
static eilc_law_settings law_of(eilc_law_type t)
{
    static double pool[64];
    static int next;
    eilc_law_settings s;
    eilc_law_defaults(&s, 1, &pool[next++ % 64]);
    s.type = t;
    return s;
}

/* The settings' Wu, to set (a scalar plant: its one entry). */
static double *wu(eilc_law_settings *s)
{
    return (double *)s->norm_optimal.Wu;
}

/* ------------------------------------------------------------------------------------------ */

static void test_closed_forms_first_order(void **state)
{
    (void)state;
    const double a = 0.8, b = 0.5, Ts = 0.02, w = 3.0;
    const long N = 150;
    const int M = 60;
    eilc_ltv sys = lti(N, 1, &a, &(double){1.0}, &b, NULL);
    eilc_law_settings no = law_of(EILC_LAW_NORM_OPTIMAL), pd = law_of(EILC_LAW_PD);
    wu(&no)[0] = 0.2;
    no.norm_optimal.lambda = 0.5;
    pd.pd.kp = eilc_law_gain_scalar(0.6);
    pd.pd.kd = eilc_law_gain_scalar(0.25);
    pd.pd.lead = 2;
    eilc_law_settings pdq = pd;
    pdq.q_filter.enabled = true;
    pdq.q_filter.cutoff = 4.0;
    const eilc_frequency_case cases[] = {{"no", &no, w}, {"pd", &pd, 1.0}, {"pdq", &pdq, 1.0}};
    eilc_frequency_point *pts = malloc(sizeof *pts * 3 * M);
    eilc_frequency_summary sm[3];
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_frequency_view(&sys, Ts, cases, 3, M, pts, sm, &err), EILC_OK);
    const double om0 = 2 * PI / (N * Ts), om1 = PI / Ts;
    for (int i = 0; i < M; i++) {
        const double om = om0 * pow(om1 / om0, (double)i / (M - 1)), th = om * Ts;
        /* G = b / (e^{j th} - a): |G|^2 = b^2 / (1 - 2 a cos th + a^2),
         * arg G = -atan2(sin th, cos th - a) */
        const double G2 = b * b / (1 - 2 * a * cos(th) + a * a);
        const double arg = -atan2(sin(th), cos(th) - a) * 180 / PI;
        const double Wu = 0.2, lam = 0.5, D = w * G2 + Wu + lam;
        const eilc_frequency_point *p = &pts[i], *q = &pts[M + i], *f = &pts[2 * M + i];
        assert_close(p->omega, om, 1e-14);
        assert_close(p->G_mag, sqrt(G2), 1e-13);
        assert_close(p->G_phase_deg, arg, 1e-13);
        assert_close(p->Q_mag, (w * G2 + lam) / D, 1e-13);
        assert_close(p->L_mag, w * sqrt(G2) / (w * G2 + lam), 1e-13);
        assert_close(p->conv, lam / D, 1e-13);
        assert_close(p->e_inf, Wu / (Wu + w * G2), 1e-13);
        assert_close(p->delta_max, 1 + Wu / (w * G2), 1e-13);
        /* pd: |L| = |kp + kd (1 - e^{-j th})| (the lead only turns it), Q = 1, e_inf = 0 */
        const double re = 0.6 + 0.25 * (1 - cos(th)), im = 0.25 * sin(th);
        assert_close(q->L_mag, sqrt(re * re + im * im), 1e-13);
        assert_true(q->Q_mag == 1.0 && q->e_inf == 0.0);
        /* with the Q filter: Q is its response */
        assert_close(f->Q_mag, eilc_qfilter_response(eilc_qfilter_pole(4.0, Ts), om, Ts), 1e-15);
        assert_close(f->L_mag, q->L_mag, 1e-15);
    }
    /* pts[0] and pts[M-1] are the grid's ends exactly */
    assert_true(pts[0].omega == om0 && pts[M - 1].omega == om1);
    /* the summaries, recomputed from the points */
    for (int c = 0; c < 3; c++) {
        double cmax = -1, at = 0, lo = 0, hi = 0;
        int count = 0, first = -1, last = -1;
        for (int i = 0; i < M; i++) {
            const eilc_frequency_point *p = &pts[c * M + i];
            if (p->conv > cmax) {
                cmax = p->conv;
                at = p->omega;
            }
            if (p->delta_max < 1) {
                count++;
                if (first < 0) {
                    first = i;
                    lo = p->omega;
                }
                last = i;
                hi = p->omega;
            }
        }
        assert_true(sm[c].conv_max == cmax && sm[c].conv_max_omega == at);
        assert_true(sm[c].monotone == (cmax < 1));
        assert_int_equal(sm[c].band_points, count);
        assert_true(sm[c].band_lo == lo && sm[c].band_hi == hi);
        assert_true(sm[c].band_contiguous == (count == 0 || count == last - first + 1));
    }
    /* norm_optimal: conv_max = lambda / (w min|G|^2 + Wu + lambda), at om1 (|G| falls); no
     * frequency with delta_max < 1 (delta_max = 1 + Wu / (w|G|^2)) */
    const double Gmin2 = b * b / ((1 + a) * (1 + a));
    assert_close(sm[0].conv_max, 0.5 / (w * Gmin2 + 0.7), 1e-13);
    assert_true(sm[0].conv_max_omega == om1 && sm[0].monotone);
    assert_int_equal(sm[0].band_points, 0);
    assert_true(sm[0].band_lo == 0 && sm[0].band_hi == 0 && sm[0].band_contiguous);
    /* pd here does not converge monotonically (conv > 1 somewhere), its band is not empty */
    assert_false(sm[1].monotone);
    assert_true(sm[1].band_points > 0);
    free(pts);
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */

/* The view against the numpy evaluation of tests/reference/ref_frequency.py. */
static void test_view_against_numpy(void **state)
{
    (void)state;
    const long N = 500;
    const int M = 120;
    const double Ts = 0.005;
    /* a third-order plant with feedthrough: a resonance and a real pole */
    const double A[9] = {0.98, -0.2, 0.0, 0.05, 0.97, 0.0, 0.0, 0.1, 0.9};
    const double B[3] = {0.0, 0.2, 0.5}, C[3] = {1.0, 0.3, -0.4}, D = 0.05;
    eilc_ltv sys = lti(N, 3, A, B, C, &D);
    eilc_law_settings s[6];
    s[0] = law_of(EILC_LAW_NORM_OPTIMAL);
    wu(&s[0])[0] = 0.05;
    s[0].norm_optimal.lambda = 2.0;
    s[1] = s[0];
    s[1].q_filter = (eilc_qfilter_settings){.enabled = true, .cutoff = 8.0};
    s[2] = law_of(EILC_LAW_PD);
    s[2].pd.kp = eilc_law_gain_scalar(0.4);
    s[2].pd.kd = eilc_law_gain_scalar(1.5);
    s[2].pd.lead = 1;
    s[3] = s[2];
    s[3].pd.lead = 3;
    s[3].q_filter = (eilc_qfilter_settings){.enabled = true, .cutoff = 20.0};
    s[4] = law_of(EILC_LAW_GRADIENT);
    s[4].gradient.beta = eilc_law_gain_scalar(0.3);
    s[5] = law_of(EILC_LAW_PD);
    s[5].pd.kp = (eilc_law_gain){.rows = 1, .cols = 1, .M = {0.7}}; /* a 1 x 1 matrix */
    s[5].pd.lead = 0;
    const eilc_frequency_case cases[] = {{"no", &s[0], 1.0},        {"no, filtered", &s[1], 2.5},
                                         {"pd", &s[2], 1.0},        {"\"pd\" lead 3", &s[3], 1.0},
                                         {"gradient", &s[4], 0.7}, {"p", &s[5], 1.0}};
    const int nc = 6;
    eilc_frequency_point *pts = malloc(sizeof *pts * nc * M);
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_frequency_view(&sys, Ts, cases, nc, M, pts, NULL, &err), EILC_OK);

    const char *dir = tu_temp_dir();
    char csv[512], json[512], out[4096];
    snprintf(csv, sizeof csv, "%s/view.csv", dir);
    snprintf(json, sizeof json, "%s/problem.json", dir);
    FILE *f = fopen(csv, "w");
    assert_non_null(f);
    assert_int_equal(eilc_frequency_write_csv(f, cases, nc, M, pts, &err), EILC_OK);
    fclose(f);
    f = fopen(json, "w");
    assert_non_null(f);
    fprintf(f, "{\"Ts\": %.17g, \"N\": %ld, \"M\": %d, \"A\": [", Ts, N, M);
    for (int i = 0; i < 3; i++)
        fprintf(f, "%s[%.17g, %.17g, %.17g]", i ? ", " : "", A[i], A[3 + i], A[6 + i]);
    fprintf(f, "], \"Bu\": [%.17g, %.17g, %.17g], \"Cz\": [%.17g, %.17g, %.17g], \"Dzu\": %.17g,",
            B[0], B[1], B[2], C[0], C[1], C[2], D);
    fprintf(f, " \"cases\": [");
    const char *names[] = {"no", "no, filtered", "pd", "\\\"pd\\\" lead 3", "gradient", "p"};
    for (int c = 0; c < nc; c++) {
        const eilc_law_settings *l = cases[c].law;
        fprintf(f,
                "%s{\"name\": \"%s\", \"law\": \"%s\", \"w\": %.17g, \"Wu\": %.17g, "
                "\"lambda\": %.17g, \"kp\": %.17g, \"kd\": %.17g, \"lead\": %ld, \"beta\": %.17g, "
                "\"cutoff\": %.17g}",
                c ? ", " : "", names[c], eilc_law_name(l->type), cases[c].w, l->norm_optimal.Wu[0],
                l->norm_optimal.lambda, eilc_law_gain_at(&l->pd.kp, 0, 0),
                eilc_law_gain_at(&l->pd.kd, 0, 0), l->pd.lead,
                eilc_law_gain_at(&l->gradient.beta, 0, 0),
                l->q_filter.enabled ? l->q_filter.cutoff : 0.0);
    }
    fprintf(f, "]}\n");
    fclose(f);
    int rc = tu_run(out, sizeof out,
                    "py=$(%s/tools/python.sh) && \"$py\" %s/reference/ref_frequency.py %s %s "
                    "--rtol 1e-10",
                    EILC_SOURCE_DIR, EILC_TEST_DATA_DIR, json, csv);
    print_message("%s", out);
    if (rc != 0)
        fail_msg("ref_frequency.py: exit %d: %s", rc, out);
    /* the comparison can fail: a view with one number changed is refused */
    f = fopen(csv, "w");
    pts[3 * M + 50].conv *= 1 + 1e-8;
    assert_int_equal(eilc_frequency_write_csv(f, cases, nc, M, pts, &err), EILC_OK);
    fclose(f);
    rc = tu_run(out, sizeof out,
                "py=$(%s/tools/python.sh) && \"$py\" %s/reference/ref_frequency.py %s %s "
                "--rtol 1e-10",
                EILC_SOURCE_DIR, EILC_TEST_DATA_DIR, json, csv);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "case '\"pd\" lead 3', conv"));
    free(pts);
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */

/* The iteration matrix of a law on sys with error weight factors U (r = 0, e_k = -T u_k): its
 * column j is the law's u_{k+1} for u_k = the j-th unit vector. */
static double *iteration_matrix(const eilc_ltv *sys, const eilc_law_settings *s, const double *U)
{
    const long N = sys->N;
    eilc_law_dims d = {.N = N, .n = sys->n, .nu = 1, .nz = 1, .has_d = sys->D != NULL,
                       .lifted = s->solver == EILC_SOLVER_LIFTED,
                       .riccati = s->solver == EILC_SOLVER_RICCATI, .constant = true};
    void *ws = NULL;
    assert_int_equal(eilc_law_ops_of(s->type)->create(&d, &ws), EILC_OK);
    double *Mx = malloc(sizeof(double) * N * N), *u = calloc(N, sizeof(double));
    double *e = malloc(sizeof(double) * N), work[16];
    assert_true(sys->n <= 8);
    for (long j = 0; j < N; j++) {
        u[j] = 1.0;
        eilc_ltv_simulate(sys, u, e, work);
        for (long t = 0; t < N; t++)
            e[t] = -e[t];
        eilc_law_problem p = {.sys = sys, .U = U, .e = e, .u = u, .Ts = TS, .tag = 0,
                              .constant = true};
        eilc_error err = EILC_ERROR_INIT;
        if (eilc_law_update(ws, s, &p, Mx + j * N, &err) != EILC_OK)
            fail_msg("column %ld: %s", j, eilc_error_text(&err));
        u[j] = 0.0;
    }
    eilc_law_ops_of(s->type)->destroy(ws);
    free(u);
    free(e);
    return Mx;
}

/* The largest singular value of the leading n x n block of Mx (ld N). */
static double sigma_max(const double *Mx, long N, long n)
{
    double *a = malloc(sizeof(double) * n * n), *sv = malloc(sizeof(double) * n);
    double *superb = malloc(sizeof(double) * n);
    for (long j = 0; j < n; j++)
        memcpy(a + j * n, Mx + j * N, sizeof(double) * n);
    assert_int_equal(LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', (int)n, (int)n, a, (int)n, sv, NULL,
                                    1, NULL, 1, superb),
                     0);
    double s = sv[0];
    free(a);
    free(sv);
    free(superb);
    return s;
}

/* The view's largest conv of one case. */
static double view_conv_max(const eilc_ltv *sys, const eilc_law_settings *s, double w)
{
    const int M = EILC_FREQUENCY_POINTS_DEFAULT;
    eilc_frequency_point *pts = malloc(sizeof *pts * M);
    eilc_frequency_summary sm;
    const eilc_frequency_case c = {"c", s, w};
    assert_int_equal(eilc_frequency_view(sys, TS, &c, 1, M, pts, &sm, NULL), EILC_OK);
    free(pts);
    return sm.conv_max;
}

/* |sigma_max - conv_max| / conv_max for one law at trial length N. full: the whole matrix, else
 * without the last input, which a strictly proper plant never lets reach z. */
static double contraction_gap(const double *A, const double *B, const double *C,
                              const double *D, long N, const eilc_law_settings *s, double w,
                              bool full, double *sigma_out, double *conv_out)
{
    eilc_ltv sys = lti(N, 2, A, B, C, D);
    double *U = malloc(sizeof(double) * N);
    for (long t = 0; t < N; t++)
        U[t] = sqrt(w); /* identity weights We = w */
    double *Mx = iteration_matrix(&sys, s, U);
    const double sg = sigma_max(Mx, N, full ? N : N - 1), cv = view_conv_max(&sys, s, w);
    if (!full) {
        /* the last input: u(N-1) never reaches z (T's last column is 0), so its column of
         * Q (I - L T) is that of Q: the norm-optimal law shrinks it by lambda / (Wu + lambda),
         * pd leaves it (the eigenvalue 1) */
        double full_sigma = sigma_max(Mx, N, N);
        if (s->type == EILC_LAW_NORM_OPTIMAL) {
            const double l = s->norm_optimal.lambda, Wu = s->norm_optimal.Wu[0];
            assert_close(Mx[(N - 1) * N + N - 1], l / (Wu + l), 1e-12);
            assert_close(full_sigma, l / (Wu + l), 1e-12);
        } else {
            assert_close(Mx[(N - 1) * N + N - 1], 1.0, 1e-15);
            assert_true(full_sigma > 1.0);
        }
    }
    free(Mx);
    free(U);
    if (sigma_out)
        *sigma_out = sg;
    if (conv_out)
        *conv_out = cv;
    return fabs(sg - cv) / cv;
}

static void test_lifted_contraction_approaches_conv(void **state)
{
    (void)state;
    const long N = 400;
    typedef struct {
        const char *what;
        const double *A, *B, *C, *D;
        eilc_law_settings s;
        double w, tol;
        bool full;
    } kase;
    kase k[5];
    k[0] = (kase){"pd kp 0.3, lead 0, biproper", Ab, Bb, Cb, &Db,
                          law_of(EILC_LAW_PD), 1.0, 1e-4, true};
    k[0].s.pd.kp = eilc_law_gain_scalar(0.3);
    k[0].s.pd.lead = 0;
    k[1] = (kase){"pd kp 0.5 kd 0.5, lead 1, strictly proper", As, Bs, Cs, &Ds,
                          law_of(EILC_LAW_PD), 1.0, 1e-4, false};
    k[1].s.pd.kp = eilc_law_gain_scalar(0.5);
    k[1].s.pd.kd = eilc_law_gain_scalar(0.5);
    k[2] = (kase){"norm_optimal w 2 Wu 0.1 lambda 1, lifted, biproper", Ab, Bb, Cb, &Db,
                          law_of(EILC_LAW_NORM_OPTIMAL), 2.0, 1e-5, true};
    k[3] = (kase){"norm_optimal w 2 Wu 0.1 lambda 1, riccati, strictly proper", As, Bs,
                          Cs, &Ds, law_of(EILC_LAW_NORM_OPTIMAL), 2.0, 1e-5, false};
    k[3].s.solver = EILC_SOLVER_RICCATI;
    k[4] = (kase){"gradient beta 0.05 w 2, riccati, biproper", Ab, Bb, Cb, &Db,
                          law_of(EILC_LAW_GRADIENT), 2.0, 1e-5, true};
    k[4].s.gradient.beta = eilc_law_gain_scalar(0.05);
    k[4].s.solver = EILC_SOLVER_RICCATI;
    for (int i = 0; i < 5; i++) {
        double sg, cv, sg2, cv2;
        double gap = contraction_gap(k[i].A, k[i].B, k[i].C, k[i].D, N, &k[i].s, k[i].w,
                                     k[i].full, &sg, &cv);
        double gap2 = contraction_gap(k[i].A, k[i].B, k[i].C, k[i].D, N / 2, &k[i].s, k[i].w,
                                      k[i].full, &sg2, &cv2);
        print_message("%s: N = %ld sigma_max %.10f, conv_max %.10f, gap %.2e (N = %ld: %.2e)\n",
                      k[i].what, N, sg, cv, gap, N / 2, gap2);
        if (!(gap < k[i].tol))
            fail_msg("%s: sigma_max %.12g vs conv_max %.12g: %.3g > %.0e", k[i].what, sg, cv, gap,
                     k[i].tol);
        assert_true(gap < gap2);
    }
}

/* ------------------------------------------------------------------------------------------ */

static void test_view_errors(void **state)
{
    (void)state;
    const int M = 10;
    eilc_frequency_point pts[20];
    eilc_law_settings no = law_of(EILC_LAW_NORM_OPTIMAL), pd = law_of(EILC_LAW_PD);
    eilc_frequency_case c = {"c", &no, 1.0};
    eilc_error err = EILC_ERROR_INIT;
    eilc_ltv sys = lti(100, 2, Ab, Bb, Cb, &Db);

    eilc_ltv mimo = sys;
    mimo.nu = 2;
    assert_int_equal(eilc_frequency_view(&mimo, TS, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "nu = nz = 1); this plant has nu = 2, nz = 1"));
    eilc_error_clear(&err);
    eilc_ltv tv = sys;
    tv.sA = 4;
    assert_int_equal(eilc_frequency_view(&tv, TS, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "time-invariant"));
    eilc_error_clear(&err);
    assert_int_equal(eilc_frequency_view(&sys, TS, &c, 1, 1, pts, NULL, &err), EILC_ERR_USAGE);
    eilc_error_clear(&err);
    eilc_ltv shrt = sys;
    shrt.N = 2;
    assert_int_equal(eilc_frequency_view(&shrt, TS, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    eilc_error_clear(&err);
    assert_int_equal(eilc_frequency_view(&sys, 0.0, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    eilc_error_clear(&err);
    c.w = 0;
    assert_int_equal(eilc_frequency_view(&sys, TS, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "error weight w = 0"));
    eilc_error_clear(&err);
    /* a law that fails its check: its own message */
    c.w = 1;
    no.norm_optimal.lambda = -2;
    assert_int_equal(eilc_frequency_view(&sys, TS, &c, 1, M, pts, NULL, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "lambda = -2"));
    eilc_error_clear(&err);
    /* pd with kp = kd = 0 does not learn: e_inf = 0 / 0 (and delta_max = 1 / 0) is refused */
    c.law = &pd;
    assert_int_equal(eilc_frequency_view(&sys, TS, &c, 1, M, pts, NULL, &err),
                     EILC_STATUS_NONFINITE);
    assert_non_null(strstr(eilc_error_text(&err), "case 'c' (pd law): e_inf = "));
    assert_non_null(strstr(eilc_error_text(&err), "|Q L G| = 0: a law that does not learn"));
    eilc_error_free(&err);
}

/* tools/plot_frequency.py: a view drawn, a bad CSV refused. */
static void test_plot_script(void **state)
{
    (void)state;
    const int M = 80;
    eilc_ltv sys = lti(300, 2, As, Bs, Cs, &Ds);
    eilc_law_settings no = law_of(EILC_LAW_NORM_OPTIMAL), pd = law_of(EILC_LAW_PD);
    pd.pd.kp = eilc_law_gain_scalar(0.5);
    pd.pd.kd = eilc_law_gain_scalar(0.5);
    pd.q_filter = (eilc_qfilter_settings){.enabled = true, .cutoff = 5};
    const eilc_frequency_case cases[] = {{"norm_optimal", &no, 1.0}, {"pd, Q 5 Hz", &pd, 1.0}};
    eilc_frequency_point *pts = malloc(sizeof *pts * 2 * M);
    assert_int_equal(eilc_frequency_view(&sys, TS, cases, 2, M, pts, NULL, NULL), EILC_OK);
    const char *dir = tu_temp_dir();
    char csv[512], png[512], bad[512], out[4096];
    snprintf(csv, sizeof csv, "%s/view.csv", dir);
    snprintf(png, sizeof png, "%s/view.png", dir);
    snprintf(bad, sizeof bad, "%s/bad.csv", dir);
    FILE *f = fopen(csv, "w");
    assert_int_equal(eilc_frequency_write_csv(f, cases, 2, M, pts, NULL), EILC_OK);
    fclose(f);
    int rc = tu_run(out, sizeof out,
                    "py=$(%s/tools/python.sh) && \"$py\" %s/tools/plot_frequency.py %s -o %s",
                    EILC_SOURCE_DIR, EILC_SOURCE_DIR, csv, png);
    if (rc != 0)
        fail_msg("plot_frequency.py: exit %d: %s", rc, out);
    assert_non_null(strstr(out, "wrote"));
    char *img = tu_read_file(png);
    assert_non_null(img);
    assert_memory_equal(img, "\x89PNG", 4);
    free(img);
    f = fopen(bad, "w");
    fputs("case,omega,G_mag\nx,1,2\n", f);
    fclose(f);
    rc = tu_run(out, sizeof out,
                "py=$(%s/tools/python.sh) && \"$py\" %s/tools/plot_frequency.py %s -o %s.png",
                EILC_SOURCE_DIR, EILC_SOURCE_DIR, bad, bad);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "header is"));
    free(pts);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_forms_first_order),
        cmocka_unit_test(test_view_against_numpy),
        cmocka_unit_test(test_lifted_contraction_approaches_conv),
        cmocka_unit_test(test_view_errors),
        cmocka_unit_test(test_plot_script),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
