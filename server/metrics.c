/* metrics.c -- Prometheus counters: requests by route and status, ruptures, step times. */
#include "metrics.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

#define NBUCKETS 9
static const double step_buckets[NBUCKETS] = {0.001, 0.01, 0.05, 0.1, 0.5, 1, 5, 30, 300};

typedef struct req_count {
    const char *route;
    unsigned status;
    uint64_t n;
    double seconds;
} req_count;

typedef struct model_count {
    const char *model;
    uint64_t ruptures;
    uint64_t steps;
    uint64_t bucket[NBUCKETS]; /* cumulative counts <= bound */
    double seconds;
} model_count;

struct metrics {
    pthread_mutex_t lock;
    req_count *req;
    size_t nreq;
    model_count mc[8];
    size_t nmc;
};

metrics *metrics_new(void)
{
    metrics *m = calloc(1, sizeof *m);
    if (m) pthread_mutex_init(&m->lock, NULL);
    return m;
}

void metrics_free(metrics *m)
{
    if (!m) return;
    pthread_mutex_destroy(&m->lock);
    free(m->req);
    free(m);
}

void metrics_request(metrics *m, const char *route, unsigned status, double seconds)
{
    pthread_mutex_lock(&m->lock);
    size_t i = 0;
    while (i < m->nreq && !(m->req[i].route == route && m->req[i].status == status))
        i++;
    if (i == m->nreq) {
        req_count *v = realloc(m->req, (m->nreq + 1) * sizeof *v);
        if (!v) goto out;
        m->req = v;
        m->req[m->nreq++] = (req_count){route, status, 0, 0};
    }
    m->req[i].n++;
    m->req[i].seconds += seconds;
out:
    pthread_mutex_unlock(&m->lock);
}

static model_count *model_slot(metrics *m, const char *model)
{
    for (size_t i = 0; i < m->nmc; i++)
        if (strcmp(m->mc[i].model, model) == 0) return &m->mc[i];
    if (m->nmc == sizeof m->mc / sizeof m->mc[0]) return NULL;
    model_count *c = &m->mc[m->nmc++];
    memset(c, 0, sizeof *c);
    c->model = model; /* class names are static strings */
    return c;
}

void metrics_step(void *ctx, const char *model, uint64_t ruptures, double seconds, bool final)
{
    metrics *m = ctx;
    pthread_mutex_lock(&m->lock);
    model_count *c = model_slot(m, model);
    if (c) {
        c->ruptures += ruptures;
        if (final) {
            c->steps++;
            c->seconds += seconds;
            for (int b = 0; b < NBUCKETS; b++)
                if (seconds <= step_buckets[b]) c->bucket[b]++;
        }
    }
    pthread_mutex_unlock(&m->lock);
}

char *metrics_render(metrics *m, sess_table *t, size_t *len)
{
    model_buf b = {0};
    int rc = model_buf_printf(&b, "# HELP foamd_sessions Sessions held, by model.\n"
                                  "# TYPE foamd_sessions gauge\n");
    for (const model_class *const *c = model_classes(); *c; c++)
        rc |= model_buf_printf(&b, "foamd_sessions{model=\"%s\"} %zu\n", (*c)->name,
                               sess_table_count(t, (*c)->name));
    rc |= model_buf_printf(&b,
                           "# HELP foamd_session_memory_bytes Memory reserved by sessions.\n"
                           "# TYPE foamd_session_memory_bytes gauge\n"
                           "foamd_session_memory_bytes %zu\n"
                           "# HELP foamd_operations_running Background steps running.\n"
                           "# TYPE foamd_operations_running gauge\n"
                           "foamd_operations_running %llu\n",
                           sess_table_memory(t), (unsigned long long)sess_table_running(t));
    pthread_mutex_lock(&m->lock);
    rc |=
        model_buf_printf(&b, "# HELP foamd_requests_total Requests answered, by route and status.\n"
                             "# TYPE foamd_requests_total counter\n");
    for (size_t i = 0; i < m->nreq; i++)
        rc |= model_buf_printf(&b, "foamd_requests_total{route=\"%s\",status=\"%u\"} %llu\n",
                               m->req[i].route, m->req[i].status, (unsigned long long)m->req[i].n);
    rc |= model_buf_printf(&b, "# HELP foamd_ruptures_total Ruptures performed, by model.\n"
                               "# TYPE foamd_ruptures_total counter\n");
    for (size_t i = 0; i < m->nmc; i++)
        rc |= model_buf_printf(&b, "foamd_ruptures_total{model=\"%s\"} %llu\n", m->mc[i].model,
                               (unsigned long long)m->mc[i].ruptures);
    rc |= model_buf_printf(&b, "# HELP foamd_step_duration_seconds Duration of steps, by model.\n"
                               "# TYPE foamd_step_duration_seconds histogram\n");
    for (size_t i = 0; i < m->nmc; i++) {
        const model_count *c = &m->mc[i];
        for (int k = 0; k < NBUCKETS; k++)
            rc |= model_buf_printf(
                &b, "foamd_step_duration_seconds_bucket{model=\"%s\",le=\"%g\"} %llu\n", c->model,
                step_buckets[k], (unsigned long long)c->bucket[k]);
        rc |= model_buf_printf(&b,
                               "foamd_step_duration_seconds_bucket{model=\"%s\",le=\"+Inf\"} %llu\n"
                               "foamd_step_duration_seconds_sum{model=\"%s\"} %.6f\n"
                               "foamd_step_duration_seconds_count{model=\"%s\"} %llu\n",
                               c->model, (unsigned long long)c->steps, c->model, c->seconds,
                               c->model, (unsigned long long)c->steps);
    }
    pthread_mutex_unlock(&m->lock);
    if (rc) {
        model_buf_free(&b);
        return NULL;
    }
    *len = b.len;
    return b.data;
}
