/* import.c -- a measured foam into a square DCEL (see import.h for the rules). One import is
 * a sequence of named checks over a scratch record (struct imp), each failing with a message
 * that names the first offending cell or vertex, then the build. Sides are paired by
 * sorting their directed keys (O(S log S) for S sides in all loops); planarity is a bucket
 * grid over the unit square. */
#include "import.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Bucket entries the planarity grid may hold per side on average (a side's bounding box
 * covers the buckets it is filed in; foam sides cover one to four). */
#define IMPORT_GRID_PER_SIDE 64
#define IMPORT_GRID_MAX 1024 /* buckets per side of the grid */
/* Pair tests the planarity check may make per side on average: a foam whose sides crowd a
 * few buckets (sizes far apart) needs more, and past this it is refused rather than checked
 * in quadratic time. */
#define IMPORT_TESTS_PER_SIDE 512

enum { W_LEFT = 1, W_RIGHT = 2, W_BOTTOM = 4, W_TOP = 8, W_LISTED = 16 };

typedef struct side_key { /* a directed side a -> b and its index in side order */
    uint64_t key;
    uint32_t s;
} side_key;

/* The scratch of one import. Sides are numbered in cell order: cell c owns sides off[c] ..
 * off[c+1]-1, side k of c running from vertex vat(c, k) to vat(c, k + 1). */
typedef struct imp {
    const model_foam *f;
    char *msg;
    size_t msglen;
    double *u, *v;       /* per vertex: coordinates in the domain [0, W] x [0, H] */
    double W, H;         /* the domain: the box scaled to area 1 (1 x 1 for a square) */
    uint8_t *wall;       /* per vertex: the W_ bits of the walls it lies on */
    bool reversed;       /* loops run clockwise: read every one backwards */
    uint32_t *len;       /* per cell: loop length (an explicit closing repeat dropped) */
    uint32_t *off;       /* per cell + 1: first side */
    uint32_t nsides;     /* sides in all loops */
    uint32_t *from, *to; /* per side: its endpoints, in the built orientation */
    uint32_t *he;        /* per side: its half-edge (sides of one edge are twins) */
    uint32_t *twin;      /* per side: the side running the other way, or DCEL_NONE (a wall) */
    uint32_t nh;         /* half-edges: two per edge */
    uint32_t *edge_s;    /* per edge: the side that created it */
    double area;         /* sum of the cells' areas (unit square) */
} imp;

__attribute__((format(printf, 2, 3))) static int bad(imp *m, const char *fmt, ...)
{
    if (m->msg && m->msglen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(m->msg, m->msglen, fmt, ap);
        va_end(ap);
    }
    return MODEL_EINVAL;
}

/* Vertex k (taken modulo the loop) of cell c, in the orientation the foam is built in. */
static uint32_t vat(const imp *m, uint32_t c, uint32_t k)
{
    uint32_t n = m->len[c];
    k %= n;
    return m->f->loops[m->f->start[c] + (m->reversed ? n - 1 - k : k)];
}

