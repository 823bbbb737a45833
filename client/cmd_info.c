/* cmd_info.c -- the commands about the server and its sessions as a whole: health, presets
 * (models with their options) and list. */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include <jansson.h>

#include "api.h"
#include "cli.h"
#include "cmd_entries.h"
#include "format.h"
#include "table.h"

int cmd_health(cmd_ctx *c, int argc, char **argv)
{
    if (argc > 1) return cli_unknown(argv[0], argv[1]);
    json_t *js;
    int rc = api_get(c, "/v1/health", c->json, &js);
    if (rc) return rc;
    if (!c->json) {
        char ver[64];
        fmt_value(ver, sizeof ver, json_object_get(js, "version"));
        const char *st = json_string_value(json_object_get(js, "status"));
        printf("%s: foamd %s at %s\n", st ? st : "?", ver, c->http->base);
    }
    json_decref(js);
    return CMD_OK;
}

/* The VALUES column of an option: its choices "a|b|c", its range "lo..hi", or "-". */
static void presets_values(char *vals, size_t n, const json_t *o)
{
    const json_t *ch = json_object_get(o, "choices"), *x;
    vals[0] = '\0';
    if (json_is_array(ch) && json_array_size(ch)) {
        size_t j;
        json_array_foreach(ch, j, x)
        {
            size_t l = strlen(vals);
            snprintf(vals + l, n - l, "%s%s", j ? "|" : "",
                     json_is_string(x) ? json_string_value(x) : "?");
        }
    } else if (json_object_get(o, "min") || json_object_get(o, "max")) {
        char lo[32], hi[32];
        fmt_value(lo, sizeof lo, json_object_get(o, "min"));
        fmt_value(hi, sizeof hi, json_object_get(o, "max"));
        snprintf(vals, n, "%s..%s", lo, hi);
    } else {
        snprintf(vals, n, "-");
    }
}

/* Print a model's options as a table (or "none"). */
static void presets_options(const json_t *opts)
{
    if (json_array_size(opts) == 0) {
        printf("  options: none\n");
        return;
    }
    printf("  options:\n");
    tbl t;
    if (tbl_init(&t, 5)) return;
    tbl_cell(&t, "    OPTION");
    tbl_cell(&t, "TYPE");
    tbl_cell(&t, "DEFAULT");
    tbl_cell(&t, "VALUES");
    tbl_cell(&t, "DESCRIPTION");
    size_t k;
    const json_t *o;
    json_array_foreach(opts, k, o)
    {
        char def[128], vals[256];
        fmt_value(def, sizeof def, json_object_get(o, "default"));
        presets_values(vals, sizeof vals, o);
        const char *oname = json_string_value(json_object_get(o, "name"));
        const char *type = json_string_value(json_object_get(o, "type"));
        const char *doc = json_string_value(json_object_get(o, "doc"));
        tbl_cell(&t, "    --%s", oname ? oname : "?");
        tbl_cell(&t, "%s", type ? type : "?");
        tbl_cell(&t, "%s", def);
        tbl_cell(&t, "%s", vals);
        tbl_cell(&t, "%s", doc ? doc : "");
    }
    tbl_print(&t, stdout, false);
    tbl_free(&t);
}

int cmd_presets(cmd_ctx *c, int argc, char **argv)
{
    const char *only = NULL;
    for (int i = 1; i < argc; i++) {
        if (argv[i][0] == '-' || only) return cli_unknown(argv[0], argv[i]);
        only = argv[i];
    }
    json_t *js;
    int rc = api_get(c, "/v1/models", c->json, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *models = json_object_get(js, "models"), *m;
    size_t i;
    bool found = false;
    json_array_foreach(models, i, m)
    {
        const char *name = json_string_value(json_object_get(m, "name"));
        if (!name || (only && strcmp(name, only) != 0)) continue;
        char presets[512] = "";
        const json_t *p;
        size_t k;
        json_array_foreach(json_object_get(m, "presets"), k, p)
        {
            size_t l = strlen(presets);
            snprintf(presets + l, sizeof presets - l, "%s%s", k ? ", " : "",
                     json_is_string(p) ? json_string_value(p) : "?");
        }
        printf("%s%s\n  presets: %s\n", found ? "\n" : "", name, presets);
        found = true;
        presets_options(json_object_get(m, "options"));
    }
    json_decref(js);
    if (only && !found) return cli_usage(argv[0], "unknown model '%s'", only);
    return CMD_OK;
}

int cmd_list(cmd_ctx *c, int argc, char **argv)
{
    if (argc > 1) return cli_unknown(argv[0], argv[1]);
    json_t *js;
    int rc = api_get(c, "/v1/sessions", c->json, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *arr = json_object_get(js, "sessions"), *s;
    if (json_array_size(arr) == 0) {
        printf("no sessions\n");
        json_decref(js);
        return CMD_OK;
    }
    tbl t;
    if (tbl_init(&t, 9)) {
        json_decref(js);
        return CMD_ESERVER;
    }
    const char *head[] = {"ID",       "MODEL", "PRESET", "CELLS",    "INITIAL",
                          "RUPTURES", "TIME",  "GEL",    "OPERATION"};
    for (size_t k = 0; k < 9; k++) {
        tbl_cell(&t, "%s", head[k]);
        if (k >= 3 && k <= 7) tbl_right(&t, k);
    }
    size_t i;
    json_array_foreach(arr, i, s)
    {
        const char *keys[] = {"id",       "model", "preset",      "cells", "initial_cells",
                              "ruptures", "time",  "gel_fraction"};
        char v[128];
        for (size_t k = 0; k < 8; k++) {
            fmt_value(v, sizeof v, json_object_get(s, keys[k]));
            tbl_cell(&t, "%s", v);
        }
        const json_t *op = json_object_get(s, "operation");
        const char *state = json_string_value(json_object_get(op, "state"));
        tbl_cell(&t, "%s", state ? state : "-");
    }
    rc = tbl_print(&t, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&t);
    json_decref(js);
    return rc;
}
