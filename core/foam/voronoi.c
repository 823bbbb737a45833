/* voronoi.c -- Voronoi initial conditions, the public entry points (voronoi.h): random sites
 * on a grid, their spatial order, the retry of degenerate draws, and the helpers both
 * builders share.
 *
 * Both build a Delaunay triangulation of integer sites (delaunay.c) and read the dual off it
 * combinatorially, never by rounded coordinates: a Voronoi vertex is a Delaunay triangle, a
 * wall vertex is a Delaunay edge together with the wall its dual crosses.
 *
 * The builders are apart: vor_square.c (clipped to the unit square) and vor_torus.c
 * (periodic); vor_build.h is what they share. */
#include "voronoi.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hilbert.h"
#include "bigmem.h"
#include "status.h"
#include "vor_build.h"

#define RETRY_MAX 8 /* full redraws of a degenerate diagram before MODEL_ENUMERIC */

/* ---------------------------------------------------------------- helpers --------- */

void vor_setmsg(char *msg, size_t msglen, const char *s)
{
    if (msg && msglen) snprintf(msg, msglen, "%s", s);
}

void vor_circumcentre(const del *d, uint32_t t, double *cx, double *cy)
{
    uint32_t a = d->v[3 * t], b = d->v[3 * t + 1], c = d->v[3 * t + 2];
    double ax = d->xy[a].x, ay = d->xy[a].y;
    double bx = d->xy[b].x - ax, by = d->xy[b].y - ay;
    double cx2 = d->xy[c].x - ax, cy2 = d->xy[c].y - ay;
    double den = 2.0 * (double)del_orient(d, a, b, c);
    double bl = bx * bx + by * by, cl = cx2 * cx2 + cy2 * cy2;
    *cx = ax + (cy2 * bl - by * cl) / den;
    *cy = ay + (bx * cl - cx2 * bl) / den;
}

/* ---------------------------------------------------------------- public ---------- */

/* A uniform coordinate: the centre of one of 2^bits grid cells across the square (odd
 * multiples of VOR_M / 2^(bits+1)), so sites are never on a wall. */
static int32_t draw(rng *r, int bits)
{
    return (int32_t)((2 * rng_below(r, (uint64_t)1 << bits) + 1) << (VOR_GRID_BITS - bits));
}

int vor_from_sites(const int32_t *x, const int32_t *y, uint32_t n, dcel_domain dom, bool geometry,
                   dcel **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (n == 0 || n > VOR_CELLS_MAX) {
        vor_setmsg(msg, msglen, n ? "too many sites" : "no sites");
        return n ? MODEL_ELIMIT : MODEL_EINVAL;
    }
    int32_t lo = dom == DCEL_TORUS ? 0 : -VOR_M / 4;
    int32_t hi = dom == DCEL_TORUS ? VOR_M - 1 : VOR_M + VOR_M / 4;
    for (uint32_t i = 0; i < n; i++)
        if (x[i] < lo || x[i] > hi || y[i] < lo || y[i] > hi) {
            vor_setmsg(msg, msglen, "site out of range");
            return MODEL_EINVAL;
        }
    if (dom == DCEL_TORUS) {
        if (n < 3) {
            vor_setmsg(msg, msglen, "a torus Voronoi diagram needs at least 3 sites");
            return MODEL_EINVAL;
        }
        /* duplicates would break the triangulation's assumptions: check them first */
        uint32_t *perm = malloc((size_t)n * sizeof *perm), *keys = malloc((size_t)n * 4);
        int r = (!perm || !keys) ? -1 : hil_sort(x, y, n, 0, VOR_M, perm, keys);
        bool dup = false;
        for (uint32_t i = 0; r == 0 && i < n && !dup; i++)
            for (uint32_t j = i + 1; j < n && keys[j] == keys[i] && !dup; j++)
                dup = x[perm[i]] == x[perm[j]] && y[perm[i]] == y[perm[j]];
        free(perm);
        free(keys);
        if (r) {
            vor_setmsg(msg, msglen, "out of memory");
            return MODEL_ENOMEM;
        }
        if (dup) {
            vor_setmsg(msg, msglen, "two sites coincide");
            return MODEL_EINVAL;
        }
        return vor_torus_run(x, y, n, geometry, out, msg, msglen);
    }
    return vor_square_run(x, y, n, geometry, out, msg, msglen);
}

int vor_generate_rng(uint32_t n, rng *r, dcel_domain dom, bool geometry, dcel **out, char *msg,
                     size_t msglen)
{
    return vor_generate_grid(n, r, dom, VOR_GRID_BITS, geometry, out, msg, msglen);
}

