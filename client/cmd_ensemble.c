/* cmd_ensemble.c -- foamctl's ensemble and series commands: run an ensemble and print mean
 * +- standard error per time (or the server's CSV/JSON), and print a session's recorded
 * series. They use only cmd_ctx's HTTP client (net.h), so they sit beside the other
 * command files without sharing their helpers. */
#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "commands.h"
#include "format.h"
#include "progress.h"
#include "table.h"

/* Seconds between polls of a running ensemble, and the longest one request may take. */
#define ENS_POLL_MS 200
#define ENS_REQUEST_TIMEOUT 60

static volatile sig_atomic_t ens_interrupted;

static void on_sigint(int sig)
{
    (void)sig;
    ens_interrupted = 1;
}

/* One request; on a transport failure or an error status the message is printed and a CMD_*
 * status returned (then out is empty). */
static int ens_call(cmd_ctx *c, const char *method, const char *path, const char *body,
                    net_response *out)
{
    int rc = net_request(c->http, method, path, body, ENS_REQUEST_TIMEOUT, NULL, NULL, out);
    if (rc != NET_OK) {
        fprintf(stderr, "foamctl: %s\n", c->http->error);
        return CMD_EUNREACH;
    }
    if (out->status >= 400) {
        json_t *j = json_loads(out->body, 0, NULL);
        const char *d = json_string_value(json_object_get(j, "detail"));
        fprintf(stderr, "foamctl: %s (HTTP %ld)\n", d ? d : out->body, out->status);
        json_decref(j);
        net_response_free(out);
        return CMD_ESERVER;
    }
    return CMD_OK;
}

/* ---- parsing the command line ---- */

/* "--times 0,0.1,0.5" (a list) or "--times 0:0.9:0.01" (from:to:every) as JSON. */
static json_t *parse_times(const char *s)
{
    double a, b, e;
    char tail;
    if (sscanf(s, "%lf:%lf:%lf%c", &a, &b, &e, &tail) == 3)
        return json_pack("{s:f,s:f,s:f}", "from", a, "to", b, "every", e);
    json_t *list = json_array();
    const char *p = s;
    while (*p) {
        char *end;
        double x = strtod(p, &end);
        if (end == p || (*end && *end != ',')) {
            json_decref(list);
            return NULL;
        }
        json_array_append_new(list, json_real(x));
        p = *end ? end + 1 : end;
    }
    return json_array_size(list) ? list : (json_decref(list), NULL);
}

/* An unsigned integer option value into spec[key]. */
static int put_uint(json_t *spec, const char *key, const char *val)
{
    char *end;
    unsigned long long x = strtoull(val, &end, 10);
    if (!*val || *end || val[0] == '-') return -1;
    json_object_set_new(spec, key, json_integer((json_int_t)x));
    return 0;
}

typedef struct ens_args {
    json_t *spec;
    bool csv, keep, paths;
    unsigned kshow; /* --K: the table shows p3..pK (0: p3..p8) */
} ens_args;

static int usage(const char *cmd, const char *why)
{
    fprintf(stderr, "foamctl %s: %s (see foamctl %s --help)\n", cmd, why, cmd);
    return CMD_EUSAGE;
}

