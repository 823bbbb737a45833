/* series.c -- a session's recorded time series (series.h).
 *
 * Two copies of the points: the recorder's, written by the stepping thread alone, and
 * pts[], appended under lock by the recorder's notify callback and read by renders. Both
 * are sized for every recording time up front, so taking a point never allocates. Readers
 * see the first `shown` points only: those of the state the session has published
 * (series_publish), so a step's last points appear with its commit, not before. */
#include "series.h"

#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonmodel.h"

struct sess_series {
    recorder *rec;        /* the stepping thread's */
    pthread_mutex_t lock; /* guards pts, count and shown */
    double *pts;          /* rec_ntimes rows of rec_stride (rec_width(kmax), statistics) */
    size_t count;         /* points taken */
    size_t shown;         /* points readers see (<= count) */
    unsigned kmax;
    size_t w;        /* doubles per point: rec_stride */
    uint64_t serial; /* series_serial */
};

static atomic_uint_fast64_t next_serial = 1;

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
    s->serial = atomic_fetch_add(&next_serial, 1);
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
    int rc = rec_catch_up(s->rec, m, err);
    if (!rc) series_publish(s);
    return rc;
}

void series_publish(sess_series *s)
{
    pthread_mutex_lock(&s->lock);
    s->shown = s->count;
    pthread_mutex_unlock(&s->lock);
}

int series_step(sess_series *s, model *m, const model_step_req *req, model_step_result *res,
                model_error *err)
{
    return rec_step(s->rec, m, req, res, err);
}

/* ---- rendering ---- */

/* What a rendering reads, copied out of the series (under its lock) so that it renders
 * with no lock held and whatever happens to the series meanwhile. */
struct series_copy {
    unsigned kmax;
    size_t w, count, nstats;
    const char *stats[REC_STATS_MAX]; /* model_stat_name's static names */
    double *times;                    /* every recording time (rec_ntimes) */
    size_t ntimes;
    double *pts; /* count points of w doubles */
};

/* Column c of a point: t, cells, gel_fraction, [error_estimate], p3..pK, the statistics. */
static size_t ncols(const series_copy *s, bool err_col)
{
    return 3 + (err_col ? 1 : 0) + (s->kmax - 2) + s->nstats;
}

/* Column c's name (a static string or buf) and its source column in a point. */
static const char *col_name(const series_copy *s, bool err_col, size_t c, char *buf, size_t cap,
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
    return s->stats[c - nf - np];
}

/* Value of column src of point p (p_n = L_n / cells; the statistics as recorded). */
static double value(unsigned kmax, const double *p, size_t src)
{
    if (src < REC_L3 || src >= rec_width(kmax)) return p[src];
    return p[REC_CELLS] > 0 ? p[src] / p[REC_CELLS] : 0;
}

/* The JSON written straight into b (as jm_dumps would give the object of series.h). */
static int write_json(model_buf *b, const series_copy *s, bool err_col, const char *prov,
                      size_t plen)
{
    int rc = model_buf_printf(b, "{\"K\":%u,\"times\":[", s->kmax);
    for (size_t i = 0; i < s->ntimes && !rc; i++) {
        if (i) rc = model_buf_append(b, ",", 1);
        if (!rc) rc = jm_buf_real(b, s->times[i]);
    }
    if (!rc) rc = model_buf_printf(b, "],\"points\":%zu", s->count);
    if (s->nstats && !rc) {
        rc = model_buf_append(b, ",\"statistics\":[", 15);
        for (size_t j = 0; j < s->nstats && !rc; j++) {
            if (j) rc = model_buf_append(b, ",", 1);
            if (!rc) rc = jm_buf_str(b, s->stats[j]);
        }
        if (!rc) rc = model_buf_append(b, "]", 1);
    }
    char buf[16];
    for (size_t c = 0; c < ncols(s, err_col) && !rc; c++) {
        size_t src;
        const char *name = col_name(s, err_col, c, buf, sizeof buf, &src);
        rc = model_buf_append(b, ",", 1);
        if (!rc) rc = jm_buf_str(b, name);
        if (!rc) rc = model_buf_append(b, ":[", 2);
        for (size_t i = 0; i < s->count && !rc; i++) {
            if (i) rc = model_buf_append(b, ",", 1);
            if (!rc) rc = jm_buf_real(b, value(s->kmax, s->pts + i * s->w, src));
        }
        if (!rc) rc = model_buf_append(b, "]", 1);
    }
    if (prov && !rc) rc = model_buf_append(b, ",\"provenance\":", 14);
    if (prov && !rc) rc = model_buf_append(b, prov, plen);
    if (!rc) rc = model_buf_append(b, "}\n", 2);
    return rc;
}

