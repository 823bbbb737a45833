/* vor_square.c -- the Voronoi diagram of integer sites clipped to the unit square, as a DCEL.
 *
 * Square: the sites plus four far corners (outside every circle through a point of the
 * square and its nearest site, so their cells never reach the square) are triangulated.
 * The dual edge of a Delaunay edge p->q lies on the bisector X(s) = (p+q)/2 + s perp(q-p);
 * it runs from s_R (circumcentre of the triangle right of p->q) to s_L (left), or to -/+
 * infinity when that triangle has a far corner. Clipping intersects [s_R, s_L] with the
 * slab intervals of the square, all as exact rationals, so ties (a vertex on a wall, a wall
 * vertex at a corner, four cocircular sites inside) are detected exactly and reported as
 * degenerate. Wall vertices are then sorted along each wall by exact rational position.
 * Exact rationals (rat) and the clipped ends of dual edges (end) live here only. */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bigmem.h"
#include "status.h"
#include "vor_build.h"
#include "voronoi.h"

enum { W_BOTTOM = 0, W_RIGHT = 1, W_TOP = 2, W_LEFT = 3, K_VERT = 4, K_INF = 5 };

typedef struct rat { /* num/den, den > 0 */
    int64_t num, den;
} rat;

static int rat_cmp(rat a, rat b)
{
    i128 l = (i128)a.num * b.den, r = (i128)b.num * a.den;
    return (l > r) - (l < r);
}

static rat mkrat(int64_t num, int64_t den)
{
    assert(den != 0);
    return den < 0 ? (rat){-num, -den} : (rat){num, den};
}

/* One end of a clipped dual edge: parameter s and what it is (wall, vertex, infinity). */
typedef struct end {
    rat s;
    int kind;
    bool tie; /* another candidate had the same parameter */
} end;

static void take_max(end *e, rat s, int kind)
{
    if (e->kind == K_INF) {
        *e = (end){s, kind, false};
        return;
    }
    int c = rat_cmp(s, e->s);
    if (c > 0)
        *e = (end){s, kind, false};
    else if (c == 0)
        e->tie = true;
}

static void take_min(end *e, rat s, int kind)
{
    if (e->kind == K_INF) {
        *e = (end){s, kind, false};
        return;
    }
    int c = rat_cmp(s, e->s);
    if (c < 0)
        *e = (end){s, kind, false};
    else if (c == 0)
        e->tie = true;
}

/* Where the vor_circumcentre of triangle t lies: 1 surely strictly inside the square, 0 surely
 * outside (or t has a far corner), 2 too close to the boundary to tell in floating point
 * (the exact clip decides). n = number of sites. */
static uint8_t tri_side(const del *d, uint32_t t, uint32_t n)
{
    uint32_t a = d->v[3 * t], b = d->v[3 * t + 1], c = d->v[3 * t + 2];
    if (a >= n || b >= n || c >= n) return 0;
    double ax = d->xy[a].x, ay = d->xy[a].y;
    double bx = d->xy[b].x - ax, by = d->xy[b].y - ay;
    double cx = d->xy[c].x - ax, cy = d->xy[c].y - ay;
    double den = 2.0 * (double)del_orient(d, a, b, c);
    double bl = bx * bx + by * by, cl = cx * cx + cy * cy;
    double nx = cy * bl - by * cl, ny = bx * cl - cx * bl;
    double ox = ax + nx / den, oy = ay + ny / den;
    /* a few ulps of each product, relative to the offset, plus the final rounding */
    double ex = 1e-14 * (fabs(cy * bl) + fabs(by * cl)) / fabs(den) + 1e-6;
    double ey = 1e-14 * (fabs(bx * cl) + fabs(cx * bl)) / fabs(den) + 1e-6;
    const double M = VOR_M;
    if (ox - ex > 0 && ox + ex < M && oy - ey > 0 && oy + ey < M) return 1;
    if (ox + ex < 0 || ox - ex > M || oy + ey < 0 || oy - ey > M) return 0;
    return 2;
}

typedef struct wpt {  /* a wall vertex: position along its wall, the half-edge arriving */
    int64_t num, den; /* coordinate along the wall (x on bottom/top, y on left/right) */
    uint32_t hin;     /* interior half-edge whose destination this is */
    uint8_t wall;
} wpt;

static int wpt_cmp(const void *pa, const void *pb)
{
    const wpt *a = pa, *b = pb;
    if (a->wall != b->wall) return a->wall < b->wall ? -1 : 1;
    int c = rat_cmp((rat){a->num, a->den}, (rat){b->num, b->den});
    /* counter-clockwise: x up along the bottom, y up along the right, then down */
    return a->wall <= W_RIGHT ? c : -c;
}

