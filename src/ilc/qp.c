/* The constrained ILC update's problem: settings, bounds, and the check of an answer (qp.h). */
#include "ilc/qp.h"

#include <math.h>
#include <string.h>

#include "ilc/qp_ipm.h"
#include "math/linalg.h"

const char *const eilc_qp_bound_names[5] = {"u_min", "u_max", "du_max", "z_min", "z_max"};

void eilc_qp_settings_default(eilc_qp_settings *set)
{
    *set = (eilc_qp_settings){.max_iter = 60,
                              .tol = 1e-12,
                              .tol_feas = 1e-9,
                              .tol_stat = 1e-9,
                              .tol_gap = 1e-9,
                              .tol_active = 1e-7,
                              .polish = true,
                              .tol_polish = 1e-6,
                              .unconstrained_first = true};
}

long eilc_qp_rows(long N, int nu, int nz)
{
    return N * (2 * (long)nu + (long)nz);
}

bool eilc_qp_bounds_any(const eilc_qp_bounds *b, int nu, int nz)
{
    for (int l = 0; l < nu; l++)
        if ((b->u_min && isfinite(b->u_min[l])) || (b->u_max && isfinite(b->u_max[l])) ||
            (b->du_max && isfinite(b->du_max[l])))
            return true;
    for (int i = 0; i < nz; i++)
        if ((b->z_min && isfinite(b->z_min[i])) || (b->z_max && isfinite(b->z_max[i])))
            return true;
    return false;
}

/* One pair of bounds lo <= hi: neither NaN, lo < +inf, hi > -inf, lo <= hi. */
static int check_pair(const double *lo, const double *hi, int k, const char *nlo, const char *nhi,
                      eilc_error *err)
{
    int bad = 0;
    double a = lo ? lo[k] : -INFINITY, b = hi ? hi[k] : INFINITY;
    if (isnan(a) || isnan(b)) {
        eilc_error_set(err, EILC_ERR_CONFIG, "%s[%d] is NaN (an absent bound is -inf/inf or omitted)",
                       isnan(a) ? nlo : nhi, k);
        return 1;
    }
    if (a == INFINITY) {
        eilc_error_set(err, EILC_ERR_CONFIG, "%s[%d] = inf: no value could meet it", nlo, k);
        bad = 1;
    }
    if (b == -INFINITY) {
        eilc_error_set(err, EILC_ERR_CONFIG, "%s[%d] = -inf: no value could meet it", nhi, k);
        bad = 1;
    }
    if (!bad && a > b) {
        eilc_error_set(err, EILC_ERR_CONFIG, "%s[%d] = %.17g is above %s[%d] = %.17g", nlo, k, a,
                       nhi, k, b);
        bad = 1;
    }
    return bad;
}

eilc_status eilc_qp_bounds_check(const eilc_qp_bounds *b, int nu, int nz, eilc_error *err)
{
    int bad = 0;
    bool rate = false;
    for (int l = 0; l < nu; l++) {
        bad += check_pair(b->u_min, b->u_max, l, "u_min", "u_max", err);
        if (b->du_max) {
            double r = b->du_max[l];
            if (!(r >= 0.0)) {
                eilc_error_set(err, EILC_ERR_CONFIG, "du_max[%d] = %.17g: a rate bound is >= 0", l,
                               r);
                bad++;
            } else if (isfinite(r)) {
                rate = true;
            }
        }
    }
    for (int i = 0; i < nz; i++)
        bad += check_pair(b->z_min, b->z_max, i, "z_min", "z_max", err);
    if (rate && !(b->Ts > 0.0 && isfinite(b->Ts))) {
        eilc_error_set(err, EILC_ERR_CONFIG,
                       "du_max is a rate per second: it needs the sample time Ts > 0 (Ts = %g)",
                       b->Ts);
        bad++;
    }
    return bad ? EILC_ERR_CONFIG : EILC_OK;
}

size_t eilc_qp_check_work_size(long N, int n, int nu, int nz)
{
    const size_t sN = (size_t)N;
    return 3 * sN * (size_t)nu + 3 * sN * (size_t)nz + 2 * (size_t)n;
}

