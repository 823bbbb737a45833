/* dcel.c -- allocation, hole records, and the full invariant validator of the half-edge foam
 * store.
 *
 * What the validator accepts is exactly the state space of the chain: under typical rules a
 * connected simple trivalent map (one loop per cell); with holes enabled (relaxed rules) also
 * islands, each a component holding none of the walls, recorded as a hole of the one cell
 * around it. Bridges (an edge with the same cell on both sides) are valid in both. */
#include "dcel.h"

#include "bigmem.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

dcel *dcel_alloc(uint32_t nv, uint32_t ne, uint32_t nf, bool geometry, bool torus_shifts)
{
    if (ne > UINT32_MAX / 2 - 1 || nv >= DCEL_OUTER || nf >= DCEL_OUTER) return NULL;
    dcel *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->width = d->height = 1;
    uint32_t nh = 2 * ne;
    d->nv = nv;
    d->nh = nh;
    d->nf = nf;
    /* malloc(0) may return NULL: allocate at least one element everywhere */
    size_t hv = nh ? nh : 1, fv = nf ? nf : 1, vv = nv ? nv : 1;
    /* big arrays go on huge pages (bigmem.h); the 64-byte alignment puts each pair of
     * half-edges (one edge, 32 bytes) in one cache line */
    d->he = big_alloc(hv * sizeof *d->he);
    d->sides = big_calloc(fv, sizeof *d->sides);
    d->fhalf = big_alloc(fv * sizeof *d->fhalf);
    d->vhalf = big_alloc(vv * sizeof *d->vhalf);
    d->vwall = big_calloc(vv, sizeof *d->vwall);
    bool ok = d->he && d->sides && d->fhalf && d->vhalf && d->vwall;
    if (geometry) {
        d->x = big_alloc(vv * sizeof *d->x);
        d->y = big_alloc(vv * sizeof *d->y);
        ok = ok && d->x && d->y;
    }
    if (torus_shifts) {
        d->shift_x = big_alloc(hv * sizeof *d->shift_x);
        d->shift_y = big_alloc(hv * sizeof *d->shift_y);
        ok = ok && d->shift_x && d->shift_y;
    }
    if (!ok) {
        dcel_free(d);
        return NULL;
    }
    return d;
}

void dcel_free(dcel *d)
{
    if (!d) return;
    free(d->he);
    free(d->sides);
    free(d->fhalf);
    free(d->vhalf);
    free(d->vwall);
    free(d->x);
    free(d->y);
    free(d->shift_x);
    free(d->shift_y);
    free(d->fhole);
    free(d->hhole);
    free(d->hole);
    free(d);
}

size_t dcel_bytes(const dcel *d)
{
    if (!d) return 0;
    size_t b = sizeof *d;
    b += (size_t)d->nh * 4 * sizeof(uint32_t);
    b += (size_t)d->nf * 2 * sizeof(uint32_t);
    b += (size_t)d->nv * (sizeof(uint32_t) + sizeof(uint8_t));
    if (d->x) b += (size_t)d->nv * 2 * sizeof(double);
    if (d->shift_x) b += (size_t)d->nh * 2 * sizeof(int8_t);
    if (d->fhole)
        b += (size_t)d->nf * sizeof(uint32_t) + (size_t)d->nh * sizeof(uint32_t) +
             (size_t)d->hole_cap * sizeof(dcel_hole);
    return b;
}

int dcel_holes_enable(dcel *d)
{
    if (d->fhole) return 0;
    uint32_t cap = d->nf / 3 + 1;
    uint32_t *fh = malloc((d->nf ? d->nf : 1) * sizeof *fh);
    uint32_t *hh = malloc((d->nh ? d->nh : 1) * sizeof *hh);
    dcel_hole *rec = malloc(cap * sizeof *rec);
    if (!fh || !hh || !rec) {
        free(fh), free(hh), free(rec);
        return -1;
    }
    for (uint32_t f = 0; f < d->nf; f++)
        fh[f] = DCEL_NONE;
    for (uint32_t h = 0; h < d->nh; h++)
        hh[h] = DCEL_NONE;
    for (uint32_t r = 0; r < cap; r++)
        rec[r] = (dcel_hole){DCEL_NONE, DCEL_NONE, r + 1 < cap ? r + 1 : DCEL_NONE, DCEL_NONE};
    d->fhole = fh, d->hhole = hh, d->hole = rec;
    d->hole_cap = cap, d->hole_free = 0, d->live_holes = 0;
    return 0;
}

