/**
 * @file stepreport.h
 * @brief The report of `eilc step` (--report STEP.yaml or STEP.json, docs/real-systems.md,
 *        docs/definition.md §11.5): YAML, or JSON by the file's extension, with the same keys
 *        in the same order, that reads back to what step found — every number finite, written
 *        with %.17g (in YAML with a '.' before an exponent, so that YAML 1.1 readers too take it
 *        for a float), the case name a string that reads back as itself (yamlwrite.h,
 *        jsonwrite.h), whatever it is. YAML has comments after some values; JSON has none.
 */
#ifndef EILC_STEPREPORT_H
#define EILC_STEPREPORT_H

#include <stdbool.h>
#include <stdio.h>

#include "eilc/error.h"
#include "offline/offline.h"

/** What the report names besides the numbers of eilc_step_result. */
typedef struct {
    const char *case_name; ///< the case: any string (quoted when it needs to be)
    const char *solver;    ///< the case's ilc.solver
    const char *estimator; ///< the estimator that ran on the log
    long delay;            ///< --delay
    bool json;             ///< JSON (else YAML)
} eilc_step_report_info;

/** Every number the report of res holds is finite: EILC_OK, else EILC_STATUS_RANGE naming
 *  the first key that is not (a number that is not finite never leaves eilc). */
eilc_status eilc_step_report_check(const eilc_step_result *res, eilc_error *err);

/** Write the report to f (eilc_step_report_check first: nothing written when it fails).
 *  EILC_ERR_IO when f reports an error. */
eilc_status eilc_step_report_write(FILE *f, const eilc_step_report_info *info,
                                   const eilc_step_result *res, eilc_error *err);

/** The word of a NIS direction in the report: "high", "low" or "none". */
const char *eilc_nis_direction_name(eilc_nis_direction d);

#endif