static uint32_t side_cell(const imp *m, uint32_t s)
{
    uint32_t lo = 0, hi = (uint32_t)m->f->ncells; /* the last c with off[c] <= s */
    while (hi - lo > 1) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (m->off[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static uint32_t side_from(const imp *m, uint32_t s)
{
    return m->from[s];
}
static uint32_t side_to(const imp *m, uint32_t s)
{
    return m->to[s];
}

/* Fill from/to once the loops are known (after check_loops and check_orientation). */
static void list_sides(imp *m)
{
    for (uint32_t c = 0, s = 0; c < m->f->ncells; c++)
        for (uint32_t i = 0; i < m->len[c]; i++, s++)
            m->from[s] = vat(m, c, i), m->to[s] = vat(m, c, i + 1);
}

/* ---- 1. coordinates and the box ---- */
static int check_coords(imp *m)
{
    const model_foam *f = m->f;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < f->nv; i++) {
        if (!isfinite(f->x[i]) || !isfinite(f->y[i]))
            return bad(m, "vertex %zu: coordinates (%g, %g) are not finite", i, f->x[i], f->y[i]);
        x0 = fmin(x0, f->x[i]), x1 = fmax(x1, f->x[i]);
        y0 = fmin(y0, f->y[i]), y1 = fmax(y1, f->y[i]);
    }
    double w = x1 - x0, h = y1 - y0, side = fmax(w, h);
    if (!(fmin(w, h) > 0) || !isfinite(side))
        return bad(m,
                   "the vertices' bounding box is %.17g x %.17g; the domain needs a positive "
                   "width and height",
                   w, h);
    if (side > IMPORT_ASPECT_MAX * fmin(w, h))
        return bad(m,
                   "the vertices' bounding box is %.17g x %.17g, longer than %d times its "
                   "width (the domain is the box the vertices span)",
                   w, h, IMPORT_ASPECT_MAX);
    /* a square within the tolerance is the unit square; a rectangle is scaled to area 1 */
    double scale = fabs(w - h) <= IMPORT_WALL_TOL * side ? side : sqrt(w) * sqrt(h);
    m->W = fabs(w - h) <= IMPORT_WALL_TOL * side ? 1 : w / scale;
    m->H = fabs(w - h) <= IMPORT_WALL_TOL * side ? 1 : h / scale;
    for (size_t i = 0; i < f->nv; i++) {
        m->u[i] = (f->x[i] - x0) / scale, m->v[i] = (f->y[i] - y0) / scale;
        m->wall[i] = 0;
    }
    return MODEL_OK;
}

/* ---- 1b. walls: inferred from the box, or marked ---- */

/* Put vertex i on the walls of bits b (W_ bits), exactly. */
static void put_on_walls(imp *m, size_t i, uint8_t b)
{
    if (b & W_LEFT) m->u[i] = 0;
    if (b & W_RIGHT) m->u[i] = m->W;
    if (b & W_BOTTOM) m->v[i] = 0;
    if (b & W_TOP) m->v[i] = m->H;
    m->wall[i] = (uint8_t)(m->wall[i] | b);
}

/* Unmarked: a vertex within IMPORT_WALL_TOL of a side lies on it. */
static void infer_walls(imp *m)
{
    double tol = IMPORT_WALL_TOL * fmax(m->W, m->H);
    for (size_t i = 0; i < m->f->nv; i++) {
        uint8_t b = 0;
        if (m->u[i] <= tol) b |= W_LEFT;
        if (m->u[i] >= m->W - tol) b |= W_RIGHT;
        if (m->v[i] <= tol) b |= W_BOTTOM;
        if (m->v[i] >= m->H - tol) b |= W_TOP;
        put_on_walls(m, i, b);
    }
}

/* Marked: each listed vertex goes onto its nearest side, or, in one cell only (a corner),
 * onto its nearest corner, within IMPORT_WALL_SNAP; incells[i] = cells vertex i is in. */
static int mark_walls(imp *m, const uint32_t *incells)
{
    const model_foam *f = m->f;
    double snap = IMPORT_WALL_SNAP * fmax(m->W, m->H);
    if (f->nwalls == 0)
        return bad(m, "'walls' lists no vertex (leave it out to infer the walls from the box)");
    for (size_t k = 0; k < f->nwalls; k++) {
        uint32_t i = f->walls[k];
        if (i >= f->nv)
            return bad(m, "walls entry %zu: vertex index %u is out of range (%zu vertices)", k, i,
                       f->nv);
        if (m->wall[i] & W_LISTED)
            return bad(m, "walls entry %zu: vertex %u is listed twice", k, i);
        m->wall[i] |= W_LISTED;
        double u = m->u[i], v = m->v[i];
        double dx = fmin(u, m->W - u), dy = fmin(v, m->H - v);
        uint8_t bx = u <= m->W - u ? W_LEFT : W_RIGHT, by = v <= m->H - v ? W_BOTTOM : W_TOP;
        if (incells[i] == 1) { /* a corner */
            if (dx > snap || dy > snap)
                return bad(m,
                           "wall vertex %u at (%g, %g) is in one cell only (a corner) but not "
                           "within %g%% of a corner of the box",
                           i, f->x[i], f->y[i], 100 * IMPORT_WALL_SNAP);
            put_on_walls(m, i, (uint8_t)(bx | by));
        } else {
            if (fmin(dx, dy) > snap)
                return bad(m,
                           "wall vertex %u at (%g, %g) is not within %g%% of a side of the box "
                           "(the walls run along the box the vertices span)",
                           i, f->x[i], f->y[i], 100 * IMPORT_WALL_SNAP);
            put_on_walls(m, i, dx <= dy ? bx : by);
        }
    }
    for (size_t i = 0; i < f->nv; i++)
        m->wall[i] &= (uint8_t)~W_LISTED;
    return MODEL_OK;
}

static int check_walls(imp *m, uint32_t *incells)
{
    const model_foam *f = m->f;
    if (!f->walls_marked) {
        infer_walls(m);
        return MODEL_OK;
    }
    memset(incells, 0, f->nv * sizeof *incells);
    for (size_t k = 0; k < f->start[f->ncells]; k++)
        if (f->loops[k] < f->nv) incells[f->loops[k]]++;
    for (uint32_t c = 0; c < f->ncells; c++) { /* an explicit closing repeat counted once */
        size_t a = f->start[c], b = f->start[c + 1];
        if (b - a > 1 && f->loops[b - 1] == f->loops[a]) incells[f->loops[a]]--;
    }
    return mark_walls(m, incells);
}

/* ---- 2. loops: long enough, indices in range, simple ---- */
static int check_loops(imp *m, uint32_t *stamp)
{
    const model_foam *f = m->f;
    uint32_t total = 0;
    for (uint32_t c = 0; c < f->ncells; c++) {
        const uint32_t *l = f->loops + f->start[c];
        size_t n = f->start[c + 1] - f->start[c];
        if (n > 1 && l[n - 1] == l[0]) n--; /* closed explicitly */
        if (n < 3) return bad(m, "cell %u has %zu vertices; a cell needs at least 3", c, n);
        for (size_t k = 0; k < n; k++) {
            if (l[k] >= f->nv)
                return bad(m, "cell %u: vertex index %u is out of range (%zu vertices)", c, l[k],
                           f->nv);
            if (stamp[l[k]] == c)
                return bad(m, "cell %u visits vertex %u twice (its loop is not simple)", c, l[k]);
            stamp[l[k]] = c;
        }
        m->len[c] = (uint32_t)n;
        m->off[c] = total;
        total += (uint32_t)n;
    }
    m->off[f->ncells] = total;
    m->nsides = total;
    return MODEL_OK;
}

/* ---- 3. orientation ---- */
static int check_orientation(imp *m)
{
    double sign0 = 0;
    m->area = 0;
    for (uint32_t c = 0; c < m->f->ncells; c++) {
        double a = 0; /* shoelace, in the loop's given order */
        const uint32_t *l = m->f->loops + m->f->start[c];
        for (uint32_t k = 0; k < m->len[c]; k++) {
            uint32_t p = l[k], q = l[(k + 1) % m->len[c]];
            a += m->u[p] * m->v[q] - m->u[q] * m->v[p];
        }
        a /= 2;
        if (!(fabs(a) > 0)) return bad(m, "cell %u has zero area", c);
        if (c == 0) sign0 = a > 0 ? 1 : -1;
        if (a * sign0 < 0)
            return bad(m,
                       "cell %u runs %s but cell 0 runs %s (every loop must run the same "
                       "way)",
                       c, a > 0 ? "counterclockwise" : "clockwise",
                       sign0 > 0 ? "counterclockwise" : "clockwise");
        m->area += fabs(a);
    }
    m->reversed = sign0 < 0;
    return MODEL_OK;
}

/* ---- 4. sides paired into edges; unpaired sides on a wall ---- */
static int cmp_key(const void *a, const void *b)
{
    const side_key *x = a, *y = b;
    if (x->key != y->key) return (x->key > y->key) - (x->key < y->key);
    return (x->s > y->s) - (x->s < y->s);
}

static uint32_t find_key(const side_key *k, uint32_t n, uint64_t key)
{
    uint32_t lo = 0, hi = n;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (k[mid].key < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && k[lo].key == key ? k[lo].s : DCEL_NONE;
}

static int pair_sides(imp *m, side_key *k)
{
    uint32_t S = m->nsides;
    list_sides(m);
    for (uint32_t s = 0; s < S; s++)
        k[s] = (side_key){(uint64_t)m->from[s] << 32 | m->to[s], s};
    qsort(k, S, sizeof *k, cmp_key);
    uint32_t dup = DCEL_NONE, orig = DCEL_NONE; /* the lowest-numbered repeat, its first */
    for (uint32_t i = 1; i < S; i++)
        if (k[i].key == k[i - 1].key && k[i].s < dup) dup = k[i].s, orig = k[i - 1].s;
    if (dup != DCEL_NONE)
        return bad(m,
                   "cell %u: side %u -> %u is also a side of cell %u in the same direction "
                   "(cells overlap, or one is wound the other way)",
                   side_cell(m, dup), side_from(m, dup), side_to(m, dup), side_cell(m, orig));
    uint32_t ne = 0;
    for (uint32_t s = 0; s < S; s++) {
        uint32_t a = side_from(m, s), b = side_to(m, s);
        uint32_t t = find_key(k, S, (uint64_t)b << 32 | a);
        m->twin[s] = t;
        if (t == DCEL_NONE && !(m->wall[a] & m->wall[b]))
            return bad(m,
                       "cell %u: side %u -> %u borders no other cell and does not lie along "
                       "a wall of the box (a gap, a hole or a missing cell)",
                       side_cell(m, s), a, b);
        if (t != DCEL_NONE && t < s) {
            m->he[s] = m->he[t] ^ 1u;
        } else {
            m->he[s] = 2 * ne;
            m->edge_s[ne++] = s;
        }
    }
    m->nh = 2 * ne;
    return MODEL_OK;
}

/* ---- 5. degrees: 3 at films' meetings, 2 at the box's corners ---- */
static int check_degrees(imp *m, uint32_t *deg, uint32_t *nwall)
{
    const model_foam *f = m->f;
    memset(deg, 0, f->nv * sizeof *deg);
    memset(nwall, 0, f->nv * sizeof *nwall);
    for (uint32_t e = 0; e < m->nh / 2; e++) {
        uint32_t s = m->edge_s[e], a = side_from(m, s), b = side_to(m, s);
        deg[a]++, deg[b]++;
        if (m->twin[s] == DCEL_NONE) nwall[a]++, nwall[b]++;
    }
    for (uint32_t v = 0; v < f->nv; v++) {
        uint8_t w = m->wall[v];
        bool corner = (w & (W_LEFT | W_RIGHT)) && (w & (W_BOTTOM | W_TOP));
        if (deg[v] == 0) return bad(m, "vertex %u belongs to no cell", v);
        if (deg[v] != (corner ? 2u : 3u))
            return bad(m,
                       "vertex %u at (%g, %g) has degree %u; a foam's vertices have 3, the "
                       "box's corners 2",
                       v, f->x[v], f->y[v], deg[v]);
        if (w && nwall[v] != 2)
            return bad(m, "wall vertex %u at (%g, %g) has %u sides along the walls, not 2", v,
                       f->x[v], f->y[v], nwall[v]);
    }
    return MODEL_OK;
}

/* ---- 6. planarity ---- */
static double orient(const imp *m, uint32_t a, uint32_t b, uint32_t c)
{
    return (m->u[b] - m->u[a]) * (m->v[c] - m->v[a]) - (m->v[b] - m->v[a]) * (m->u[c] - m->u[a]);
}

/* c lies on segment a-b, given orient(a, b, c) == 0. */
static bool on_segment(const imp *m, uint32_t a, uint32_t b, uint32_t c)
{
    return fmin(m->u[a], m->u[b]) <= m->u[c] && m->u[c] <= fmax(m->u[a], m->u[b]) &&
           fmin(m->v[a], m->v[b]) <= m->v[c] && m->v[c] <= fmax(m->v[a], m->v[b]);
}

/* Sides a-b and c-d meet other than at one shared endpoint (crossing, touching, or lying
 * along each other from a shared endpoint). */
static bool sides_meet(const imp *m, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    if (a == d || b == d) { /* make the shared endpoint, if any, a == c */
        uint32_t t = c;
        c = d, d = t;
    }
    if (b == c) {
        uint32_t t = a;
        a = b, b = t;
    }
    if (a == c) {
        double dot =
            (m->u[b] - m->u[a]) * (m->u[d] - m->u[a]) + (m->v[b] - m->v[a]) * (m->v[d] - m->v[a]);
        return orient(m, a, b, d) == 0 && dot > 0;
    }
    double o1 = orient(m, a, b, c), o2 = orient(m, a, b, d), o3 = orient(m, c, d, a),
           o4 = orient(m, c, d, b);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return true;
    return (o1 == 0 && on_segment(m, a, b, c)) || (o2 == 0 && on_segment(m, a, b, d)) ||
           (o3 == 0 && on_segment(m, c, d, a)) || (o4 == 0 && on_segment(m, c, d, b));
}

typedef struct grid {
    uint32_t g;     /* buckets per side */
    size_t *first;  /* per bucket + 1: first entry */
    uint32_t *item; /* edges, bucket by bucket */
} grid;

static uint32_t cell_of(double t, uint32_t g)
{
    double k = floor(t * g);
    return k < 0 ? 0 : k >= g ? g - 1 : (uint32_t)k;
}

/* The bucket range [i0, i1] x [j0, j1] of edge e's bounding box. */
static void edge_box(const imp *m, const grid *gr, uint32_t e, uint32_t r[4])
{
    uint32_t s = m->edge_s[e], a = side_from(m, s), b = side_to(m, s);
    double W = m->W, H = m->H; /* buckets span the domain */
    r[0] = cell_of(fmin(m->u[a], m->u[b]) / W, gr->g);
    r[1] = cell_of(fmax(m->u[a], m->u[b]) / W, gr->g);
    r[2] = cell_of(fmin(m->v[a], m->v[b]) / H, gr->g);
    r[3] = cell_of(fmax(m->v[a], m->v[b]) / H, gr->g);
}

/* File every edge in the buckets its bounding box covers (two passes: count, then place). */
static int grid_fill(imp *m, grid *gr)
{
    uint32_t E = m->nh / 2, g = (uint32_t)ceil(sqrt((double)E));
    gr->g = g < 1 ? 1 : g > IMPORT_GRID_MAX ? IMPORT_GRID_MAX : g;
    size_t nb = (size_t)gr->g * gr->g, total = 0, cap = (size_t)IMPORT_GRID_PER_SIDE * E + nb;
    gr->first = calloc(nb + 1, sizeof *gr->first);
    if (!gr->first) return MODEL_ENOMEM;
    for (uint32_t e = 0; e < E; e++) {
        uint32_t r[4];
        edge_box(m, gr, e, r);
        total += (size_t)(r[1] - r[0] + 1) * (r[3] - r[2] + 1);
        if (total > cap)
            return bad(m,
                       "cell %u: the sides are too long beside the box for the planarity "
                       "check (more than %d grid buckets per side on average)",
                       side_cell(m, m->edge_s[e]), IMPORT_GRID_PER_SIDE);
        for (uint32_t j = r[2]; j <= r[3]; j++)
            for (uint32_t i = r[0]; i <= r[1]; i++)
                gr->first[(size_t)j * gr->g + i + 1]++;
    }
    for (size_t b = 0; b < nb; b++)
        gr->first[b + 1] += gr->first[b];
    gr->item = malloc((total ? total : 1) * sizeof *gr->item);
    size_t *fill = malloc(nb * sizeof *fill);
    if (!gr->item || !fill) {
        free(fill);
        return MODEL_ENOMEM;
    }
    memcpy(fill, gr->first, nb * sizeof *fill);
    for (uint32_t e = 0; e < E; e++) {
        uint32_t r[4];
        edge_box(m, gr, e, r);
        for (uint32_t j = r[2]; j <= r[3]; j++)
            for (uint32_t i = r[0]; i <= r[1]; i++)
                gr->item[fill[(size_t)j * gr->g + i]++] = e;
    }
    free(fill);
    return MODEL_OK;
}

static int check_planar(imp *m)
{
    grid gr = {0};
    int rc = grid_fill(m, &gr);
    uint64_t tests = 0, budget = (uint64_t)IMPORT_TESTS_PER_SIDE * (m->nh / 2 + 1);
    for (uint32_t e = 0; !rc && e < m->nh / 2; e++) {
        uint32_t s = m->edge_s[e], a = side_from(m, s), b = side_to(m, s), r[4];
        edge_box(m, &gr, e, r);
        for (uint32_t j = r[2]; !rc && j <= r[3]; j++)
            for (uint32_t i = r[0]; !rc && i <= r[1]; i++) {
                size_t bk = (size_t)j * gr.g + i;
                tests += gr.first[bk + 1] - gr.first[bk];
                if (tests > budget) {
                    rc = bad(m,
                             "cell %u: too many sides crowd one part of the box for the "
                             "planarity check (more than %d tests per side)",
                             side_cell(m, s), IMPORT_TESTS_PER_SIDE);
                    break;
                }
                for (size_t q = gr.first[bk]; !rc && q < gr.first[bk + 1]; q++) {
                    uint32_t o = gr.item[q], t = m->edge_s[o];
                    uint32_t c = side_from(m, t), d = side_to(m, t);
                    if (o != e && sides_meet(m, a, b, c, d))
                        rc = bad(m,
                                 "cell %u: side %u -> %u crosses or touches side %u -> %u of "
                                 "cell %u (the embedding is not planar)",
                                 side_cell(m, s), a, b, c, d, side_cell(m, t));
                }
            }
    }
    free(gr.first);
    free(gr.item);
    return rc;
}

/* ---- 7. the cells tile the box ---- */
static int check_area(imp *m)
{
    double box = m->W * m->H; /* 1 up to rounding */
    if (fabs(m->area / box - 1) > IMPORT_AREA_TOL)
        return bad(m,
                   "the cells' areas sum to %.17g of the box's area, not 1 (cells overlap or "
                   "leave gaps)",
                   m->area / box);
    return MODEL_OK;
}

/* ---- the build ---- */
static int build(imp *m, bool geometry, uint32_t *outer_from, dcel **out)
{
    const model_foam *f = m->f;
    dcel *d = dcel_alloc((uint32_t)f->nv, m->nh / 2, (uint32_t)f->ncells, geometry, false);
    if (!d) return MODEL_ENOMEM;
    d->domain = DCEL_SQUARE;
    d->width = m->W, d->height = m->H;
    memset(outer_from, 0xff, f->nv * sizeof *outer_from);
    for (uint32_t c = 0; c < f->ncells; c++) {
        uint32_t n = m->len[c], s0 = m->off[c];
        for (uint32_t k = 0; k < n; k++) {
            uint32_t s = s0 + k, h = m->he[s], a = vat(m, c, k), b = vat(m, c, k + 1);
            d->he[h] = (dcel_half){.origin = a,
                                   .next = m->he[s0 + (k + 1) % n],
                                   .prev = m->he[s0 + (k + n - 1) % n],
                                   .face = c};
            d->vhalf[a] = h;
            if (m->twin[s] == DCEL_NONE) {
                d->he[h ^ 1u] = (dcel_half){.origin = b, .face = DCEL_OUTER};
                outer_from[b] = h ^ 1u;
            }
        }
        d->sides[c] = n;
        d->fhalf[c] = m->he[s0];
    }
    for (uint32_t s = 0; s < m->nsides; s++) /* the wall cycle: outer half-edges end to end */
        if (m->twin[s] == DCEL_NONE) {
            uint32_t o = m->he[s] ^ 1u, a = side_from(m, s), nx = outer_from[a];
            if (nx == DCEL_NONE) {
                dcel_free(d);
                return bad(m, "wall vertex %u: the walls do not run once around the box", a);
            }
            d->he[o].next = nx;
            d->he[nx].prev = o;
        }
    for (uint32_t v = 0; v < f->nv; v++) {
        d->vwall[v] = m->wall[v] != 0;
        if (geometry) d->x[v] = m->u[v], d->y[v] = m->v[v];
    }
    d->live_v = (uint32_t)f->nv, d->live_e = m->nh / 2, d->live_f = (uint32_t)f->ncells;
    char why[200];
    int v = dcel_validate(d, why, sizeof why);
    if (v) {
        dcel_free(d);
        return v == -2 ? MODEL_ENOMEM : bad(m, "the cells do not form one foam: %s", why);
    }
    *out = d;
    return MODEL_OK;
}

int import_build(const model_foam *f, bool geometry, dcel **out, char *msg, size_t msglen)
{
    *out = NULL;
    imp m = {.f = f, .msg = msg, .msglen = msglen};
    if (f->ncells == 0 || f->ncells > IMPORT_BUILD_CELLS_MAX)
        return bad(&m, "an imported foam has 1 to %u cells, not %zu", IMPORT_BUILD_CELLS_MAX,
                   f->ncells);
    if (f->nv > (size_t)MODEL_FOAM_VERTICES_PER_CELL * f->ncells ||
        f->start[f->ncells] > (size_t)IMPORT_BUILD_SIDES_PER_CELL * f->ncells)
        return bad(&m, "an imported foam has at most %d vertices and %d sides per cell",
                   MODEL_FOAM_VERTICES_PER_CELL, IMPORT_BUILD_SIDES_PER_CELL);
    size_t nv = f->nv ? f->nv : 1, S = f->start[f->ncells] ? f->start[f->ncells] : 1;
    m.u = malloc(nv * sizeof *m.u);
    m.v = malloc(nv * sizeof *m.v);
    m.wall = malloc(nv);
    m.len = malloc(f->ncells * sizeof *m.len);
    m.off = malloc((f->ncells + 1) * sizeof *m.off);
    m.he = malloc(S * sizeof *m.he);
    m.twin = malloc(S * sizeof *m.twin);
    m.edge_s = malloc(S * sizeof *m.edge_s);
    m.from = malloc(S * sizeof *m.from);
    m.to = malloc(S * sizeof *m.to);
    uint32_t *va = malloc(nv * sizeof *va), *vb = malloc(nv * sizeof *vb);
    side_key *keys = malloc(S * sizeof *keys);
    int rc = MODEL_ENOMEM;
    if (!m.u || !m.v || !m.wall || !m.len || !m.off || !m.he || !m.twin || !m.edge_s || !m.from ||
        !m.to || !va || !vb || !keys)
        goto end;
    memset(va, 0xff, nv * sizeof *va);
    rc = check_coords(&m);
    if (!rc) rc = check_loops(&m, va);
    if (!rc) rc = check_walls(&m, vb);
    if (!rc) rc = check_orientation(&m);
    if (!rc) rc = pair_sides(&m, keys);
    if (!rc) rc = check_degrees(&m, va, vb);
    if (!rc) rc = check_planar(&m);
    if (!rc) rc = check_area(&m);
    if (!rc) rc = build(&m, geometry, va, out);
end:
    if (rc == MODEL_ENOMEM) bad(&m, "out of memory importing the foam"); /* keeps rc */
    free(m.u);
    free(m.v);
    free(m.wall);
    free(m.len);
    free(m.off);
    free(m.he);
    free(m.twin);
    free(m.edge_s);
    free(m.from);
    free(m.to);
    free(va);
    free(vb);
    free(keys);
    return rc;
}

int import_export(const dcel *d, model_foam *f)
{
    memset(f, 0, sizeof *f);
    if (!d->x || d->domain != DCEL_SQUARE) return MODEL_ENOTSUP;
    uint32_t *id = malloc((d->nv ? d->nv : 1) * sizeof *id);
    double *x = malloc((d->live_v + 1) * sizeof *x), *y = malloc((d->live_v + 1) * sizeof *y);
    /* the loops, then the wall vertices (marked: the import puts them back exactly) */
    uint32_t *loops = malloc((2 * (size_t)d->live_e + d->live_v + 1) * sizeof *loops);
    size_t *start = malloc(((size_t)d->live_f + 1) * sizeof *start);
    if (!id || !x || !y || !loops || !start) {
        free(id), free(x), free(y), free(loops), free(start);
        return MODEL_ENOMEM;
    }
    uint32_t n = 0;
    for (uint32_t v = 0; v < d->nv; v++)
        if (d->vhalf[v] != DCEL_NONE) id[v] = n, x[n] = d->x[v], y[n] = d->y[v], n++;
    size_t k = 0, c = 0;
    for (uint32_t fc = 0; fc < d->nf; fc++) {
        if (d->sides[fc] == 0) continue;
        start[c++] = k;
        uint32_t h = d->fhalf[fc];
        do {
            loops[k++] = id[d->he[h].origin];
            h = d->he[h].next;
        } while (h != d->fhalf[fc]);
    }
    start[c] = k;
    size_t nw = 0;
    for (uint32_t v = 0; v < d->nv; v++)
        if (d->vhalf[v] != DCEL_NONE && d->vwall[v]) loops[k + nw++] = id[v];
    free(id);
    *f = (model_foam){.x = x,
                      .y = y,
                      .nv = n,
                      .loops = loops,
                      .start = start,
                      .ncells = c,
                      .walls_marked = true,
                      .walls = loops + k,
                      .nwalls = nw};
    return MODEL_OK;
}

void import_export_free(model_foam *f)
{
    free((void *)f->x);
    free((void *)f->y);
    free((void *)f->loops);
    free((void *)f->start);
    memset(f, 0, sizeof *f);
}
