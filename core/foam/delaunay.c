/* delaunay.c -- incremental Delaunay triangulation (walk location, Lawson flips, exact
 * integer predicates) used to build Voronoi initial conditions.
 *
 * Points are inserted in the caller's order (spatially sorted for short walks) into a
 * square of four enclosing corners, so every inserted point is strictly interior and the
 * hull never changes. A point on an edge splits the two adjacent triangles into four; a
 * point strictly inside a triangle splits it into three. Triangles are never deleted:
 * after k insertions there are 2 + 2k of them. */
#include "delaunay.h"

#include "bigmem.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>

#define PX(d, i) ((d)->xy[i].x)
#define PY(d, i) ((d)->xy[i].y)

int64_t del_orient(const del *d, uint32_t a, uint32_t b, uint32_t c)
{
    int64_t ax = PX(d, a), ay = PY(d, a);
    return ((int64_t)PX(d, b) - ax) * ((int64_t)PY(d, c) - ay) -
           ((int64_t)PY(d, b) - ay) * ((int64_t)PX(d, c) - ax);
}

del_i128 del_incircle(const del *t, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    int64_t dx = PX(t, d), dy = PY(t, d);
    int64_t adx = PX(t, a) - dx, ady = PY(t, a) - dy;
    int64_t bdx = PX(t, b) - dx, bdy = PY(t, b) - dy;
    int64_t cdx = PX(t, c) - dx, cdy = PY(t, c) - dy;
    /* lifts < 2^61 and crosses < 2^61 fit int64; their products need int128 */
    int64_t al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    return (del_i128)al * (bdx * cdy - cdx * bdy) + (del_i128)bl * (cdx * ady - adx * cdy) +
           (del_i128)cl * (adx * bdy - bdx * ady);
}

int del_incircle_sign(const del *t, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    /* coordinate differences (< 2^31) are exact in double; the rest is bounded as in
     * Shewchuk's incircle filter, whose constant (10 + 96 eps) eps we round up to 4e-15 */
    double dx = PX(t, d), dy = PY(t, d);
    double adx = PX(t, a) - dx, ady = PY(t, a) - dy;
    double bdx = PX(t, b) - dx, bdy = PY(t, b) - dy;
    double cdx = PX(t, c) - dx, cdy = PY(t, c) - dy;
    double bc1 = bdx * cdy, bc2 = cdx * bdy, ca1 = cdx * ady, ca2 = adx * cdy;
    double ab1 = adx * bdy, ab2 = bdx * ady;
    double al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    double det = al * (bc1 - bc2) + bl * (ca1 - ca2) + cl * (ab1 - ab2);
    double perm =
        al * (fabs(bc1) + fabs(bc2)) + bl * (fabs(ca1) + fabs(ca2)) + cl * (fabs(ab1) + fabs(ab2));
    double err = 4e-15 * perm;
    if (det > err) return 1;
    if (det < -err) return -1;
    del_i128 e = del_incircle(t, a, b, c, d);
    return (e > 0) - (e < 0);
}

static void set_tri(del *d, uint32_t t, uint32_t a, uint32_t b, uint32_t c)
{
    d->v[3 * t] = a;
    d->v[3 * t + 1] = b;
    d->v[3 * t + 2] = c;
}

static void link(del *d, uint32_t h, uint32_t o)
{
    d->opp[h] = o;
    if (o != DEL_NONE) d->opp[o] = h;
}