typedef struct sq {
    del dt;
    uint32_t n;
    uint32_t *hmap; /* Delaunay half-edge -> DCEL half-edge, NONE if not emitted */
    uint32_t *tvid; /* triangle -> interior vertex id */
    uint32_t *fid;  /* site -> face id */
    uint8_t *tin;   /* triangle -> tri_side */
    wpt *w;
    size_t nw, wcap;
} sq;

static void sq_free(sq *s)
{
    del_free(&s->dt);
    free(s->hmap);
    free(s->tvid);
    free(s->fid);
    free(s->tin);
    free(s->w);
}

static int add_wpt(sq *s, rat par, int wall, int64_t sx, int64_t sy, int64_t ux, int64_t uy,
                   uint32_t hin)
{
    if (s->nw == s->wcap) {
        size_t nc = s->wcap ? 2 * s->wcap : 256;
        wpt *nw = realloc(s->w, nc * sizeof *nw);
        if (!nw) return -1;
        s->w = nw;
        s->wcap = nc;
    }
    /* 2X(s) = (p+q) + 2 s (-uy, ux); the coordinate along the wall, times 2 den */
    wpt *w = &s->w[s->nw++];
    if (wall == W_BOTTOM || wall == W_TOP)
        w->num = sx * par.den - 2 * par.num * uy;
    else
        w->num = sy * par.den + 2 * par.num * ux;
    w->den = 2 * par.den;
    w->hin = hin;
    w->wall = (uint8_t)wall;
    return 0;
}

/* Clip the dual of Delaunay half-edge e (p->q, both sites). Returns 1 if a piece of positive
 * length lies in the square (ends in *lo, *hi), 0 if none, -1 if degenerate. */
static int clip(const sq *s, uint32_t e, end *lo, end *hi, int64_t *sx_, int64_t *sy_, int64_t *ux_,
                int64_t *uy_)
{
    const del *d = &s->dt;
    uint32_t p = d->v[e], q = d->v[del_nxt(e)], o = d->opp[e];
    const struct del_pt *P = d->xy;
    int64_t px = P[p].x, py = P[p].y;
    int64_t ux = P[q].x - px, uy = P[q].y - py;
    int64_t sx = px + P[q].x, sy = py + P[q].y, M2 = 2 * (int64_t)VOR_M;
    *sx_ = sx, *sy_ = sy, *ux_ = ux, *uy_ = uy;
    *lo = (end){{0, 1}, K_INF, false};
    *hi = (end){{0, 1}, K_INF, false};
    uint32_t rR = d->v[del_prv(o)], rL = d->v[del_prv(e)];
    if (rR < s->n) { /* vor_circumcentre parameter (|w|^2 - u.w) / (2 u x w), w = r - p */
        int64_t wx = P[rR].x - px, wy = P[rR].y - py;
        take_max(lo, mkrat(wx * wx + wy * wy - ux * wx - uy * wy, 2 * (ux * wy - uy * wx)), K_VERT);
    }
    if (rL < s->n) {
        int64_t wx = P[rL].x - px, wy = P[rL].y - py;
        take_min(hi, mkrat(wx * wx + wy * wy - ux * wx - uy * wy, 2 * (ux * wy - uy * wx)), K_VERT);
    }
    /* x(s) = sx/2 - s uy in (0, M) */
    if (uy == 0) {
        if (sx == 0 || sx == M2) return -1; /* the bisector is a wall line */
        if (sx < 0 || sx > M2) return 0;
    } else if (uy > 0) {
        take_min(hi, mkrat(sx, 2 * uy), W_LEFT);
        take_max(lo, mkrat(sx - M2, 2 * uy), W_RIGHT);
    } else {
        take_max(lo, mkrat(-sx, -2 * uy), W_LEFT);
        take_min(hi, mkrat(M2 - sx, -2 * uy), W_RIGHT);
    }
    /* y(s) = sy/2 + s ux in (0, M) */
    if (ux == 0) {
        if (sy == 0 || sy == M2) return -1;
        if (sy < 0 || sy > M2) return 0;
    } else if (ux > 0) {
        take_max(lo, mkrat(-sy, 2 * ux), W_BOTTOM);
        take_min(hi, mkrat(M2 - sy, 2 * ux), W_TOP);
    } else {
        take_min(hi, mkrat(sy, -2 * ux), W_BOTTOM);
        take_max(lo, mkrat(sy - M2, -2 * ux), W_TOP);
    }
    assert(lo->kind != K_INF && hi->kind != K_INF);
    int c = rat_cmp(lo->s, hi->s);
    if (c > 0) return 0;
    if (c == 0 || lo->tie || hi->tie) return -1;
    return 1;
}