uint32_t dcel_hole_add(dcel *d, uint32_t f, uint32_t h)
{
    uint32_t r = d->hole_free;
    d->hole_free = d->hole[r].next;
    uint32_t first = d->fhole[f];
    d->hole[r] = (dcel_hole){h, f, first, DCEL_NONE};
    if (first != DCEL_NONE) d->hole[first].prev = r;
    d->fhole[f] = r;
    d->hhole[h] = r;
    d->live_holes++;
    return r;
}

void dcel_hole_del(dcel *d, uint32_t r)
{
    dcel_hole *x = &d->hole[r];
    if (x->prev != DCEL_NONE)
        d->hole[x->prev].next = x->next;
    else
        d->fhole[x->face] = x->next;
    if (x->next != DCEL_NONE) d->hole[x->next].prev = x->prev;
    if (d->hhole[x->half] == r) d->hhole[x->half] = DCEL_NONE;
    *x = (dcel_hole){DCEL_NONE, DCEL_NONE, d->hole_free, DCEL_NONE};
    d->hole_free = r;
    d->live_holes--;
}

/* Record the first failure in msg; always returns -1 so callers can `return fail(...)`. */
__attribute__((format(printf, 3, 4))) static int fail(char *msg, size_t msglen, const char *fmt,
                                                      ...)
{
    if (msg && msglen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, msglen, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static bool half_live(const dcel *d, uint32_t h)
{
    return h < d->nh && d->he[h].origin != DCEL_NONE;
}

/* Half-edge links, origins and faces (everything local to one half-edge). */
static int check_halves(const dcel *d, uint64_t *live_h, char *msg, size_t msglen)
{
    uint64_t n = 0;
    for (uint32_t h = 0; h < d->nh; h++) {
        uint32_t o = d->he[h].origin, t = dcel_twin(h);
        if (o == DCEL_NONE) {
            if (d->he[t].origin != DCEL_NONE)
                return fail(msg, msglen, "half-edge %u deleted but its twin %u is not", h, t);
            continue;
        }
        n++;
        if (o >= d->nv || d->vhalf[o] == DCEL_NONE)
            return fail(msg, msglen, "half-edge %u: origin %u is not a live vertex", h, o);
        uint32_t nx = d->he[h].next, pv = d->he[h].prev;
        if (!half_live(d, nx) || !half_live(d, pv))
            return fail(msg, msglen, "half-edge %u: next %u / prev %u not live", h, nx, pv);
        if (d->he[nx].prev != h || d->he[pv].next != h)
            return fail(msg, msglen, "half-edge %u: next/prev not inverse", h);
        if (d->he[nx].origin != dcel_dest(d, h))
            return fail(msg, msglen, "half-edge %u: next %u does not start at its destination", h,
                        nx);
        uint32_t f = d->he[h].face;
        if (f == DCEL_OUTER) {
            if (d->domain == DCEL_TORUS)
                return fail(msg, msglen, "half-edge %u on the outer face of a torus", h);
        } else if (f >= d->nf || d->sides[f] == 0) {
            return fail(msg, msglen, "half-edge %u: face %u is not a live cell", h, f);
        }
        if (d->he[nx].face != f)
            return fail(msg, msglen, "half-edge %u and its next %u have different faces", h, nx);
        if (dcel_dest(d, h) == o) return fail(msg, msglen, "half-edge %u is a loop at %u", h, o);
        if (f == DCEL_OUTER && d->he[t].face == DCEL_OUTER)
            return fail(msg, msglen, "edge %u has the outer face on both sides", h / 2);
        if (d->shift_x && (d->shift_x[t] != -d->shift_x[h] || d->shift_y[t] != -d->shift_y[h]))
            return fail(msg, msglen, "half-edge %u: twin shift is not the opposite", h);
    }
    *live_h = n;
    return 0;
}

/* Face loops: each live cell's loop from fhalf has length sides and stays on the face. */
static int check_faces(const dcel *d, uint64_t live_h, uint64_t *live_f, uint64_t *sum_sides,
                       uint64_t *outer_h, char *msg, size_t msglen)
{
    uint64_t nf = 0, sum = 0, inner = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        if (d->sides[f] == 0) continue;
        nf++;
        if (d->sides[f] < 3) return fail(msg, msglen, "cell %u has %u sides", f, d->sides[f]);
        uint32_t h0 = d->fhalf[f];
        if (!half_live(d, h0) || d->he[h0].face != f)
            return fail(msg, msglen, "cell %u: fhalf %u is not on it", f, h0);
        uint64_t len = 0;
        uint32_t h = h0;
        do {
            if (d->he[h].face != f)
                return fail(msg, msglen, "cell %u: loop reaches half-edge %u of face %u", f, h,
                            d->he[h].face);
            if (++len > d->sides[f])
                return fail(msg, msglen, "cell %u: loop longer than its %u sides", f, d->sides[f]);
            h = d->he[h].next;
        } while (h != h0);
        if (len != d->sides[f])
            return fail(msg, msglen, "cell %u: loop has %llu half-edges, sides = %u", f,
                        (unsigned long long)len, d->sides[f]);
        sum += len;
    }
    for (uint32_t h = 0; h < d->nh; h++)
        if (d->he[h].origin != DCEL_NONE && d->he[h].face != DCEL_OUTER) inner++;
    /* loops are disjoint cycles of next, so equal totals mean every cell half-edge is on
     * its face's loop */
    if (inner != sum)
        return fail(msg, msglen, "%llu cell half-edges but the loops cover %llu",
                    (unsigned long long)inner, (unsigned long long)sum);
    *live_f = nf;
    *sum_sides = sum;
    *outer_h = live_h - inner;
    return 0;
}

/* Vertex rotations (degree, no multi-edges) and the wall flags' local consistency. */
static int check_vertices(const dcel *d, uint64_t live_h, uint64_t *live_v, uint64_t *corners,
                          char *msg, size_t msglen)
{
    uint64_t nv = 0, orbit_total = 0, deg2 = 0;
    for (uint32_t v = 0; v < d->nv; v++) {
        uint32_t h0 = d->vhalf[v];
        if (h0 == DCEL_NONE) continue;
        nv++;
        if (!half_live(d, h0) || d->he[h0].origin != v)
            return fail(msg, msglen, "vertex %u: vhalf %u does not leave it", v, h0);
        uint32_t nb[4], deg = 0, nouter = 0, h = h0;
        do {
            if (d->he[h].origin != v)
                return fail(msg, msglen, "vertex %u: rotation reaches half-edge %u", v, h);
            if (deg == 3) return fail(msg, msglen, "vertex %u has degree > 3", v);
            nb[deg++] = dcel_dest(d, h);
            if (d->he[h].face == DCEL_OUTER || d->he[dcel_twin(h)].face == DCEL_OUTER) nouter++;
            h = d->he[dcel_twin(h)].next;
        } while (h != h0);
        orbit_total += deg;
        for (uint32_t i = 0; i < deg; i++)
            for (uint32_t j = 0; j < i; j++)
                if (nb[i] == nb[j])
                    return fail(msg, msglen, "multi-edge between vertices %u and %u", v, nb[i]);
        if (d->domain == DCEL_TORUS) {
            if (deg != 3) return fail(msg, msglen, "torus vertex %u has degree %u", v, deg);
            if (d->vwall[v]) return fail(msg, msglen, "torus vertex %u marked as wall", v);
        } else {
            if (deg == 2) {
                deg2++;
                if (!d->vwall[v] || nouter != 2)
                    return fail(msg, msglen, "degree-2 vertex %u is not a corner of the walls", v);
            } else if (deg != 3) {
                return fail(msg, msglen, "vertex %u has degree %u", v, deg);
            }
            if (d->vwall[v] && nouter != 2)
                return fail(msg, msglen, "wall vertex %u has %u wall edges", v, nouter);
            if (!d->vwall[v] && nouter != 0)
                return fail(msg, msglen, "interior vertex %u touches a wall edge", v);
            if (d->x && d->vwall[v]) {
                double x = d->x[v], y = d->y[v], e = 1e-9, w = d->width, t = d->height;
                if (!(fabs(x) < e || fabs(x - w) < e || fabs(y) < e || fabs(y - t) < e))
                    return fail(msg, msglen, "wall vertex %u at (%g, %g) is off the square", v, x,
                                y);
            }
        }
    }
    /* rotations are disjoint cycles of next(twin(.)): equal totals cover every half-edge */
    if (orbit_total != live_h)
        return fail(msg, msglen, "vertex rotations cover %llu of %llu half-edges",
                    (unsigned long long)orbit_total, (unsigned long long)live_h);
    *live_v = nv;
    *corners = deg2;
    return 0;
}

/* Square: the outer half-edges form one simple cycle through exactly the wall vertices. */
static int check_walls(const dcel *d, uint64_t outer_h, uint64_t live_v, uint8_t *seen, char *msg,
                       size_t msglen)
{
    uint32_t h0 = DCEL_NONE;
    for (uint32_t h = 0; h < d->nh && h0 == DCEL_NONE; h++)
        if (d->he[h].origin != DCEL_NONE && d->he[h].face == DCEL_OUTER) h0 = h;
    if (h0 == DCEL_NONE) return fail(msg, msglen, "square without walls");
    uint64_t len = 0, nwall = 0;
    uint32_t h = h0;
    memset(seen, 0, d->nv);
    do {
        uint32_t v = d->he[h].origin;
        if (!d->vwall[v]) return fail(msg, msglen, "wall cycle passes interior vertex %u", v);
        if (seen[v]) return fail(msg, msglen, "wall cycle visits vertex %u twice", v);
        seen[v] = 1;
        if (++len > outer_h) return fail(msg, msglen, "wall cycle does not close");
        h = d->he[h].next;
    } while (h != h0);
    if (len != outer_h)
        return fail(msg, msglen, "wall cycle has %llu of %llu wall edges", (unsigned long long)len,
                    (unsigned long long)outer_h);
    for (uint32_t v = 0; v < d->nv; v++)
        if (d->vhalf[v] != DCEL_NONE && d->vwall[v]) nwall++;
    if (nwall != len)
        return fail(msg, msglen, "%llu wall vertices but the wall cycle has %llu",
                    (unsigned long long)nwall, (unsigned long long)len);
    (void)live_v;
    return 0;
}

/* Connectivity by a depth-first search over vertices (seen is scratch of nv bytes). */
static int check_connected(const dcel *d, uint64_t live_v, uint8_t *seen, uint32_t *stack,
                           char *msg, size_t msglen)
{
    memset(seen, 0, d->nv);
    uint32_t start = DCEL_NONE;
    for (uint32_t v = 0; v < d->nv && start == DCEL_NONE; v++)
        if (d->vhalf[v] != DCEL_NONE) start = v;
    if (start == DCEL_NONE) return live_v ? fail(msg, msglen, "no live vertex") : 0;
    uint64_t reached = 0, top = 0;
    stack[top++] = start;
    seen[start] = 1;
    while (top) {
        uint32_t v = stack[--top], h = d->vhalf[v];
        reached++;
        do {
            uint32_t w = dcel_dest(d, h);
            if (!seen[w]) {
                seen[w] = 1;
                stack[top++] = w;
            }
            h = d->he[dcel_twin(h)].next;
        } while (h != d->vhalf[v]);
    }
    if (reached != live_v)
        return fail(msg, msglen, "graph is disconnected (%llu of %llu vertices reached)",
                    (unsigned long long)reached, (unsigned long long)live_v);
    return 0;
}

/* ---- cells with holes (relaxed rules) ---- */

/* The hole records: each live cell's list is well linked, names live half-edges of the cell,
 * and agrees with hhole; dead faces have none; live_holes records are in use. */
static int check_hole_records(const dcel *d, char *msg, size_t msglen)
{
    uint64_t used = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        uint32_t prev = DCEL_NONE;
        if (d->sides[f] == 0 && d->fhole[f] != DCEL_NONE)
            return fail(msg, msglen, "dead face %u has holes", f);
        for (uint32_t r = d->fhole[f]; r != DCEL_NONE; prev = r, r = d->hole[r].next) {
            if (r >= d->hole_cap || ++used > d->hole_cap)
                return fail(msg, msglen, "cell %u: hole list is broken at record %u", f, r);
            const dcel_hole *x = &d->hole[r];
            if (x->face != f || x->prev != prev)
                return fail(msg, msglen, "cell %u: hole record %u is linked wrongly", f, r);
            if (!half_live(d, x->half) || d->hhole[x->half] != r)
                return fail(msg, msglen, "cell %u: hole record %u names half-edge %u wrongly", f, r,
                            x->half);
        }
    }
    if (used != d->live_holes)
        return fail(msg, msglen, "%llu hole records in cells, live_holes = %u",
                    (unsigned long long)used, d->live_holes);
    for (uint32_t h = 0; h < d->nh; h++) {
        uint32_t r = d->hhole[h];
        if (r != DCEL_NONE && (r >= d->hole_cap || d->hole[r].half != h))
            return fail(msg, msglen, "half-edge %u claims hole record %u", h, r);
    }
    /* the free chain holds every other record, each once (dcel_hole_add takes its head),
     * blank as dcel_hole_del leaves it: a free record naming a half-edge could be claimed by
     * that half-edge's hhole above, and a rupture through it would free it again (from a
     * face it is not in) */
    uint64_t free_n = 0;
    for (uint32_t r = d->hole_free; r != DCEL_NONE; r = d->hole[r].next)
        if (r >= d->hole_cap || d->hole[r].face != DCEL_NONE || d->hole[r].half != DCEL_NONE ||
            d->hole[r].prev != DCEL_NONE || ++free_n > d->hole_cap - used)
            return fail(msg, msglen, "the free hole records are chained wrongly at record %u", r);
    if (free_n != d->hole_cap - used)
        return fail(msg, msglen, "%llu free hole records, %llu expected",
                    (unsigned long long)free_n, (unsigned long long)(d->hole_cap - used));
    return 0;
}

