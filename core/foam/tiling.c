/* tiling.c -- Archimedean tilings (see tiling.h), in two steps: lay out the polygons of one
 * lattice as point sets in lattice units, then build the DCEL from them: on the unit torus
 * (vertices identified by their wrapped coordinates, half-edges paired through a hash of
 * their endpoints, each half-edge's lattice shift read off the unwrapped polygon), or on the
 * square (polygons clipped to the box, points numbered through the same hash, and the foam
 * imported, which pairs, checks and builds it). */
#include "tiling.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "import.h"
#include "polygons.h"
#include "status.h"

#define KEY_BITS 30 /* wrapped coordinates identified on a 2^-30 grid */

/* ---- polygons: points in lattice units, loops delimited by start[] ---- */

typedef struct polys {
    double *x, *y;
    uint32_t *start; /* polygon f is points start[f] .. start[f+1]-1, counterclockwise */
    uint32_t np, nf, cap_p, cap_f;
} polys;

static int poly_begin(polys *p)
{
    if (p->nf + 2 > p->cap_f) {
        uint32_t cap = p->cap_f ? 2 * p->cap_f : 1024;
        uint32_t *s = realloc(p->start, cap * sizeof *s);
        if (!s) return -1;
        p->start = s, p->cap_f = cap;
    }
    p->start[p->nf] = p->np;
    return 0;
}

static int poly_point(polys *p, double x, double y)
{
    if (p->np == p->cap_p) {
        uint32_t cap = p->cap_p ? 2 * p->cap_p : 4096;
        double *nx = realloc(p->x, cap * sizeof *nx);
        if (!nx) return -1;
        p->x = nx;
        double *ny = realloc(p->y, cap * sizeof *ny);
        if (!ny) return -1;
        p->y = ny, p->cap_p = cap;
    }
    p->x[p->np] = x, p->y[p->np] = y, p->np++;
    return 0;
}

/* Close the polygon begun last: drop repeated points, order the rest counterclockwise about
 * their mean (the polygons here are convex). */
static void poly_end(polys *p)
{
    uint32_t s = p->start[p->nf], k = s;
    for (uint32_t i = s; i < p->np; i++) {
        bool dup = false;
        for (uint32_t j = s; j < k && !dup; j++)
            dup = fabs(p->x[i] - p->x[j]) < 1e-9 && fabs(p->y[i] - p->y[j]) < 1e-9;
        if (!dup) p->x[k] = p->x[i], p->y[k] = p->y[i], k++;
    }
    p->np = k;
    double mx = 0, my = 0;
    for (uint32_t i = s; i < k; i++)
        mx += p->x[i], my += p->y[i];
    mx /= k - s, my /= k - s;
    for (uint32_t i = s + 1; i < k; i++) /* insertion sort by angle: at most 12 points */
        for (uint32_t j = i;
             j > s && atan2(p->y[j] - my, p->x[j] - mx) < atan2(p->y[j - 1] - my, p->x[j - 1] - mx);
             j--) {
            double tx = p->x[j], ty = p->y[j];
            p->x[j] = p->x[j - 1], p->y[j] = p->y[j - 1];
            p->x[j - 1] = tx, p->y[j - 1] = ty;
        }
    p->nf++;
    p->start[p->nf] = p->np;
}

static void polys_free(polys *p)
{
    free(p->x);
    free(p->y);
    free(p->start);
}

/* ---- lattices ---- */

/* 4.8.8 on a k x k square lattice of spacing 1: an octagon at each lattice point, a square
 * (turned 45 degrees) at each cell centre. */
static int lay_488(polys *p, uint32_t k)
{
    double L = 1, s = L / (1 + sqrt(2.0)), h = L / 2, q = s / 2;
    const double ox[8] = {h, h, q, -q, -h, -h, -q, q}, oy[8] = {-q, q, h, h, q, -q, -h, -h};
    for (uint32_t i = 0; i < k; i++)
        for (uint32_t j = 0; j < k; j++) {
            double cx = i, cy = j;
            if (poly_begin(p)) return -1;
            for (int m = 0; m < 8; m++)
                if (poly_point(p, cx + ox[m], cy + oy[m])) return -1;
            poly_end(p);
            if (poly_begin(p)) return -1;
            if (poly_point(p, cx + h, cy + q) || poly_point(p, cx + L - q, cy + h) ||
                poly_point(p, cx + h, cy + L - q) || poly_point(p, cx + q, cy + h))
                return -1;
            poly_end(p);
        }
    return 0;
}

