/* lloyd.c -- Lloyd iterations over Voronoi diagrams (see lloyd.h). */
#include "lloyd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "geom.h"
#include "status.h"
#include "voronoi.h"

/* Centroid of live cell f (unwrapped from its first vertex on the torus, then wrapped). */
static void centroid(const dcel *d, uint32_t f, double *cx, double *cy)
{
    uint32_t h0 = d->fhalf[f], h = h0, v0 = d->he[h0].origin;
    double px = 0, py = 0, a2 = 0, sx = 0, sy = 0;
    do {
        double dx, dy;
        geom_half_vec(d, h, &dx, &dy);
        double qx = px + dx, qy = py + dy, cr = px * qy - qx * py;
        a2 += cr, sx += (px + qx) * cr, sy += (py + qy) * cr;
        px = qx, py = qy;
        h = d->he[h].next;
    } while (h != h0);
    *cx = d->x[v0] + sx / (3 * a2);
    *cy = d->y[v0] + sy / (3 * a2);
    if (d->domain == DCEL_TORUS) *cx -= floor(*cx), *cy -= floor(*cy);
}

/* New sites at the centroids of d's cells, in cell order, on the site grid. */
static void centroid_sites(const dcel *d, int32_t *x, int32_t *y)
{
    uint32_t k = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        if (!d->sides[f]) continue;
        double cx, cy;
        centroid(d, f, &cx, &cy);
        int64_t gx = llround(cx * VOR_M), gy = llround(cy * VOR_M);
        if (d->domain == DCEL_TORUS) gx %= VOR_M, gy %= VOR_M; /* 1 - tiny rounds to M */
        x[k] = (int32_t)gx, y[k] = (int32_t)gy, k++;
    }
}

int lloyd_generate(uint32_t n, rng *r, dcel_domain dom, uint32_t iters, bool geometry, dcel **out,
                   char *msg, size_t msglen)
{
    return lloyd_generate_cancel(n, r, dom, iters, geometry, NULL, out, msg, msglen);
}

int lloyd_generate_cancel(uint32_t n, rng *r, dcel_domain dom, uint32_t iters, bool geometry,
                          const atomic_bool *cancel, dcel **out, char *msg, size_t msglen)
{
    *out = NULL;
    dcel *d;
    int rc = vor_generate_rng(n, r, dom, iters > 0 || geometry, &d, msg, msglen);
    if (rc || iters == 0) {
        *out = rc ? NULL : d;
        return rc;
    }
    int32_t *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    if (!x || !y) {
        rc = MODEL_ENOMEM;
        snprintf(msg, msglen, "out of memory for the Lloyd sites");
    }
    for (uint32_t it = 0; !rc && it < iters; it++) {
        if (cancel && atomic_load(cancel)) {
            rc = MODEL_ECANCELLED;
            snprintf(msg, msglen, "cancelled after %u of %u Lloyd iterations", it, iters);
            break;
        }
        centroid_sites(d, x, y);
        dcel_free(d);
        d = NULL;
        rc = vor_from_sites(x, y, n, dom, it + 1 < iters || geometry, &d, msg, msglen);
        if (rc == MODEL_EINVAL) { /* two centroids on one grid point: a degenerate draw */
            rc = MODEL_ENUMERIC;
            snprintf(msg, msglen, "Lloyd iteration %u: %s", it + 1, "two centroids coincide");
        }
    }
    free(x);
    free(y);
    if (rc) {
        dcel_free(d);
        return rc;
    }
    *out = d;
    return MODEL_OK;
}