static int parse_ensemble(int argc, char **argv, ens_args *a)
{
    const char *cmd = argv[0];
    if (argc < 3) return usage(cmd, "MODEL and PRESET are required");
    a->spec = json_pack("{s:s,s:s}", "model", argv[1], "preset", argv[2]);
    for (int i = 3; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(o, "--csv") == 0) {
            a->csv = true;
        } else if (strcmp(o, "--keep") == 0) {
            a->keep = true;
        } else if (strcmp(o, "--paths") == 0) {
            a->paths = true;
            json_object_set_new(a->spec, "paths", json_true());
        } else if (!v) {
            return usage(cmd, "an option lacks its value");
        } else if (strcmp(o, "--cells") == 0 || strcmp(o, "--replicas") == 0 ||
                   strcmp(o, "--seed") == 0 || strcmp(o, "--K") == 0) {
            if (put_uint(a->spec, strcmp(o, "--K") == 0 ? "K" : o + 2, v))
                return usage(cmd, "--cells, --replicas, --seed and --K take an integer >= 0");
            if (strcmp(o, "--K") == 0)
                a->kshow = (unsigned)json_integer_value(json_object_get(a->spec, "K"));
            i++;
        } else if (strcmp(o, "--times") == 0) {
            json_t *t = parse_times(v);
            if (!t) return usage(cmd, "--times takes T1,T2,... or FROM:TO:EVERY");
            json_object_set_new(a->spec, "times", t);
            i++;
        } else if (strcmp(o, "--set") == 0 && strchr(v, '=')) {
            const char *eq = strchr(v, '=');
            char name[64];
            snprintf(name, sizeof name, "%.*s", (int)(eq - v), v);
            json_t *val = json_loads(eq + 1, JSON_DECODE_ANY, NULL);
            json_object_set_new(a->spec, name, val ? val : json_string(eq + 1));
            i++;
        } else {
            return usage(cmd, "unknown option");
        }
    }
    if (!json_object_get(a->spec, "times")) return usage(cmd, "--times is required");
    if (a->csv && a->paths)
        return usage(cmd, "the CSV has one row per time and no paths: use --paths with the "
                          "table or --json");
    return CMD_OK;
}

/* ---- running ---- */

/* Poll the ensemble at path until it ends, drawing progress on stderr; Ctrl-C cancels it.
 * Returns CMD_OK when done. */
static int wait_done(cmd_ctx *c, const char *path)
{
    for (;;) {
        if (ens_interrupted) {
            char cancel[200];
            snprintf(cancel, sizeof cancel, "%s/cancel", path);
            net_response r = {0};
            if (ens_call(c, "POST", cancel, "{}", &r) == CMD_OK) net_response_free(&r);
            fprintf(stderr, "\nfoamctl: interrupted; the ensemble was cancelled\n");
            return CMD_EINTR;
        }
        net_response r = {0};
        int rc = ens_call(c, "GET", path, NULL, &r);
        if (rc) return rc;
        json_t *s = json_loads(r.body, 0, NULL);
        net_response_free(&r);
        const char *st = json_string_value(json_object_get(s, "state"));
        long long done = (long long)json_integer_value(json_object_get(s, "replicas_done"));
        long long all = (long long)json_integer_value(json_object_get(s, "replicas"));
        json_t *eta = json_object_get(s, "eta_seconds");
        if (prog_enabled()) { /* a progress line on a terminal only, never in a pipe or file */
            fprintf(stderr, "\r%s: %lld/%lld replicas%s", st ? st : "?", done, all,
                    json_is_number(eta) ? "" : "          ");
            if (json_is_number(eta)) fprintf(stderr, ", %.1f s left   ", json_number_value(eta));
        }
        bool running = st && (strcmp(st, "queued") == 0 || strcmp(st, "running") == 0);
        bool ok = st && strcmp(st, "done") == 0;
        char why[300];
        snprintf(why, sizeof why, "%s",
                 json_string_value(json_object_get(s, "error"))
                     ? json_string_value(json_object_get(s, "error"))
                     : "");
        json_decref(s);
        if (!running) {
            if (prog_enabled()) fputc('\n', stderr);
            if (ok) return CMD_OK;
            fprintf(stderr, "foamctl: the ensemble ended %s%s%s\n", st ? st : "?",
                    why[0] ? ": " : "", why);
            return CMD_ESERVER;
        }
        struct timespec ts = {0, ENS_POLL_MS * 1000000L};
        nanosleep(&ts, NULL);
    }
}

/* Whether column q is left out of the tables (the time reached and the densities u_n). */
static bool skip_column(const char *q)
{
    return q[0] == 'u' || strcmp(q, "t") == 0;
}

/* With "paths": one row per replica and time, the replica's own values of the columns of the
 * mean table ("-" for null), after a blank line. */
