/*
 * plant.type flexible_joint (cfg_joint.h): its sections are plain keys of the schema, read one
 * by one; the model takes the plant's parameters for what it leaves out. A key of the other
 * plant type is named as such in the unknown-key message.
 */
#include "config/cfg_joint.h"

#include <stdio.h>

void cfg_read_joint(cfg_ctx *x, const yt_node *const *sec, eilc_config *c)
{
    const eilc_plant_type joint = EILC_PLANT_FLEXIBLE_JOINT;
    const char *lti_keys[CFG_SECTION_MAX], *plant_keys[CFG_SECTION_MAX];
    const size_t nlti = cfg_section_names(CFG_S_PLANT, EILC_PLANT_LTI, lti_keys, CFG_SECTION_MAX);
    const size_t nplant = cfg_section_names(CFG_S_PLANT, joint, plant_keys, CFG_SECTION_MAX);
    const cfg_keyhint plant_hint = {NULL, lti_keys, nlti, "is a key of plant.type lti"};
    const cfg_keyhint model_hint = {"plant.type flexible_joint", plant_keys, nplant,
                                    "is a key of plant only (the model is the system the "
                                    "estimator and the ILC assume; their noise is estimator.Q "
                                    "and estimator.R)"};
    cfg_values v;
    cfg_read_section(x, sec[CFG_S_PLANT], CFG_S_PLANT, joint, "plant", c, NULL, &plant_hint, &v);
    cfg_schema_inherit(CFG_S_MODEL, joint, c); /* the model: what it leaves out is the plant's */
    cfg_read_section(x, sec[CFG_S_MODEL], CFG_S_MODEL, joint, "model", c, NULL, &model_hint, &v);
    x->nu = x->nz = 1;
    snprintf(x->nu_src, sizeof x->nu_src, "the flexible joint has one input (nu = 1)");
    snprintf(x->nz_src, sizeof x->nz_src, "the flexible joint has one output z (nz = 1)");
    cfg_read_section(x, sec[CFG_S_ESTIMATOR], CFG_S_ESTIMATOR, joint, "estimator", c, NULL, NULL,
                     &v);
    cfg_read_section(x, sec[CFG_S_CONTROLLER], CFG_S_CONTROLLER, joint, "controller", c, NULL, NULL,
                     &v);
}
