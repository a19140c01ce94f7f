/* The report of `eilc step` (stepreport.h). */
#include "offline/stepreport.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "base/yamlwrite.h"

/* The numbers of the report, by key, in the order written. */
typedef struct {
    const char *key;
    double v;
} number;

static int numbers(const eilc_step_result *r, number *out)
{
    int n = 0;
    out[n++] = (number){"rmse_est", r->rmse_est};
    if (r->has_baseline) {
        out[n++] = (number){"rmse_est_baseline", r->rmse_est_baseline};
        out[n++] = (number){"rho_est", r->rho_est};
    }
    if (r->has_bound)
        out[n++] = (number){"sigma_max", r->sigma_max};
    out[n++] = (number){"u_norm", r->u_norm};
    out[n++] = (number){"du_norm", r->du_norm};
    if (r->has_nis) {
        out[n++] = (number){"nis.mean", r->nis_mean};
        out[n++] = (number){"nis.mean_interval_99[0]", r->mean_lo};
        out[n++] = (number){"nis.mean_interval_99[1]", r->mean_hi};
        out[n++] = (number){"nis.bounds_95[0]", r->nis_lo};
        out[n++] = (number){"nis.bounds_95[1]", r->nis_hi};
        out[n++] = (number){"nis.fraction_outside", r->nis_outside};
        out[n++] = (number){"nis.fraction_outside_max", r->outside_max};
    }
    return n;
}

eilc_status eilc_step_report_check(const eilc_step_result *res, eilc_error *err)
{
    number v[16];
    const int n = numbers(res, v);
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i].v))
            return eilc_error_set(err, EILC_STATUS_RANGE,
                                  "the report's %s is %g, not a finite number", v[i].key,
                                  v[i].v);
    return EILC_OK;
}

/* %.17g (reads back to the same bits), with ".0" before an exponent that has no '.' before it:
 * YAML 1.1 (PyYAML) reads 1e+20 as a string, 1.0e+20 as a float. */
static void put_number(FILE *f, double v)
{
    char s[40];
    snprintf(s, sizeof s, "%.17g", v);
    char *e = strchr(s, 'e');
    if (e && !memchr(s, '.', (size_t)(e - s)))
        fprintf(f, "%.*s.0%s", (int)(e - s), s, e);
    else
        fputs(s, f);
}

eilc_status eilc_step_report_write(FILE *f, const eilc_step_report_info *info,
                                   const eilc_step_result *res, eilc_error *err)
{
    eilc_status st = eilc_step_report_check(res, err);
    if (st != EILC_OK)
        return st;
    fprintf(f, "# eilc step: the report of one ILC update from a logged trial "
               "(docs/real-systems.md)\n");
    fprintf(f, "case: ");
    eilc_yaml_write_string(f, info->case_name);
    fprintf(f, "\nsolver: ");
    eilc_yaml_write_string(f, info->solver);
    fprintf(f, "\nN: %ld\ndelay: %ld\nestimator: ", res->N, info->delay);
    eilc_yaml_write_string(f, info->estimator);
    fprintf(f, "\nrmse_est: ");
    put_number(f, res->rmse_est);
    fprintf(f, "   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)\n");
    if (res->has_baseline) {
        fprintf(f, "rmse_est_baseline: ");
        put_number(f, res->rmse_est_baseline);
        fprintf(f, "\nrho_est: ");
        put_number(f, res->rho_est);
        fprintf(f, "   # 100 |r - z_hat|_k / |r - z_hat|_baseline [%%]\n");
    } else {
        fprintf(f, "rho_est: null   # no --baseline\n");
    }
    if (res->has_bound) {
        fprintf(f, "sigma_max: ");
        put_number(f, res->sigma_max);
        fprintf(f, "   # lambda / lambda_min(T'WT + Wu + lambda I) of this step (Theorem 4: < 1)\n");
    }
    fprintf(f, "u_norm: ");
    put_number(f, res->u_norm);
    fprintf(f, "\ndu_norm: ");
    put_number(f, res->du_norm);
    fprintf(f, "   # |u_{k+1} - u_k|_2\n");
    if (!res->has_nis) {
        fprintf(f, "nis: null   # the estimator gives no innovation\n");
    } else {
        fprintf(f, "nis:\n  dof: %d\n  mean: ", res->nis_dof);
        put_number(f, res->nis_mean);
        fprintf(f, "\n  mean_interval_99: [");
        put_number(f, res->mean_lo);
        fprintf(f, ", ");
        put_number(f, res->mean_hi);
        fprintf(f, "]\n  bounds_95: [");
        put_number(f, res->nis_lo);
        fprintf(f, ", ");
        put_number(f, res->nis_hi);
        fprintf(f, "]\n  fraction_outside: ");
        put_number(f, res->nis_outside);
        fprintf(f, "\n  fraction_outside_max: ");
        put_number(f, res->outside_max);
        fprintf(f, "\n  consistent: %s\n", res->nis_consistent ? "true" : "false");
    }
    if (ferror(f))
        return eilc_error_set(err, EILC_ERR_IO, "cannot write the report: %s",
                              strerror(errno ? errno : EIO));
    return EILC_OK;
}