int del_init(del *d, const int32_t *x, const int32_t *y, uint32_t n, int32_t lo, int32_t hi)
{
    *d = (del){0};
    uint32_t npts = n + 4;
    assert(npts > n);
    d->npts = npts;
    d->cap_t = 2 + 2 * n;
    d->v = big_alloc((size_t)3 * d->cap_t * sizeof *d->v);
    d->opp = big_alloc((size_t)3 * d->cap_t * sizeof *d->opp);
    d->xy = big_alloc((size_t)npts * sizeof *d->xy);
    d->stack_cap = 64;
    d->stack = malloc(d->stack_cap * sizeof *d->stack);
    if (!d->v || !d->opp || !d->stack || !d->xy) {
        del_free(d);
        return -1;
    }
    for (uint32_t i = 0; i < n; i++)
        d->xy[i] = (struct del_pt){x[i], y[i]};
    d->xy[n] = (struct del_pt){lo, lo};
    d->xy[n + 1] = (struct del_pt){hi, lo};
    d->xy[n + 2] = (struct del_pt){hi, hi};
    d->xy[n + 3] = (struct del_pt){lo, hi};
    uint32_t c0 = npts - 4, c1 = npts - 3, c2 = npts - 2, c3 = npts - 1;
    set_tri(d, 0, c0, c1, c2);
    set_tri(d, 1, c0, c2, c3);
    for (int i = 0; i < 6; i++)
        d->opp[i] = DEL_NONE;
    link(d, 2, 3); /* c2->c0 in triangle 0, c0->c2 in triangle 1 */
    d->nt = 2;
    d->last = 0;
    return 0;
}

void del_free(del *d)
{
    free(d->v);
    free(d->opp);
    free(d->stack);
    free(d->xy);
    d->v = d->opp = d->stack = NULL;
    d->xy = NULL;
}

/* Walk from d->last to the triangle containing point p. Sets *on to the half-edge p lies on
 * (DEL_NONE if strictly inside), returns the triangle, or DEL_NONE if p is a vertex. */
static uint32_t locate(del *d, uint32_t p, uint32_t *on)
{
    uint32_t t = d->last;
    for (uint32_t step = 0;; step++) {
        uint32_t s = step % 3; /* rotate the first edge tried, so the walk cannot cycle */
        bool moved = false;
        for (uint32_t k = 0; k < 3; k++) {
            uint32_t h = 3 * t + (s + k) % 3;
            if (del_orient(d, d->v[h], d->v[del_nxt(h)], p) < 0) {
                assert(d->opp[h] != DEL_NONE); /* p is inside the enclosing square */
                t = d->opp[h] / 3;
                moved = true;
                break;
            }
        }
        if (moved) continue;
        uint32_t zero = DEL_NONE, nzero = 0;
        for (uint32_t k = 0; k < 3; k++) {
            uint32_t h = 3 * t + k;
            if (del_orient(d, d->v[h], d->v[del_nxt(h)], p) == 0) {
                zero = h;
                nzero++;
            }
        }
        if (nzero >= 2) return DEL_NONE; /* on two edges: p is their common vertex */
        *on = zero;
        return t;
    }
}

/* Flip edges opposite the new point p (corner 0 of each stacked triangle, the suspect edge
 * being its half-edge 1) until the triangulation is Delaunay again. */
static int legalize(del *d, size_t n)
{
    while (n) {
        uint32_t e = d->stack[--n];
        uint32_t t1 = e / 3;
        assert(e % 3 == 1);
        uint32_t o = d->opp[e];
        if (o == DEL_NONE) continue;
        uint32_t p = d->v[3 * t1], a = d->v[3 * t1 + 1], b = d->v[3 * t1 + 2];
        uint32_t t2 = o / 3, od = del_nxt(o), ob = del_prv(o); /* o: b->a, od: a->d, ob: d->b */
        uint32_t dd = d->v[ob];
        if (del_incircle_sign(d, p, a, b, dd) <= 0) continue;
        uint32_t x_pa = d->opp[3 * t1], x_bp = d->opp[3 * t1 + 2];
        uint32_t x_ad = d->opp[od], x_db = d->opp[ob];
        set_tri(d, t1, p, a, dd); /* p->a, a->d, d->p */
        set_tri(d, t2, p, dd, b); /* p->d, d->b, b->p */
        link(d, 3 * t1, x_pa);
        link(d, 3 * t1 + 1, x_ad);
        link(d, 3 * t1 + 2, 3 * t2);
        link(d, 3 * t2 + 1, x_db);
        link(d, 3 * t2 + 2, x_bp);
        if (n + 2 > d->stack_cap) {
            size_t nc = 2 * d->stack_cap;
            uint32_t *ns = realloc(d->stack, nc * sizeof *ns);
            if (!ns) return -1;
            d->stack = ns;
            d->stack_cap = nc;
        }
        d->stack[n++] = 3 * t1 + 1;
        d->stack[n++] = 3 * t2 + 1;
    }
    return 0;
}

