/* vor_torus.c -- the Voronoi diagram of integer sites on the flat unit torus, as a DCEL.
 *
 * Torus: sites plus periodic copies within a margin w of the tile are triangulated; the
 * margin is grown until every circumcircle of a triangle at a base site lies inside the
 * copied region, which makes the stars of the base sites exactly the periodic ones. A
 * periodic triangle is represented by its translate whose least vertex (site id, shift) has
 * shift 0; a periodic edge by its half from the lower site id. */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bigmem.h"
#include "status.h"
#include "vor_build.h"
#include "voronoi.h"

typedef struct tor {
    del dt;
    int32_t *px, *py;
    uint32_t *orig; /* point -> site */
    int8_t *shx, *shy;
    uint32_t n, np;
    uint32_t *vh, *tvid, *hmap, *vtri;
} tor;

static void tor_free(tor *s)
{
    del_free(&s->dt);
    free(s->px);
    free(s->py);
    free(s->orig);
    free(s->shx);
    free(s->shy);
    free(s->vh);
    free(s->tvid);
    free(s->hmap);
    free(s->vtri);
    memset(s, 0, sizeof *s);
}

static inline int shcode(const tor *s, uint32_t i)
{
    return (s->shx[i] + 1) * 3 + s->shy[i] + 1;
}

/* Key order of points: site id, then shift code; the base copy of site p is (p, 4). */
static inline bool key_less(const tor *s, uint32_t a, uint32_t b)
{
    return s->orig[a] != s->orig[b] ? s->orig[a] < s->orig[b] : shcode(s, a) < shcode(s, b);
}

/* The out-edge of base site b whose destination is site id with shift (dx, dy), or NONE. */
static uint32_t star_find(const tor *s, uint32_t b, uint32_t id, int dx, int dy)
{
    const del *d = &s->dt;
    uint32_t e0 = s->vh[b], e = e0;
    do {
        uint32_t q = d->v[del_nxt(e)];
        if (s->orig[q] == id && s->shx[q] == dx && s->shy[q] == dy) return e;
        e = d->opp[del_prv(e)];
    } while (e != e0);
    return NONE;
}

/* Triangulate the sites and their copies within margin w. Returns 0, 1 when the margin is
 * too small (some base triangle's circle leaves the copied region), -1 on no memory. */
static int tor_triangulate(tor *s, const int32_t *x, const int32_t *y, int64_t w)
{
    uint32_t n = s->n;
    const int64_t M = VOR_M;
    size_t cap = n;
    for (int pass = 0; pass < 2; pass++) {
        size_t np = n;
        for (int sxv = -1; sxv <= 1; sxv++)
            for (int syv = -1; syv <= 1; syv++) {
                if (!sxv && !syv) continue;
                for (uint32_t i = 0; i < n; i++) {
                    int64_t cx = x[i] + sxv * M, cy = y[i] + syv * M;
                    if (cx < -w || cx >= M + w || cy < -w || cy >= M + w) continue;
                    if (pass) {
                        s->px[np] = (int32_t)cx, s->py[np] = (int32_t)cy;
                        s->orig[np] = i;
                        s->shx[np] = (int8_t)sxv, s->shy[np] = (int8_t)syv;
                    }
                    np++;
                }
            }
        if (!pass) {
            cap = np + 4;
            s->px = big_alloc(cap * sizeof *s->px);
            s->py = big_alloc(cap * sizeof *s->py);
            s->orig = big_alloc(cap * sizeof *s->orig);
            s->shx = big_alloc(cap);
            s->shy = big_alloc(cap);
            s->vh = big_alloc(cap * sizeof *s->vh);
            if (!s->px || !s->py || !s->orig || !s->shx || !s->shy || !s->vh) return -1;
            for (uint32_t i = 0; i < n; i++) {
                s->px[i] = x[i], s->py[i] = y[i];
                s->orig[i] = i;
                s->shx[i] = s->shy[i] = 0;
            }
        } else {
            s->np = (uint32_t)np;
        }
    }
    uint32_t np = s->np;
    for (uint32_t i = np; i < np + 4; i++) {
        s->orig[i] = NONE;
        s->shx[i] = s->shy[i] = 0;
    }
    if (del_init(&s->dt, s->px, s->py, np, -3 * VOR_M, 4 * VOR_M)) return -1;
    free(s->px);
    free(s->py);
    s->px = s->py = NULL;
    for (uint32_t i = 0; i < np; i++) {
        int r = del_insert(&s->dt, i);
        if (r < 0) return -1;
        assert(r == 0); /* distinct sites give distinct copies */
    }
    del_vertex_edges(&s->dt, s->vh);
    /* every triangle at a base site must have its circle inside the copied region */
    const del *d = &s->dt;
    double lim_lo = (double)-w, lim_hi = (double)(M + w), slack = 1e-6 * (double)M + 4;
    for (uint32_t p = 0; p < n; p++) {
        uint32_t e0 = s->vh[p], e = e0;
        do {
            uint32_t t = e / 3;
            for (uint32_t k = 0; k < 3; k++)
                if (d->v[3 * t + k] >= np) return 1;
            double cx, cy;
            vor_circumcentre(d, t, &cx, &cy);
            double ax = d->xy[d->v[3 * t]].x - cx, ay = d->xy[d->v[3 * t]].y - cy;
            double r = sqrt(ax * ax + ay * ay) + slack;
            if (cx - r <= lim_lo || cx + r >= lim_hi || cy - r <= lim_lo || cy + r >= lim_hi)
                return 1;
            e = d->opp[del_prv(e)];
        } while (e != e0);
    }
    return 0;
}

