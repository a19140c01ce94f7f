/* The rules of the ukf's and the pf's keys that involve the model (cfg_estimators.h). */
#include "cfg_estimators.h"

void cfg_check_estimator_params(cfg_ctx *x, const yt_node *est, const eilc_config *c)
{
    if (c->estimator_type != EILC_ESTIMATOR_UKF)
        return;
    const yt_node *kappa = cfg_find_key(est, "kappa");
    const int n = c->plant_type == EILC_PLANT_LTI ? c->lti_model.nx : 4;
    if (!kappa || n <= 0 || (double)n + c->est_params.kappa > 0.0)
        return;
    cfg_report_value(x, kappa, "estimator.kappa",
                     "the unscented transform needs n + kappa > 0 with n = %d, the model's "
                     "states (n + lambda = alpha^2 (n + kappa) spreads the sigma points)",
                     n);
}
