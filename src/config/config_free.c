/* What a configuration owns (config.h): freeing it — every row's value by the rows' machinery
 * (cfg_rows.h), what a plant type's rows do not own by its class — and the files it reads. */
#include "config/config_plant.h"
#include "config/config.h"

#include "config/cfg_keys.h"
#include "config/config_free.h"
#include "plants/plant.h"
#include "schema/cfg_base.h"

#include <stdlib.h>
#include <string.h>

/* The filter's block: the configuration's, whatever rows fill it. */
static void free_filter(eilc_filter_spec *f)
{
    free(f->Q);
    free(f->R);
    free(f->P0);
    free(f->x0);
    memset(f, 0, sizeof *f);
}

/* The values of c's rows of the plant type's (plant_rows) or the others, those of a case
 * (cases) or the others, in the structs of v. */
static void free_rows(eilc_config *c, const cfg_view *v, bool plant_rows, bool cases)
{
    const cfg_key *rows[CFG_ROWS_MAX];
    cfg_row_origin from[CFG_ROWS_MAX];
    const size_t n = cfg_rows_of(c->plant_type, rows, from, CFG_ROWS_MAX);
    for (size_t i = 0; i < n; i++) {
        const cfg_key *k = rows[i];
        if ((from[i] == CFG_ROW_PLANT) != plant_rows || k->base == CFG_IN_FILTER ||
            (k->section == CFG_S_CASE) != cases)
            continue;
        cfg_free_value(k, cfg_key_ptr(k, v));
    }
}

void cfg_free_plant(eilc_config *c)
{
    const eilc_plant_class *cls = eilc_plant_class_of(c->plant_type);
    if (c->plant && cls) {
        const cfg_view v = cfg_view_of(c, NULL, NULL);
        free_rows(c, &v, true, false);
        if (cls->free)
            cls->free(c->plant);
    }
    free(c->plant);
    c->plant = NULL;
    free_filter(&c->filter);
}

void eilc_config_free(eilc_config *c)
{
    if (!c)
        return;
    cfg_free_plant(c);
    const cfg_view v = cfg_view_of(c, NULL, NULL);
    free_rows(c, &v, false, false);
    for (int i = 0; c->cases && i < c->ncases; i++) {
        const cfg_view cv = cfg_view_of(c, &c->cases[i], NULL);
        free_rows(c, &cv, false, true);
    }
    free(c->cases);
    free(c->ilc.name);
    free(c->source);
    eilc_log_format_free(&c->log);
    cfg_free_origins(c->origins, c->norigins);
    memset(c, 0, sizeof *c);
}

int eilc_config_inputs(const eilc_config *c, eilc_input_file *out, int max)
{
    int n = 0;
    if (c->source && c->source[0] && n < max)
        out[n++] = (eilc_input_file){c->source, "the configuration file"};
    if (c->reference_file.path && n < max)
        out[n++] = (eilc_input_file){c->reference_file.path, "reference.file"};
    const eilc_plant_class *cls = eilc_plant_class_of(c->plant_type);
    if (cls && cls->inputs && c->plant) {
        const eilc_plant_config pc = eilc_config_plant(c);
        n += cls->inputs(&pc, out + n, max - n);
    }
    return n;
}
