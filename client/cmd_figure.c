/* cmd_figure.c -- foamctl figure NAME --out DIR: the paper's seven figures regenerated on a
 * server, each as DIR/NAME.svg and DIR/NAME.csv (the numbers it draws).
 *
 * A figure is one or four panels the server draws (GET .../plot.svg and .../plot.csv of an
 * ensemble, GET .../snapshots.svg and .csv of a session); this file only chooses what to create
 * and which panels to ask for, lays several panels out in one document and prefixes the CSV rows
 * with their panel's name. What it creates (the ensembles, the snapshot sessions) is deleted
 * before it returns, also on failure and on Ctrl-C. --all shares the ensembles between figures:
 * four of them serve the five plot figures.
 *
 * Defaults are the paper's: snapshots of 2500 cells at G(0), G(250), ..., G(2000); ensembles of
 * 50 replicas, the network of 3 x 10^4 cells and the mean-field model of 10^5, recorded from
 * t = 0 to 0.9 every 0.02 (the statistical topologies at t = 0.06k, k = 0..15, are among those
 * times). --cells sets the size of every foam created; the snapshot counts follow it (k N / 10). */
#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "api.h"
#include "cli.h"
#include "commands.h"
#include "progress.h"

#define FIG_POLL_MS 100
#define FIG_TIMES "{\"from\":0,\"to\":0.9,\"every\":0.02}"
#define FIG_TOPOLOGY_TIMES                                                                         \
    "0,0.06,0.12,0.18,0.24,0.3,0.36,0.42,0.48,0.54,0.6,0.66,0.72,0.78,0.84,0.9"

enum { START_VORONOI, START_HEX, NSTARTS };
enum { MODEL_NETWORK, MODEL_MEANFIELD, NMODELS };
static const char *const start_name[] = {"voronoi", "hex"};
static const char *const model_name[] = {"network", "meanfield"};

typedef struct fig_opts {
    const char *out;
    unsigned long long cells, replicas, seed; /* cells 0: the paper's per foam */
} fig_opts;

/* What this run created on the server, deleted at the end. */
typedef struct fig_state {
    cmd_ctx *c;
    const fig_opts *o;
    char ens[NSTARTS][NMODELS][40]; /* "" until created */
} fig_state;

/* ---- the server ---- */

static int post_json(fig_state *f, const char *path, json_t *body, char *id, size_t cap)
{
    net_response r = {0};
    json_t *js = NULL;
    int rc = api_call(f->c, "POST", path, body, NULL, NULL, &r, &js);
    json_decref(body);
    if (rc) return rc;
    const char *s = json_string_value(json_object_get(js, "id"));
    snprintf(id, cap, "%s", s ? s : "");
    json_decref(js);
    net_response_free(&r);
    if (!id[0]) {
        cli_error("the server's answer to POST %s has no id", path);
        return CMD_ESERVER;
    }
    return CMD_OK;
}

static void delete_path(fig_state *f, const char *kind, const char *id)
{
    char path[128];
    snprintf(path, sizeof path, "/v1/%s/%s", kind, id);
    net_response r = {0};
    if (api_call(f->c, "DELETE", path, NULL, NULL, NULL, &r, NULL) == CMD_OK) net_response_free(&r);
}

static void say(const char *fmt, const char *a, const char *b)
{
    if (!prog_enabled()) return; /* progress on a terminal only */
    char line[200];
    snprintf(line, sizeof line, fmt, a, b);
    prog_draw(-1, line);
}