/* Walk the loop through h0, which must stay on face f and meet no half-edge already seen
 * (each loop is named once); adds its length to *len, at most cap in all. */
static int walk_loop(const dcel *d, uint32_t f, uint32_t h0, uint8_t *seen, uint64_t cap,
                     uint64_t *len, char *msg, size_t msglen)
{
    uint32_t h = h0;
    do {
        if (d->he[h].face != f)
            return fail(msg, msglen, "cell %u: loop reaches half-edge %u of face %u", f, h,
                        d->he[h].face);
        if (seen[h]) return fail(msg, msglen, "cell %u: the loop through %u is named twice", f, h);
        seen[h] = 1;
        if (++*len > cap) return fail(msg, msglen, "cell %u: loops longer than its sides", f);
        h = d->he[h].next;
    } while (h != h0);
    return 0;
}

/* As check_faces, the loops of a cell being its fhalf loop and one per hole record. */
static int check_faces_holes(const dcel *d, uint64_t live_h, uint64_t *live_f, uint64_t *sum_sides,
                             uint64_t *outer_h, uint8_t *seen, char *msg, size_t msglen)
{
    if (check_hole_records(d, msg, msglen)) return -1;
    memset(seen, 0, d->nh);
    uint64_t nf = 0, sum = 0, inner = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        if (d->sides[f] == 0) continue;
        nf++;
        if (d->sides[f] < 3) return fail(msg, msglen, "cell %u has %u sides", f, d->sides[f]);
        uint32_t h0 = d->fhalf[f];
        if (!half_live(d, h0)) return fail(msg, msglen, "cell %u: fhalf %u is not live", f, h0);
        uint64_t len = 0;
        if (walk_loop(d, f, h0, seen, d->sides[f], &len, msg, msglen)) return -1;
        for (uint32_t r = d->fhole[f]; r != DCEL_NONE; r = d->hole[r].next)
            if (walk_loop(d, f, d->hole[r].half, seen, d->sides[f], &len, msg, msglen)) return -1;
        if (len != d->sides[f])
            return fail(msg, msglen, "cell %u: loops have %llu half-edges, sides = %u", f,
                        (unsigned long long)len, d->sides[f]);
        sum += len;
    }
    for (uint32_t h = 0; h < d->nh; h++)
        if (d->he[h].origin != DCEL_NONE && d->he[h].face != DCEL_OUTER) inner++;
    if (inner != sum)
        return fail(msg, msglen, "%llu cell half-edges but the loops cover %llu",
                    (unsigned long long)inner, (unsigned long long)sum);
    *live_f = nf;
    *sum_sides = sum;
    *outer_h = live_h - inner;
    return 0;
}

