/**
 * @file cfg_keys.h
 * @brief The keys of a configuration (private to the configuration): the plant-independent
 *        table with the plant type's rows and the estimators' own spliced in where they stand
 *        in the file, the view of a configuration's structs the rows' machinery takes, and the
 *        sizes of its matrix keys.
 */
#ifndef EILC_CFG_KEYS_H
#define EILC_CFG_KEYS_H

#include "config/config_plant.h"
#include "schema/cfg_rows.h"

enum { CFG_ROWS_MAX = 192 }; ///< rows of one plant type's configuration

/** Where a row of a configuration comes from. */
typedef enum {
    CFG_ROW_COMMON,   ///< the plant-independent table (cfg_keys.c)
    CFG_ROW_PLANT,    ///< the plant type's class
    CFG_ROW_ESTIMATOR ///< an estimator's own keys
} cfg_row_origin;

/** Every row of a configuration of plant type p, in the order of the file's sections (the
 *  plant-independent table with the plant's and the estimators' rows spliced in), into out (at
 *  most max); origin (may be NULL) gets where each came from. Returns the count. */
size_t cfg_rows_of(int p, const cfg_key **out, cfg_row_origin *origin, size_t max);

/** The keys of section s for plant type p in the allowed-keys order (no CFG_NOTE or
 *  CFG_UNLISTED rows), into out (at most max); returns the count. */
size_t cfg_section_keys(cfg_section s, int p, const cfg_key **out, size_t max);
/** The same keys' names. */
size_t cfg_section_names(cfg_section s, int p, const char **out, size_t max);
/** The key `key` of section s for plant type p (NULL if there is none). */
const cfg_key *cfg_schema_find(cfg_section s, int p, const char *key);
/** The index of the plant type named `name`, or -1. */
int cfg_plant_index(const char *name);

/** The view of c's rows: kase the case of case keys (NULL: the ilc section's), est the
 *  estimator spec of the estimator section's rows (NULL: the section's own). */
cfg_view cfg_view_of(eilc_config *c, eilc_case *kase, eilc_estimator_spec *est);

/** A key of another estimator type than `estimator`, given at path (the rows' machinery's
 *  cfg_other_estimator_fn): reported, but with an estimator that neither filters nor sees the
 *  truth (an LTI plant's none, whose reader says no estimator key is used). */
void cfg_report_other_estimator(cfg_ctx *x, const cfg_key *k, const yt_node *n, const char *path,
                                int estimator);

/** Read section s of c (map: its value) at path with every key c's plant type has there, into
 *  the structs of cfg_view_of(c, kase, NULL): cfg_read_section() with those rows; keys of
 *  another estimator type are reported. */
void cfg_read_config_section(cfg_ctx *x, const yt_node *map, cfg_section s, eilc_config *c,
                             eilc_case *kase, const char *path, const cfg_keyhint *h,
                             cfg_values *out);

/** results/<name of the configuration file without .yaml/.yml>.csv ("default" without a
 *  file): output.csv's default. NULL when out of memory. */
char *cfg_default_csv_path(const char *file);

/** The default estimator of plant type p: the first it offers. */
eilc_estimator_type cfg_default_estimator(int p);

#endif
