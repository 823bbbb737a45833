/* record.c -- the time-series recorder of record.h: a step split at recording times.
 *
 * State: the times (ascending), the index of the next point to take, and a preallocated
 * table of points. A point is taken when the model's reported time is >= its recording time;
 * the splits ask for exactly that time (until_time), so for the chains the point is taken at
 * the first rupture count whose reported time reaches it, whatever the caller's chunking. */
#include "record.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Diagnostics scanned for the error estimate; more than any model reports. */
#define REC_DIAG_CAP 64

struct recorder {
    double *times;  /* n recording times, strictly ascending */
    size_t n, next; /* points taken: 0..next-1 */
    unsigned kmax;
    const char *stats[REC_STATS_MAX]; /* statistics recorded after L_kmax (static names) */
    size_t nstats;
    double *points; /* n rows of rec_stride: rec_width(kmax) + nstats */
    model_hist scratch;
    rec_notify notify;
    void *notify_ctx;
};

int rec_check_times(const double *times, size_t n, model_error *err)
{
    if (n == 0) return model_error_set(err, MODEL_EINVAL, "at least one recording time is needed");
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(times[i]) || times[i] < 0)
            return model_error_set(err, MODEL_EINVAL, "time %zu (%g) must be finite and >= 0", i,
                                   times[i]);
        if (i > 0 && !(times[i] > times[i - 1]))
            return model_error_set(err, MODEL_EINVAL,
                                   "times must be strictly ascending (time %zu = %.17g follows "
                                   "%.17g)",
                                   i, times[i], times[i - 1]);
    }
    return MODEL_OK;
}

size_t rec_mem_estimate(size_t n, unsigned kmax)
{
    return sizeof(recorder) + n * sizeof(double) * (1 + rec_width(kmax) + REC_STATS_MAX) +
           64 * sizeof(model_hist_entry);
}

int rec_new(const double *times, size_t n, unsigned kmax, recorder **out, model_error *err)
{
    *out = NULL;
    int rc = rec_check_times(times, n, err);
    if (rc) return rc;
    if (kmax < 3 || kmax > REC_KMAX_MAX)
        return model_error_set(err, MODEL_EINVAL, "K = %u is outside [3, %d]", kmax, REC_KMAX_MAX);
    recorder *r = calloc(1, sizeof *r);
    if (!r) goto nomem;
    r->n = n;
    r->kmax = kmax;
    r->times = malloc(n * sizeof *r->times);
    r->points = malloc(n * rec_width(kmax) * sizeof *r->points);
    if (!r->times || !r->points) goto nomem;
    memcpy(r->times, times, n * sizeof *times);
    *out = r;
    return MODEL_OK;
nomem:
    rec_free(r);
    return model_error_set(err, MODEL_ENOMEM, "out of memory for %zu recording times", n);
}

void rec_free(recorder *r)
{
    if (!r) return;
    free(r->times);
    free(r->points);
    model_hist_free(&r->scratch);
    free(r);
}

size_t rec_stride(const recorder *r)
{
    return rec_width(r->kmax) + r->nstats;
}

size_t rec_nstats(const recorder *r)
{
    return r->nstats;
}

const char *rec_stat_name(const recorder *r, size_t j)
{
    return r->stats[j];
}

int rec_set_stats(recorder *r, const char *const *names, size_t n, model_error *err)
{
    if (r->next) return model_error_set(err, MODEL_EINVAL, "points were taken already");
    if (n > REC_STATS_MAX)
        return model_error_set(err, MODEL_EINVAL, "at most %d statistics can be recorded, not %zu",
                               REC_STATS_MAX, n);
    double *p = realloc(r->points, r->n * (rec_width(r->kmax) + n) * sizeof *p);
    if (!p) return model_error_set(err, MODEL_ENOMEM, "out of memory for the statistics");
    r->points = p;
    memcpy(r->stats, names, n * sizeof *names);
    r->nstats = n;
    return MODEL_OK;
}