static int write_csv(model_buf *b, const series_copy *s, bool err_col)
{
    char buf[16];
    int rc = model_buf_append(b, "time", 4);
    for (size_t c = 0; c < ncols(s, err_col) && !rc; c++) {
        size_t src;
        rc = model_buf_printf(b, ",%s", col_name(s, err_col, c, buf, sizeof buf, &src));
    }
    if (!rc) rc = model_buf_append(b, "\n", 1);
    for (size_t i = 0; i < s->count && !rc; i++) {
        char num[40]; /* numbers as in JSON: shortest round-trip */
        rc = model_buf_append(b, num, (size_t)jm_real(s->times[i], num, sizeof num));
        for (size_t c = 0; c < ncols(s, err_col) && !rc; c++) {
            size_t src;
            col_name(s, err_col, c, buf, sizeof buf, &src);
            double x = value(s->kmax, s->pts + i * s->w, src);
            rc = isfinite(x) ? model_buf_printf(b, ",%.*s", jm_real(x, num, sizeof num), num)
                             : model_buf_append(b, ",", 1);
        }
        if (!rc) rc = model_buf_append(b, "\n", 1);
    }
    return rc;
}

size_t series_text_bound(sess_series *s, size_t count, bool csv)
{
    /* a number is at most 24 characters and its separator; a point is also copied */
    size_t cols = 4 + (s->kmax - 2) + rec_nstats(s->rec) + 1;
    double numbers = (double)count * (double)cols + (double)rec_ntimes(s->rec);
    double copy = (double)(count * s->w + rec_ntimes(s->rec)) * sizeof(double);
    double text = 25.0 * numbers + 64.0 * (double)cols + 4096;
    (void)csv; /* CSV writes the same numbers (shortest round-trip, at most 24 characters) */
    double all = copy + text + sizeof(series_copy);
    return all >= (double)SIZE_MAX ? SIZE_MAX : (size_t)all;
}

series_copy *series_copy_take(sess_series *s, size_t count)
{
    series_copy *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->kmax = s->kmax;
    c->w = s->w;
    c->nstats = rec_nstats(s->rec);
    for (size_t j = 0; j < c->nstats; j++)
        c->stats[j] = rec_stat_name(s->rec, j);
    c->ntimes = rec_ntimes(s->rec);
    c->times = malloc((c->ntimes ? c->ntimes : 1) * sizeof *c->times);
    pthread_mutex_lock(&s->lock);
    c->count = count < s->shown ? count : s->shown;
    c->pts = malloc((c->count ? c->count : 1) * c->w * sizeof *c->pts);
    if (c->pts) memcpy(c->pts, s->pts, c->count * c->w * sizeof *c->pts);
    pthread_mutex_unlock(&s->lock);
    if (!c->times || !c->pts) {
        series_copy_free(c);
        return NULL;
    }
    memcpy(c->times, rec_times(s->rec), c->ntimes * sizeof *c->times);
    return c;
}

void series_copy_free(series_copy *c)
{
    if (!c) return;
    free(c->times);
    free(c->pts);
    free(c);
}

char *series_copy_render(const series_copy *c, const model_class *cls, const char *prov,
                         size_t plen, bool csv, size_t *len)
{
    bool err_col = cls->deterministic; /* the chains have no error estimate */
    model_buf b = {0};
    int rc = csv ? write_csv(&b, c, err_col) : write_json(&b, c, err_col, prov, plen);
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
    size_t plen = 0;
    char *ptext = prov && !csv ? jm_dumps(prov, &plen) : NULL;
    series_copy *c = prov && !csv && !ptext ? NULL : series_copy_take(s, SIZE_MAX);
    char *text = c ? series_copy_render(c, cls, ptext, plen, csv, len) : NULL;
    series_copy_free(c);
    free(ptext);
    return text;
}

uint64_t series_serial(const sess_series *s)
{
    return s->serial;
}

size_t series_count(sess_series *s)
{
    pthread_mutex_lock(&s->lock);
    size_t n = s->shown;
    pthread_mutex_unlock(&s->lock);
    return n;
}

json_t *series_point_json(sess_series *s, const model_class *cls, size_t i)
{
    size_t w = s->w;
    double p[w];
    series_copy shape = {.kmax = s->kmax, .w = w, .nstats = rec_nstats(s->rec)};
    for (size_t j = 0; j < shape.nstats; j++)
        shape.stats[j] = rec_stat_name(s->rec, j);
    pthread_mutex_lock(&s->lock);
    bool have = i < s->shown;
    if (have) memcpy(p, s->pts + i * w, w * sizeof *p);
    pthread_mutex_unlock(&s->lock);
    json_t *o = have ? json_object() : NULL;
    if (!o) return NULL;
    bool err_col = cls->deterministic;
    json_object_set_new(o, "index", json_integer((json_int_t)i));
    json_object_set_new(o, "time", json_real(rec_times(s->rec)[i]));
    char buf[16];
    for (size_t c = 0; c < ncols(&shape, err_col); c++) {
        size_t src;
        const char *name = col_name(&shape, err_col, c, buf, sizeof buf, &src);
        double x = value(s->kmax, p, src);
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