void eilc_qp_weigh(const eilc_qp_problem *qp, long N, const double *x, double *out)
{
    const int nz = qp->sys->nz;
    const size_t b = (size_t)nz * (size_t)nz;
    double d[EILC_SMALL_MAX], ud[EILC_SMALL_MAX];
    if (nz == 1) { /* scalar output: W = U^2 */
        for (long t = 0; t < N; t++) {
            const double w = qp->U ? qp->U[t] * qp->U[t] : 1.0;
            out[t] = w * (x[t] - qp->e[t]);
        }
        return;
    }
    for (long t = 0; t < N; t++) {
        const size_t o = (size_t)t * (size_t)nz;
        for (int i = 0; i < nz; i++)
            d[i] = x[o + (size_t)i] - qp->e[o + (size_t)i];
        if (!qp->U) {
            memcpy(out + o, d, sizeof(double) * (size_t)nz);
            continue;
        }
        /* W(t) d = U'(U d), U upper triangular */
        const double *Ut = qp->U + (size_t)t * b;
        eilc_small_upper_mul(nz, 1, Ut, d, ud);
        for (int j = 0; j < nz; j++) {
            double s = 0.0;
            for (int k = 0; k <= j; k++)
                s += EILC_AT(Ut, nz, k, j) * ud[k];
            out[o + (size_t)j] = s;
        }
    }
}

void eilc_qp_adjoint(const eilc_ltv *sys, const double *a, double *g, double *lam)
{
    /* g = T'a for dz(t) = C xi + D v, xi(t+1) = A xi + B v: with lam(N) = 0, backwards
     *   g(t) = B(t)'lam(t+1) + D(t)'a(t),   lam(t) = A(t)'lam(t+1) + C(t)'a(t). */
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    double *l = lam, *ln = lam + n;
    memset(ln, 0, sizeof(double) * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *at = a + (size_t)t * (size_t)nz;
        double *gt = g + (size_t)t * (size_t)nu;
        for (int j = 0; j < nu; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(B, n, k, j) * ln[k];
            if (sys->D)
                for (int i = 0; i < nz; i++)
                    s += EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, j) * at[i];
            gt[j] = s;
        }
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, j) * ln[k];
            for (int i = 0; i < nz; i++)
                s += EILC_AT(C, nz, i, j) * at[i];
            l[j] = s;
        }
        double *sw = l;
        l = ln;
        ln = sw;
    }
}

/* The kind of a row: 0 input, 1 rate, 2 output; its sample and component (workspace of Nw). */
static void row_of(long r, long Nw, int nu, int nz, int *kind, long *t, int *comp)
{
    const long bu = Nw * nu;
    if (r < bu) {
        *kind = 0;
        *t = r / nu;
        *comp = (int)(r % nu);
    } else if (r < 2 * bu) {
        *kind = 1;
        *t = (r - bu) / nu;
        *comp = (int)((r - bu) % nu);
    } else {
        *kind = 2;
        *t = (r - 2 * bu) / nz;
        *comp = (int)((r - 2 * bu) % nz);
    }
}

/* The bound's name for a row kind and side (upper or lower). */
static const char *bound_name(int kind, bool upper)
{
    return kind == 0 ? eilc_qp_bound_names[upper ? 1 : 0]
                     : kind == 1 ? eilc_qp_bound_names[2] : eilc_qp_bound_names[upper ? 4 : 3];
}

/* Row r's bounds and value at the answer (unshifted): input u(t), rate u(t) - u(t-1), output
 * z_hat(t) + dz(t); rows without a bound get -/+inf. */
static void row_value(const eilc_qp_problem *qp, long r, long Nw, const double *un,
                      const double *tz, double *lo, double *hi, double *val)
{
    const eilc_qp_bounds *b = &qp->bounds;
    const int nu = qp->sys->nu, nz = qp->sys->nz;
    int kind, k;
    long t;
    row_of(r, Nw, nu, nz, &kind, &t, &k);
    *lo = -INFINITY;
    *hi = INFINITY;
    if (kind == 0) {
        *val = un[t * nu + k];
        if (b->u_min)
            *lo = b->u_min[k];
        if (b->u_max)
            *hi = b->u_max[k];
    } else if (kind == 1) {
        *val = t > 0 ? un[t * nu + k] - un[(t - 1) * nu + k] : 0.0;
        if (t > 0 && b->du_max && isfinite(b->du_max[k])) {
            *hi = b->du_max[k] * b->Ts;
            *lo = -*hi;
        }
    } else {
        *val = qp->zhat ? qp->zhat[t * nz + k] + tz[t * nz + k] : tz[t * nz + k];
        if (t > 0 && b->z_min)
            *lo = b->z_min[k];
        if (t > 0 && b->z_max)
            *hi = b->z_max[k];
    }
}

