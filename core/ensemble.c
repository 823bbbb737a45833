/* ensemble.c -- the replica runner and the replica-order reduction of ensemble.h.
 *
 * Workers take replica indices from one atomic counter; each creates its replica's model,
 * records it (record.h) straight into that replica's row and frees it. Rows are disjoint,
 * so workers share nothing but the counter and the failure slot (under a mutex). Which
 * worker ran which replica is invisible in the rows, and the reduction reads the rows in
 * replica order after the workers have joined: the result is a function of the spec. */
#include "ensemble.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"

/* ---- the seed rule ---- */

uint64_t ens_replica_seed(uint64_t seed, uint64_t r)
{
    if (r == 0) return seed;
    uint64_t z = (seed << 32) + (r & 0xffffffffULL); /* splitmix64's output function */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return z % (RNG_SEED_MAX + 1);
}

/* ---- checks and sizes ---- */

int ens_check(const ens_spec *s, model_error *err)
{
    int rc = model_params_check(s->cls, &s->params, err);
    if (rc) return rc;
    if (s->params.seed > RNG_SEED_MAX)
        return model_error_set(err, MODEL_EINVAL, "seed must be in [0, %llu]",
                               (unsigned long long)RNG_SEED_MAX);
    if (s->replicas < 1 || s->replicas > ENS_REPLICAS_MAX)
        return model_error_set(err, MODEL_EINVAL, "replicas must be in [1, %llu]",
                               (unsigned long long)ENS_REPLICAS_MAX);
    if (s->cls->deterministic && s->replicas != 1)
        return model_error_set(err, MODEL_EINVAL,
                               "model '%s' is deterministic: replicas must be 1 (its error "
                               "estimate is reported instead of error bars)",
                               s->cls->name);
    rc = rec_check_times(s->times, s->ntimes, err);
    if (rc) return rc;
    if (s->kmax < 3 || s->kmax > REC_KMAX_MAX)
        return model_error_set(err, MODEL_EINVAL, "K = %u is outside [3, %d]", s->kmax,
                               REC_KMAX_MAX);
    if (s->threads < 1) return model_error_set(err, MODEL_EINVAL, "threads must be >= 1");
    if (s->nstats > REC_STATS_MAX)
        return model_error_set(err, MODEL_EINVAL, "at most %d statistics can be recorded, not %zu",
                               REC_STATS_MAX, s->nstats);
    for (size_t j = 0; j < s->nstats; j++)
        if (!s->stats[j] || model_stat_name(s->cls, s->stats[j]) != s->stats[j])
            return model_error_set(err, MODEL_EINVAL,
                                   "statistic %zu is not one the '%s' model can record", j,
                                   s->cls->name);
    return MODEL_OK;
}

size_t ens_row_len(const ens_spec *s)
{
    return ENS_ROW_POINTS + s->ntimes * (rec_width(s->kmax) + s->nstats);
}

size_t ens_mem_estimate(const ens_spec *s)
{
    size_t model_bytes = s->cls->mem_estimate(&s->params);
    if (model_bytes == 0) return 0;
    uint64_t workers = s->threads < s->replicas ? s->threads : s->replicas;
    double rows = (double)s->replicas * (double)ens_row_len(s) * sizeof(double);
    double result = 2.0 * (double)s->ntimes * (double)ens_spec_nq(s) * sizeof(double);
    double total = (double)workers * (double)(model_bytes + rec_mem_estimate(s->ntimes, s->kmax)) +
                   rows + result;
    return total >= (double)SIZE_MAX ? SIZE_MAX : (size_t)total;
}

/* ---- running ---- */

typedef struct run_ctx {
    const ens_spec *s;
    uint64_t r0, r1;
    double *rows;
    atomic_uint_fast64_t next; /* next replica to take */
    atomic_bool stop;          /* a replica failed or was cancelled: take no more */
    pthread_mutex_t lock;      /* guards the fields below */
    bool failed, cancelled;
    uint64_t fail_r; /* lowest failed replica */
    model_error fail_err;
} run_ctx;

static void count_point(void *ctx, size_t i, const double *point)
{
    (void)i;
    (void)point;
    atomic_fetch_add((atomic_uint_fast64_t *)ctx, 1);
}