/* Build the clipped diagram of s->n sites already triangulated in s->dt. */
static int sq_build(sq *s, bool geometry, dcel **out, char *msg, size_t msglen)
{
    const del *d = &s->dt;
    uint32_t n = s->n, nh3 = 3 * d->nt;
    s->hmap = big_alloc((size_t)nh3 * sizeof *s->hmap);
    s->tvid = big_alloc((size_t)d->nt * sizeof *s->tvid);
    s->fid = big_alloc((size_t)n * sizeof *s->fid);
    s->tin = big_alloc(d->nt);
    if (!s->hmap || !s->tvid || !s->fid || !s->tin) goto nomem;
    for (uint32_t t = 0; t < d->nt; t++)
        s->tin[t] = tri_side(d, t, n);
    memset(s->hmap, 0xff, (size_t)nh3 * sizeof *s->hmap);
    memset(s->tvid, 0xff, (size_t)d->nt * sizeof *s->tvid);
    memset(s->fid, 0xff, (size_t)n * sizeof *s->fid);

    uint32_t nvor = 0, nint = 0;
    for (uint32_t e = 0; e < nh3; e++) {
        uint32_t o = d->opp[e];
        if (o == NONE || o < e) continue;
        uint32_t p = d->v[e], q = d->v[o];
        if (p >= n || q >= n) continue;
        end lo, hi;
        int64_t sx = 0, sy = 0, ux = 0, uy = 0;
        int r;
        if (s->tin[e / 3] == 1 && s->tin[o / 3] == 1) {
            /* both ends strictly inside: an interior edge unless the four are cocircular */
            r = del_incircle_sign(d, p, q, d->v[del_prv(e)], d->v[del_prv(o)]) ? 1 : -1;
            lo.kind = hi.kind = K_VERT;
        } else {
            r = clip(s, e, &lo, &hi, &sx, &sy, &ux, &uy);
        }
        if (r < 0) {
            vor_setmsg(msg, msglen,
                       "degenerate Voronoi diagram (cocircular sites or a vertex on a wall)");
            return MODEL_ENUMERIC;
        }
        if (r == 0) continue;
        uint32_t k = nvor++;
        s->hmap[e] = 2 * k;
        s->hmap[o] = 2 * k + 1;
        s->fid[p] = s->fid[q] = 0;
        if (lo.kind == K_VERT) {
            if (s->tvid[o / 3] == NONE) s->tvid[o / 3] = nint++;
        } else if (add_wpt(s, lo.s, lo.kind, sx, sy, ux, uy, 2 * k + 1)) {
            goto nomem;
        }
        if (hi.kind == K_VERT) {
            if (s->tvid[e / 3] == NONE) s->tvid[e / 3] = nint++;
        } else if (add_wpt(s, hi.s, hi.kind, sx, sy, ux, uy, 2 * k)) {
            goto nomem;
        }
    }
    uint32_t nf = 0;
    for (uint32_t i = 0; i < n; i++)
        if (s->fid[i] != NONE || (nvor == 0 && n == 1)) s->fid[i] = nf++;
    if (nf == 0) {
        vor_setmsg(msg, msglen, "no site has a cell in the square");
        return MODEL_EINVAL;
    }
    if (s->nw) qsort(s->w, s->nw, sizeof *s->w, wpt_cmp);
    for (size_t i = 1; i < s->nw; i++)
        if (wpt_cmp(&s->w[i - 1], &s->w[i]) == 0) {
            vor_setmsg(msg, msglen,
                       "degenerate Voronoi diagram (two edges meet a wall at one point)");
            return MODEL_ENUMERIC;
        }
    uint32_t nw = (uint32_t)s->nw, nb = nw + 4; /* boundary vertices, CCW from (0,0) */
    dcel *g = dcel_alloc(nint + nb, nvor + nb, nf, geometry, false);
    if (!g) goto nomem;
    g->domain = DCEL_SQUARE;

    /* Voronoi edges, in the order they were numbered. An end is a vertex exactly when its
     * triangle got a vertex id (vor_circumcentre inside: then all three of its edges end
     * there), else a wall point, wired below. */
    for (uint32_t e = 0; e < nh3; e++) {
        uint32_t H = s->hmap[e];
        if (H == NONE || (H & 1)) continue;
        uint32_t o = d->opp[e];
        g->he[H].face = s->fid[d->v[e]];
        g->he[H + 1].face = s->fid[d->v[o]];
        if (s->tvid[o / 3] != NONE) {
            g->he[H].origin = s->tvid[o / 3];
            g->he[H + 1].next = s->hmap[d->opp[del_prv(o)]];
            assert(g->he[H + 1].next != NONE);
        }
        if (s->tvid[e / 3] != NONE) {
            g->he[H + 1].origin = s->tvid[e / 3];
            g->he[H].next = s->hmap[d->opp[del_prv(e)]];
            assert(g->he[H].next != NONE);
        }
    }
    /* boundary: b_j for j < nb; corner c sits before the points of wall c */
    uint32_t *bw = malloc((size_t)nb * sizeof *bw); /* wall point index, or NONE at corners */
    if (!bw) {
        dcel_free(g);
        goto nomem;
    }
    {
        uint32_t j = 0;
        size_t i = 0;
        for (int c = 0; c < 4; c++) {
            bw[j++] = NONE;
            while (i < nw && s->w[i].wall == c)
                bw[j++] = (uint32_t)i++;
        }
        assert(j == nb && i == nw);
    }
    for (uint32_t j = 0; j < nb; j++) {
        uint32_t j1 = j + 1 == nb ? 0 : j + 1, jm = j == 0 ? nb - 1 : j - 1;
        uint32_t W = 2 * (nvor + j), v = nint + j;
        g->he[W].origin = v;
        g->he[W + 1].origin = nint + j1;
        g->he[W + 1].face = DCEL_OUTER;
        g->he[W + 1].next = 2 * (nvor + jm) + 1;
        g->he[W].next = bw[j1] == NONE ? 2 * (nvor + j1) : s->w[bw[j1]].hin ^ 1u;
        g->vwall[v] = 1;
        if (bw[j] != NONE) {
            uint32_t hin = s->w[bw[j]].hin;
            g->he[hin].next = W;
            g->he[hin ^ 1u].origin = v;
        }
    }
    /* faces of the wall half-edges: carried along from the last wall point */
    {
        uint32_t f = nf == 1 ? 0 : NONE, j0 = 0;
        if (nw) {
            while (bw[j0] == NONE)
                j0++;
        }
        for (uint32_t t = 0; t < nb; t++) {
            uint32_t j = (j0 + t) % nb;
            if (bw[j] != NONE) f = g->he[s->w[bw[j]].hin].face;
            assert(f != NONE);
            g->he[2 * (nvor + j)].face = f;
        }
    }
    for (uint32_t h = 0; h < g->nh; h++) {
        g->he[g->he[h].next].prev = h;
        g->vhalf[g->he[h].origin] = h;
        if (g->he[h].face != DCEL_OUTER) {
            g->sides[g->he[h].face]++;
            g->fhalf[g->he[h].face] = h;
        }
    }
    g->live_v = g->nv;
    g->live_e = g->nh / 2;
    g->live_f = g->nf;
    if (geometry) {
        for (uint32_t t = 0; t < d->nt; t++) {
            if (s->tvid[t] == NONE) continue;
            double cx, cy;
            vor_circumcentre(d, t, &cx, &cy);
            /* exactly inside; keep rounding from putting it on or past a wall */
            g->x[s->tvid[t]] = fmin(fmax(cx / VOR_M, 0x1p-60), 1 - 0x1p-53);
            g->y[s->tvid[t]] = fmin(fmax(cy / VOR_M, 0x1p-60), 1 - 0x1p-53);
        }
        /* boundary vertices: corner c (counter-clockwise from (0,0)) or a wall point */
        for (uint32_t j = 0, c = 0; j < nb; j++) {
            uint32_t v = nint + j;
            if (bw[j] == NONE) {
                g->x[v] = (c == 1 || c == 2) ? 1 : 0;
                g->y[v] = c >= 2 ? 1 : 0;
                c++;
                continue;
            }
            const wpt *w = &s->w[bw[j]];
            double t = (double)w->num / (double)w->den / VOR_M;
            g->x[v] = w->wall == W_LEFT ? 0 : w->wall == W_RIGHT ? 1 : t;
            g->y[v] = w->wall == W_BOTTOM ? 0 : w->wall == W_TOP ? 1 : t;
        }
    }
    free(bw);
    *out = g;
    return MODEL_OK;
nomem:
    vor_setmsg(msg, msglen, "out of memory building the Voronoi diagram");
    return MODEL_ENOMEM;
}

/* Triangulate the n sites x, y into s->dt, inside four far corners. Returns 0, 1 if two
 * sites coincide, -1 on allocation failure. */
static int sq_triangulate(sq *s, const int32_t *x, const int32_t *y)
{
    if (del_init(&s->dt, x, y, s->n, -3 * VOR_M, 4 * VOR_M)) return -1;
    for (uint32_t i = 0; i < s->n; i++) {
        int r = del_insert(&s->dt, i);
        if (r) return r;
    }
    return 0;
}

int vor_square_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
                   char *msg, size_t msglen)
{
    sq s = {0};
    s.n = n;
    int r = sq_triangulate(&s, x, y);
    if (r < 0) {
        vor_setmsg(msg, msglen, "out of memory triangulating the sites");
        r = MODEL_ENOMEM;
    } else if (r > 0) {
        vor_setmsg(msg, msglen, "two sites coincide");
        r = MODEL_EINVAL;
    } else {
        r = sq_build(&s, geometry, out, msg, msglen);
    }
    sq_free(&s);
    return r;
}
