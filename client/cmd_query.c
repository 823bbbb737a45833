/* cmd_query.c -- the commands that read a session: show, hist, gel and snapshot. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "api.h"
#include "cli.h"
#include "cmd_entries.h"
#include "format.h"
#include "table.h"

/* GET the session named by the one ID argument, or its sub-resource suffix ("", "/gel",
 * ...). Returns CMD_OK with *js owned by the caller (NULL when --json printed the answer
 * raw), or an exit code with *js = NULL. */
static int query_get_session(cmd_ctx *c, int argc, char **argv, const char *suffix, const char **id,
                             json_t **js)
{
    *js = NULL;
    int rc = cli_one_id(argc, argv, id);
    if (rc) return rc;
    char *path = api_session_path(*id, suffix);
    rc = path ? api_get(c, path, c->json, js) : CMD_ESERVER;
    free(path);
    return rc;
}

int cmd_show(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = query_get_session(c, argc, argv, "", &id, &js);
    if (!rc && !c->json) rc = fmt_print_session(js);
    json_decref(js);
    return rc;
}

static int query_side_cmp(const void *a, const void *b)
{
    long long x = atoll(*(const char *const *)a), y = atoll(*(const char *const *)b);
    return (x > y) - (x < y);
}

/* The keys of obj sorted as side numbers; *n set; NULL if empty or no memory. free() it. */
static const char **query_sides(const json_t *obj, size_t *n)
{
    *n = json_is_object(obj) ? json_object_size(obj) : 0;
    if (!*n) return NULL;
    const char **keys = malloc(*n * sizeof *keys);
    if (!keys) {
        *n = 0;
        return NULL;
    }
    size_t i = 0;
    const char *k;
    const json_t *v;
    json_object_foreach((json_t *)obj, k, v) keys[i++] = k;
    qsort(keys, *n, sizeof *keys, query_side_cmp);
    return keys;
}

int cmd_hist(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = query_get_session(c, argc, argv, "/histogram", &id, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *counts = json_object_get(js, "counts"), *fr = json_object_get(js, "fractions");
    double initial = fmt_num(json_object_get(js, "initial_cells"), 0);
    char t[64], cells[64], init[64], rup[64];
    fmt_value(t, sizeof t, json_object_get(js, "time"));
    fmt_value(cells, sizeof cells, json_object_get(js, "cells"));
    fmt_value(init, sizeof init, json_object_get(js, "initial_cells"));
    fmt_value(rup, sizeof rup, json_object_get(js, "ruptures"));
    printf("session %s at t=%s (%s ruptures): %s cells of %s initially\n", id, t, rup, cells, init);
    size_t n;
    const char **keys = query_sides(counts, &n);
    tbl tb;
    if (tbl_init(&tb, 4)) {
        free(keys);
        json_decref(js);
        return CMD_ESERVER;
    }
    for (size_t k = 0; k < 4; k++)
        tbl_right(&tb, k);
    tbl_cell(&tb, "SIDES");
    tbl_cell(&tb, "COUNT");
    tbl_cell(&tb, "FRACTION");
    tbl_cell(&tb, "COUNT/N");
    for (size_t i = 0; i < n; i++) {
        char cnt[64];
        const json_t *cv = json_object_get(counts, keys[i]);
        fmt_value(cnt, sizeof cnt, cv);
        tbl_cell(&tb, "%s", keys[i]);
        tbl_cell(&tb, "%s", cnt);
        tbl_cell(&tb, "%.6f", fmt_num(json_object_get(fr, keys[i]), 0));
        tbl_cell(&tb, "%.6f", initial > 0 ? fmt_num(cv, 0) / initial : 0.0);
    }
    rc = tbl_print(&tb, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&tb);
    free(keys);
    json_decref(js);
    return rc;
}

int cmd_gel(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = query_get_session(c, argc, argv, "/gel", &id, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    tbl t;
    if (tbl_init(&t, 2)) {
        json_decref(js);
        return CMD_ESERVER;
    }
    const char *keys[] = {"time", "ruptures", "gel_fraction", "max_sides", "total_sides"};
    const char *labels[] = {"time", "ruptures", "gel fraction", "max sides", "total sides"};
    for (size_t k = 0; k < 5; k++) {
        char v[64];
        fmt_value(v, sizeof v, json_object_get(js, keys[k]));
        tbl_cell(&t, "%s", labels[k]);
        tbl_cell(&t, "%s", v);
    }
    rc = tbl_print(&t, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&t);
    json_decref(js);
    return rc;
}

int cmd_snapshot(cmd_ctx *c, int argc, char **argv)
{
    const char *cmd = argv[0], *id = NULL, *file = NULL;
    for (int i = 1; i < argc; i++) {
        int r;
        const char *v;
        if ((r = cli_opt(cmd, argc, argv, &i, "-o", &v)) ||
            (r = cli_opt(cmd, argc, argv, &i, "--output", &v))) {
            if (r < 0) return CMD_EUSAGE;
            file = v;
        } else if ((argv[i][0] == '-' && argv[i][1]) || id) {
            return cli_unknown(cmd, argv[i]);
        } else {
            id = argv[i];
        }
    }
    int rc = cli_need_id(cmd, id);
    if (rc) return rc;
    if (!file || !*file) return cli_usage(cmd, "missing -o FILE.svg (or -o - for stdout)");
    char *path = api_session_path(id, "/snapshot.svg");
    net_response r;
    rc = path ? api_call(c, "GET", path, NULL, NULL, NULL, &r, NULL) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (strcmp(file, "-") == 0) {
        fwrite(r.body, 1, r.len, stdout);
    } else {
        FILE *f = fopen(file, "wb");
        if (!f || fwrite(r.body, 1, r.len, f) != r.len || fclose(f) != 0) {
            cli_error("cannot write %s: %s", file, strerror(errno));
            if (f) remove(file);
            net_response_free(&r);
            return CMD_ESERVER;
        }
        fprintf(c->json ? stderr : stdout, "wrote %s (%zu bytes)\n", file, r.len);
    }
    net_response_free(&r);
    return CMD_OK;
}
