/* dcel.c -- allocation and the full invariant validator of the half-edge foam store. */
#include "dcel.h"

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
    if (hv & 1) hv++; /* aligned_alloc needs a multiple of the alignment */
    d->he = aligned_alloc(32, hv * sizeof *d->he);
    d->sides = calloc(fv, sizeof *d->sides);
    d->fhalf = malloc(fv * sizeof *d->fhalf);
    d->vhalf = malloc(vv * sizeof *d->vhalf);
    d->vwall = calloc(vv, sizeof *d->vwall);
    bool ok = d->he && d->sides && d->fhalf && d->vhalf && d->vwall;
    if (geometry) {
        d->x = malloc(vv * sizeof *d->x);
        d->y = malloc(vv * sizeof *d->y);
        ok = ok && d->x && d->y;
    }
    if (torus_shifts) {
        d->shift_x = malloc(hv * sizeof *d->shift_x);
        d->shift_y = malloc(hv * sizeof *d->shift_y);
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
    return b;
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

int dcel_validate(const dcel *d, char *msg, size_t msglen)
{
    if (msg && msglen) msg[0] = '\0';
    if (!d) return fail(msg, msglen, "no store");
    if (d->nh % 2) return fail(msg, msglen, "odd half-edge count %u", d->nh);
    if (d->domain != DCEL_SQUARE && d->domain != DCEL_TORUS)
        return fail(msg, msglen, "unknown domain %d", (int)d->domain);
    uint64_t live_h = 0, live_f = 0, sum = 0, outer_h = 0, live_v = 0, corners = 0;
    if (check_halves(d, &live_h, msg, msglen)) return -1;
    if (check_faces(d, live_h, &live_f, &sum, &outer_h, msg, msglen)) return -1;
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
        if (V - Ei + F != 1)
            return fail(msg, msglen, "Euler: V - E + F = %lld, not 1", (long long)(V - Ei + F));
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
    uint8_t *seen = malloc(d->nv ? d->nv : 1);
    uint32_t *stack = malloc((d->nv ? d->nv : 1) * sizeof *stack);
    if (!seen || !stack) {
        free(seen);
        free(stack);
        fail(msg, msglen, "out of memory while validating");
        return -2;
    }
    int rc = 0;
    if (d->domain == DCEL_SQUARE) rc = check_walls(d, outer_h, live_v, seen, msg, msglen);
    if (!rc) rc = check_connected(d, live_v, seen, stack, msg, msglen);
    free(seen);
    free(stack);
    return rc;
}