/* Vertex m of the 12-gon at lattice point (cx, cy): angle 15 + 30 m degrees, radius r. */
static int dodec_vertex(polys *p, double cx, double cy, double r, int m)
{
    double a = (15.0 + 30.0 * m) * 3.14159265358979323846 / 180.0;
    return poly_point(p, cx + r * cos(a), cy + r * sin(a));
}

/* The vertices of the 12-gon at lattice point q that flank the direction toward (tx, ty)
 * (+/- 15 degrees): the side of q's 12-gon that faces that point. */
static int facing_side(polys *p, double qx, double qy, double r, double tx, double ty)
{
    double deg = atan2(ty - qy, tx - qx) * 180.0 / 3.14159265358979323846;
    int m = (int)lround((deg - 15.0) / 30.0); /* the vertex just below the direction... */
    double d = deg - (15.0 + 30.0 * m);
    if (d < 0) m--; /* ...so that vertices m and m+1 flank it */
    return dodec_vertex(p, qx, qy, r, m) || dodec_vertex(p, qx, qy, r, m + 1);
}

/* 4.6.12 (squares = true) or 3.12.12 on an R x C triangular lattice of spacing 1: 12-gons at
 * lattice points, hexagons or triangles at lattice triangle centres, squares (4.6.12) at
 * lattice edge midpoints. Row j is shifted by j/2 (R even, so the rows wrap). */
static int lay_tri(polys *p, uint32_t R, uint32_t C, bool squares)
{
    const double ax = 1, ay = 0, bx = 0.5, by = sqrt(3.0) / 2;
    double c15 = cos(3.14159265358979323846 / 12), s15 = sin(3.14159265358979323846 / 12);
    double r = squares ? 1 / (2 * (c15 + s15)) : 1 / (2 * c15);
    for (uint32_t j = 0; j < R; j++)
        for (uint32_t i = 0; i < C; i++) {
            double px = i * ax + j * bx, py = i * ay + j * by;
            if (poly_begin(p)) return -1;
            for (int m = 0; m < 12; m++)
                if (dodec_vertex(p, px, py, r, m)) return -1;
            poly_end(p);
            /* the two lattice triangles above-right of p: (p, p+a, p+b), (p+a, p+a+b, p+b) */
            double tri[2][3][2] = {
                {{px, py}, {px + ax, py + ay}, {px + bx, py + by}},
                {{px + ax, py + ay}, {px + ax + bx, py + ay + by}, {px + bx, py + by}}};
            for (int t = 0; t < 2; t++) {
                double cx = (tri[t][0][0] + tri[t][1][0] + tri[t][2][0]) / 3;
                double cy = (tri[t][0][1] + tri[t][1][1] + tri[t][2][1]) / 3;
                if (poly_begin(p)) return -1;
                for (int v = 0; v < 3; v++)
                    if (facing_side(p, tri[t][v][0], tri[t][v][1], r, cx, cy)) return -1;
                poly_end(p);
            }
            if (!squares) continue;
            /* squares on the lattice edges p-(p+a), p-(p+b), p-(p+b-a) */
            double nb[3][2] = {
                {px + ax, py + ay}, {px + bx, py + by}, {px + bx - ax, py + by - ay}};
            for (int e = 0; e < 3; e++) {
                if (poly_begin(p)) return -1;
                if (facing_side(p, px, py, r, nb[e][0], nb[e][1]) ||
                    facing_side(p, nb[e][0], nb[e][1], r, px, py))
                    return -1;
                poly_end(p);
            }
        }
    return 0;
}

/* ---- the builder: polygons on the torus to a DCEL ---- */

typedef struct hmap { /* open addressing, uint64 keys (never UINT64_MAX) to uint32 */
    uint64_t *k;
    uint32_t *v, mask;
} hmap;

static int hmap_init(hmap *m, size_t n)
{
    size_t cap = 16;
    while (cap < 2 * n)
        cap *= 2;
    m->k = malloc(cap * sizeof *m->k);
    m->v = malloc(cap * sizeof *m->v);
    m->mask = (uint32_t)(cap - 1);
    if (!m->k || !m->v) return -1;
    memset(m->k, 0xff, cap * sizeof *m->k);
    return 0;
}

/* The slot of key: holding it, or empty where it goes. */
static uint32_t hmap_slot(const hmap *m, uint64_t key)
{
    uint64_t h = key * 0x9e3779b97f4a7c15ull;
    uint32_t i = (uint32_t)(h >> 32) & m->mask;
    while (m->k[i] != UINT64_MAX && m->k[i] != key)
        i = (i + 1) & m->mask;
    return i;
}