static uint32_t uf_find(uint32_t *up, uint32_t x)
{
    while (up[x] != x)
        x = up[x] = up[up[x]];
    return x;
}

/* Components of a store with holes: label them (comp, by depth-first search), check Euler
 * V - E + L = 2 on each (L its face loops, the walls' outer loop included: the rotation
 * system of each component is planar), that a cell's loops lie in distinct components,
 * that there is one component per hole besides the walls' own, and that the cells holding
 * islands tie all components together (each island sits in a cell). */
static int check_components(const dcel *d, uint64_t live_v, uint8_t *seen, uint32_t *stack,
                            char *msg, size_t msglen)
{
    uint32_t *comp = malloc((d->nv ? d->nv : 1) * sizeof *comp);
    int64_t *cnt = NULL; /* per component: V - E + L */
    uint32_t *up = NULL, *stamp = NULL;
    int rc = 0;
    if (!comp) goto nomem;
    uint32_t nc = 0;
    for (uint32_t v = 0; v < d->nv; v++)
        comp[v] = DCEL_NONE;
    for (uint32_t s = 0; s < d->nv; s++) {
        if (d->vhalf[s] == DCEL_NONE || comp[s] != DCEL_NONE) continue;
        uint64_t top = 0;
        stack[top++] = s;
        comp[s] = nc;
        while (top) {
            uint32_t v = stack[--top], h = d->vhalf[v];
            do {
                uint32_t w = dcel_dest(d, h);
                if (comp[w] == DCEL_NONE) comp[w] = nc, stack[top++] = w;
                h = d->he[dcel_twin(h)].next;
            } while (h != d->vhalf[v]);
        }
        nc++;
    }
    (void)live_v;
    cnt = calloc(nc ? nc : 1, sizeof *cnt);
    up = malloc((nc ? nc : 1) * sizeof *up);
    stamp = malloc((nc ? nc : 1) * sizeof *stamp);
    if (!cnt || !up || !stamp) goto nomem;
    for (uint32_t v = 0; v < d->nv; v++)
        if (d->vhalf[v] != DCEL_NONE) cnt[comp[v]]++;
    memset(seen, 0, d->nh);
    for (uint32_t h = 0; h < d->nh; h++) {
        if (d->he[h].origin == DCEL_NONE) continue;
        if (!(h & 1)) cnt[comp[d->he[h].origin]]--; /* one per edge */
        if (seen[h]) continue;
        cnt[comp[d->he[h].origin]]++; /* a new loop */
        for (uint32_t g = h; !seen[g]; g = d->he[g].next)
            seen[g] = 1;
    }
    for (uint32_t i = 0; i < nc && !rc; i++)
        if (cnt[i] != 2)
            rc = fail(msg, msglen, "component %u: V - E + L = %lld, not 2 (not planar)", i,
                      (long long)cnt[i]);
    if (!rc && nc != 1 + (uint64_t)d->live_holes)
        rc = fail(msg, msglen, "%u components but %u islands recorded", nc, d->live_holes);
    for (uint32_t i = 0; i < nc; i++)
        up[i] = i, stamp[i] = DCEL_NONE;
    for (uint32_t f = 0; f < d->nf && !rc; f++) {
        if (d->sides[f] == 0) continue;
        uint32_t c0 = comp[d->he[d->fhalf[f]].origin];
        stamp[c0] = f;
        for (uint32_t r = d->fhole[f]; r != DCEL_NONE && !rc; r = d->hole[r].next) {
            uint32_t ci = comp[d->he[d->hole[r].half].origin];
            if (stamp[ci] == f) {
                rc = fail(msg, msglen, "cell %u has two loops in component %u", f, ci);
                break;
            }
            stamp[ci] = f;
            up[uf_find(up, ci)] = uf_find(up, c0);
        }
    }
    for (uint32_t i = 1; i < nc && !rc; i++)
        if (uf_find(up, i) != uf_find(up, 0))
            rc = fail(msg, msglen, "component %u lies in no cell of the others", i);
    free(comp), free(cnt), free(up), free(stamp);
    return rc;
nomem:
    free(comp), free(cnt), free(up), free(stamp);
    fail(msg, msglen, "out of memory while validating");
    return -2;
}

