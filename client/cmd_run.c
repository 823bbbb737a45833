/* cmd_run.c -- 'run', the paper's experiment table: create (or take) a session, step it to
 * each requested time, and tabulate cells, gel fraction and the 3..8-gon fractions. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "api.h"
#include "buf.h"
#include "cli.h"
#include "cmd_entries.h"
#include "format.h"
#include "options.h"
#include "table.h"
#include "wait.h"

/* ---- the list of times ---- */

/* x rounded to 12 significant digits (removes the error of a + k*d). */
static double run_round12(double x)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%.12g", x);
    return strtod(buf, NULL);
}

/* The times parsed so far, as doubles in a byte buffer. */
static size_t run_count(const buf *b)
{
    return b->len / sizeof(double);
}

static double run_at(const buf *b, size_t i)
{
    double x;
    memcpy(&x, b->data + i * sizeof x, sizeof x);
    return x;
}

static int run_push(buf *b, double x)
{
    return buf_append(b, &x, sizeof x);
}

/* Expand "a, b, ..., t" after a and b were pushed: push a + k(b - a) for k = 2.. up to t,
 * then t itself unless the progression lands on it. 0, or -1 if the progression is bad. */
static int run_expand(buf *b, double t)
{
    size_t n = run_count(b);
    double a = run_at(b, n - 2), d = run_at(b, n - 1) - a;
    if (!(d > 0)) return -1;
    size_t steps = (size_t)floor((t - a) / d + 1e-9);
    if (steps > 100000) return -1;
    for (size_t k = 2; k <= steps; k++) {
        double x = a + (double)k * d; /* 3*0.1 -> 0.3, not 0.30000000000000004 */
        if (run_push(b, x > 0 ? run_round12(x) : x)) return -1;
    }
    n = run_count(b);
    if (fabs(run_at(b, n - 1) - t) < 1e-9 * (1 + t)) {
        memcpy(b->data + (n - 1) * sizeof t, &t, sizeof t);
        return 0;
    }
    return run_push(b, t);
}

/* Parse "0,0.1,0.2" or "0,0.1,...,0.9" (an arithmetic progression) into *ts (free() it),
 * nondecreasing. 0, or -1 with *ts NULL. */
static int run_parse_times(const char *s, double **ts, size_t *n)
{
    buf b = {0};
    bool ellipsis = false;
    for (const char *p = s; *p;) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char item[64];
        double t;
        if (len == 0 || len >= sizeof item) goto bad;
        memcpy(item, p, len);
        item[len] = '\0';
        if (strcmp(item, "...") == 0) {
            if (ellipsis || run_count(&b) < 2) goto bad;
            ellipsis = true;
        } else if (cli_parse_real(item, &t) || t < 0) {
            goto bad;
        } else if (ellipsis ? run_expand(&b, t) : run_push(&b, t)) {
            goto bad;
        } else {
            ellipsis = false;
        }
        p = end ? end + 1 : p + len;
        if (end && !*p) goto bad;
    }
    *n = run_count(&b);
    if (ellipsis || *n == 0) goto bad;
    for (size_t i = 1; i < *n; i++)
        if (run_at(&b, i) < run_at(&b, i - 1)) goto bad;
    *ts = (double *)(void *)buf_take(&b, NULL);
    return *ts ? 0 : -1;
bad:
    buf_free(&b);
    *ts = NULL;
    *n = 0;
    return -1;
}

/* ---- the command ---- */

/* run's own options, beside the create options. */
typedef struct run_opts {
    const char *times, *existing; /* --times LIST, --session ID */
    bool csv, normalized, keep;
    double *ts; /* the parsed times */
    size_t nt;
} run_opts;

/* Take run's options out of s->args (left there by opt_parse_spec) and check them. */
static int run_parse_opts(const char *cmd, const opt_spec *s, run_opts *o)
{
    memset(o, 0, sizeof *o);
    o->times = "0,0.1,...,0.9";
    for (int i = 0; i < s->nargs; i++) {
        const char *a = s->args[i], *eq = strchr(a, '=');
        size_t n = eq ? (size_t)(eq - a) : strlen(a);
        const char *v = eq ? eq + 1 : (i + 1 < s->nargs ? s->args[i + 1] : "");
        if (strncmp(a, "--times", n) == 0 && n == 7) {
            o->times = v;
            i += !eq;
        } else if (strncmp(a, "--session", n) == 0 && n == 9) {
            o->existing = v;
            i += !eq;
        } else if (eq) {
            return cli_usage(cmd, "%.*s takes no value", (int)n, a);
        } else if (strcmp(a, "--csv") == 0) {
            o->csv = true;
        } else if (strcmp(a, "--normalized") == 0) {
            o->normalized = true;
        } else if (strcmp(a, "--keep") == 0) {
            o->keep = true;
        }
    }
    if (run_parse_times(o->times, &o->ts, &o->nt))
        return cli_usage(cmd, "--times expects increasing times like 0,0.1,...,0.9, not '%s'",
                         o->times);
    if (o->existing && !*o->existing) return cli_usage(cmd, "--session needs a session ID");
    if (o->existing && s->given)
        return cli_usage(cmd, "--session runs an existing session; it takes no create options");
    return CMD_OK;
}

/* The session being tabulated and the paths of its resources. */
typedef struct run_state {
    json_t *session; /* its latest state */
    char *id, *path, *hpath, *gpath;
    json_t *rows; /* for --json */
    tbl t;        /* for people and --csv */
} run_state;

