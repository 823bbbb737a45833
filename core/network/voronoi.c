/* voronoi.c -- Voronoi diagrams as DCELs: clipped to the unit square, or on the torus.
 *
 * Both build a Delaunay triangulation of integer sites (delaunay.c) and read the dual off it
 * combinatorially, never by rounded coordinates: a Voronoi vertex is a Delaunay triangle, a
 * wall vertex is a Delaunay edge together with the wall its dual crosses.
 *
 * Square: the sites plus four far corners (outside every circle through a point of the
 * square and its nearest site, so their cells never reach the square) are triangulated.
 * The dual edge of a Delaunay edge p->q lies on the bisector X(s) = (p+q)/2 + s perp(q-p);
 * it runs from s_R (circumcentre of the triangle right of p->q) to s_L (left), or to -/+
 * infinity when that triangle has a far corner. Clipping intersects [s_R, s_L] with the
 * slab intervals of the square, all as exact rationals, so ties (a vertex on a wall, a wall
 * vertex at a corner, four cocircular sites inside) are detected exactly and reported as
 * degenerate. Wall vertices are then sorted along each wall by exact rational position.
 *
 * Torus: sites plus periodic copies within a margin w of the tile are triangulated; the
 * margin is grown until every circumcircle of a triangle at a base site lies inside the
 * copied region, which makes the stars of the base sites exactly the periodic ones. A
 * periodic triangle is represented by its translate whose least vertex (site id, shift) has
 * shift 0; a periodic edge by its half from the lower site id. */
#include "voronoi.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "delaunay.h"
#include "hilbert.h"
#include "model.h"

typedef del_i128 i128;

#define NONE DEL_NONE
#define RETRY_MAX 8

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

/* Huge pages for the freshly allocated arrays of g (first touch is costly on some hosts). */
static void advise_dcel(dcel *g)
{
    del_advise_huge(g->he, (size_t)g->nh * sizeof *g->he);
    del_advise_huge(g->fhalf, (size_t)g->nf * 4);
    del_advise_huge(g->vhalf, (size_t)g->nv * 4);
    if (g->x) {
        del_advise_huge(g->x, (size_t)g->nv * 8);
        del_advise_huge(g->y, (size_t)g->nv * 8);
    }
}

static void setmsg(char *msg, size_t msglen, const char *s)
{
    if (msg && msglen) snprintf(msg, msglen, "%s", s);
}

/* Circumcentre of triangle t in grid units (double; for pictures only). */
static void circumcentre(const del *d, uint32_t t, double *cx, double *cy)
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

/* ---------------------------------------------------------------- square ---------- */