static void hmap_free(hmap *m)
{
    free(m->k);
    free(m->v);
}

static double wrap01(double v)
{
    return v - floor(v);
}

static uint64_t grid_key(double x, double y)
{
    const int64_t G = (int64_t)1 << KEY_BITS;
    uint64_t gx = (uint64_t)(llround(wrap01(x) * (double)G) % G);
    uint64_t gy = (uint64_t)(llround(wrap01(y) * (double)G) % G);
    return gx << 32 | gy;
}

/* Build the torus DCEL of p, whose coordinates are scaled by (1/wx, 1/wy) onto the unit
 * torus. MODEL_EINVAL if the polygons do not close up into a simple trivalent map. */
static int build_torus(const polys *p, double wx, double wy, bool geometry, dcel **out, char *msg,
                       size_t msglen)
{
    uint32_t *pv = malloc((size_t)p->np * sizeof *pv); /* point -> vertex */
    uint32_t *ph = malloc((size_t)p->np * sizeof *ph); /* point -> half-edge leaving it */
    double *vx = malloc((size_t)p->np * sizeof *vx), *vy = malloc((size_t)p->np * sizeof *vy);
    hmap vm = {0}, em = {0};
    dcel *d = NULL;
    int rc = MODEL_ENOMEM;
    if (!pv || !ph || !vx || !vy || hmap_init(&vm, p->np) || hmap_init(&em, p->np)) goto done;
    uint32_t nv = 0, nh = 0;
    for (uint32_t i = 0; i < p->np; i++) { /* vertices: points identified modulo the torus */
        uint32_t s = hmap_slot(&vm, grid_key(p->x[i] / wx, p->y[i] / wy));
        if (vm.k[s] == UINT64_MAX) {
            vm.k[s] = grid_key(p->x[i] / wx, p->y[i] / wy), vm.v[s] = nv;
            vx[nv] = wrap01(p->x[i] / wx), vy[nv] = wrap01(p->y[i] / wy), nv++;
        }
        pv[i] = vm.v[s];
    }
    for (uint32_t f = 0; f < p->nf; f++) /* half-edges: a twin for every side */
        for (uint32_t i = p->start[f]; i < p->start[f + 1]; i++) {
            uint32_t j = i + 1 < p->start[f + 1] ? i + 1 : p->start[f];
            uint64_t key = (uint64_t)pv[i] << 32 | pv[j], tkey = (uint64_t)pv[j] << 32 | pv[i];
            uint32_t s = hmap_slot(&em, key), t = hmap_slot(&em, tkey);
            if (em.k[s] != UINT64_MAX || pv[i] == pv[j]) {
                snprintf(msg, msglen, "tiling: polygon %u repeats a side (lattice too small)", f);
                rc = MODEL_EINVAL;
                goto done;
            }
            em.k[s] = key;
            em.v[s] = em.k[t] == tkey ? em.v[t] ^ 1u : nh, nh += em.k[t] == tkey ? 0 : 2;
            ph[i] = em.v[s];
        }
    if (p->np != nh) {
        snprintf(msg, msglen, "tiling: %u sides without a twin", nh - p->np);
        rc = MODEL_EINVAL;
        goto done;
    }
    d = dcel_alloc(nv, nh / 2, p->nf, geometry, geometry);
    if (!d) goto done;
    d->domain = DCEL_TORUS;
    for (uint32_t f = 0; f < p->nf; f++) {
        uint32_t s = p->start[f], e = p->start[f + 1];
        for (uint32_t i = s; i < e; i++) {
            uint32_t j = i + 1 < e ? i + 1 : s, k = i > s ? i - 1 : e - 1, h = ph[i];
            d->he[h] = (dcel_half){.origin = pv[i], .next = ph[j], .prev = ph[k], .face = f};
            d->vhalf[pv[i]] = h;
            if (geometry) { /* the unwrapped side against the wrapped endpoints */
                double dx = (p->x[j] - p->x[i]) / wx - (vx[pv[j]] - vx[pv[i]]);
                double dy = (p->y[j] - p->y[i]) / wy - (vy[pv[j]] - vy[pv[i]]);
                d->shift_x[h] = (int8_t)lround(dx), d->shift_y[h] = (int8_t)lround(dy);
            }
        }
        d->sides[f] = e - s;
        d->fhalf[f] = ph[s];
    }
    if (geometry) {
        memcpy(d->x, vx, nv * sizeof *vx);
        memcpy(d->y, vy, nv * sizeof *vy);
    }
    d->live_v = nv, d->live_e = nh / 2, d->live_f = p->nf;
    int v = dcel_validate(d, msg, msglen);
    rc = v == -2 ? MODEL_ENOMEM : v ? MODEL_EINVAL : MODEL_OK;
done:
    if (rc == MODEL_ENOMEM) snprintf(msg, msglen, "out of memory building the tiling");
    if (rc) dcel_free(d);
    *out = rc ? NULL : d;
    free(pv);
    free(ph);
    free(vx);
    free(vy);
    hmap_free(&vm);
    hmap_free(&em);
    return rc;
}

