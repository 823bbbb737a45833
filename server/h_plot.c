/* h_plot.c -- plots of recorded numbers: GET /v1/sessions/ID/plot.svg|.csv (a session's
 * series) and GET /v1/ensembles/ID/plot.svg|.csv (an ensemble's result, optionally with a
 * second ensemble drawn dashed over it: ?with=ID).
 *
 * Query: quantity = p | u | gel_fraction | cells (p by default); against = t (default) or n
 * (the distribution over side numbers at chosen times); n = side numbers ("3-8", "3,5,7";
 * 3..min(8, K) by default); times = recorded times for against = n (eight spread over the
 * recording by default); paths = true | false (single replicas, where recorded; true). A
 * parameter that is unknown, or a value the numbers do not hold (n outside 3..K, a time not
 * recorded), is answered 422 invalid-plot naming it.
 *
 * The handler only copies the recorded text (the series' or the result's JSON, as the
 * routes without .svg send it); a thread of its own parses it, checks the request against
 * it and draws (plot.c), so the HTTP workers never draw. Like the snapshot picture a plot
 * occupies one of max-renders slots from the request until its answer is sent, and its bytes
 * (10x the text while it is parsed, then the answer) count against memory-budget. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ensemble_run.h"
#include "http.h"
#include "plot.h"

#define PLOT_LIST_MAX 64     /* side numbers or times in one request */
#define PLOT_TIMES_DEFAULT 8 /* times drawn against n when none are asked for */
#define PLOT_PARSE_FACTOR 10 /* bytes a parsed JSON text holds per byte of text (jansson) */

typedef enum { Q_P, Q_U, Q_GEL, Q_CELLS } quantity;

/* What the query asks, checked for syntax only (the numbers are checked in the job). */
typedef struct plot_req {
    quantity q;
    bool against_n, paths;
    long n[PLOT_LIST_MAX];
    size_t nn; /* 0: the default */
    double t[PLOT_LIST_MAX];
    size_t nt; /* 0: the default */
    char with[64];
} plot_req;

/* ---- the query ---- */

static const char *arg(http_req *r, const char *name)
{
    return MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, name);
}

typedef struct unknown_arg {
    const char *const *known;
    char name[64];
} unknown_arg;

static enum MHD_Result find_unknown(void *cls, enum MHD_ValueKind kind, const char *key,
                                    const char *value)
{
    (void)kind, (void)value;
    unknown_arg *u = cls;
    for (const char *const *k = u->known; *k; k++)
        if (strcmp(*k, key) == 0) return MHD_YES;
    snprintf(u->name, sizeof u->name, "%s", key);
    return MHD_NO;
}

/* 0, or -1 with the unknown parameter's name in name[cap]. */
int h_args_known(http_req *r, const char *const *known, char *name, size_t cap)
{
    unknown_arg u = {known, ""};
    MHD_get_connection_values(r->conn, MHD_GET_ARGUMENT_KIND, find_unknown, &u);
    if (!u.name[0]) return 0;
    snprintf(name, cap, "%s", u.name);
    return -1;
}

/* Side numbers "3-8,10" into n[]; -1 with a message on a malformed list. */
static int parse_sides(const char *s, long *n, size_t *count, char *msg, size_t cap)
{
    *count = 0;
    const char *p = s;
    while (*p) {
        char *end;
        long a = strtol(p, &end, 10), b = a;
        if (end == p) goto bad;
        if (*end == '-') {
            const char *q = end + 1;
            b = strtol(q, &end, 10);
            if (end == q || b < a) goto bad;
        }
        if (a < 0 || b > 100000) goto bad;
        for (long v = a; v <= b; v++) {
            if (*count == PLOT_LIST_MAX) {
                snprintf(msg, cap, "'n' lists more than %d side numbers", PLOT_LIST_MAX);
                return -1;
            }
            n[(*count)++] = v;
        }
        if (*end == ',' && end[1])
            end++;
        else if (*end)
            goto bad;
        p = end;
    }
    if (*count) return 0;
bad:
    snprintf(msg, cap, "'n' must be side numbers such as 3-8 or 3,4,6 (got '%.40s')", s);
    return -1;
}

