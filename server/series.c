/* series.c -- a session's recorded time series (series.h).
 *
 * Two copies of the points: the recorder's, written by the stepping thread alone, and
 * pts[], appended under lock by the recorder's notify callback and read by renders. Both
 * are sized for every recording time up front, so taking a point never allocates. */
#include "series.h"

#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonmodel.h"

struct sess_series {
    recorder *rec;        /* the stepping thread's */
    pthread_mutex_t lock; /* guards pts and count */
    double *pts;          /* rec_ntimes rows of rec_stride (rec_width(kmax), statistics) */
    size_t count;
    unsigned kmax;
    size_t w; /* doubles per point: rec_stride */
};

static void on_point(void *ctx, size_t i, const double *point)
{
    sess_series *s = ctx;
    size_t w = s->w;
    pthread_mutex_lock(&s->lock);
    memcpy(s->pts + i * w, point, w * sizeof *point);
    s->count = i + 1;
    pthread_mutex_unlock(&s->lock);
}

sess_series *series_new(const double *times, size_t n, unsigned kmax, const char *const *stats,
                        size_t nstats, model_error *err)
{
    sess_series *s = calloc(1, sizeof *s);
    if (!s) {
        model_error_set(err, MODEL_ENOMEM, "out of memory");
        return NULL;
    }
    if (rec_new(times, n, kmax, &s->rec, err)) {
        free(s);
        return NULL;
    }
    if (rec_set_stats(s->rec, stats, nstats, err)) {
        rec_free(s->rec);
        free(s);
        return NULL;
    }
    s->kmax = kmax;
    s->w = rec_stride(s->rec);
    s->pts = malloc(n * s->w * sizeof *s->pts);
    if (!s->pts) {
        rec_free(s->rec);
        free(s);
        model_error_set(err, MODEL_ENOMEM, "out of memory for %zu recording times", n);
        return NULL;
    }
    pthread_mutex_init(&s->lock, NULL);
    rec_set_notify(s->rec, on_point, s);
    return s;
}

