/* The frequency view of the learning laws on an LTI SISO model (frequency.h). */
#include "ilc/frequency.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include "base/csv.h"
#include "ilc/qfilter.h"
#include "math/linalg.h"

#define PI 3.14159265358979323846264338327950288

eilc_status eilc_frequency_grid(long N, double Ts, int M, double *omega, eilc_error *err)
{
    if (!(Ts > 0.0) || !isfinite(Ts))
        return eilc_error_set(err, EILC_ERR_CONFIG, "the frequency view needs Ts > 0 (Ts = %g)",
                              Ts);
    if (N < 3)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "the frequency view needs N >= 3 samples (N = %ld): its band "
                              "2 pi / (N Ts) .. pi / Ts is empty otherwise",
                              N);
    if (M < 2)
        return eilc_error_set(err, EILC_ERR_USAGE,
                              "the frequency view needs at least 2 frequency points (M = %d)", M);
    /* omega_i = om0 (om1 / om0)^(i / (M-1)), om0 = 2 pi / (N Ts), om1 = pi / Ts */
    const double w0 = 2.0 * PI / ((double)N * Ts), w1 = PI / Ts;
    for (int i = 0; i < M; i++)
        omega[i] = w0 * pow(w1 / w0, (double)i / (double)(M - 1));
    omega[0] = w0;
    omega[M - 1] = w1;
    return EILC_OK;
}

/* Q and L of a law (frequency.h) with error weight w at omega, wTs = omega Ts [rad],
 * G = G(omega). */
static void law_response(const eilc_law_settings *s, double w, double complex G, double wTs,
                         double *Q, double complex *L)
{
    const double G2 = creal(G) * creal(G) + cimag(G) * cimag(G);
    switch (s->type) {
    case EILC_LAW_NORM_OPTIMAL: {
        const double Wu = s->norm_optimal.Wu[0], lambda = s->norm_optimal.lambda;
        /* Q = (w|G|^2 + lambda) / (w|G|^2 + Wu + lambda), L = w conj(G) / (w|G|^2 + lambda) */
        *Q = (w * G2 + lambda) / (w * G2 + Wu + lambda);
        *L = w * conj(G) / (w * G2 + lambda);
        break;
    }
    case EILC_LAW_PD: {
        const double kp = eilc_law_gain_at(&s->pd.kp, 0, 0), kd = eilc_law_gain_at(&s->pd.kd, 0, 0);
        /* L = (kp + kd (1 - z^-1)) z^d: e(t+d) is z^d E(z); z^-1 = e^{-j wTs}, z^d = e^{j d wTs} */
        *Q = 1.0;
        *L = (kp + kd * (1.0 - cexp(-I * wTs))) * cexp(I * (wTs * (double)s->pd.lead));
        break;
    }
    case EILC_LAW_GRADIENT:
    default:
        /* T'W e at omega: the adjoint of G is conj(G) */
        *Q = 1.0;
        *L = eilc_law_gain_at(&s->gradient.beta, 0, 0) * w * conj(G);
        break;
    }
}