/* Wait until ensemble id is done: CMD_OK, or its failure printed. */
static int wait_ensemble(fig_state *f, const char *id)
{
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    for (;;) {
        if (prog_interrupted()) return CMD_EINTR;
        json_t *js = NULL;
        net_response r = {0};
        int rc = api_call(f->c, "GET", path, NULL, NULL, NULL, &r, &js);
        if (rc) return rc;
        net_response_free(&r);
        const char *st = json_string_value(json_object_get(js, "state"));
        bool done = st && strcmp(st, "done") == 0;
        bool running = st && (strcmp(st, "queued") == 0 || strcmp(st, "running") == 0);
        if (!done && !running) {
            const char *why = json_string_value(json_object_get(js, "error"));
            cli_error("ensemble %s ended %s%s%s", id, st ? st : "?", why ? ": " : "",
                      why ? why : "");
        }
        json_decref(js);
        if (done) return CMD_OK;
        if (!running) return CMD_ESERVER;
        struct timespec ts = {0, FIG_POLL_MS * 1000000L};
        nanosleep(&ts, NULL);
    }
}

static unsigned long long cells_of(const fig_opts *o, int model)
{
    return o->cells ? o->cells : model == MODEL_NETWORK ? 30000 : 100000;
}

/* The ensemble of (start, model), created and run on first use; its id in f. */
static int ensemble(fig_state *f, int start, int model, const char **id)
{
    char *slot = f->ens[start][model];
    *id = slot;
    if (slot[0]) return CMD_OK;
    json_t *spec =
        json_pack("{s:s,s:s,s:I,s:I,s:I,s:i,s:b,s:o}", "model", model_name[model], "preset",
                  start_name[start], "cells", (json_int_t)cells_of(f->o, model), "replicas",
                  (json_int_t)f->o->replicas, "seed", (json_int_t)f->o->seed, "K", 12, "paths", 1,
                  "times", json_loads(FIG_TIMES, 0, NULL));
    if (!spec) return CMD_ESERVER;
    say("running the %s %s ensemble", model_name[model], start_name[start]);
    int rc = post_json(f, "/v1/ensembles", spec, slot, sizeof f->ens[start][model]);
    return rc ? rc : wait_ensemble(f, slot);
}

/* GET path into *out (the caller frees it). */
static int get_text(fig_state *f, const char *path, net_response *out)
{
    return api_call(f->c, "GET", path, NULL, NULL, NULL, out, NULL);
}

/* ---- writing ---- */

typedef struct figure_out {
    char svg[4096], csv[4096]; /* paths */
    FILE *fs, *fc;
} figure_out;

static int open_out(const fig_opts *o, const char *name, figure_out *w)
{
    snprintf(w->svg, sizeof w->svg, "%s/%s.svg", o->out, name);
    snprintf(w->csv, sizeof w->csv, "%s/%s.csv", o->out, name);
    w->fs = fopen(w->svg, "w");
    w->fc = w->fs ? fopen(w->csv, "w") : NULL;
    if (!w->fc) {
        cli_error("cannot write %s: %s", w->fs ? w->csv : w->svg, strerror(errno));
        if (w->fs) fclose(w->fs);
        return CMD_EUSAGE;
    }
    return CMD_OK;
}

static int close_out(figure_out *w)
{
    int bad = ferror(w->fs) | ferror(w->fc);
    bad |= fclose(w->fs) != 0;
    bad |= fclose(w->fc) != 0;
    if (bad) {
        cli_error("writing %s or %s failed", w->svg, w->csv);
        return CMD_ESERVER;
    }
    printf("%s\n%s\n", w->svg, w->csv);
    return CMD_OK;
}

/* One panel of a layout: the server's plot document nested at (x, y) with its clip id made
 * unique, and its CSV rows (header dropped unless first) prefixed with the panel's name. */
