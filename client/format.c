/* format.c -- foamctl's output for people; see format.h. */
#include "format.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "table.h"

#define FMT_VALUE_LINE 80 /* longest object or array shown whole */

void fmt_value(char *buf, size_t n, const json_t *v)
{
    if (!v || json_is_null(v)) {
        snprintf(buf, n, "-");
    } else if (json_is_integer(v)) {
        snprintf(buf, n, "%lld", (long long)json_integer_value(v));
    } else if (json_is_real(v)) {
        double x = json_real_value(v);
        if (x == floor(x) && fabs(x) < 1e9)
            snprintf(buf, n, "%.0f", x);
        else
            snprintf(buf, n, "%.6g", x);
    } else if (json_is_boolean(v)) {
        snprintf(buf, n, "%s", json_is_true(v) ? "yes" : "no");
    } else if (json_is_string(v)) {
        snprintf(buf, n, "%s", json_string_value(v));
    } else {
        /* an object or array; a long one (an imported foam) is cut to a line */
        char *s = json_dumps(v, JSON_COMPACT | JSON_SORT_KEYS);
        size_t len = s ? strlen(s) : 0;
        if (len > FMT_VALUE_LINE)
            snprintf(buf, n, "%.*s... (%zu bytes of JSON; --json prints it)", FMT_VALUE_LINE - 24,
                     s, len);
        else
            snprintf(buf, n, "%s", s ? s : "?");
        free(s);
    }
}

double fmt_num(const json_t *v, double def)
{
    return json_is_number(v) ? json_number_value(v) : def;
}

void fmt_bytes(char *buf, size_t n, const json_t *v)
{
    if (!json_is_number(v)) {
        snprintf(buf, n, "-");
        return;
    }
    double b = json_number_value(v);
    const char *unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int u = 0;
    while (b >= 1024 && u < 4) {
        b /= 1024;
        u++;
    }
    if (u == 0)
        snprintf(buf, n, "%.0f B", b);
    else
        snprintf(buf, n, "%.1f %s", b, unit[u]);
}

void fmt_operation(char *buf, size_t n, const json_t *op)
{
    if (!json_is_object(op)) {
        snprintf(buf, n, "none");
        return;
    }
    const char *state = json_string_value(json_object_get(op, "state"));
    char done[32], target[32], elapsed[32], eta[32];
    fmt_value(done, sizeof done, json_object_get(op, "ruptures_done"));
    fmt_value(target, sizeof target, json_object_get(op, "target_ruptures"));
    snprintf(elapsed, sizeof elapsed, "%.1f s", fmt_num(json_object_get(op, "elapsed_seconds"), 0));
    const json_t *e = json_object_get(op, "eta_seconds");
    if (json_is_number(e))
        snprintf(eta, sizeof eta, ", eta %.1f s", json_number_value(e));
    else
        eta[0] = '\0';
    const json_t *ut = json_object_get(op, "until_time");
    if (json_is_number(ut)) snprintf(target, sizeof target, "t=%g", json_number_value(ut));
    snprintf(buf, n, "%s (%s ruptures, target %s, %s%s)", state ? state : "?", done, target,
             elapsed, strcmp(state ? state : "", "running") == 0 ? eta : "");
}

int fmt_print_session(const json_t *s)
{
    tbl t;
    if (tbl_init(&t, 2)) return CMD_ESERVER;
    char v[512];
    static const struct {
        const char *key, *label;
    } rows[] = {
        {"id", "id"},
        {"model", "model"},
        {"preset", "preset"},
        {"seed", "seed"},
        {"initial_cells", "initial cells"},
        {"cells", "cells"},
        {"ruptures", "ruptures"},
        {"time", "time"},
        {"absorbed", "absorbed"},
        {"total_sides", "total sides"},
        {"max_sides", "max sides"},
        {"gel_fraction", "gel fraction"},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        const json_t *x = json_object_get(s, rows[i].key);
        if (!x) continue;
        fmt_value(v, sizeof v, x);
        tbl_cell(&t, "%s", rows[i].label);
        tbl_cell(&t, "%s", v);
    }
    if (json_object_get(s, "memory_bytes")) {
        fmt_bytes(v, sizeof v, json_object_get(s, "memory_bytes"));
        tbl_cell(&t, "memory");
        tbl_cell(&t, "%s", v);
    }
    const char *groups[] = {"options", "diagnostics"};
    for (size_t g = 0; g < 2; g++) {
        const json_t *o = json_object_get(s, groups[g]);
        if (!json_is_object(o) || json_object_size(o) == 0) continue;
        const char *k;
        const json_t *x;
        int first = 1;
        json_object_foreach((json_t *)o, k, x)
        {
            fmt_value(v, sizeof v, x);
            tbl_cell(&t, "%s", first ? groups[g] : "");
            tbl_cell(&t, "%s = %s", k, v);
            first = 0;
        }
    }
    fmt_operation(v, sizeof v, json_object_get(s, "operation"));
    tbl_cell(&t, "operation");
    tbl_cell(&t, "%s", v);
    int rc = tbl_print(&t, stdout, false);
    tbl_free(&t);
    return rc ? CMD_ESERVER : CMD_OK;
}

void fmt_uncertain(char *buf, size_t n, double v, double se, bool compact)
{
    const char *pm = compact ? "+-" : " +- ";
    if (!isfinite(v)) {
        snprintf(buf, n, "-");
        return;
    }
    if (!isfinite(se) || se < 0) { /* one replica: no error bar */
        snprintf(buf, n, "%.6g", v);
        return;
    }
    if (se == 0) {
        snprintf(buf, n, "%.6g%s0", v, pm);
        return;
    }
    /* two significant digits of se: its last one is at 10^(e - 1) */
    int e = (int)floor(log10(se));
    double unit = pow(10, e - 1), r = round(se / unit);
    if (r >= 100) { /* 0.0996 rounds to 0.10: one place fewer */
        e++;
        unit *= 10;
        r = round(se / unit);
    }
    int decimals = 1 - e;
    double vr = round(v / unit) * unit, sr = r * unit;
    if (decimals > 0)
        snprintf(buf, n, "%.*f%s%.*f", decimals, vr, pm, decimals, sr);
    else
        snprintf(buf, n, "%.0f%s%.0f", vr, pm, sr);
}