int del_insert(del *d, uint32_t p)
{
    assert(p < d->npts - 4);
    uint32_t on = DEL_NONE;
    uint32_t t = locate(d, p, &on);
    if (t == DEL_NONE) return 1;
    assert(d->nt + 2 <= d->cap_t);
    uint32_t n1 = d->nt, n2 = d->nt + 1;
    d->nt += 2;
    if (on == DEL_NONE) {
        uint32_t a = d->v[3 * t], b = d->v[3 * t + 1], c = d->v[3 * t + 2];
        uint32_t xab = d->opp[3 * t], xbc = d->opp[3 * t + 1], xca = d->opp[3 * t + 2];
        set_tri(d, t, p, a, b);
        set_tri(d, n1, p, b, c);
        set_tri(d, n2, p, c, a);
        link(d, 3 * t + 1, xab);
        link(d, 3 * n1 + 1, xbc);
        link(d, 3 * n2 + 1, xca);
        link(d, 3 * t + 2, 3 * n1);
        link(d, 3 * n1 + 2, 3 * n2);
        link(d, 3 * n2 + 2, 3 * t);
        d->stack[0] = 3 * t + 1;
        d->stack[1] = 3 * n1 + 1;
        d->stack[2] = 3 * n2 + 1;
        d->last = t;
        return legalize(d, 3);
    }
    /* p on half-edge on: a->b of t = (a, b, c); o: b->a of t' = (b, a, dd) */
    uint32_t o = d->opp[on];
    assert(o != DEL_NONE);
    uint32_t tp = o / 3;
    uint32_t a = d->v[on], b = d->v[del_nxt(on)], c = d->v[del_prv(on)];
    uint32_t dd = d->v[del_prv(o)];
    uint32_t xbc = d->opp[del_nxt(on)], xca = d->opp[del_prv(on)];
    uint32_t xad = d->opp[del_nxt(o)], xdb = d->opp[del_prv(o)];
    set_tri(d, t, p, b, c);   /* A */
    set_tri(d, n1, p, c, a);  /* B */
    set_tri(d, tp, p, a, dd); /* C */
    set_tri(d, n2, p, dd, b); /* D */
    link(d, 3 * t + 1, xbc);
    link(d, 3 * n1 + 1, xca);
    link(d, 3 * tp + 1, xad);
    link(d, 3 * n2 + 1, xdb);
    link(d, 3 * t, 3 * n2 + 2);  /* p->b | b->p */
    link(d, 3 * t + 2, 3 * n1);  /* c->p | p->c */
    link(d, 3 * n1 + 2, 3 * tp); /* a->p | p->a */
    link(d, 3 * tp + 2, 3 * n2); /* d->p | p->d */
    d->stack[0] = 3 * t + 1;
    d->stack[1] = 3 * n1 + 1;
    d->stack[2] = 3 * tp + 1;
    d->stack[3] = 3 * n2 + 1;
    d->last = t;
    return legalize(d, 4);
}

void del_vertex_edges(const del *d, uint32_t *out)
{
    for (uint32_t i = 0; i < d->npts; i++)
        out[i] = DEL_NONE;
    for (uint32_t h = 0; h < 3 * d->nt; h++)
        out[d->v[h]] = h;
}