static int parse_times(const char *s, double *t, size_t *count, char *msg, size_t cap)
{
    *count = 0;
    const char *p = s;
    while (*p) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v)) break;
        if (*count == PLOT_LIST_MAX) {
            snprintf(msg, cap, "'times' lists more than %d times", PLOT_LIST_MAX);
            return -1;
        }
        t[(*count)++] = v;
        if (*end == ',' && end[1])
            end++;
        else if (*end)
            break;
        p = end;
        if (!*p) return 0;
    }
    snprintf(msg, cap, "'times' must be recorded times such as 0,0.06,0.12 (got '%.40s')", s);
    return -1;
}

static int parse_req(http_req *r, bool ensemble, plot_req *q, char *msg, size_t cap)
{
    static const char *const known_s[] = {"quantity", "against", "n", "times", "paths", NULL};
    static const char *const known_e[] = {"quantity", "against", "n", "times",
                                          "paths",    "with",    NULL};
    char name[64];
    if (h_args_known(r, ensemble ? known_e : known_s, name, sizeof name)) {
        snprintf(msg, cap, "unknown parameter '%s' (known: quantity, against, n, times, paths%s)",
                 name, ensemble ? ", with" : "");
        return -1;
    }
    *q = (plot_req){.q = Q_P, .paths = true};
    const char *v = arg(r, "quantity");
    if (v) {
        static const char *const names[] = {"p", "u", "gel_fraction", "cells"};
        size_t i = 0;
        while (i < 4 && strcmp(v, names[i]) != 0)
            i++;
        if (i == 4) {
            snprintf(msg, cap,
                     "unknown quantity '%.40s': one of p (fractions of cells), u (per initial "
                     "cell), gel_fraction, cells",
                     v);
            return -1;
        }
        q->q = (quantity)i;
    }
    if ((v = arg(r, "against"))) {
        if (strcmp(v, "n") && strcmp(v, "t")) {
            snprintf(msg, cap, "'against' must be t or n (got '%.40s')", v);
            return -1;
        }
        q->against_n = v[0] == 'n';
    }
    if (q->against_n && (q->q == Q_GEL || q->q == Q_CELLS)) {
        snprintf(msg, cap, "against = n draws p or u over side numbers, not %s",
                 q->q == Q_GEL ? "gel_fraction" : "cells");
        return -1;
    }
    if ((v = arg(r, "n")) && parse_sides(v, q->n, &q->nn, msg, cap)) return -1;
    if ((v = arg(r, "times")) && parse_times(v, q->t, &q->nt, msg, cap)) return -1;
    if (q->nt && !q->against_n) {
        snprintf(msg, cap, "'times' picks the times drawn against = n; against = t draws them all");
        return -1;
    }
    if ((v = arg(r, "paths"))) {
        if (strcmp(v, "true") && strcmp(v, "false")) {
            snprintf(msg, cap, "'paths' must be true or false (got '%.40s')", v);
            return -1;
        }
        q->paths = v[0] == 't';
    }
    if ((v = arg(r, "with"))) snprintf(q->with, sizeof q->with, "%s", v);
    return 0;
}

/* ---- the numbers: a series or a result, seen alike ---- */

typedef struct source {
    char group[32], title[160];
    json_t *mean, *se, *paths; /* se NULL without error bars, paths NULL without paths */
    json_t *times;             /* the recording times */
    size_t count;              /* points recorded so far */
    unsigned K;
    double N;    /* initial cells (u_n = L_n / N) */
    bool series; /* u_n computed from p_n and cells */
    uint64_t replicas;
} source;

