/* metrics.h -- request, step and session counters rendered in the Prometheus text format. */
#ifndef FOAMD_METRICS_H
#define FOAMD_METRICS_H

#include <stddef.h>
#include <stdint.h>

#include "session.h"

typedef struct metrics metrics;

/* New zeroed counters; NULL on allocation failure. */
metrics *metrics_new(void);
void metrics_free(metrics *m); /* NULL is a no-op */
/* Count one finished request. route is a static string. Can't fail (drops on ENOMEM). */
void metrics_request(metrics *m, const char *route, unsigned status, double seconds);
/* Session-table hook: ruptures done by a chunk, and (final) the duration of a step. */
void metrics_step(void *ctx, const char *model, uint64_t ruptures, double seconds, bool final);
/* Render everything, with session gauges from t, into a malloc'd NUL-terminated string
 * (*len bytes); NULL on allocation failure. The caller frees it. */
char *metrics_render(metrics *m, sess_table *t, size_t *len);

#endif