/* Build the torus diagram from a finished triangulation. Returns MODEL_OK, MODEL_ENUMERIC
 * (not a simple periodic triangulation: too few sites), MODEL_ENOMEM. */
static int tor_build(tor *s, bool geometry, dcel **out, char *msg, size_t msglen)
{
    const del *d = &s->dt;
    uint32_t n = s->n, nh3 = 3 * d->nt;
    s->tvid = big_alloc((size_t)d->nt * sizeof *s->tvid);
    s->hmap = big_alloc((size_t)nh3 * sizeof *s->hmap);
    s->vtri = big_alloc((size_t)2 * n * sizeof *s->vtri);
    if (!s->tvid || !s->hmap || !s->vtri) {
        vor_setmsg(msg, msglen, "out of memory building the torus Voronoi diagram");
        return MODEL_ENOMEM;
    }
    memset(s->tvid, 0xff, (size_t)d->nt * sizeof *s->tvid);
    memset(s->hmap, 0xff, (size_t)nh3 * sizeof *s->hmap);
    uint32_t nv = 0, ne = 0;
    /* pass 1: canonical translates get vertex ids */
    for (uint32_t p = 0; p < n; p++) {
        uint32_t e0 = s->vh[p], e = e0;
        do {
            uint32_t t = e / 3, a = d->v[del_nxt(e)], b = d->v[del_prv(e)];
            if (s->tvid[t] == NONE && key_less(s, p, a) && key_less(s, p, b)) {
                if (nv == 2 * n) goto bad;
                s->vtri[nv] = t;
                s->tvid[t] = nv++;
            }
            e = d->opp[del_prv(e)];
        } while (e != e0);
    }
    if (nv != 2 * n) goto bad;
    /* pass 2: other translates take the id of their canonical one */
    for (uint32_t p = 0; p < n; p++) {
        uint32_t e0 = s->vh[p], e = e0;
        do {
            uint32_t t = e / 3;
            if (s->tvid[t] == NONE) {
                uint32_t m = e; /* half-edge of t leaving its least vertex */
                for (uint32_t c = 3 * t; c < 3 * t + 3; c++)
                    if (key_less(s, d->v[c], d->v[m])) m = c;
                uint32_t mv = d->v[m], a = d->v[del_nxt(m)], b = d->v[del_prv(m)];
                int ax = s->shx[a] - s->shx[mv], ay = s->shy[a] - s->shy[mv];
                int bx = s->shx[b] - s->shx[mv], by = s->shy[b] - s->shy[mv];
                if (abs(ax) > 1 || abs(ay) > 1 || abs(bx) > 1 || abs(by) > 1) goto bad;
                uint32_t f = star_find(s, s->orig[mv], s->orig[a], ax, ay);
                if (f == NONE) goto bad;
                uint32_t c = d->v[del_prv(f)];
                if (s->orig[c] != s->orig[b] || s->shx[c] != bx || s->shy[c] != by) goto bad;
                s->tvid[t] = s->tvid[f / 3];
                assert(s->tvid[t] != NONE);
            }
            e = d->opp[del_prv(e)];
        } while (e != e0);
    }
    /* edges: each periodic Delaunay edge once, half 2k at the lower site id */
    for (uint32_t p = 0; p < n; p++) {
        uint32_t e0 = s->vh[p], e = e0;
        do {
            if (s->hmap[e] == NONE) {
                uint32_t q = d->v[del_nxt(e)];
                if (s->orig[q] <= p || ne == 3 * n) goto bad;
                uint32_t f = star_find(s, s->orig[q], p, -s->shx[q], -s->shy[q]);
                if (f == NONE || s->hmap[f] != NONE) goto bad;
                s->hmap[e] = 2 * ne;
                s->hmap[f] = 2 * ne + 1;
                ne++;
            }
            e = d->opp[del_prv(e)];
        } while (e != e0);
    }
    if (ne != 3 * n) goto bad;
    dcel *g = dcel_alloc(nv, ne, n, geometry, geometry);
    if (!g) {
        vor_setmsg(msg, msglen, "out of memory building the torus Voronoi diagram");
        return MODEL_ENOMEM;
    }
    g->domain = DCEL_TORUS;
    for (uint32_t p = 0; p < n; p++) {
        uint32_t e0 = s->vh[p], e = e0;
        do {
            uint32_t H = s->hmap[e], r = d->opp[del_prv(e)];
            g->he[H].face = p;
            g->he[H].origin = s->tvid[d->opp[e] / 3];
            g->he[H].next = s->hmap[r];
            e = r;
        } while (e != e0);
    }
    for (uint32_t h = 0; h < g->nh; h++) {
        g->he[g->he[h].next].prev = h;
        g->vhalf[g->he[h].origin] = h;
        g->sides[g->he[h].face]++;
        g->fhalf[g->he[h].face] = h;
    }
    /* simple graph: three distinct neighbours, none the vertex itself */
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t h0 = g->vhalf[v], h1 = g->he[h0 ^ 1u].next, h2 = g->he[h1 ^ 1u].next;
        uint32_t a = g->he[h0 ^ 1u].origin, b = g->he[h1 ^ 1u].origin, c = g->he[h2 ^ 1u].origin;
        if (g->he[h2 ^ 1u].next != h0 || a == v || b == v || c == v || a == b || b == c || a == c) {
            dcel_free(g);
            goto bad;
        }
    }
    g->live_v = nv;
    g->live_e = ne;
    g->live_f = n;
    if (geometry) {
        for (uint32_t v = 0; v < nv; v++) {
            double cx, cy;
            vor_circumcentre(d, s->vtri[v], &cx, &cy);
            cx /= VOR_M, cy /= VOR_M;
            g->x[v] = cx - floor(cx);
            g->y[v] = cy - floor(cy);
        }
        for (uint32_t p = 0; p < n; p++) {
            uint32_t e0 = s->vh[p], e = e0;
            do {
                uint32_t H = s->hmap[e];
                double rx, ry, lx, ly;
                vor_circumcentre(d, d->opp[e] / 3, &rx, &ry);
                vor_circumcentre(d, e / 3, &lx, &ly);
                uint32_t a = g->he[H].origin, b = g->he[H ^ 1u].origin;
                double fx = (lx - rx) / VOR_M - (g->x[b] - g->x[a]);
                double fy = (ly - ry) / VOR_M - (g->y[b] - g->y[a]);
                long kx = lround(fx), ky = lround(fy);
                g->shift_x[H] = (int8_t)(kx < -1 ? -1 : kx > 1 ? 1 : kx);
                g->shift_y[H] = (int8_t)(ky < -1 ? -1 : ky > 1 ? 1 : ky);
                e = d->opp[del_prv(e)];
            } while (e != e0);
        }
    }
    *out = g;
    return MODEL_OK;
bad:
    vor_setmsg(msg, msglen,
               "torus Voronoi diagram is not a simple trivalent graph (too few sites)");
    return MODEL_ENUMERIC;
}

int vor_torus_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
                  char *msg, size_t msglen)
{
    const int64_t M = VOR_M;
    double f = 4.0 * sqrt((log((double)n) + 1.0) / (3.14159265358979 * (double)n));
    int64_t w = f >= 1 ? M : (int64_t)(f * (double)M) + 1;
    for (;;) {
        tor s = {0};
        s.n = n;
        int r = tor_triangulate(&s, x, y, w);
        if (r == 0)
            r = tor_build(&s, geometry, out, msg, msglen);
        else if (r < 0) {
            vor_setmsg(msg, msglen, "out of memory triangulating the torus");
            r = MODEL_ENOMEM;
        } else if (w >= M) {
            vor_setmsg(msg, msglen,
                       "torus Voronoi diagram: too few sites for a periodic triangulation");
            r = MODEL_ENUMERIC;
        } else {
            w = 2 * w > M ? M : 2 * w;
            r = -1;
        }
        tor_free(&s);
        if (r >= 0) return r;
    }
}
