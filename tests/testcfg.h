/* The tests' view of a configuration's parts: the plant type's settings and the estimators'
 * own keys, as the modules that own them declare them. */
#ifndef EILC_TESTCFG_H
#define EILC_TESTCFG_H

#include "config/config.h"
#include "plants/plant.h"
#include "estimators/est_pf.h"
#include "estimators/est_ukf.h"
#include "plants/joint/joint_settings.h"
#include "plants/lti/lti_settings.h"
#include "plants/plugin/plugin_settings.h"

static inline eilc_joint_settings *tu_joint(const eilc_config *c)
{
    return (eilc_joint_settings *)c->plant;
}

static inline eilc_lti_settings *tu_lti(const eilc_config *c)
{
    return (eilc_lti_settings *)c->plant;
}

static inline eilc_plugin_settings *tu_plugin(const eilc_config *c)
{
    return (eilc_plugin_settings *)c->plant;
}

static inline eilc_pf_settings *tu_pf(const eilc_estimator_spec *s)
{
    return (eilc_pf_settings *)(void *)s->own.bytes;
}

static inline eilc_ukf_settings *tu_ukf(const eilc_estimator_spec *s)
{
    return (eilc_ukf_settings *)(void *)s->own.bytes;
}

#endif
