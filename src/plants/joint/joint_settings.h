/**
 * @file joint_settings.h
 * @brief The flexible joint's settings (plant.type flexible_joint): the simulated joint and the
 *        model the estimator and the ILC assume, the plant's noise and initial state, the P
 *        controller. Its configuration keys are rows into this struct (joint_config.c).
 */
#ifndef EILC_JOINT_SETTINGS_H
#define EILC_JOINT_SETTINGS_H

#include "plants/joint/joint.h"

typedef struct {
    eilc_joint_params plant;         ///< the simulated joint (plant.Jm ... plant.gear_ratio)
    eilc_joint_params model;         ///< what the EKF, the linearisation and T assume (model.*:
                                     ///< the plant's values unless given)
    double process_noise_var;        ///< variance of w applied to the plant [Nm^2], >= 0
    double measurement_noise_var[2]; ///< variances of v applied to the plant [rad^2, (m/s^2)^2]
    double x0[4];                    ///< plant initial state (qa, qm, qa', qm') [rad, rad/s]
    double kp;                       ///< controller.kp: P gain on the motor angle [Nm/rad]
} eilc_joint_settings;

#endif