static double jv(json_t *o, const char *key, size_t i)
{
    json_t *v = json_array_get(json_object_get(o, key), i);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* The value of key ("p3", "u4", "gel_fraction", "cells", "t") at point i of o. */
static double qv(const source *s, json_t *o, const char *key, size_t i)
{
    if (s->series && key[0] == 'u' && key[1] >= '0' && key[1] <= '9') {
        char p[24];
        snprintf(p, sizeof p, "p%s", key + 1);
        return jv(o, p, i) * jv(o, "cells", i) / s->N;
    }
    return jv(o, key, i);
}

/* A source from the text of an ensemble's result (series false) or a session's series. */
static int source_from(json_t *doc, bool series, double N, const char *title, const char *group,
                       source *s, char *msg, size_t cap)
{
    *s = (source){.series = series, .N = N, .replicas = 1};
    json_t *k = json_object_get(doc, "K");
    s->times = json_object_get(doc, "times");
    s->K = json_is_integer(k) ? (unsigned)json_integer_value(k) : 0;
    if (!json_is_array(s->times) || s->K < 3) {
        snprintf(msg, cap, "the recorded numbers could not be read");
        return -1;
    }
    if (series) {
        s->mean = doc;
        snprintf(s->group, sizeof s->group, "%.31s", group);
        s->count = (size_t)json_integer_value(json_object_get(doc, "points"));
        snprintf(s->title, sizeof s->title, "%.159s", title);
    } else {
        s->mean = json_object_get(doc, "mean");
        s->replicas = (uint64_t)json_integer_value(json_object_get(doc, "replicas"));
        s->N = (double)json_integer_value(json_object_get(doc, "initial_cells"));
        if (s->replicas >= 2) s->se = json_object_get(doc, "se");
        s->paths = json_object_get(doc, "paths");
        s->count = json_array_size(s->times);
        const char *model = json_string_value(json_object_get(doc, "model"));
        const char *preset = json_string_value(json_object_get(doc, "preset"));
        snprintf(s->group, sizeof s->group, "%.31s", model ? model : "ensemble");
        snprintf(s->title, sizeof s->title, "%.31s %.31s, %llu cells, %llu replica%s", s->group,
                 preset ? preset : "", (unsigned long long)s->N, (unsigned long long)s->replicas,
                 s->replicas == 1 ? "" : "s");
    }
    if (!json_is_object(s->mean) || s->count > json_array_size(s->times)) {
        snprintf(msg, cap, "the recorded numbers could not be read");
        return -1;
    }
    return 0;
}

/* The index of recorded (and reached) time t in s, or -1. */
static long time_index(const source *s, double t)
{
    for (size_t i = 0; i < s->count; i++) {
        double r = json_number_value(json_array_get(s->times, i));
        if (fabs(r - t) <= 1e-9 * fmax(1, fabs(t))) return (long)i;
    }
    return -1;
}

/* ---- the chart ---- */

static const char *const qnames[] = {"p", "u", "gel_fraction", "cells"};

static void key_of(quantity q, long n, char *buf, size_t cap)
{
    if (q == Q_P || q == Q_U)
        snprintf(buf, cap, "%s%ld", qnames[q], n);
    else
        snprintf(buf, cap, "%s", qnames[q]);
}

/* One quantity of s against t: its paths (faint), then its mean (with a band). */
static int add_time_lines(plot_chart *c, const source *s, const plot_req *q, long n,
                          const char *dash, bool named, bool mean_pass)
{
    char key[24];
    key_of(q->q, n, key, sizeof key);
    const char *color = (q->q == Q_P || q->q == Q_U) ? plot_side_color(n) : "#222";
    if (!mean_pass) {
        for (size_t r = 0; q->paths && r < json_array_size(s->paths); r++) {
            json_t *p = json_array_get(s->paths, r);
            plot_line *l = plot_add_line(c, s->count, false);
            if (!l) return -1;
            snprintf(l->key, sizeof l->key, "%s", key);
            snprintf(l->group, sizeof l->group, "%.31s", s->group);
            l->role = PLOT_PATH;
            l->replica = (long)json_integer_value(json_object_get(p, "replica"));
            snprintf(l->color, sizeof l->color, "%s", color);
            l->dash = dash, l->width = 0.8, l->opacity = 0.18;
            for (size_t i = 0; i < s->count; i++) {
                l->x[i] = qv(s, p, "t", i);
                l->y[i] = qv(s, p, key, i);
            }
        }
        return 0;
    }
    plot_line *l = plot_add_line(c, s->count, s->se != NULL);
    if (!l) return -1;
    snprintf(l->key, sizeof l->key, "%s", key);
    snprintf(l->group, sizeof l->group, "%.31s", s->group);
    l->role = s->replicas >= 2 ? PLOT_MEAN : PLOT_VALUE;
    snprintf(l->color, sizeof l->color, "%s", color);
    l->dash = dash;
    if (q->q == Q_P || q->q == Q_U)
        snprintf(l->label, sizeof l->label, "%ld-gons%s%.31s", n, named ? " " : "",
                 named ? s->group : "");
    else
        snprintf(l->label, sizeof l->label, "%s%s%.31s", q->q == Q_GEL ? "gel fraction" : "cells",
                 named ? " " : "", named ? s->group : "");
    for (size_t i = 0; i < s->count; i++) {
        l->x[i] = qv(s, s->mean, "t", i);
        l->y[i] = qv(s, s->mean, key, i);
        if (l->se) l->se[i] = qv(s, s->se, key, i);
    }
    return 0;
}

/* The distribution over n of s at recorded time index ti. */
static int add_sides_line(plot_chart *c, const source *s, const plot_req *q, const long *ns,
                          size_t nn, size_t ti, size_t k, size_t of, const char *dash, bool named)
{
    plot_line *l = plot_add_line(c, nn, s->se != NULL);
    if (!l) return -1;
    double t = json_number_value(json_array_get(s->times, ti));
    snprintf(l->key, sizeof l->key, "t=" PLOT_NUM, t);
    snprintf(l->group, sizeof l->group, "%.31s", s->group);
    snprintf(l->label, sizeof l->label, "t = %.4g%s%.31s", t, named ? " " : "",
             named ? s->group : "");
    l->role = s->replicas >= 2 ? PLOT_MEAN : PLOT_VALUE;
    l->dash = dash;
    l->marks = true;
    l->width = 1.6;
    plot_ramp_color(k, of, l->color);
    for (size_t j = 0; j < nn; j++) {
        char key[24];
        key_of(q->q, ns[j], key, sizeof key);
        l->x[j] = (double)ns[j];
        l->y[j] = qv(s, s->mean, key, ti);
        if (l->se) l->se[j] = qv(s, s->se, key, ti);
    }
    return 0;
}

/* The side numbers drawn: q's, or 3..min(8, K). */
static size_t sides_drawn(const plot_req *q, const source *s, long *ns)
{
    if (q->nn) {
        memcpy(ns, q->n, q->nn * sizeof *ns);
        return q->nn;
    }
    size_t k = 0;
    for (long n = 3; n <= 8 && n <= (long)s->K; n++)
        ns[k++] = n;
    return k;
}

/* Check q against the sources: 0, or -1 with the message of a 422. */
static int check_req(const plot_req *q, const source *src, size_t nsrc, const long *ns, size_t nn,
                     char *msg, size_t cap)
{
    for (size_t j = 0; j < nsrc; j++) {
        const source *s = &src[j];
        for (size_t i = 0; i < nn && (q->q == Q_P || q->q == Q_U); i++)
            if (ns[i] < 3 || ns[i] > (long)s->K) {
                snprintf(msg, cap,
                         "n = %ld is outside the recorded side numbers 3..%u (K = %u%s%s)", ns[i],
                         s->K, s->K, nsrc > 1 ? " in " : "", nsrc > 1 ? s->group : "");
                return -1;
            }
        if (q->against_n && !s->count) {
            snprintf(msg, cap, "nothing is recorded yet%s%s: no time to draw against n",
                     nsrc > 1 ? " in " : "", nsrc > 1 ? s->group : "");
            return -1;
        }
        for (size_t i = 0; i < q->nt; i++)
            if (time_index(s, q->t[i]) < 0) {
                double a = json_number_value(json_array_get(s->times, 0));
                double b = s->count ? json_number_value(json_array_get(s->times, s->count - 1)) : a;
                snprintf(msg, cap,
                         "t = %.10g is not a recorded time%s%s (%zu recorded so far, from %.10g "
                         "to %.10g)",
                         q->t[i], nsrc > 1 ? " of " : "", nsrc > 1 ? s->group : "", s->count, a, b);
                return -1;
            }
    }
    return 0;
}

static void labels(plot_chart *c, const plot_req *q, const source *src, size_t nsrc)
{
    static const char *const ylab[] = {"fraction of cells p_n", "n-gons per initial cell u_n",
                                       "gel fraction", "cells"};
    snprintf(c->xlabel, sizeof c->xlabel, "%s",
             q->against_n ? "sides n" : "t (ruptures / initial cells)");
    if (src[0].replicas >= 2)
        snprintf(c->ylabel, sizeof c->ylabel, "%s (mean of %llu, +-1 SE)", ylab[q->q],
                 (unsigned long long)src[0].replicas);
    else
        snprintf(c->ylabel, sizeof c->ylabel, "%s", ylab[q->q]);
    if (nsrc > 1) {
        snprintf(c->title, sizeof c->title, "%.150s (solid)", src[0].title);
        snprintf(c->subtitle, sizeof c->subtitle, "%.150s (dashed)", src[1].title);
    } else
        snprintf(c->title, sizeof c->title, "%s", src[0].title);
    c->xinteger = q->against_n;
}

#define DASH "6 4" /* the second source's lines, as the dashboard's kinetic overlay */

/* Fill c from the sources as q asks: 0, -1 with a 422's message, -2 out of memory. */
static int build_chart(const plot_req *q, const source *src, size_t nsrc, plot_chart *c, char *msg,
                       size_t cap)
{
    long ns[PLOT_LIST_MAX];
    size_t nn = sides_drawn(q, &src[0], ns);
    if (check_req(q, src, nsrc, ns, nn, msg, cap)) return -1;
    labels(c, q, src, nsrc);
    if (!q->against_n) {
        size_t nq = (q->q == Q_P || q->q == Q_U) ? nn : 1;
        for (int pass = 0; pass < 2; pass++) /* every path under every mean */
            for (size_t j = 0; j < nsrc; j++)
                for (size_t i = 0; i < nq; i++)
                    if (add_time_lines(c, &src[j], q, nq == nn ? ns[i] : 0, j ? DASH : NULL,
                                       nsrc > 1, pass == 1))
                        return -2;
        return 0;
    }
    size_t ti[PLOT_LIST_MAX], nt = q->nt;
    for (size_t j = 0; j < nsrc; j++) {
        if (q->nt) {
            for (size_t i = 0; i < nt; i++)
                ti[i] = (size_t)time_index(&src[j], q->t[i]);
        } else { /* spread over what the first source recorded */
            size_t cnt = src[0].count, k = cnt < PLOT_TIMES_DEFAULT ? cnt : PLOT_TIMES_DEFAULT;
            nt = 0;
            for (size_t i = 0; i < k; i++) {
                size_t idx = k > 1 ? i * (cnt - 1) / (k - 1) : 0;
                double t = json_number_value(json_array_get(src[0].times, idx));
                long at = time_index(&src[j], t);
                if (at < 0) {
                    snprintf(msg, cap,
                             "t = %.10g (drawn by default) is not recorded in %s: ask "
                             "for times both record",
                             t, src[j].group);
                    return -1;
                }
                ti[nt++] = (size_t)at;
            }
        }
        for (size_t i = 0; i < nt; i++)
            if (add_sides_line(c, &src[j], q, ns, nn, ti[i], i, nt, j ? DASH : NULL, nsrc > 1))
                return -2;
    }
    return 0;
}

/* ---- the job: parse, check and draw off the HTTP workers ---- */

typedef struct plot_job {
    http_req *r;
    bool csv, series;
    plot_req q;
    /* the numbers as JSON, the first and the ?with source: a session's series text (owned,
     * malloc'd) or an ensemble's own result text, read through the handle ent[i] */
    const char *text[2];
    size_t len[2];
    char *owned;
    ens_entry *ent[2];
    size_t ntext;
    double N;        /* a session's initial cells */
    char title[160]; /* a session's title */
    char group[32];  /* a session's model */
    size_t reserved; /* bytes of the memory budget held while the job runs */
    /* outcome: status 0 and out, or a problem */
    unsigned status;
    const char *slug;
    char msg[300];
    model_buf out;
} plot_job;

/* Drop source i's text: the series' copy, or the handle on the ensemble holding it. */
static void release_text(plot_job *j, size_t i)
{
    if (j->ent[i]) ens_entry_release(j->r->server->ensembles, j->ent[i]);
    j->ent[i] = NULL;
    if (i == 0) free(j->owned);
    if (i == 0) j->owned = NULL;
    j->text[i] = NULL;
}

static void plot_work(plot_job *j)
{
    json_t *doc[2] = {NULL, NULL};
    source src[2];
    plot_chart c = {0};
    for (size_t i = 0; i < j->ntext; i++) {
        doc[i] = json_loadb(j->text[i], j->len[i], 0, NULL);
        release_text(j, i);
        if (!doc[i]) goto nomem; /* the server's own JSON: only memory can fail it */
        if (source_from(doc[i], j->series, j->N, j->title, j->group, &src[i], j->msg,
                        sizeof j->msg)) {
            j->status = 500, j->slug = "internal";
            goto out;
        }
    }
    if (j->ntext == 2 && strcmp(src[0].group, src[1].group) == 0)
        snprintf(src[1].group + strlen(src[1].group), sizeof src[1].group - strlen(src[1].group),
                 " (with)");
    int rc = build_chart(&j->q, src, j->ntext, &c, j->msg, sizeof j->msg);
    if (rc == -1) {
        j->status = 422, j->slug = "invalid-plot";
        goto out;
    }
    if (rc || (j->csv ? plot_csv(&c, &j->out) : plot_svg(&c, &j->out))) goto nomem;
    goto out;
nomem:
    j->status = 503, j->slug = "out-of-memory";
    snprintf(j->msg, sizeof j->msg, "out of memory drawing the plot");
out:
    if (j->status) model_buf_free(&j->out);
    plot_chart_free(&c);
    json_decref(doc[0]);
    json_decref(doc[1]);
}

static void *plot_thread(void *arg)
{
    plot_job *j = arg;
    sess_table *t = j->r->server->table;
    plot_work(j);
    http_wake(j->r); /* from here on j and its request may be gone */
    sess_table_job_end(t);
    return NULL;
}

static void job_free(plot_job *j)
{
    for (size_t i = 0; i < 2; i++)
        release_text(j, i);
    model_buf_free(&j->out);
    free(j);
}

static enum MHD_Result plot_answer(http_req *r)
{
    plot_job *j = r->wjob;
    r->wjob = NULL;
    enum MHD_Result res =
        h_send_drawing(r, j->reserved, j->status, j->slug, j->msg, j->csv, &j->out);
    job_free(j);
    return res;
}

/* Run j off the HTTP workers and answer r when it is done (the render slot is held). */
enum MHD_Result h_render_async(http_req *r, void *(*fn)(void *), void *j,
                               enum MHD_Result (*answer)(http_req *r))
{
    r->wjob = j;
    pthread_mutex_init(&r->wlock, NULL);
    r->wlock_init = true;
    pthread_t th;
    pthread_attr_t at;
    pthread_attr_init(&at);
    pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
    sess_table_job_begin(r->server->table);
    int rc = pthread_create(&th, &at, fn, j);
    pthread_attr_destroy(&at);
    if (rc) fn(j); /* no thread to be had: draw here */
    return http_wait(r, answer);
}

/* Reserve the job's parsing bytes and start it; on failure answer at once. */
static enum MHD_Result start_job(http_req *r, plot_job *j)
{
    srv *sv = r->server;
    size_t bytes = 0;
    for (size_t i = 0; i < j->ntext; i++)
        bytes += j->len[i] * PLOT_PARSE_FACTOR;
    if (sess_table_reserve_bytes(sv->table, bytes) != SESS_OK) {
        job_free(j);
        h_render_end(sv);
        return http_problem(r, 503, "limit-exceeded",
                            "drawing the plot needs about %zu bytes; with what is held that "
                            "exceeds memory-budget = %llu",
                            bytes, (unsigned long long)sv->cfg.memory_budget);
    }
    j->reserved = bytes;
    return h_render_async(r, plot_thread, j, plot_answer);
}

/* A new job for r, its query parsed; NULL after answering (the render slot released). */
static plot_job *new_job(http_req *r, bool csv, bool ensemble, enum MHD_Result *sent)
{
    char msg[300];
    plot_req q;
    if (parse_req(r, ensemble, &q, msg, sizeof msg)) {
        h_render_end(r->server);
        *sent = http_problem(r, 422, "invalid-plot", "%s", msg);
        return NULL;
    }
    plot_job *j = calloc(1, sizeof *j);
    if (!j) {
        h_render_end(r->server);
        *sent = http_problem(r, 503, "out-of-memory", "out of memory");
        return NULL;
    }
    j->r = r;
    j->csv = csv;
    j->q = q;
    return j;
}

static enum MHD_Result session_plot(http_req *r, bool csv)
{
    enum MHD_Result sent;
    if (!h_render_begin(r, &sent)) return sent;
    plot_job *j = new_job(r, csv, false, &sent);
    if (!j) return sent;
    session *s = h_lookup(r, &sent);
    if (!s) {
        job_free(j);
        h_render_end(r->server);
        return sent;
    }
    sess_view v;
    bool none = false;
    size_t len = 0; /* vrc != 0: no text, and no length */
    int vrc = sess_view_get(s, &v);
    j->owned = vrc ? NULL : sess_series_text(s, false, &len, &none);
    j->text[0] = j->owned;
    j->len[0] = len;
    char id[24];
    snprintf(id, sizeof id, "%s", sess_id(s));
    sess_release(r->server->table, s);
    if (!vrc) {
        j->series = true;
        j->ntext = 1;
        j->N = (double)v.sum.initial_cells;
        snprintf(j->group, sizeof j->group, "%.31s", v.cls->name);
        snprintf(j->title, sizeof j->title, "session %s: %s %s, %llu cells", id, v.cls->name,
                 v.preset, (unsigned long long)v.sum.initial_cells);
        sess_view_free(&v);
    }
    if (!j->text[0]) {
        job_free(j);
        h_render_end(r->server);
        if (none)
            return http_problem(r, 404, "no-series",
                                "session '%s' records no series (POST /v1/sessions/%s/record)", id,
                                id);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    return start_job(r, j);
}

/* The result text of ensemble id into *text; 0, or -1 with the problem queued. */
static int ensemble_text(http_req *r, const char *id, bool in_query, plot_job *j, size_t i,
                         enum MHD_Result *sent)
{
    ens_table *t = r->server->ensembles;
    ens_entry *e = ens_table_get(t, id, r->user);
    if (!e) {
        *sent = in_query ? http_problem(r, 422, "invalid-plot", "with: no ensemble '%.64s'", id)
                         : http_problem(r, 404, "unknown-ensemble", "no ensemble '%s'", id);
        return -1;
    }
    const char *state;
    if (ens_entry_result(t, e, false, &j->text[i], &j->len[i], &state) == ENS_RESULT_NOT_DONE) {
        ens_entry_release(t, e);
        *sent = http_problem(r, 409, "not-done",
                             "ensemble '%.64s' is %s: it has numbers to plot only once it is done",
                             id, state);
        return -1;
    }
    j->ent[i] = e; /* the text is the entry's: held until parsed */
    return 0;
}

static enum MHD_Result ensemble_plot(http_req *r, bool csv)
{
    enum MHD_Result sent;
    if (!h_render_begin(r, &sent)) return sent;
    plot_job *j = new_job(r, csv, true, &sent);
    if (!j) return sent;
    if (ensemble_text(r, r->args[0], false, j, 0, &sent) ||
        (j->q.with[0] && ensemble_text(r, j->q.with, true, j, 1, &sent))) {
        job_free(j);
        h_render_end(r->server);
        return sent;
    }
    j->ntext = j->q.with[0] ? 2 : 1;
    return start_job(r, j);
}

enum MHD_Result h_session_plot_svg(http_req *r)
{
    return session_plot(r, false);
}
enum MHD_Result h_session_plot_csv(http_req *r)
{
    return session_plot(r, true);
}
enum MHD_Result h_ensemble_plot_svg(http_req *r)
{
    return ensemble_plot(r, false);
}
enum MHD_Result h_ensemble_plot_csv(http_req *r)
{
    return ensemble_plot(r, true);
}