/* Where the circumcentre of triangle t lies: 1 surely strictly inside the square, 0 surely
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
    if (rR < s->n) { /* circumcentre parameter (|w|^2 - u.w) / (2 u x w), w = r - p */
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
    s->hmap = del_big_alloc((size_t)nh3 * sizeof *s->hmap);
    s->tvid = del_big_alloc((size_t)d->nt * sizeof *s->tvid);
    s->fid = del_big_alloc((size_t)n * sizeof *s->fid);
    s->tin = del_big_alloc(d->nt);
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
            setmsg(msg, msglen,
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
        setmsg(msg, msglen, "no site has a cell in the square");
        return MODEL_EINVAL;
    }
    if (s->nw) qsort(s->w, s->nw, sizeof *s->w, wpt_cmp);
    for (size_t i = 1; i < s->nw; i++)
        if (wpt_cmp(&s->w[i - 1], &s->w[i]) == 0) {
            setmsg(msg, msglen, "degenerate Voronoi diagram (two edges meet a wall at one point)");
            return MODEL_ENUMERIC;
        }
    uint32_t nw = (uint32_t)s->nw, nb = nw + 4; /* boundary vertices, CCW from (0,0) */
    dcel *g = dcel_alloc(nint + nb, nvor + nb, nf, geometry, false);
    if (!g) goto nomem;
    advise_dcel(g);
    g->domain = DCEL_SQUARE;

    /* Voronoi edges, in the order they were numbered. An end is a vertex exactly when its
     * triangle got a vertex id (circumcentre inside: then all three of its edges end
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
            circumcentre(d, t, &cx, &cy);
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
    setmsg(msg, msglen, "out of memory building the Voronoi diagram");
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

/* ---------------------------------------------------------------- torus ----------- */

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
            s->px = del_big_alloc(cap * sizeof *s->px);
            s->py = del_big_alloc(cap * sizeof *s->py);
            s->orig = del_big_alloc(cap * sizeof *s->orig);
            s->shx = del_big_alloc(cap);
            s->shy = del_big_alloc(cap);
            s->vh = del_big_alloc(cap * sizeof *s->vh);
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
            circumcentre(d, t, &cx, &cy);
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
    s->tvid = del_big_alloc((size_t)d->nt * sizeof *s->tvid);
    s->hmap = del_big_alloc((size_t)nh3 * sizeof *s->hmap);
    s->vtri = del_big_alloc((size_t)2 * n * sizeof *s->vtri);
    if (!s->tvid || !s->hmap || !s->vtri) {
        setmsg(msg, msglen, "out of memory building the torus Voronoi diagram");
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
        setmsg(msg, msglen, "out of memory building the torus Voronoi diagram");
        return MODEL_ENOMEM;
    }
    advise_dcel(g);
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
            circumcentre(d, s->vtri[v], &cx, &cy);
            cx /= VOR_M, cy /= VOR_M;
            g->x[v] = cx - floor(cx);
            g->y[v] = cy - floor(cy);
        }
        for (uint32_t p = 0; p < n; p++) {
            uint32_t e0 = s->vh[p], e = e0;
            do {
                uint32_t H = s->hmap[e];
                double rx, ry, lx, ly;
                circumcentre(d, d->opp[e] / 3, &rx, &ry);
                circumcentre(d, e / 3, &lx, &ly);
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
    setmsg(msg, msglen, "torus Voronoi diagram is not a simple trivalent graph (too few sites)");
    return MODEL_ENUMERIC;
}

static int tor_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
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
            setmsg(msg, msglen, "out of memory triangulating the torus");
            r = MODEL_ENOMEM;
        } else if (w >= M) {
            setmsg(msg, msglen,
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

/* ---------------------------------------------------------------- public ---------- */

/* A uniform coordinate: the centre of one of 2^bits grid cells across the square (odd
 * multiples of VOR_M / 2^(bits+1)), so sites are never on a wall. */
static int32_t draw(rng *r, int bits)
{
    return (int32_t)((2 * rng_below(r, (uint64_t)1 << bits) + 1) << (VOR_GRID_BITS - bits));
}

static int sq_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
                  char *msg, size_t msglen)
{
    sq s = {0};
    s.n = n;
    int r = sq_triangulate(&s, x, y);
    if (r < 0) {
        setmsg(msg, msglen, "out of memory triangulating the sites");
        r = MODEL_ENOMEM;
    } else if (r > 0) {
        setmsg(msg, msglen, "two sites coincide");
        r = MODEL_EINVAL;
    } else {
        r = sq_build(&s, geometry, out, msg, msglen);
    }
    sq_free(&s);
    return r;
}

int vor_from_sites(const int32_t *x, const int32_t *y, uint32_t n, dcel_domain dom, bool geometry,
                   dcel **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (n == 0 || n > VOR_CELLS_MAX) {
        setmsg(msg, msglen, n ? "too many sites" : "no sites");
        return n ? MODEL_ELIMIT : MODEL_EINVAL;
    }
    int32_t lo = dom == DCEL_TORUS ? 0 : -VOR_M / 4;
    int32_t hi = dom == DCEL_TORUS ? VOR_M - 1 : VOR_M + VOR_M / 4;
    for (uint32_t i = 0; i < n; i++)
        if (x[i] < lo || x[i] > hi || y[i] < lo || y[i] > hi) {
            setmsg(msg, msglen, "site out of range");
            return MODEL_EINVAL;
        }
    if (dom == DCEL_TORUS) {
        if (n < 3) {
            setmsg(msg, msglen, "a torus Voronoi diagram needs at least 3 sites");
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
            setmsg(msg, msglen, "out of memory");
            return MODEL_ENOMEM;
        }
        if (dup) {
            setmsg(msg, msglen, "two sites coincide");
            return MODEL_EINVAL;
        }
        return tor_run(x, y, n, geometry, out, msg, msglen);
    }
    return sq_run(x, y, n, geometry, out, msg, msglen);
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
        setmsg(msg, msglen, "a Voronoi diagram needs at least one site");
        return MODEL_EINVAL;
    }
    if (n > VOR_CELLS_MAX) {
        setmsg(msg, msglen, "too many Voronoi cells");
        return MODEL_ELIMIT;
    }
    if (bits < 1 || bits > VOR_GRID_BITS || (uint64_t)n > ((uint64_t)1 << (2 * bits)) / 4) {
        setmsg(msg, msglen, "grid too coarse for the number of sites");
        return MODEL_EINVAL;
    }
    if (dom == DCEL_TORUS && n < VOR_TORUS_MIN) {
        if (msg && msglen)
            snprintf(msg, msglen, "a torus Voronoi diagram needs at least %u sites", VOR_TORUS_MIN);
        return MODEL_EINVAL;
    }
    /* sites in draw order (x, y), then along the curve (sx, sy); the former are freed
     * before the triangulation to keep the peak low */
    int32_t *sx = del_big_alloc((size_t)n * sizeof *sx);
    int32_t *sy = del_big_alloc((size_t)n * sizeof *sy);
    int32_t *x = NULL, *y = NULL;
    uint32_t *perm = NULL, *keys = NULL;
    int ret = MODEL_ENOMEM;
    if (!sx || !sy) goto done;
    for (int attempt = 0; attempt < RETRY_MAX; attempt++) {
        x = del_big_alloc((size_t)n * sizeof *x);
        y = del_big_alloc((size_t)n * sizeof *y);
        perm = del_big_alloc((size_t)n * sizeof *perm);
        keys = del_big_alloc((size_t)n * sizeof *keys);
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
        ret = dom == DCEL_TORUS ? tor_run(sx, sy, n, geometry, out, msg, msglen)
                                : sq_run(sx, sy, n, geometry, out, msg, msglen);
        if (ret != MODEL_ENUMERIC) break;
    }
done:
    if (ret == MODEL_ENOMEM) setmsg(msg, msglen, "out of memory generating a Voronoi diagram");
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
        setmsg(msg, msglen, "seed out of range");
        return MODEL_EINVAL;
    }
    rng *r = rng_alloc(seed);
    if (!r) {
        setmsg(msg, msglen, "out of memory");
        return MODEL_ENOMEM;
    }
    int ret = vor_generate_rng(n, r, dom, geometry, out, msg, msglen);
    rng_free(r);
    return ret;
}

int vor_histogram(uint32_t n, uint64_t seed, uint64_t *counts, size_t maxsides, uint64_t *over,
                  char *msg, size_t msglen)
{
    for (size_t k = 0; k < maxsides; k++)
        counts[k] = 0;
    if (over) *over = 0;
    dcel *g;
    int r = vor_generate(n, seed, DCEL_SQUARE, false, &g, msg, msglen);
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