void series_free(sess_series *s)
{
    if (!s) return;
    rec_free(s->rec);
    free(s->pts);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

size_t series_mem_estimate(size_t n, unsigned kmax)
{
    return sizeof(sess_series) + rec_mem_estimate(n, kmax) +
           n * (rec_width(kmax) + REC_STATS_MAX) * sizeof(double);
}

int series_catch_up(sess_series *s, const model *m, model_error *err)
{
    return rec_catch_up(s->rec, m, err);
}

int series_step(sess_series *s, model *m, const model_step_req *req, model_step_result *res,
                model_error *err)
{
    return rec_step(s->rec, m, req, res, err);
}

/* ---- rendering ---- */

/* Column c of a point: t, cells, gel_fraction, [error_estimate], p3..pK, the statistics. */
static size_t ncols(const sess_series *s, bool err_col)
{
    return 3 + (err_col ? 1 : 0) + (s->kmax - 2) + rec_nstats(s->rec);
}

/* Column c's name (a static string or buf) and its source column in a point. */
static const char *col_name(const sess_series *s, bool err_col, size_t c, char *buf, size_t cap,
                            size_t *src)
{
    static const char *const fixed[] = {"t", "cells", "gel_fraction", "error_estimate"};
    size_t nf = err_col ? 4 : 3, np = s->kmax - 2;
    if (c < nf) {
        *src = c; /* REC_T, REC_CELLS, REC_GEL, REC_ERR */
        return fixed[c];
    }
    if (c < nf + np) {
        snprintf(buf, cap, "p%zu", 3 + c - nf);
        *src = REC_L3 + c - nf;
        return buf;
    }
    *src = rec_width(s->kmax) + c - nf - np;
    return rec_stat_name(s->rec, c - nf - np);
}

/* Value of column src of point p (p_n = L_n / cells; the statistics as recorded). */
static double value(const sess_series *s, const double *p, size_t src)
{
    if (src < REC_L3 || src >= rec_width(s->kmax)) return p[src];
    return p[REC_CELLS] > 0 ? p[src] / p[REC_CELLS] : 0;
}

/* The statistics recorded, as a list of names. */
static json_t *stats_list(const sess_series *s)
{
    json_t *a = json_array();
    for (size_t j = 0; j < rec_nstats(s->rec); j++)
        json_array_append_new(a, json_string(rec_stat_name(s->rec, j)));
    return a;
}

static char *render_json(sess_series *s, const double *pts, size_t count, bool err_col,
                         const json_t *prov, size_t *len)
{
    size_t w = s->w;
    json_t *o = json_object(), *times = json_array();
    const double *tv = rec_times(s->rec);
    for (size_t i = 0; i < rec_ntimes(s->rec); i++)
        json_array_append_new(times, json_real(tv[i]));
    json_object_set_new(o, "K", json_integer(s->kmax));
    json_object_set_new(o, "times", times);
    json_object_set_new(o, "points", json_integer((json_int_t)count));
    if (rec_nstats(s->rec)) json_object_set_new(o, "statistics", stats_list(s));
    char buf[16];
    for (size_t c = 0; c < ncols(s, err_col); c++) {
        size_t src;
        const char *name = col_name(s, err_col, c, buf, sizeof buf, &src);
        json_t *a = json_array();
        for (size_t i = 0; i < count; i++) {
            double x = value(s, pts + i * w, src);
            json_array_append_new(a, isfinite(x) ? json_real(x) : json_null());
        }
        json_object_set_new(o, name, a);
    }
    /* a copy: the session's object is read by other threads, and refcounts are writes */
    if (prov) json_object_set_new(o, "provenance", json_deep_copy(prov));
    char *text = jm_dumps(o, len);
    json_decref(o);
    char *nl = text ? realloc(text, *len + 2) : NULL;
    if (!nl) {
        free(text);
        return NULL;
    }
    nl[(*len)++] = '\n';
    nl[*len] = '\0';
    return nl;
}

static char *render_csv(sess_series *s, const double *pts, size_t count, bool err_col, size_t *len)
{
    size_t w = s->w;
    model_buf b = {0};
    char buf[16];
    int rc = model_buf_append(&b, "time", 4);
    for (size_t c = 0; c < ncols(s, err_col) && !rc; c++) {
        size_t src;
        rc = model_buf_printf(&b, ",%s", col_name(s, err_col, c, buf, sizeof buf, &src));
    }
    if (!rc) rc = model_buf_append(&b, "\n", 1);
    const double *tv = rec_times(s->rec);
    for (size_t i = 0; i < count && !rc; i++) {
        rc = model_buf_printf(&b, "%.17g", tv[i]);
        for (size_t c = 0; c < ncols(s, err_col) && !rc; c++) {
            size_t src;
            col_name(s, err_col, c, buf, sizeof buf, &src);
            double x = value(s, pts + i * w, src);
            rc = isfinite(x) ? model_buf_printf(&b, ",%.17g", x) : model_buf_append(&b, ",", 1);
        }
        if (!rc) rc = model_buf_append(&b, "\n", 1);
    }
    if (rc) {
        model_buf_free(&b);
        return NULL;
    }
    *len = b.len;
    return b.data;
}

char *series_render(sess_series *s, const model_class *cls, const json_t *prov, bool csv,
                    size_t *len)
{
    size_t w = s->w;
    pthread_mutex_lock(&s->lock); /* copy, then render without the lock */
    size_t count = s->count;
    double *pts = malloc((count ? count : 1) * w * sizeof *pts);
    if (pts) memcpy(pts, s->pts, count * w * sizeof *pts);
    pthread_mutex_unlock(&s->lock);
    if (!pts) return NULL;
    bool err_col = cls->deterministic; /* the chains have no error estimate */
    char *text = csv ? render_csv(s, pts, count, err_col, len)
                     : render_json(s, pts, count, err_col, prov, len);
    free(pts);
    return text;
}

size_t series_count(sess_series *s)
{
    pthread_mutex_lock(&s->lock);
    size_t n = s->count;
    pthread_mutex_unlock(&s->lock);
    return n;
}

json_t *series_point_json(sess_series *s, const model_class *cls, size_t i)
{
    size_t w = s->w;
    double p[w];
    pthread_mutex_lock(&s->lock);
    bool have = i < s->count;
    if (have) memcpy(p, s->pts + i * w, w * sizeof *p);
    pthread_mutex_unlock(&s->lock);
    json_t *o = have ? json_object() : NULL;
    if (!o) return NULL;
    bool err_col = cls->deterministic;
    json_object_set_new(o, "index", json_integer((json_int_t)i));
    json_object_set_new(o, "time", json_real(rec_times(s->rec)[i]));
    char buf[16];
    for (size_t c = 0; c < ncols(s, err_col); c++) {
        size_t src;
        const char *name = col_name(s, err_col, c, buf, sizeof buf, &src);
        double x = value(s, p, src);
        json_object_set_new(o, name, isfinite(x) ? json_real(x) : json_null());
    }
    return o;
}

int series_from_record(json_t *record, const model_class *cls, uint64_t max_times,
                       sess_series **out, size_t *bytes, ensj_error *e)
{
    *out = NULL;
    *bytes = 0;
    ensj_limits lim = {1, max_times, max_times};
    double *times;
    size_t n, nstats;
    unsigned K;
    const char *stats[REC_STATS_MAX];
    if (ensj_record(record, &lim, cls, &times, &n, &K, stats, &nstats, e)) return -1;
    model_error me = {0};
    *out = series_new(times, n, K, stats, nstats, &me);
    free(times);
    if (!*out) {
        bool nomem = me.code == MODEL_ENOMEM;
        e->status = nomem ? 503 : 422;
        e->type = nomem ? "out-of-memory" : "invalid-field";
        snprintf(e->msg, sizeof e->msg, "%s", me.msg);
        return -1;
    }
    *bytes = series_mem_estimate(n, K);
    return 0;
}