eilc_status eilc_qp_check(const eilc_qp_problem *qp, const double *u_next, const double *y,
                          const eilc_qp_settings *set, eilc_qp_info *info, double *work,
                          eilc_error *err)
{
    const eilc_ltv *sys = qp->sys;
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    const size_t Nu = (size_t)N * (size_t)nu, Nz = (size_t)N * (size_t)nz;
    const long nr = eilc_qp_rows(N, nu, nz);
    double *du = work, *g = du + Nu, *gy = g + Nu, *tz = gy + Nu, *af = tz + Nz, *yz = af + Nz;
    double *xi = yz + Nz;

    for (size_t i = 0; i < Nu; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the constrained update produced a non-finite u(t = %ld)",
                                  (long)(i / (size_t)nu));
    for (long r = 0; r < nr; r++)
        if (!isfinite(y[r]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the constrained update produced a non-finite multiplier");

    /* du = u_{k+1} - u_k, tz = T du (simulated) */
    for (size_t i = 0; i < Nu; i++)
        du[i] = u_next[i] - qp->u[i];
    eilc_ltv_simulate(sys, du, tz, xi);

    /* the scale of each kind's rows: max |value|, |finite bound| */
    double R[3] = {0.0, 0.0, 0.0};
    for (long r = 0; r < nr; r++) {
        double lo, hi, val;
        int kind, k;
        long t;
        row_of(r, N, nu, nz, &kind, &t, &k);
        row_value(qp, r, N, u_next, tz, &lo, &hi, &val);
        R[kind] = fmax(R[kind], fabs(val));
        if (isfinite(lo))
            R[kind] = fmax(R[kind], fabs(lo));
        if (isfinite(hi))
            R[kind] = fmax(R[kind], fabs(hi));
    }
    /* a rate is the difference of two inputs, rounded as they are: its rows' scale includes
     * the inputs' */
    R[1] = fmax(R[1], R[0]);
    for (int k = 0; k < 3; k++)
        if (!(R[k] > 0.0))
            R[k] = 1e-300;

    /* J(du) = 1/2 sum |U(e - T du)|^2 + 1/2 u'Wu u + 1/2 lambda |du|^2 */
    double J = 0.0;
    for (long t = 0; t < N; t++) {
        double d[EILC_SMALL_MAX], ud[EILC_SMALL_MAX];
        for (int i = 0; i < nz; i++)
            d[i] = qp->e[t * nz + i] - tz[t * nz + i];
        eilc_small_upper_mul(nz, 1, qp->U ? qp->U + (size_t)t * (size_t)nz * (size_t)nz : NULL,
                             d, ud);
        for (int i = 0; i < nz; i++)
            J += 0.5 * ud[i] * ud[i];
        const double *ut = u_next + (size_t)t * (size_t)nu;
        for (int j = 0; j < nu; j++) {
            for (int l = 0; l < nu; l++)
                J += 0.5 * ut[j] * EILC_AT(qp->Wu, nu, j, l) * ut[l];
            J += 0.5 * qp->lambda * du[t * nu + j] * du[t * nu + j];
        }
    }

    /* feasibility, the signs of the multipliers, the gap sum |y_i| dist_i, the active rows */
    double feas = 0.0, gap = 0.0, worst_gap = -1.0;
    long first_bad = -1, sign_bad = -1, gap_row = -1;
    long active[3] = {0, 0, 0}, first[3] = {-1, -1, -1};
    for (long r = 0; r < nr; r++) {
        double lo, hi, val;
        int kind, k;
        long t;
        row_of(r, N, nu, nz, &kind, &t, &k);
        row_value(qp, r, N, u_next, tz, &lo, &hi, &val);
        double viol = fmax(fmax(lo - val, val - hi), 0.0) / R[kind];
        feas = fmax(feas, viol);
        if (viol > set->tol_feas && first_bad < 0)
            first_bad = r;
        if ((y[r] > 0.0 && !isfinite(hi)) || (y[r] < 0.0 && !isfinite(lo))) {
            if (sign_bad < 0)
                sign_bad = r;
            continue;
        }
        double dist = y[r] > 0.0 ? hi - val : y[r] < 0.0 ? val - lo : 0.0;
        double c = fabs(y[r]) * fabs(dist);
        gap += c;
        if (c > worst_gap) {
            worst_gap = c;
            gap_row = r;
        }
        if ((isfinite(hi) && hi - val <= set->tol_active * R[kind]) ||
            (isfinite(lo) && val - lo <= set->tol_active * R[kind])) {
            active[kind]++;
            if (first[kind] < 0 || t < first[kind])
                first[kind] = t;
        }
    }

    /* stationarity: grad J + G'y = T'(W(T du - e) + y_z) + Wu u_{k+1} + lambda du + y_u + D'y_du
     * with the rate rows' difference operator D (D'w)(t) = w(t) - w(t+1); the scale is that of
     * its terms */
    eilc_qp_weigh(qp, N, tz, af);
    eilc_qp_adjoint(sys, af, g, xi);
    const double *yu = y, *ydu = y + Nu, *yo = y + 2 * Nu;
    memcpy(yz, yo, sizeof(double) * Nz);
    eilc_qp_adjoint(sys, yz, gy, xi);
    double D = 0.0, sb = 0.0, sg = 0.0, sy = 0.0;
    for (long t = 0; t < N; t++)
        for (int j = 0; j < nu; j++) {
            const size_t i = (size_t)t * (size_t)nu + (size_t)j;
            double b = qp->lambda * du[i];
            for (int l = 0; l < nu; l++)
                b += EILC_AT(qp->Wu, nu, j, l) * u_next[(size_t)t * (size_t)nu + (size_t)l];
            gy[i] += yu[i] + ydu[i] - (t + 1 < N ? ydu[i + (size_t)nu] : 0.0);
            sg = fmax(sg, fabs(g[i]));
            sb = fmax(sb, fabs(b));
            sy = fmax(sy, fabs(gy[i]));
            g[i] += b + gy[i];
        }
    D = fmax(fmax(sg, sb), sy);
    double stat = 0.0;
    long stat_t = -1;
    for (size_t i = 0; i < Nu; i++) {
        double s = D > 0.0 ? fabs(g[i]) / D : (g[i] == 0.0 ? 0.0 : INFINITY);
        if (s > stat)
            stat = s;
        if (s > set->tol_stat && stat_t < 0)
            stat_t = (long)(i / (size_t)nu);
    }
    double gap_rel = J > 0.0 ? gap / J : (gap == 0.0 ? 0.0 : INFINITY);

    if (info) {
        info->feas = feas;
        info->stat = stat;
        info->gap = gap_rel;
        info->J = J;
        info->active_u = active[0];
        info->active_du = active[1];
        info->active_z = active[2];
        info->active = active[0] + active[1] + active[2];
        info->first_u = first[0];
        info->first_du = first[1];
        info->first_z = first[2];
    }

    if (sign_bad >= 0) {
        int kind, k;
        long t;
        row_of(sign_bad, N, nu, nz, &kind, &t, &k);
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update's answer fails its check: t = %ld: a "
                              "multiplier %.3g of %s[%d], a bound that is not given",
                              t, y[sign_bad], bound_name(kind, y[sign_bad] > 0.0), k);
    }
    if (first_bad >= 0) {
        double lo, hi, val;
        int kind, k;
        long t;
        row_of(first_bad, N, nu, nz, &kind, &t, &k);
        row_value(qp, first_bad, N, u_next, tz, &lo, &hi, &val);
        bool upper = val > hi;
        double bv = kind == 1 ? qp->bounds.du_max[k] : upper ? hi : lo;
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update's answer fails its check: t = %ld: %s[%d] = "
                              "%.17g is not met (%s %.17g, by %.3g of the rows' scale; accepted "
                              "up to %.0e)",
                              t, bound_name(kind, upper), k, bv,
                              kind == 1 ? "u(t) - u(t-1) =" : "value", val,
                              fmax(lo - val, val - hi) / R[kind], set->tol_feas);
    }
    if (!(stat <= set->tol_stat))
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update's answer fails its check: t = %ld: the "
                              "optimality (stationarity) residual is %.3g of its terms' scale "
                              "(accepted up to %.0e)",
                              stat_t, stat, set->tol_stat);
    if (!(gap_rel <= set->tol_gap)) {
        int kind, k;
        long t;
        row_of(gap_row, N, nu, nz, &kind, &t, &k);
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update's answer fails its check: t = %ld: %s[%d] "
                              "has a multiplier %.3g away from its bound (complementarity): the "
                              "gap is %.3g of the objective (accepted up to %.0e)",
                              t, bound_name(kind, y[gap_row] > 0.0), k, y[gap_row], gap_rel,
                              set->tol_gap);
    }
    return EILC_OK;
}