/* The chosen statistics of m into q[0..nstats). */
static int take_stats(const recorder *r, const model *m, double *q, model_error *err)
{
    model_stats st;
    int rc = model_get_statistics(m, &st, err);
    if (rc) return rc;
    for (size_t j = 0; j < r->nstats; j++)
        q[j] = model_stats_value(&st, r->stats[j]);
    model_stats_free(&st);
    return MODEL_OK;
}

void rec_set_notify(recorder *r, rec_notify fn, void *ctx)
{
    r->notify = fn;
    r->notify_ctx = ctx;
}

/* The model's "err_estimate" diagnostic, or NaN. */
static double error_estimate(const model *m)
{
    model_field f[REC_DIAG_CAP];
    size_t n = model_get_diagnostics(m, f, REC_DIAG_CAP);
    for (size_t i = 0; i < n && i < REC_DIAG_CAP; i++)
        if (strcmp(f[i].name, "err_estimate") == 0 && f[i].type == MODEL_FIELD_REAL)
            return f[i].u.r;
    return NAN;
}

/* Take the next point from m's current state. */
static int take_point(recorder *r, const model *m, const model_summary *s, model_error *err)
{
    int rc = model_get_histogram(m, &r->scratch, err);
    if (rc) return rc;
    double *p = r->points + r->next * rec_stride(r);
    if (r->nstats && (rc = take_stats(r, m, p + rec_width(r->kmax), err))) return rc;
    p[REC_T] = s->time;
    p[REC_CELLS] = s->cells;
    p[REC_GEL] = s->gel_fraction;
    p[REC_ERR] = error_estimate(m);
    for (unsigned k = 3; k <= r->kmax; k++)
        p[REC_L3 + k - 3] = 0;
    for (size_t i = 0; i < r->scratch.n; i++) {
        int64_t sides = r->scratch.v[i].sides;
        if (sides >= 3 && sides <= (int64_t)r->kmax) p[REC_L3 + sides - 3] = r->scratch.v[i].count;
    }
    size_t i = r->next++;
    if (r->notify) r->notify(r->notify_ctx, i, p);
    return MODEL_OK;
}

int rec_catch_up(recorder *r, const model *m, model_error *err)
{
    model_summary s;
    model_get_summary(m, &s);
    while (r->next < r->n && (s.absorbed || s.time >= r->times[r->next])) {
        int rc = take_point(r, m, &s, err);
        if (rc) return rc;
    }
    return MODEL_OK;
}

int rec_step(recorder *r, model *m, const model_step_req *req, model_step_result *res,
             model_error *err)
{
    res->performed = 0;
    res->stop = MODEL_STOP_DONE;
    int rc = rec_catch_up(r, m, err);
    if (rc) return rc;
    for (;;) {
        if (req->cancel && atomic_load(req->cancel)) { /* between splits too */
            res->stop = MODEL_STOP_CANCELLED;
            return MODEL_OK;
        }
        model_step_req sub = *req;
        sub.ruptures = req->ruptures - res->performed;
        bool to_point = false;
        if (r->next < r->n && (req->until_time < 0 || r->times[r->next] < req->until_time)) {
            sub.until_time = r->times[r->next];
            to_point = true;
        }
        size_t taken = r->next;
        model_step_result sr;
        rc = model_step(m, &sub, &sr, err);
        res->performed += sr.performed;
        res->stop = sr.stop;
        if (rc) {
            model_error ignored;
            rec_catch_up(r, m, &ignored); /* keep what the state reached */
            return rc;
        }
        rc = rec_catch_up(r, m, err);
        if (rc) return rc;
        /* a split ended at its point: go on with the rest of the request */
        if (to_point && sr.stop == MODEL_STOP_TIME && r->next > taken) continue;
        if (sr.stop == MODEL_STOP_TIME && !to_point) return MODEL_OK;
        if (to_point && sr.stop == MODEL_STOP_TIME) res->stop = MODEL_STOP_DONE; /* stuck */
        return MODEL_OK;
    }
}

size_t rec_count(const recorder *r)
{
    return r->next;
}

size_t rec_ntimes(const recorder *r)
{
    return r->n;
}

const double *rec_times(const recorder *r)
{
    return r->times;
}

const double *rec_point(const recorder *r, size_t i)
{
    return r->points + i * rec_stride(r);
}