int dcel_validate(const dcel *d, char *msg, size_t msglen)
{
    if (msg && msglen) msg[0] = '\0';
    if (!d) return fail(msg, msglen, "no store");
    if (d->nh % 2) return fail(msg, msglen, "odd half-edge count %u", d->nh);
    if (d->domain != DCEL_SQUARE && d->domain != DCEL_TORUS)
        return fail(msg, msglen, "unknown domain %d", (int)d->domain);
    uint64_t live_h = 0, live_f = 0, sum = 0, outer_h = 0, live_v = 0, corners = 0;
    bool holes = d->fhole != NULL;
    if (holes && d->domain != DCEL_SQUARE) return fail(msg, msglen, "holes on a torus");
    if (check_halves(d, &live_h, msg, msglen)) return -1;
    if (holes) {
        uint8_t *hseen = malloc(d->nh ? d->nh : 1);
        if (!hseen) {
            fail(msg, msglen, "out of memory while validating");
            return -2;
        }
        int rc = check_faces_holes(d, live_h, &live_f, &sum, &outer_h, hseen, msg, msglen);
        free(hseen);
        if (rc) return -1;
    } else if (check_faces(d, live_h, &live_f, &sum, &outer_h, msg, msglen)) {
        return -1;
    }
    if (check_vertices(d, live_h, &live_v, &corners, msg, msglen)) return -1;
    uint64_t E = live_h / 2;
    if (live_v != d->live_v || E != d->live_e || live_f != d->live_f)
        return fail(msg, msglen, "live counts V=%u E=%u F=%u but the store has %llu, %llu, %llu",
                    d->live_v, d->live_e, d->live_f, (unsigned long long)live_v,
                    (unsigned long long)E, (unsigned long long)live_f);
    int64_t V = (int64_t)live_v, Ei = (int64_t)E, F = (int64_t)live_f;
    if (d->domain == DCEL_SQUARE) {
        if (corners != 4)
            return fail(msg, msglen, "%llu corners (degree-2 vertices), not 4",
                        (unsigned long long)corners);
        int64_t comps = 1 + (holes ? (int64_t)d->live_holes : 0);
        if (V - Ei + F != comps)
            return fail(msg, msglen, "Euler: V - E + F = %lld, not %lld", (long long)(V - Ei + F),
                        (long long)comps);
        if (2 * Ei != 3 * V - 4)
            return fail(msg, msglen, "2E = %lld but 3V - 4 = %lld", (long long)(2 * Ei),
                        (long long)(3 * V - 4));
        if ((int64_t)sum != 2 * Ei - (int64_t)outer_h)
            return fail(msg, msglen, "sum of sides %llu != 2E - W = %lld", (unsigned long long)sum,
                        (long long)(2 * Ei - (int64_t)outer_h));
    } else {
        if (V - Ei + F != 0 || V != 2 * F || Ei != 3 * F)
            return fail(msg, msglen, "torus Euler fails: V=%lld E=%lld F=%lld", (long long)V,
                        (long long)Ei, (long long)F);
    }
    size_t nseen = holes && d->nh > d->nv ? d->nh : d->nv;
    uint8_t *seen = malloc(nseen ? nseen : 1);
    uint32_t *stack = malloc((d->nv ? d->nv : 1) * sizeof *stack);
    if (!seen || !stack) {
        free(seen);
        free(stack);
        fail(msg, msglen, "out of memory while validating");
        return -2;
    }
    int rc = 0;
    if (d->domain == DCEL_SQUARE) rc = check_walls(d, outer_h, live_v, seen, msg, msglen);
    if (!rc)
        rc = holes ? check_components(d, live_v, seen, stack, msg, msglen)
                   : check_connected(d, live_v, seen, stack, msg, msglen);
    free(seen);
    free(stack);
    return rc;
}