eilc_status eilc_frequency_view(const eilc_ltv *sys, double Ts, const eilc_frequency_case *cases,
                                int ncases, int M, eilc_frequency_point *points,
                                eilc_frequency_summary *summary, eilc_error *err)
{
    if (sys->nu != 1 || sys->nz != 1)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "the frequency view needs one ILC input and one controlled output "
                              "(nu = nz = 1); this plant has nu = %d, nz = %d",
                              sys->nu, sys->nz);
    if (eilc_ltv_A_varies(sys) || sys->sB != 0 || sys->sC != 0 || (sys->D && sys->sD != 0))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "the frequency view needs a time-invariant model (an LTI plant): "
                              "this lifted system changes over the trial");
    int bad = 0;
    for (int c = 0; c < ncases; c++) {
        if (eilc_law_check(cases[c].law, 1, 1, err) != EILC_OK)
            bad++;
        if (!(cases[c].w > 0.0) || !isfinite(cases[c].w)) {
            eilc_error_set(err, EILC_ERR_CONFIG,
                           "case '%s': the error weight w = %g of the frequency view must be "
                           "> 0 and finite",
                           cases[c].name, cases[c].w);
            bad++;
        }
    }
    if (bad)
        return EILC_ERR_CONFIG;
    double *omega = malloc(sizeof(double) * (size_t)(M > 0 ? M : 1));
    if (!omega)
        return EILC_ERR_NOMEM;
    eilc_status st = eilc_frequency_grid(sys->N, Ts, M, omega, err);
    if (st != EILC_OK) {
        free(omega);
        return st;
    }
    const int n = sys->n;
    const size_t sn = (size_t)n;
    double complex *Z = malloc(sizeof(double complex) * (sn * sn + sn));
    int *ipiv = malloc(sizeof(int) * (sn ? sn : 1));
    if (!Z || !ipiv) {
        free(omega);
        free(Z);
        free(ipiv);
        return EILC_ERR_NOMEM;
    }
    double complex *x = Z + sn * sn;

    for (int i = 0; i < M && st == EILC_OK; i++) {
        const double om = omega[i];
        const double complex z = cexp(I * om * Ts);
        /* G = Cz x + Dzu with (z I - A) x = Bu (LU with pivoting, zgesv) */
        for (int j = 0; j < n; j++) {
            for (int r = 0; r < n; r++)
                Z[(size_t)j * sn + (size_t)r] = (r == j ? z : 0.0) - EILC_AT(sys->A, n, r, j);
            x[j] = sys->B[j];
        }
        st = eilc_zgesv(n, 1, Z, n, ipiv, x, n);
        if (st != EILC_OK) {
            if (st == EILC_STATUS_SINGULAR)
                eilc_error_set(err, st,
                               "the frequency view: e^{j omega Ts} I - A is singular at omega = "
                               "%g rad/s (A has an eigenvalue on the unit circle there)",
                               om);
            break;
        }
        double complex G = sys->D ? sys->D[0] : 0.0;
        for (int j = 0; j < n; j++)
            G += sys->C[j] * x[j];

        for (int c = 0; c < ncases; c++) {
            const eilc_law_settings *s = cases[c].law;
            double Q;
            double complex L;
            law_response(s, cases[c].w, G, om * Ts, &Q, &L);
            if (s->q_filter.enabled)
                Q *= eilc_qfilter_response(eilc_qfilter_pole(s->q_filter.cutoff, Ts), om, Ts);
            /* conv = |Q (1 - L G)|, e_inf = |(1 - Q) / (1 - Q + Q L G)|,
             * delta_max = (1 - conv) / |Q L G| */
            const double complex QLG = Q * L * G;
            eilc_frequency_point *pt = &points[(size_t)c * (size_t)M + (size_t)i];
            pt->omega = om;
            pt->G_mag = cabs(G);
            pt->G_phase_deg = carg(G) * (180.0 / PI);
            pt->Q_mag = fabs(Q);
            pt->L_mag = cabs(L);
            pt->conv = cabs(Q - QLG);
            pt->e_inf = cabs((1.0 - Q) / (1.0 - Q + QLG));
            pt->delta_max = (1.0 - pt->conv) / cabs(QLG);
            const double v[] = {pt->G_mag, pt->G_phase_deg, pt->Q_mag, pt->L_mag,
                                pt->conv,  pt->e_inf,       pt->delta_max};
            const char *const names[] = {"G_mag", "G_phase_deg", "Q_mag",    "L_mag",
                                         "conv",  "e_inf",       "delta_max"};
            for (int k = 0; k < 7 && st == EILC_OK; k++)
                if (!isfinite(v[k]))
                    st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                                        "case '%s' (%s law): %s = %g at omega = %g rad/s "
                                        "(|G| = %g, |Q L G| = %g: a law that does not learn "
                                        "there?)",
                                        cases[c].name, eilc_law_name(s->type), names[k], v[k], om,
                                        pt->G_mag, cabs(QLG));
            if (st != EILC_OK)
                break;
        }
    }
    free(Z);
    free(ipiv);
    free(omega);
    if (st != EILC_OK || !summary)
        return st;

    /* the summaries: the largest conv and where, the band where delta_max < 1 */
    for (int c = 0; c < ncases; c++) {
        const eilc_frequency_point *p = points + (size_t)c * (size_t)M;
        eilc_frequency_summary *sm = &summary[c];
        int first = -1, last = -1;
        sm->conv_max = p[0].conv;
        sm->conv_max_omega = p[0].omega;
        sm->band_points = 0;
        for (int i = 0; i < M; i++) {
            if (p[i].conv > sm->conv_max) {
                sm->conv_max = p[i].conv;
                sm->conv_max_omega = p[i].omega;
            }
            if (p[i].delta_max < 1.0) {
                if (first < 0)
                    first = i;
                last = i;
                sm->band_points++;
            }
        }
        sm->monotone = sm->conv_max < 1.0;
        sm->band_lo = first >= 0 ? p[first].omega : 0.0;
        sm->band_hi = first >= 0 ? p[last].omega : 0.0;
        sm->band_contiguous = first < 0 || sm->band_points == last - first + 1;
    }
    return EILC_OK;
}

eilc_status eilc_frequency_write_csv(FILE *f, const eilc_frequency_case *cases, int ncases, int M,
                                     const eilc_frequency_point *points, eilc_error *err)
{
    fputs("case,omega,G_mag,G_phase_deg,Q_mag,L_mag,conv,e_inf,delta_max\n", f);
    for (int c = 0; c < ncases; c++)
        for (int i = 0; i < M; i++) {
            const eilc_frequency_point *p = &points[(size_t)c * (size_t)M + (size_t)i];
            eilc_csv_write_field(f, cases[c].name);
            fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p->omega, p->G_mag,
                    p->G_phase_deg, p->Q_mag, p->L_mag, p->conv, p->e_inf, p->delta_max);
        }
    if (ferror(f))
        return eilc_error_set(err, EILC_ERR_IO, "writing the frequency view failed");
    return EILC_OK;
}