int vor_generate_grid(uint32_t n, rng *r, dcel_domain dom, int bits, bool geometry, dcel **out,
                      char *msg, size_t msglen)
{
    *out = NULL;
    if (n == 0) {
        vor_setmsg(msg, msglen, "a Voronoi diagram needs at least one site");
        return MODEL_EINVAL;
    }
    if (n > VOR_CELLS_MAX) {
        vor_setmsg(msg, msglen, "too many Voronoi cells");
        return MODEL_ELIMIT;
    }
    if (bits < 1 || bits > VOR_GRID_BITS || (uint64_t)n > ((uint64_t)1 << (2 * bits)) / 4) {
        vor_setmsg(msg, msglen, "grid too coarse for the number of sites");
        return MODEL_EINVAL;
    }
    if (dom == DCEL_TORUS && n < VOR_TORUS_MIN) {
        if (msg && msglen)
            snprintf(msg, msglen, "a torus Voronoi diagram needs at least %u sites", VOR_TORUS_MIN);
        return MODEL_EINVAL;
    }
    /* sites in draw order (x, y), then along the curve (sx, sy); the former are freed
     * before the triangulation to keep the peak low */
    int32_t *sx = big_alloc((size_t)n * sizeof *sx);
    int32_t *sy = big_alloc((size_t)n * sizeof *sy);
    int32_t *x = NULL, *y = NULL;
    uint32_t *perm = NULL, *keys = NULL;
    int ret = MODEL_ENOMEM;
    if (!sx || !sy) goto done;
    for (int attempt = 0; attempt < RETRY_MAX; attempt++) {
        x = big_alloc((size_t)n * sizeof *x);
        y = big_alloc((size_t)n * sizeof *y);
        perm = big_alloc((size_t)n * sizeof *perm);
        keys = big_alloc((size_t)n * sizeof *keys);
        if (!x || !y || !perm || !keys) goto done;
        for (uint32_t i = 0; i < n; i++) {
            x[i] = draw(r, bits);
            y[i] = draw(r, bits);
        }
        /* spatial order; coincident sites share a curve cell, hence are near in the order */
        for (;;) {
            if (hil_sort(x, y, n, 0, VOR_M, perm, keys)) goto done;
            bool dup = false;
            for (uint32_t i = 0; i < n; i++)
                for (uint32_t j = i + 1; j < n && keys[j] == keys[i]; j++)
                    if (x[perm[i]] == x[perm[j]] && y[perm[i]] == y[perm[j]]) {
                        x[perm[j]] = draw(r, bits);
                        y[perm[j]] = draw(r, bits);
                        dup = true;
                    }
            if (!dup) break;
        }
        for (uint32_t i = 0; i < n; i++) {
            sx[i] = x[perm[i]];
            sy[i] = y[perm[i]];
        }
        free(x);
        free(y);
        free(perm);
        free(keys);
        x = y = NULL;
        perm = keys = NULL;
        ret = dom == DCEL_TORUS ? vor_torus_run(sx, sy, n, geometry, out, msg, msglen)
                                : vor_square_run(sx, sy, n, geometry, out, msg, msglen);
        if (ret != MODEL_ENUMERIC) break;
    }
done:
    if (ret == MODEL_ENOMEM) vor_setmsg(msg, msglen, "out of memory generating a Voronoi diagram");
    free(x);
    free(y);
    free(sx);
    free(sy);
    free(perm);
    free(keys);
    return ret;
}

int vor_generate(uint32_t n, uint64_t seed, dcel_domain dom, bool geometry, dcel **out, char *msg,
                 size_t msglen)
{
    *out = NULL;
    if (seed > RNG_SEED_MAX) {
        vor_setmsg(msg, msglen, "seed out of range");
        return MODEL_EINVAL;
    }
    rng *r = rng_alloc(seed);
    if (!r) {
        vor_setmsg(msg, msglen, "out of memory");
        return MODEL_ENOMEM;
    }
    int ret = vor_generate_rng(n, r, dom, geometry, out, msg, msglen);
    rng_free(r);
    return ret;
}

int vor_histogram(uint32_t n, uint64_t seed, dcel_domain dom, uint64_t *counts, size_t maxsides,
                  uint64_t *over, char *msg, size_t msglen)
{
    for (size_t k = 0; k < maxsides; k++)
        counts[k] = 0;
    if (over) *over = 0;
    dcel *g;
    int r = vor_generate(n, seed, dom, false, &g, msg, msglen);
    if (r) return r;
    for (uint32_t f = 0; f < g->nf; f++) {
        uint32_t k = g->sides[f];
        if (k < maxsides)
            counts[k]++;
        else if (over)
            (*over)++;
    }
    dcel_free(g);
    return MODEL_OK;
}