/* ---- the square: polygons clipped to the box, then imported ---- */

/* The point where side p-q crosses the line coordinate axis (0: x, 1: y) = c, computed from
 * the endpoints in a fixed order so the two polygons that share the side get the same bits. */
static void cut(double px, double py, double qx, double qy, int axis, double c, double *ox,
                double *oy)
{
    if (px > qx || (px == qx && py > qy)) {
        double t = px;
        px = qx, qx = t, t = py, py = qy, qy = t;
    }
    double a = axis ? py : px, b = axis ? qy : qx, t = (c - a) / (b - a);
    *ox = axis ? px + t * (qx - px) : c;
    *oy = axis ? c : py + t * (qy - py);
}

/* Clip convex polygon (n points in x, y) to the half-plane side * (coord - c) <= 0 of axis,
 * into ox, oy; returns the new point count (at most n + 1). */
static uint32_t clip_half(const double *x, const double *y, uint32_t n, int axis, double c,
                          double side, double *ox, double *oy)
{
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t j = (i + 1) % n;
        double vi = side * ((axis ? y[i] : x[i]) - c), vj = side * ((axis ? y[j] : x[j]) - c);
        if (vi <= 0) ox[k] = x[i], oy[k] = y[i], k++;
        if ((vi < 0 && vj > 0) || (vi > 0 && vj < 0)) {
            cut(x[i], y[i], x[j], y[j], axis, c, &ox[k], &oy[k]);
            k++;
        }
    }
    return k;
}

/* Clip every polygon of p to [0, L]^2 and number the points that remain as vertices (shared
 * between polygons through a hash of their coordinates on a 2^-30 grid of the box), into a
 * foam f whose arrays are malloc'd (freed by the caller: x, loops, start). */
static int clip_to_box(const polys *p, double L, model_foam *f)
{
    size_t cap = (size_t)p->np + 4 * (size_t)p->nf + 16;
    double *x = malloc(2 * cap * sizeof *x), *y = x ? x + cap : NULL;
    uint32_t *loops = malloc(cap * sizeof *loops);
    size_t *start = malloc(((size_t)p->nf + 1) * sizeof *start);
    hmap vm = {0};
    if (!x || !loops || !start || hmap_init(&vm, cap)) {
        free(x), free(loops), free(start), hmap_free(&vm);
        return MODEL_ENOMEM;
    }
    size_t nv = 0, k = 0, nc = 0;
    for (uint32_t c = 0; c < p->nf; c++) {
        double ax[24], ay[24], bx[24], by[24];
        uint32_t n = p->start[c + 1] - p->start[c];
        memcpy(ax, p->x + p->start[c], n * sizeof *ax);
        memcpy(ay, p->y + p->start[c], n * sizeof *ay);
        n = clip_half(ax, ay, n, 0, 0, -1, bx, by);
        n = clip_half(bx, by, n, 0, L, 1, ax, ay);
        n = clip_half(ax, ay, n, 1, 0, -1, bx, by);
        n = clip_half(bx, by, n, 1, L, 1, ax, ay);
        double area = 0;
        for (uint32_t i = 0; i < n; i++)
            area += ax[i] * ay[(i + 1) % n] - ax[(i + 1) % n] * ay[i];
        if (n < 3 || !(area > 0)) continue; /* outside the box, or touching it only */
        start[nc++] = k;
        for (uint32_t i = 0; i < n; i++) {
            uint64_t key = grid_key(ax[i] / (2 * L), ay[i] / (2 * L)); /* [0, L] in [0, 1/2] */
            uint32_t s = hmap_slot(&vm, key);
            if (vm.k[s] == UINT64_MAX)
                vm.k[s] = key, vm.v[s] = (uint32_t)nv, x[nv] = ax[i], y[nv] = ay[i], nv++;
            uint32_t v = vm.v[s];
            if (k == start[nc - 1] || loops[k - 1] != v) loops[k++] = v; /* no repeated points */
        }
        if (k - start[nc - 1] > 1 && loops[k - 1] == loops[start[nc - 1]]) k--;
    }
    start[nc] = k;
    hmap_free(&vm);
    *f = (model_foam){.x = x, .y = y, .nv = nv, .loops = loops, .start = start, .ncells = nc};
    return MODEL_OK;
}

