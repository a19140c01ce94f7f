/* What a configuration owns (config.h): freeing it, and where its keys came from
 * (eilc_config_origin). The bottom of the configuration module: loading is config_load.c. */
#include "config/config.h"

#include "config/cfg_base.h"
#include "plants/plugin_load.h"

#include <stdlib.h>
#include <string.h>

static void free_lti(eilc_lti_matrices *m)
{
    free(m->A);
    free(m->Bu);
    free(m->Br);
    free(m->G);
    free(m->Cy);
    free(m->Dyu);
    free(m->Dyr);
    free(m->Cz);
    free(m->Dzu);
    free(m->Dzr);
    memset(m, 0, sizeof *m);
}

/* The plugin plant's part of c: the library closed, its keys' values. */
static void free_plugin(eilc_config *c)
{
    if (c->plugin) {
        eilc_plugin_close(c->plugin);
        free(c->plugin);
    }
    double **owned[] = {&c->plugin_params, &c->plugin_model_params, &c->plugin_x0,
                        &c->plugin_process_cov, &c->plugin_meas_cov, &c->plugin_Q,
                        &c->plugin_R, &c->plugin_P0, &c->plugin_xhat0, &c->ctrl_Cy,
                        &c->ctrl_Kp, &c->ctrl_Ki, &c->ctrl_Kd};
    for (size_t i = 0; i < sizeof owned / sizeof owned[0]; i++) {
        free(*owned[i]);
        *owned[i] = NULL;
    }
    free(c->plugin_library);
    c->plugin = NULL;
    c->plugin_library = NULL;
}

void eilc_config_free(eilc_config *c)
{
    if (!c)
        return;
    free_lti(&c->lti);
    free_lti(&c->lti_model);
    free(c->lti_process_cov);
    free(c->lti_meas_cov);
    free(c->lti_x0);
    free(c->amplitudes);
    free(c->reference_file);
    free(c->reference_data);
    free(c->lti_Q);
    free(c->lti_R);
    free(c->lti_P0);
    free(c->lti_xhat0);
    free_plugin(c);
    if (c->cases)
        for (int i = 0; i < c->ncases; i++)
            free(c->cases[i].name);
    free(c->cases);
    free(c->ilc.name);
    free(c->source);
    free(c->csv_path);
    free(c->trajectories_path);
    cfg_free_origins(c->origins, c->norigins);
    memset(c, 0, sizeof *c);
}

const char *eilc_config_origin(const eilc_config *c, const char *key)
{
    for (int i = 0; i < c->norigins; i++)
        if (strcmp(c->origins[i].key, key) == 0)
            return c->origins[i].text;
    return NULL;
}