static void put_panel(figure_out *w, const net_response *svg, const net_response *csv,
                      const char *panel, int k, int x, int y, bool first)
{
    const char *body = strchr(svg->body, '\n'); /* after the server's <svg ...> line */
    fprintf(w->fs,
            "<svg class=\"panel\" data-panel=\"%s\" x=\"%d\" y=\"%d\" width=\"640\" "
            "height=\"360\" viewBox=\"0 0 640 360\">",
            panel, x, y);
    char id[16];
    snprintf(id, sizeof id, "plotclip%d", k);
    for (const char *p = body ? body : ""; *p;) { /* rename "plotclip" (id and url) */
        const char *hit = strstr(p, "plotclip");
        if (!hit) {
            fputs(p, w->fs);
            break;
        }
        fwrite(p, 1, (size_t)(hit - p), w->fs);
        fputs(id, w->fs);
        p = hit + strlen("plotclip");
    }
    const char *rows = strchr(csv->body, '\n');
    if (first) fprintf(w->fc, "panel,%.*s\n", (int)(rows - csv->body), csv->body);
    for (const char *p = rows ? rows + 1 : ""; *p;) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        fprintf(w->fc, "%s,%.*s\n", panel, (int)len, p);
        p += len + (nl != NULL);
    }
}

/* A panel to ask for: the ensemble of (start, model), the query, and its name. */
typedef struct panel_spec {
    int start, model;
    const char *query;
    int with_model; /* -1, or the model of the same start drawn dashed over it */
    const char *name;
} panel_spec;

/* A figure of n panels (1 or 4: two by two) with a caption line. */
static int plot_figure(fig_state *f, const char *name, const char *caption, const panel_spec *ps,
                       int n)
{
    net_response svg[4] = {{0}}, csv[4] = {{0}};
    int rc = CMD_OK;
    for (int k = 0; k < n && !rc; k++) {
        const char *id, *with = NULL;
        rc = ensemble(f, ps[k].start, ps[k].model, &id);
        if (!rc && ps[k].with_model >= 0) rc = ensemble(f, ps[k].start, ps[k].with_model, &with);
        char path[600];
        for (int form = 0; form < 2 && !rc; form++) {
            snprintf(path, sizeof path, "/v1/ensembles/%s/plot.%s?%s%s%s", id, form ? "csv" : "svg",
                     ps[k].query, with ? "&with=" : "", with ? with : "");
            rc = get_text(f, path, form ? &csv[k] : &svg[k]);
        }
    }
    figure_out w;
    if (!rc) rc = open_out(f->o, name, &w);
    if (!rc) {
        int cols = n == 1 ? 1 : 2, rows = n == 1 ? 1 : 2, top = 28;
        int W = 640 * cols, H = 360 * rows + top;
        fprintf(w.fs,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %d %d\" width=\"%d\" "
                "height=\"%d\" class=\"foamd-figure\" data-figure=\"%s\">\n<rect width=\"%d\" "
                "height=\"%d\" fill=\"#fff\"/>\n<text x=\"12\" y=\"19\" font-size=\"14\" "
                "font-family=\"sans-serif\" fill=\"#222\">%s</text>\n",
                W, H, W, H, name, W, H, caption);
        for (int k = 0; k < n; k++)
            put_panel(&w, &svg[k], &csv[k], ps[k].name, k, 640 * (k % cols), top + 360 * (k / cols),
                      k == 0);
        fputs("</svg>\n", w.fs);
        rc = close_out(&w);
    }
    for (int k = 0; k < n; k++) {
        net_response_free(&svg[k]);
        net_response_free(&csv[k]);
    }
    return rc;
}

