/* One trial of plant + P controller + EKF, SPEC.md §2 (trial.h). */
#include "eilc/trial.h"

#include <math.h>
#include <string.h>

#include "eilc/linalg.h"

eilc_status eilc_trial_alloc(eilc_trial *tr, long N)
{
    memset(tr, 0, sizeof *tr);
    size_t n = (size_t)N;
    tr->block = eilc_alloc(n * (4 + 4 + 1 + 8 + 1 + 1));
    if (!tr->block)
        return EILC_ERR_NOMEM;
    tr->N = N;
    tr->x = tr->block;
    tr->xhat = tr->x + 4 * n;
    tr->P11 = tr->xhat + 4 * n;
    tr->K = tr->P11 + n;
    tr->tau = tr->K + 8 * n;
    tr->y1 = tr->tau + n;
    return EILC_OK;
}

void eilc_trial_free(eilc_trial *tr)
{
    eilc_free(tr->block);
    memset(tr, 0, sizeof *tr);
}

eilc_status eilc_trial_run(const eilc_trial_setup *setup, eilc_ekf *ekf, const double *r,
                           const double *u, eilc_rng *g, eilc_trial *out, eilc_error *err)
{
    const eilc_joint *plant = setup->plant;
    const double stiffness_limit = plant->p.d / plant->Ts;
    double x[4], y[2], v[2];
    memcpy(x, setup->x0, sizeof x);
    eilc_ekf_reset(ekf, setup->xhat0, setup->P0);

    for (long t = 0; t < out->N; t++) {
        /* 1. noise v(t) (two normals) then w(t); measurement y = h(x) + v */
        v[0] = setup->v_sd[0] * eilc_rng_normal(g);
        v[1] = setup->v_sd[1] * eilc_rng_normal(g);
        double w = setup->w_sd * eilc_rng_normal(g);
        eilc_joint_meas(plant, x, y);
        y[0] += v[0];
        y[1] += v[1];

        /* 2. EKF measurement update -> x_hat(t|t), P(t|t), K(t); h has no tau term */
        if (eilc_ekf_measure(ekf, y, NULL) != EILC_OK)
            return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                  "t = %ld: EKF innovation covariance S = H P H' + R is not "
                                  "positive definite (check estimator.R and estimator.P0)",
                                  t);
        if (!eilc_all_finite(ekf->x, 4) || !eilc_all_finite(ekf->P, 16))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the EKF estimate is not finite (the filter diverged)",
                                  t);
        memcpy(out->xhat + 4 * t, ekf->x, 4 * sizeof(double));
        memcpy(out->K + 8 * t, ekf->K, 8 * sizeof(double));
        out->P11[t] = ekf->P[0];

        /* 3. P controller on the measured motor angle, ILC signal added to the reference */
        double tau = setup->kp * (r[t] + u[t] - y[0]);
        out->tau[t] = tau;
        out->y1[t] = y[0];
        memcpy(out->x + 4 * t, x, sizeof x);

        /* 4. plant step, guarded: explicit Euler needs k1 + 3 k3 Delta^2 < d/Ts */
        double delta = x[1] - x[0];
        if (!eilc_all_finite(x, 4) || !isfinite(tau))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the simulated state is not finite (qa = %g, qm = %g, "
                                  "qa' = %g, qm' = %g, tau = %g)",
                                  t, x[0], x[1], x[2], x[3], tau);
        double ks = eilc_joint_tangent_stiffness(&plant->p, delta);
        if (ks >= stiffness_limit)
            return eilc_error_set(
                err, EILC_STATUS_UNSTABLE,
                "t = %ld: deflection Delta = qm - qa = %.6g rad gives a tangent "
                "stiffness k1 + 3 k3 Delta^2 = %.6g Nm/rad >= d/Ts = %.6g Nm/rad: "
                "explicit Euler is unstable there (reduce Ts, k3 or the ILC "
                "step size: a larger lambda)",
                t, delta, ks, stiffness_limit);
        eilc_joint_step(plant, x, tau + w, x);

        /* 5. EKF time update with the torque the controller applied */
        eilc_ekf_predict(ekf, &tau);
    }
    return EILC_OK;
}