/* Create the session (or fetch the --session one) and set up the paths and the table. */
static int run_open(cmd_ctx *c, const char *cmd, opt_spec *s, const run_opts *o, run_state *st)
{
    int rc;
    if (o->existing) {
        st->path = api_session_path(o->existing, "");
        rc = st->path ? api_get(c, st->path, false, &st->session) : CMD_ESERVER;
    } else {
        rc = opt_create_session(c, cmd, s, false, &st->session);
    }
    if (rc) return rc;
    const char *sid = json_string_value(json_object_get(st->session, "id"));
    st->id = sid ? strdup(sid) : NULL;
    if (!st->id) return CMD_ESERVER;
    if (!st->path) st->path = api_session_path(st->id, "");
    st->hpath = api_session_path(st->id, "/histogram");
    st->gpath = api_session_path(st->id, "/gel");
    st->rows = json_array();
    if (!st->path || !st->hpath || !st->gpath || !st->rows || tbl_init(&st->t, 9))
        return CMD_ESERVER;
    tbl_cell(&st->t, "t");
    tbl_cell(&st->t, "cells");
    tbl_cell(&st->t, "gel");
    for (int k = 3; k <= 8; k++)
        tbl_cell(&st->t, "%s%d", o->normalized ? "p" : "u", k);
    for (size_t k = 0; k < 9; k++)
        tbl_right(&st->t, k);
    return CMD_OK;
}

/* Step the session to time t unless it is there already. */
static int run_advance(cmd_ctx *c, run_state *st, double t)
{
    if (t <= fmt_num(json_object_get(st->session, "time"), 0)) return CMD_OK;
    json_t *body = json_pack("{s:f}", "until_time", t);
    json_t *res = NULL;
    int rc = body ? wait_step(c, st->path, body, &res, NULL) : CMD_ESERVER;
    json_decref(body);
    if (rc) return rc;
    const char *stop = wait_stop_reason(res);
    if (strcmp(stop, "cancelled") == 0 || strcmp(stop, "failed") == 0) {
        cli_error("the step to t=%g ended: %s", t, stop);
        rc = CMD_ESERVER;
    } else if (strcmp(stop, "numeric") == 0) {
        cli_error("warning: the model cannot continue past t=%g",
                  fmt_num(json_object_get(res, "time"), 0));
    }
    json_decref(st->session);
    st->session = res;
    return rc;
}

/* Read the histogram and gel measures and add one row for requested time t. */
static int run_row(cmd_ctx *c, run_state *st, const run_opts *o, double t)
{
    json_t *h = NULL, *g = NULL;
    int rc = api_get(c, st->hpath, false, &h);
    if (!rc) rc = api_get(c, st->gpath, false, &g);
    if (!rc) {
        const json_t *counts = json_object_get(h, "counts");
        double cells = fmt_num(json_object_get(h, "cells"), 0);
        double n0 = fmt_num(json_object_get(h, "initial_cells"), 0);
        double denom = o->normalized ? cells : n0;
        char cs[64];
        fmt_value(cs, sizeof cs, json_object_get(h, "cells"));
        tbl_cell(&st->t, "%.4f", fmt_num(json_object_get(h, "time"), 0));
        tbl_cell(&st->t, "%s", cs);
        tbl_cell(&st->t, "%.6f", fmt_num(json_object_get(g, "gel_fraction"), 0));
        for (int k = 3; k <= 8; k++) {
            char key[8];
            snprintf(key, sizeof key, "%d", k);
            double cnt = fmt_num(json_object_get(counts, key), 0);
            tbl_cell(&st->t, "%.6f", denom > 0 ? cnt / denom : 0.0);
        }
        json_array_append_new(
            st->rows, json_pack("{s:f,s:O,s:O}", "requested_time", t, "histogram", h, "gel", g));
    }
    json_decref(h);
    json_decref(g);
    return rc;
}

/* Print the rows gathered (also after an interruption); rc is the run's status so far. */
static int run_print(const cmd_ctx *c, run_state *st, const run_opts *o, int rc)
{
    if (c->json) {
        json_t *doc = json_pack("{s:s,s:O}", "session", st->id, "rows", st->rows);
        if (doc) json_dumpf(doc, stdout, JSON_INDENT(2));
        putchar('\n');
        json_decref(doc);
    } else if (tbl_print(&st->t, stdout, o->csv) && rc == CMD_OK) {
        rc = CMD_ESERVER;
    }
    return rc;
}

/* Delete the session run created, unless --keep or --session; free st. */
static void run_close(cmd_ctx *c, run_state *st, const run_opts *o)
{
    if (st->id && !o->existing) {
        if (o->keep) {
            fprintf(stderr, "foamctl: kept session %s\n", st->id);
        } else {
            net_response r;
            if (net_request(c->http, "DELETE", st->path, NULL, 10, NULL, NULL, &r) == NET_OK)
                net_response_free(&r);
        }
    }
    tbl_free(&st->t);
    free(st->hpath);
    free(st->gpath);
    free(st->path);
    free(st->id);
    json_decref(st->rows);
    json_decref(st->session);
}

int cmd_run(cmd_ctx *c, int argc, char **argv)
{
    static const char *const extra[] = {"--times=", "--csv",      "--normalized",
                                        "--keep",   "--session=", NULL};
    const char *cmd = argv[0];
    opt_spec s;
    run_opts o = {0};
    run_state st = {0};
    int rc = opt_parse_spec(argc, argv, extra, &s);
    if (!rc) rc = run_parse_opts(cmd, &s, &o);
    if (!rc) rc = run_open(c, cmd, &s, &o, &st);
    for (size_t i = 0; !rc && i < o.nt; i++) {
        rc = run_advance(c, &st, o.ts[i]);
        if (!rc) rc = run_row(c, &st, &o, o.ts[i]);
    }
    if (st.id && st.rows && (rc == CMD_OK || rc == CMD_EINTR)) rc = run_print(c, &st, &o, rc);
    run_close(c, &st, &o);
    free(o.ts);
    opt_spec_free(&s);
    return rc;
}