/* The snapshot figure of one start: a session of its own, nine states, deleted after. */
static int snapshot_figure(fig_state *f, const char *name, int start)
{
    unsigned long long N = f->o->cells ? f->o->cells : 2500;
    json_t *spec =
        json_pack("{s:s,s:s,s:I,s:I,s:b}", "model", "network", "preset", start_name[start], "cells",
                  (json_int_t)N, "seed", (json_int_t)f->o->seed, "geometry", 1);
    char id[40];
    say("drawing the %s sample path%s", start_name[start], "");
    int rc = post_json(f, "/v1/sessions", spec, id, sizeof id);
    if (rc) return rc;
    char counts[256] = "", path[400];
    for (int k = 0; k <= 8; k++) /* G(0), G(N/10), ..., G(8N/10): the paper's 250k of 2500 */
        snprintf(counts + strlen(counts), sizeof counts - strlen(counts), "%s%llu", k ? "," : "",
                 (unsigned long long)((N * (unsigned long long)k + 5) / 10));
    net_response svg = {0}, csv = {0};
    snprintf(path, sizeof path, "/v1/sessions/%s/snapshots.svg?columns=3&ruptures=%s", id, counts);
    rc = get_text(f, path, &svg);
    snprintf(path, sizeof path, "/v1/sessions/%s/snapshots.csv?ruptures=%s", id, counts);
    if (!rc) rc = get_text(f, path, &csv);
    delete_path(f, "sessions", id);
    figure_out w;
    if (!rc) rc = open_out(f->o, name, &w);
    if (!rc) {
        fwrite(svg.body, 1, svg.len, w.fs);
        fwrite(csv.body, 1, csv.len, w.fc);
        rc = close_out(&w);
    }
    net_response_free(&svg);
    net_response_free(&csv);
    return rc;
}

/* ---- the seven figures ---- */

static int fig_snapshots_voronoi(fig_state *f, const char *name)
{
    return snapshot_figure(f, name, START_VORONOI);
}
static int fig_snapshots_hex(fig_state *f, const char *name)
{
    return snapshot_figure(f, name, START_HEX);
}

static int fractions(fig_state *f, const char *name, int start)
{
    panel_spec p = {start, MODEL_NETWORK, "quantity=u&n=3-8", MODEL_MEANFIELD, "fractions"};
    char cap[200];
    snprintf(cap, sizeof cap, "n-gon densities u_n, %s start: network solid, mean-field dashed",
             start == START_VORONOI ? "Voronoi" : "hexagonal");
    return plot_figure(f, name, cap, &p, 1);
}
static int fig_fractions_voronoi(fig_state *f, const char *name)
{
    return fractions(f, name, START_VORONOI);
}
static int fig_fractions_hex(fig_state *f, const char *name)
{
    return fractions(f, name, START_HEX);
}

static int topologies(fig_state *f, const char *name, int start)
{
    static const char u[] = "quantity=u&against=n&n=3-12&paths=false&times=" FIG_TOPOLOGY_TIMES;
    static const char p[] = "quantity=p&against=n&n=3-12&paths=false&times=" FIG_TOPOLOGY_TIMES;
    panel_spec ps[4] = {{start, MODEL_NETWORK, u, -1, "network-u"},
                        {start, MODEL_NETWORK, p, -1, "network-p"},
                        {start, MODEL_MEANFIELD, u, -1, "meanfield-u"},
                        {start, MODEL_MEANFIELD, p, -1, "meanfield-p"}};
    char cap[200];
    snprintf(cap, sizeof cap,
             "Statistical topologies at t = 0.06k, k = 0..15, %s start: sub-probabilities u_n "
             "(left), probabilities p_n (right); network (top), mean-field (bottom)",
             start == START_VORONOI ? "Voronoi" : "hexagonal");
    return plot_figure(f, name, cap, ps, 4);
}
static int fig_topologies_voronoi(fig_state *f, const char *name)
{
    return topologies(f, name, START_VORONOI);
}
static int fig_topologies_hex(fig_state *f, const char *name)
{
    return topologies(f, name, START_HEX);
}

static int fig_gel(fig_state *f, const char *name)
{
    static const char q[] = "quantity=gel_fraction";
    panel_spec ps[4] = {{START_HEX, MODEL_NETWORK, q, -1, "hex-network"},
                        {START_HEX, MODEL_MEANFIELD, q, -1, "hex-meanfield"},
                        {START_VORONOI, MODEL_NETWORK, q, -1, "voronoi-network"},
                        {START_VORONOI, MODEL_MEANFIELD, q, -1, "voronoi-meanfield"}};
    return plot_figure(f, name,
                       "Gel fractions: hexagonal start (top), Voronoi start (bottom); network "
                       "(left), mean-field (right); single replicas faint, means solid",
                       ps, 4);
}