/* The tiling laid out over [0, L]^2 (lattice units, L from the requested count and the
 * tiling's cells per unit area) with a margin, shifted by an irrational offset so that no
 * tiling vertex or film falls on a wall, clipped to the box and imported. */
static int build_square(bool sq, bool t6, uint32_t n, bool geometry, dcel **out, char *msg,
                        size_t msglen)
{
    const double ox = 0.3183098861837907, oy = 0.2360679774997897; /* 1/pi, sqrt(5) - 2 */
    double per = sq ? 2 : (t6 ? 6 : 3) / (sqrt(3.0) / 2);          /* cells per unit area */
    double L = sqrt(n / per);
    if (L < 1) L = 1;
    polys p = {0};
    int rc;
    if (sq) {
        uint32_t k = (uint32_t)ceil(L) + 2;
        rc = lay_488(&p, k);
        for (uint32_t i = 0; i < p.np; i++)
            p.x[i] -= 1 - ox, p.y[i] -= 1 - oy;
    } else { /* rows shift right by half a unit each: lay more columns and move left */
        uint32_t R = 2 * (uint32_t)ceil((L / (sqrt(3.0) / 2) + 6) / 2);
        uint32_t C = (uint32_t)ceil(L) + R / 2 + 3;
        rc = lay_tri(&p, R, C, t6);
        for (uint32_t i = 0; i < p.np; i++)
            p.x[i] -= R / 2.0 + 1 - ox, p.y[i] -= sqrt(3.0) - oy;
    }
    model_foam f = {0};
    if (!rc) rc = clip_to_box(&p, L, &f) ? -1 : 0;
    polys_free(&p);
    if (rc) {
        snprintf(msg, msglen, "out of memory laying out the tiling");
        return MODEL_ENOMEM;
    }
    rc = import_build(&f, geometry, out, msg, msglen);
    free((void *)f.x);
    free((void *)f.loops);
    free((void *)f.start);
    return rc;
}

int tiling_build(const char *name, uint32_t n, dcel_domain dom, bool geometry, dcel **out,
                 char *msg, size_t msglen)
{
    *out = NULL;
    bool sq = strcmp(name, "4.8.8") == 0, t6 = strcmp(name, "4.6.12") == 0,
         t3 = strcmp(name, "3.12.12") == 0;
    if (!sq && !t6 && !t3) return snprintf(msg, msglen, "unknown tiling '%s'", name), MODEL_EINVAL;
    if (n == 0) return snprintf(msg, msglen, "'cells' is required (>= 1)"), MODEL_EINVAL;
    if (n > TILING_CELLS_MAX)
        return snprintf(msg, msglen, "tilings: at most %u cells", TILING_CELLS_MAX), MODEL_ELIMIT;
    if (dom == DCEL_SQUARE) return build_square(sq, t6, n, geometry, out, msg, msglen);
    polys p = {0};
    int rc;
    double wx, wy;
    if (sq) {
        uint32_t k = (uint32_t)lround(sqrt(n / 2.0));
        if (k < 2) k = 2;
        rc = lay_488(&p, k);
        wx = wy = k;
    } else {
        /* R rows of C lattice points, R even, C / R near sqrt(3)/2 (unstretched) */
        double per = t6 ? 6 : 3, rc2 = sqrt(n / per / (sqrt(3.0) / 2));
        uint32_t R = 2 * (uint32_t)lround(rc2 / 2), C;
        if (R < 4) R = 4;
        C = (uint32_t)lround(n / per / R);
        if (C < 4) C = 4;
        rc = lay_tri(&p, R, C, t6);
        wx = C, wy = R * sqrt(3.0) / 2;
    }
    if (rc) {
        polys_free(&p);
        snprintf(msg, msglen, "out of memory laying out the tiling");
        return MODEL_ENOMEM;
    }
    rc = build_torus(&p, wx, wy, geometry, out, msg, msglen);
    polys_free(&p);
    return rc;
}