static void print_paths(json_t *res)
{
    json_t *paths = json_object_get(res, "paths"), *times = json_object_get(res, "times");
    json_t *mean = json_object_get(res, "mean");
    if (!json_is_array(paths)) return;
    printf("\n%-8s %10s %-8s", "replica", "seed", "time");
    const char *q;
    json_t *v;
    json_object_foreach(mean, q, v)
    {
        if (!skip_column(q)) printf(" %12s", q);
    }
    printf("\n");
    for (size_t r = 0; r < json_array_size(paths); r++) {
        json_t *p = json_array_get(paths, r);
        for (size_t i = 0; i < json_array_size(times); i++) {
            printf("%-8lld %10lld %-8.4g",
                   (long long)json_integer_value(json_object_get(p, "replica")),
                   (long long)json_integer_value(json_object_get(p, "seed")),
                   json_number_value(json_array_get(times, i)));
            json_object_foreach(mean, q, v)
            {
                if (skip_column(q)) continue;
                json_t *x = json_array_get(json_object_get(p, q), i);
                if (json_is_number(x))
                    printf(" %12.6g", json_number_value(x));
                else
                    printf(" %12s", "-");
            }
            printf("\n");
        }
    }
}

/* The table's width limit: a terminal of 120 columns. */
#define ENS_TABLE_COLUMNS 120

/* The table's columns: t, cells, gel, p3..p(kshow). */
typedef struct ens_table {
    size_t ncols, nrows;
    char (*cell)[48]; /* (nrows + 1) x ncols, the header first */
} ens_table;

/* Fill the table of res: percent scales gel and p_n by 100; compact drops the spaces around
 * "+-". Returns the width it prints at (two spaces between columns). */
static size_t fill_table(json_t *res, bool percent, bool compact, ens_table *t)
{
    json_t *times = json_object_get(res, "times");
    json_t *mean = json_object_get(res, "mean"), *se = json_object_get(res, "se");
    size_t width = 0;
    for (size_t c = 0; c < t->ncols; c++) {
        char key[24];
        const char *head;
        if (c == 0)
            head = "t";
        else if (c == 1)
            head = "cells";
        else if (c == 2)
            head = "gel";
        else
            snprintf(key, sizeof key, "p%zu", c), head = key;
        bool frac = c >= 2;
        snprintf(t->cell[c], sizeof t->cell[c], "%s%s", head, frac && percent ? "%" : "");
        size_t w = strlen(t->cell[c]);
        const char *q = c == 1 ? "cells" : c == 2 ? "gel_fraction" : head;
        for (size_t i = 0; i < t->nrows; i++) {
            char *cell = t->cell[(i + 1) * t->ncols + c];
            if (c == 0) {
                snprintf(cell, 48, "%.4g", json_number_value(json_array_get(times, i)));
            } else {
                json_t *m = json_array_get(json_object_get(mean, q), i);
                json_t *e = json_array_get(json_object_get(se, q), i);
                double k = frac && percent ? 100 : 1;
                fmt_uncertain(cell, 48, json_is_number(m) ? k * json_number_value(m) : NAN,
                              json_is_number(e) ? k * json_number_value(e) : NAN, compact);
            }
            if (strlen(cell) > w) w = strlen(cell);
        }
        width += w + (c ? 2 : 0);
    }
    return width;
}

/* The table: t, then mean +- se of cells, gel fraction and p3..p(kshow) (each se to two
 * significant digits, the mean to the same place), fitted to ENS_TABLE_COLUMNS if it can be:
 * fractions in percent, then "+-" without spaces; then the paths, if any. */
static void print_result(json_t *res, unsigned kshow)
{
    unsigned K = (unsigned)json_integer_value(json_object_get(res, "K"));
    if (!kshow) kshow = K < 8 ? K : 8;
    if (kshow > K) kshow = K;
    ens_table t = {.ncols = 3 + (kshow >= 3 ? kshow - 2 : 0),
                   .nrows = json_array_size(json_object_get(res, "times"))};
    t.cell = calloc((t.nrows + 1) * t.ncols, sizeof *t.cell);
    if (!t.cell) {
        fprintf(stderr, "foamctl: out of memory\n");
        return;
    }
    bool percent = false, compact = false;
    if (fill_table(res, percent, compact, &t) > ENS_TABLE_COLUMNS) {
        percent = true;
        if (fill_table(res, percent, compact, &t) > ENS_TABLE_COLUMNS) {
            compact = true;
            fill_table(res, percent, compact, &t);
        }
    }
    tbl out;
    if (tbl_init(&out, t.ncols) == 0) {
        for (size_t c = 0; c < t.ncols; c++)
            tbl_right(&out, c);
        for (size_t i = 0; i < (t.nrows + 1) * t.ncols; i++)
            tbl_cell(&out, "%s", t.cell[i]);
        if (tbl_print(&out, stdout, false)) fprintf(stderr, "foamctl: writing the table failed\n");
        tbl_free(&out);
    }
    free(t.cell);
    print_paths(res);
}