typedef struct figure_def {
    const char *name, *paper; /* the paper's figure, in words */
    int (*make)(fig_state *f, const char *name);
} figure_def;

static const figure_def figures[] = {
    {"snapshots-voronoi", "sample path G(0)..G(2000) of a Voronoi foam", fig_snapshots_voronoi},
    {"snapshots-hex", "sample path G(0)..G(2000) of a hexagonal foam", fig_snapshots_hex},
    {"fractions-voronoi", "n-gon densities, network vs mean-field, Voronoi start",
     fig_fractions_voronoi},
    {"fractions-hex", "n-gon densities, network vs mean-field, hexagonal start", fig_fractions_hex},
    {"topologies-voronoi", "statistical topologies at t = 0.06k, Voronoi start",
     fig_topologies_voronoi},
    {"topologies-hex", "statistical topologies at t = 0.06k, hexagonal start", fig_topologies_hex},
    {"gel", "gel fractions of both models for both starts", fig_gel},
    {NULL, NULL, NULL},
};

/* ---- the command ---- */

static int fig_usage(const char *why)
{
    cli_error("figure: %s (see foamctl figure --help)", why);
    fputs("figures:\n", stderr);
    for (const figure_def *d = figures; d->name; d++)
        fprintf(stderr, "  %-20s %s\n", d->name, d->paper);
    return CMD_EUSAGE;
}

static int parse_count(const char *v, unsigned long long min, unsigned long long *out)
{
    char *end;
    errno = 0;
    unsigned long long x = strtoull(v, &end, 10);
    if (!*v || *end || v[0] == '-' || errno || x < min) return -1;
    *out = x;
    return 0;
}

int cmd_figure(cmd_ctx *c, int argc, char **argv)
{
    fig_opts o = {.replicas = 50, .seed = 1};
    const char *name = NULL;
    bool all = false;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--all") == 0) {
            all = true;
        } else if (a[0] != '-') {
            if (name) return fig_usage("one figure NAME (or --all)");
            name = a;
        } else if (!v) {
            return fig_usage("an option lacks its value");
        } else if (strcmp(a, "--out") == 0 || strcmp(a, "-o") == 0) {
            o.out = v, i++;
        } else if (strcmp(a, "--cells") == 0) {
            if (parse_count(v, 1, &o.cells)) return fig_usage("--cells takes an integer >= 1");
            i++;
        } else if (strcmp(a, "--replicas") == 0) {
            if (parse_count(v, 1, &o.replicas))
                return fig_usage("--replicas takes an integer >= 1");
            i++;
        } else if (strcmp(a, "--seed") == 0) {
            if (parse_count(v, 0, &o.seed)) return fig_usage("--seed takes an integer >= 0");
            i++;
        } else {
            return fig_usage("unknown option");
        }
    }
    if (!o.out) return fig_usage("--out DIR is required");
    if (all == (name != NULL)) return fig_usage("name one figure, or --all");
    const figure_def *one = NULL;
    for (const figure_def *d = figures; name && d->name; d++)
        if (strcmp(d->name, name) == 0) one = d;
    if (name && !one) return fig_usage("unknown figure");
    if (mkdir(o.out, 0777) && errno != EEXIST) {
        cli_error("cannot create %s: %s", o.out, strerror(errno));
        return CMD_EUSAGE;
    }
    fig_state f = {.c = c, .o = &o};
    int rc = CMD_OK;
    for (const figure_def *d = figures; d->name && !rc; d++)
        if (all || d == one) rc = d->make(&f, d->name);
    prog_clear();
    if (prog_interrupted()) rc = CMD_EINTR;
    for (int s = 0; s < NSTARTS; s++) /* whatever happened: delete what was created */
        for (int m = 0; m < NMODELS; m++)
            if (f.ens[s][m][0]) delete_path(&f, "ensembles", f.ens[s][m]);
    return rc;
}