/* Step a recorded replica until every point is taken or it can go no further. */
static int record_all(const ens_spec *s, recorder *rec, model *m, bool *cancelled, model_error *err)
{
    double last = s->times[s->ntimes - 1];
    while (rec_count(rec) < s->ntimes) {
        if (s->cancel && atomic_load(s->cancel)) {
            *cancelled = true;
            return MODEL_OK;
        }
        model_summary before;
        model_get_summary(m, &before);
        uint64_t until = model_ruptures_until(before.initial_cells, before.ruptures, last);
        model_step_req req = {
            .ruptures = until == UINT64_MAX ? until : until + 1, /* saturated, never wrapped */
            .until_time = last,
            .cancel = s->cancel,
        };
        model_step_result res;
        size_t taken = rec_count(rec);
        int rc = rec_step(rec, m, &req, &res, err);
        if (rc) return rc;
        if (res.stop == MODEL_STOP_CANCELLED) {
            *cancelled = true;
            return MODEL_OK;
        }
        model_summary after;
        model_get_summary(m, &after);
        /* a resumable stop (a solver's step budget) moved on: go on; else this is the end */
        if (after.absorbed || (after.time <= before.time && rec_count(rec) == taken)) break;
    }
    return MODEL_OK;
}

/* Run replica r into row (NaN for points never reached). */
static int run_replica(const ens_spec *s, uint64_t r, double *row, bool *cancelled,
                       model_error *err)
{
    size_t w = rec_width(s->kmax) + s->nstats;
    for (size_t i = 0; i < ens_row_len(s); i++)
        row[i] = NAN;
    model_params p = s->params;
    p.seed = ens_replica_seed(s->params.seed, r);
    p.cancel = s->cancel; /* a long build (Lloyd) stops too */
    model *m = NULL;
    recorder *rec = NULL;
    int rc = model_create(s->cls, &p, &m, err);
    if (rc == MODEL_ECANCELLED) *cancelled = true;
    if (rc) return rc == MODEL_ECANCELLED ? MODEL_OK : rc;
    rc = rec_new(s->times, s->ntimes, s->kmax, &rec, err);
    if (!rc) rc = rec_set_stats(rec, s->stats, s->nstats, err);
    if (rc) goto done;
    if (s->points_done) rec_set_notify(rec, count_point, s->points_done);
    model_summary sum;
    model_get_summary(m, &sum);
    if (s->max_cells && sum.initial_cells > s->max_cells) {
        rc = model_error_set(err, MODEL_ELIMIT, "cells = %llu exceeds the limit %llu",
                             (unsigned long long)sum.initial_cells,
                             (unsigned long long)s->max_cells);
        goto done;
    }
    row[0] = (double)sum.initial_cells;
    rc = record_all(s, rec, m, cancelled, err);
    for (size_t i = 0; i < rec_count(rec); i++)
        memcpy(row + ENS_ROW_POINTS + i * w, rec_point(rec, i), w * sizeof *row);
done:
    rec_free(rec);
    model_free(m);
    return rc;
}

static void *worker(void *arg)
{
    run_ctx *c = arg;
    const ens_spec *s = c->s;
    size_t len = ens_row_len(s);
    while (!atomic_load(&c->stop)) {
        uint64_t r = atomic_fetch_add(&c->next, 1);
        if (r >= c->r1) break;
        model_error err = {0};
        bool cancelled = false;
        double *row = c->rows + (r - c->r0) * len;
        int rc = run_replica(s, r, row, &cancelled, &err);
        if (rc || cancelled) {
            pthread_mutex_lock(&c->lock);
            if (rc && (!c->failed || r < c->fail_r)) {
                c->failed = true;
                c->fail_r = r;
                c->fail_err = err;
            }
            c->cancelled = c->cancelled || cancelled;
            pthread_mutex_unlock(&c->lock);
            atomic_store(&c->stop, true);
        } else if (s->on_replica) {
            s->on_replica(s->ctx, r, row);
        }
    }
    return NULL;
}