int cmd_ensemble(cmd_ctx *c, int argc, char **argv)
{
    ens_args a = {0};
    int rc = parse_ensemble(argc, argv, &a);
    if (rc) {
        json_decref(a.spec);
        return rc;
    }
    char *body = json_dumps(a.spec, JSON_COMPACT);
    json_decref(a.spec);
    net_response r = {0};
    rc = body ? ens_call(c, "POST", "/v1/ensembles", body, &r) : CMD_ESERVER;
    free(body);
    if (rc) return rc;
    json_t *st = json_loads(r.body, 0, NULL);
    net_response_free(&r);
    char path[160];
    snprintf(path, sizeof path, "/v1/ensembles/%s",
             json_string_value(json_object_get(st, "id"))
                 ? json_string_value(json_object_get(st, "id"))
                 : "?");
    json_decref(st);
    void (*old)(int) = signal(SIGINT, on_sigint);
    rc = wait_done(c, path);
    signal(SIGINT, old);
    if (rc == CMD_OK) {
        char rpath[200];
        snprintf(rpath, sizeof rpath, "%s/result%s", path, a.csv ? "?format=csv" : "");
        rc = ens_call(c, "GET", rpath, NULL, &r);
        if (rc == CMD_OK && (a.csv || c->json)) {
            fwrite(r.body, 1, r.len, stdout);
        } else if (rc == CMD_OK) {
            json_t *res = json_loads(r.body, 0, NULL);
            print_result(res, a.kshow);
            json_decref(res);
        }
        if (rc == CMD_OK) net_response_free(&r);
    }
    if (!a.keep && rc != CMD_EUNREACH) { /* the result is printed: free the server's copy */
        net_response d = {0};
        if (ens_call(c, "DELETE", path, NULL, &d) == CMD_OK) net_response_free(&d);
    } else if (a.keep) {
        fprintf(stderr, "ensemble %s kept\n", path + strlen("/v1/ensembles/"));
    }
    return rc;
}

int cmd_series(cmd_ctx *c, int argc, char **argv)
{
    const char *id = NULL;
    bool csv = false;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--csv") == 0)
            csv = true;
        else if (!id && argv[i][0] != '-')
            id = argv[i];
        else
            return usage(argv[0], "unknown option");
    }
    if (!id) return usage(argv[0], "a session ID is required");
    char *eid = net_escape(id);
    if (!eid) return CMD_ESERVER;
    char path[256];
    snprintf(path, sizeof path, "/v1/sessions/%s/series%s", eid, csv ? "?format=csv" : "");
    free(eid);
    net_response r = {0};
    int rc = ens_call(c, "GET", path, NULL, &r);
    if (rc) return rc;
    if (csv || c->json) {
        fwrite(r.body, 1, r.len, stdout);
        net_response_free(&r);
        return CMD_OK;
    }
    json_t *s = json_loads(r.body, 0, NULL);
    net_response_free(&r);
    json_t *times = json_object_get(s, "times");
    size_t n = (size_t)json_integer_value(json_object_get(s, "points"));
    const char *q;
    json_t *v;
    printf("%-8s", "time");
    json_object_foreach(s, q, v)
    {
        if (json_is_array(v) && strcmp(q, "times")) printf(" %12s", q);
    }
    printf("\n");
    for (size_t i = 0; i < n; i++) {
        printf("%-8.4g", json_number_value(json_array_get(times, i)));
        json_object_foreach(s, q, v)
        {
            if (!json_is_array(v) || strcmp(q, "times") == 0) continue;
            json_t *x = json_array_get(v, i);
            if (json_is_number(x))
                printf(" %12.6g", json_number_value(x));
            else
                printf(" %12s", "-");
        }
        printf("\n");
    }
    json_decref(s);
    return CMD_OK;
}