int ens_run(const ens_spec *s, uint64_t r0, uint64_t r1, double *rows, bool *cancelled,
            model_error *err)
{
    *cancelled = false;
    run_ctx c = {.s = s, .r0 = r0, .r1 = r1, .rows = rows};
    atomic_init(&c.next, r0);
    atomic_init(&c.stop, false);
    pthread_mutex_init(&c.lock, NULL);
    uint64_t want = r1 > r0 ? r1 - r0 : 0;
    if (want > s->threads) want = s->threads;
    pthread_t *th = calloc(want ? want : 1, sizeof *th);
    size_t started = 0;
    if (th)
        for (; started + 1 < want; started++) /* the caller's thread is the last worker */
            if (pthread_create(&th[started], NULL, worker, &c)) break;
    worker(&c);
    for (size_t i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    free(th);
    pthread_mutex_destroy(&c.lock);
    *cancelled = c.cancelled;
    if (c.failed) {
        if (err) *err = c.fail_err;
        return c.fail_err.code ? c.fail_err.code : MODEL_ENOMEM;
    }
    return MODEL_OK;
}

/* ---- reducing ---- */

/* Replica r's derived quantities at point i into q[0..nq). */
static void derive(const ens_spec *s, const double *row, size_t i, double *q)
{
    unsigned K = s->kmax;
    size_t w = rec_width(K);
    const double *p = row + ENS_ROW_POINTS + i * (w + s->nstats);
    double N = row[0];
    q[ENS_Q_T] = p[REC_T];
    q[ENS_Q_CELLS] = p[REC_CELLS];
    q[ENS_Q_GEL] = p[REC_GEL];
    q[ENS_Q_ERR] = p[REC_ERR];
    for (unsigned n = 3; n <= K; n++) {
        double L = p[REC_L3 + n - 3];
        q[ens_q_p(K, n)] = p[REC_CELLS] > 0 ? L / p[REC_CELLS] : (isnan(L) ? NAN : 0);
        q[ens_q_u(K, n)] = L / N;
    }
    for (size_t j = 0; j < s->nstats; j++)
        q[ens_nq(K) + j] = p[w + j];
}

int ens_reduce(const ens_spec *s, const double *rows, bool keep_values, ens_result *out,
               model_error *err)
{
    memset(out, 0, sizeof *out);
    uint64_t R = s->replicas;
    size_t T = s->ntimes, nq = ens_spec_nq(s), len = ens_row_len(s);
    double *q = malloc(nq * sizeof *q);
    out->mean = calloc(T * nq, sizeof *out->mean);
    out->se = calloc(T * nq, sizeof *out->se);
    if (keep_values) out->values = malloc((size_t)R * T * nq * sizeof *out->values);
    if (!q || !out->mean || !out->se || (keep_values && !out->values)) {
        free(q);
        ens_result_free(out);
        return model_error_set(err, MODEL_ENOMEM, "out of memory reducing %llu replicas",
                               (unsigned long long)R);
    }
    out->replicas = R;
    out->initial_cells = rows[0];
    out->ntimes = T;
    out->nq = nq;
    out->kmax = s->kmax;
    for (size_t i = 0; i < T; i++) {
        double *mean = out->mean + i * nq, *se = out->se + i * nq;
        for (uint64_t r = 0; r < R; r++) { /* sums in replica order */
            derive(s, rows + r * len, i, q);
            for (size_t k = 0; k < nq; k++)
                mean[k] += q[k];
            if (keep_values) memcpy(out->values + (r * T + i) * nq, q, nq * sizeof *q);
        }
        for (size_t k = 0; k < nq; k++)
            mean[k] /= (double)R;
        for (uint64_t r = 0; r < R; r++) { /* second pass: squared deviations */
            derive(s, rows + r * len, i, q);
            for (size_t k = 0; k < nq; k++)
                se[k] += (q[k] - mean[k]) * (q[k] - mean[k]);
        }
        for (size_t k = 0; k < nq; k++)
            se[k] = R > 1 ? sqrt(se[k] / (double)(R - 1) / (double)R) : NAN;
    }
    free(q);
    return MODEL_OK;
}

void ens_result_free(ens_result *r)
{
    free(r->mean);
    free(r->se);
    free(r->values);
    memset(r, 0, sizeof *r);
}
