/* test_chain.c -- rupturable set and rupture on hand-built foams, and randomised properties. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chain.h"
#include "dcel.h"
#include "rng.h"
#include "test.h"
#include "voronoi.h"

/* ---- a small geometric foam builder: vertices with coordinates and edges (with torus
 * shifts); the embedding comes from sorting directions at each vertex ---- */

typedef struct {
    uint32_t nv, ne;
    double x[4096], y[4096];
    uint32_t p[8192], q[8192];
    int sx[8192], sy[8192];
} foam_in;

static uint32_t fv(foam_in *f, double x, double y)
{
    f->x[f->nv] = x;
    f->y[f->nv] = y;
    return f->nv++;
}

static uint32_t fe(foam_in *f, uint32_t p, uint32_t q, int sx, int sy)
{
    f->p[f->ne] = p, f->q[f->ne] = q, f->sx[f->ne] = sx, f->sy[f->ne] = sy;
    return f->ne++;
}

static void hdir(const foam_in *f, uint32_t h, double *dx, double *dy)
{
    uint32_t e = h / 2;
    double ddx = f->x[f->q[e]] + f->sx[e] - f->x[f->p[e]];
    double ddy = f->y[f->q[e]] + f->sy[e] - f->y[f->p[e]];
    *dx = h & 1 ? -ddx : ddx;
    *dy = h & 1 ? -ddy : ddy;
}

/* Build the dcel of f (square: walls are vertices on the boundary). NULL if malformed. */
static dcel *build(const foam_in *f, dcel_domain dom, bool geometry)
{
    uint32_t nh = 2 * f->ne;
    uint32_t *org = malloc(nh * sizeof *org), *nxt = malloc(nh * sizeof *nxt);
    uint32_t *lab = malloc(nh * sizeof *lab);
    uint32_t(*out)[3] = calloc(f->nv, sizeof *out);
    uint32_t *deg = calloc(f->nv, sizeof *deg);
    double *ang = malloc(nh * sizeof *ang);
    for (uint32_t h = 0; h < nh; h++) {
        org[h] = h & 1 ? f->q[h / 2] : f->p[h / 2];
        double dx, dy;
        hdir(f, h, &dx, &dy);
        ang[h] = atan2(dy, dx);
        uint32_t v = org[h];
        if (deg[v] == 3) return NULL;
        uint32_t i = deg[v]++;
        while (i > 0 && ang[out[v][i - 1]] > ang[h])
            out[v][i] = out[v][i - 1], i--;
        out[v][i] = h; /* counterclockwise order */
    }
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t t = h ^ 1u, v = org[t], k = 0;
        while (out[v][k] != t)
            k++;
        nxt[h] = out[v][(k + deg[v] - 1) % deg[v]]; /* clockwise after twin: face on the left */
        lab[h] = DCEL_NONE;
    }
    uint32_t nloops = 0, outer = DCEL_NONE;
    for (uint32_t h = 0; h < nh; h++) {
        if (lab[h] != DCEL_NONE) continue;
        double px = f->x[org[h]], py = f->y[org[h]], area = 0;
        uint32_t g = h;
        do {
            lab[g] = nloops;
            double dx, dy;
            hdir(f, g, &dx, &dy);
            area += px * (py + dy) - (px + dx) * py;
            px += dx, py += dy;
            g = nxt[g];
        } while (g != h);
        if (area < 0 && dom == DCEL_SQUARE) outer = nloops;
        nloops++;
    }
    uint32_t nf = dom == DCEL_SQUARE ? nloops - 1 : nloops;
    dcel *d = dcel_alloc(f->nv, f->ne, nf, geometry, dom == DCEL_TORUS && geometry);
    d->domain = dom;
    for (uint32_t h = 0; h < nh; h++) {
        d->he[h].origin = org[h];
        d->he[h].next = nxt[h];
        d->he[nxt[h]].prev = h;
        uint32_t l = lab[h];
        d->he[h].face = l == outer ? DCEL_OUTER : (outer != DCEL_NONE && l > outer ? l - 1 : l);
        if (d->shift_x) {
            int s = h & 1 ? -1 : 1;
            d->shift_x[h] = (int8_t)(s * f->sx[h / 2]);
            d->shift_y[h] = (int8_t)(s * f->sy[h / 2]);
        }
    }
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t fc = d->he[h].face;
        if (fc != DCEL_OUTER) d->sides[fc]++, d->fhalf[fc] = h;
    }
    for (uint32_t v = 0; v < f->nv; v++) {
        d->vhalf[v] = out[v][0];
        double x = f->x[v], y = f->y[v];
        d->vwall[v] = dom == DCEL_SQUARE && (x == 0 || x == 1 || y == 0 || y == 1);
        if (geometry) d->x[v] = x, d->y[v] = y;
    }
    d->live_v = f->nv, d->live_e = f->ne, d->live_f = nf;
    free(org), free(nxt), free(lab), free(out), free(deg), free(ang);
    return d;
}

/* Random brick wall: R rows, each with k dividers at random abscissae (k drawn in
 * [kmin, kmax]); a trivalent foam in the square or on the torus (R >= 2, kmin >= 2). */
static dcel *brick(foam_in *f, uint32_t R, uint32_t kmin, uint32_t kmax, dcel_domain dom,
                   uint64_t seed, bool geometry)
{
    rng *r = rng_alloc(seed);
    f->nv = f->ne = 0;
    uint32_t lines = dom == DCEL_SQUARE ? R + 1 : R;
    static uint32_t onl[64][256]; /* vertices on each line, sorted by x */
    static double onx[64][256];
    uint32_t non[64] = {0};
    for (uint32_t row = 0; row < R; row++) {
        uint32_t k = kmin + (uint32_t)rng_below(r, kmax - kmin + 1);
        for (uint32_t j = 0; j < k; j++) {
            double x = (j + 0.1 + 0.8 * rng_uniform(r)) / k;
            uint32_t lo = row, hi = (row + 1) % lines;
            uint32_t a = fv(f, x, (double)lo / R), b = fv(f, x, (double)(row + 1) / R);
            if (dom == DCEL_TORUS && row + 1 == R) f->y[b] = 0;
            fe(f, a, b, 0, dom == DCEL_TORUS && row + 1 == R);
            onl[lo][non[lo]] = a, onx[lo][non[lo]++] = x;
            onl[hi][non[hi]] = b, onx[hi][non[hi]++] = x;
        }
    }
    uint32_t left[65], right[65];
    for (uint32_t l = 0; l < lines; l++) {
        for (uint32_t i = 1; i < non[l]; i++) /* insertion sort by x */
            for (uint32_t j = i; j > 0 && onx[l][j - 1] > onx[l][j]; j--) {
                double tx = onx[l][j];
                onx[l][j] = onx[l][j - 1], onx[l][j - 1] = tx;
                uint32_t tv = onl[l][j];
                onl[l][j] = onl[l][j - 1], onl[l][j - 1] = tv;
            }
        for (uint32_t i = 0; i + 1 < non[l]; i++)
            fe(f, onl[l][i], onl[l][i + 1], 0, 0);
        if (dom == DCEL_TORUS) {
            fe(f, onl[l][non[l] - 1], onl[l][0], 1, 0);
        } else {
            double y = (double)l / R;
            left[l] = fv(f, 0, y), right[l] = fv(f, 1, y);
            if (non[l]) {
                fe(f, left[l], onl[l][0], 0, 0);
                fe(f, onl[l][non[l] - 1], right[l], 0, 0);
            } else {
                fe(f, left[l], right[l], 0, 0);
            }
        }
    }
    if (dom == DCEL_SQUARE)
        for (uint32_t l = 0; l < R; l++) {
            fe(f, left[l], left[l + 1], 0, 0);
            fe(f, right[l], right[l + 1], 0, 0);
        }
    rng_free(r);
    return build(f, dom, geometry);
}

static foam_in F;
static char msg[512];

static bool valid(const dcel *d)
{
    int rc = dcel_validate(d, msg, sizeof msg);
    if (rc) fprintf(stderr, "invalid: %s\n", msg);
    return rc == 0;
}

/* the edge joining p and q (DCEL_NONE if none) */
static uint32_t edge_of(const dcel *d, uint32_t p, uint32_t q)
{
    for (uint32_t h = 0; h < d->nh; h++)
        if (d->he[h].origin == p && dcel_dest(d, h) == q) return h / 2;
    return DCEL_NONE;
}

static uint32_t count_sides(const dcel *d, uint32_t n)
{
    uint32_t k = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        k += d->sides[f] == n;
    return k;
}

static void square_walls(foam_in *f, const uint32_t *ring, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++)
        fe(f, ring[i], ring[(i + 1) % n], 0, 0);
}

/* ---- hand-built foams ---- */

/* Square with a horizontal chord at y = 1/2 and a stub from the bottom wall to it. */
static void test_one_wall(void)
{
    memset(&F, 0, sizeof F);
    uint32_t c0 = fv(&F, 0, 0), w1 = fv(&F, 0.5, 0), c2 = fv(&F, 1, 0), w3 = fv(&F, 1, 0.5);
    uint32_t c4 = fv(&F, 1, 1), c5 = fv(&F, 0, 1), w6 = fv(&F, 0, 0.5), m7 = fv(&F, 0.5, 0.5);
    uint32_t ring[] = {c0, w1, c2, w3, c4, c5, w6};
    square_walls(&F, ring, 7);
    uint32_t e67 = fe(&F, w6, m7, 0, 0), e73 = fe(&F, m7, w3, 0, 0), e17 = fe(&F, w1, m7, 0, 0);
    dcel *d = build(&F, DCEL_SQUARE, true);
    CHECK(valid(d));
    CHECK(count_sides(d, 4) == 2 && count_sides(d, 5) == 1);
    chain *c = chain_new(d);
    CHECK(chain_count(c) == 3);
    CHECK(chain_is_rupturable(c, e67) && chain_is_rupturable(c, e73) &&
          chain_is_rupturable(c, e17));
    for (uint32_t e = 0; e < 7; e++)
        CHECK(!chain_is_rupturable(c, e)); /* walls */
    chain_reaction rx;
    CHECK(chain_rupture(c, 0, &rx) == CHAIN_ENOTRUP);
    CHECK(chain_rupture(c, e17, &rx) == 0);
    CHECK(rx.type == CHAIN_ONE_WALL && rx.s3 == 4 && rx.s4 == 4 && rx.s1 + rx.s2 == 5);
    CHECK(valid(d));
    CHECK(d->live_f == 2 && d->live_v == 6 && d->live_e == 7);
    CHECK(count_sides(d, 4) == 2);
    CHECK(d->vhalf[w1] == DCEL_NONE && d->vhalf[m7] == DCEL_NONE);
    /* the smoothed wall vertex left one wall edge c0-c2, the stub's top left w6-w3 */
    uint32_t wall = edge_of(d, c0, c2), chord = edge_of(d, w6, w3);
    CHECK(wall != DCEL_NONE && chord != DCEL_NONE);
    CHECK(wall != DCEL_NONE &&
          (d->he[2 * wall].face == DCEL_OUTER) != (d->he[2 * wall + 1].face == DCEL_OUTER));
    chain_stats st;
    chain_get_stats(c, &st);
    CHECK(st.total_sides == 8 && st.max_sides == 4 && st.by_type[CHAIN_ONE_WALL] == 1);
    /* now the chord between two wall vertices is the only rupturable edge */
    CHECK(chain_count(c) == 1 && chain_edge_at(c, 0) == chord);
    CHECK(chain_check(c, msg, sizeof msg) == 0);
    CHECK(chain_rupture(c, chord, &rx) == 0);
    CHECK(rx.type == CHAIN_TWO_WALL && rx.s3 == 4 && rx.s4 == 4);
    CHECK(valid(d));
    CHECK(d->live_f == 1 && d->live_v == 4 && count_sides(d, 4) == 1);
    CHECK(chain_count(c) == 0);
    chain_get_stats(c, &st);
    CHECK(st.total_sides == 4 && st.by_type[CHAIN_TWO_WALL] == 1);
    rng *r = rng_alloc(1);
    uint64_t done = 7;
    CHECK(chain_step(c, r, 10, &done) == 0 && done == 0); /* absorbing */
    rng_free(r);
    chain_free(c);
    dcel_free(d);

    /* the other order: the stub's neighbour 6-7 first makes a 3-gon, then 1-3 merges it */
    d = build(&F, DCEL_SQUARE, false);
    c = chain_new(d);
    CHECK(chain_rupture(c, e67, &rx) == 0 && rx.type == CHAIN_ONE_WALL);
    CHECK(valid(d));
    CHECK(count_sides(d, 3) == 1 && count_sides(d, 5) == 1);
    uint32_t e13 = edge_of(d, w1, w3);
    CHECK(e13 != DCEL_NONE && chain_count(c) == 1 && chain_is_rupturable(c, e13));
    CHECK(chain_rupture(c, e13, &rx) == 0 && rx.type == CHAIN_TWO_WALL);
    CHECK(rx.s3 + rx.s4 == 8 && count_sides(d, 4) == 1 && valid(d));
    chain_free(c);
    dcel_free(d);
}

/* "H": interior edge u0-v0 with each end joined to both walls. */
static void test_interior(void)
{
    memset(&F, 0, sizeof F);
    uint32_t c0 = fv(&F, 0, 0), b1 = fv(&F, 0.4, 0), b2 = fv(&F, 0.6, 0), c3 = fv(&F, 1, 0);
    uint32_t c4 = fv(&F, 1, 1), t5 = fv(&F, 0.6, 1), t6 = fv(&F, 0.4, 1), c7 = fv(&F, 0, 1);
    uint32_t u0 = fv(&F, 0.4, 0.5), v0 = fv(&F, 0.6, 0.5);
    uint32_t ring[] = {c0, b1, b2, c3, c4, t5, t6, c7};
    square_walls(&F, ring, 8);
    uint32_t e = fe(&F, u0, v0, 0, 0);
    uint32_t eb = fe(&F, u0, b1, 0, 0), et = fe(&F, u0, t6, 0, 0);
    fe(&F, v0, b2, 0, 0), fe(&F, v0, t5, 0, 0);
    dcel *d = build(&F, DCEL_SQUARE, true);
    CHECK(valid(d));
    chain *c = chain_new(d);
    CHECK(chain_count(c) == 5); /* all interior edges */
    CHECK(chain_edge_status(d, e) == CHAIN_RUPTURABLE);
    CHECK(chain_edge_status(d, eb) == CHAIN_RUPTURABLE &&
          chain_edge_status(d, et) == CHAIN_RUPTURABLE);
    chain_reaction rx;
    CHECK(chain_rupture(c, e, &rx) == 0);
    CHECK(rx.type == CHAIN_INTERIOR && rx.s1 == 5 && rx.s2 == 5 && rx.s3 == 4 && rx.s4 == 4);
    CHECK(valid(d));
    CHECK(d->live_f == 3 && count_sides(d, 4) == 3); /* three vertical strips */
    CHECK(edge_of(d, b1, t6) != DCEL_NONE && edge_of(d, b2, t5) != DCEL_NONE);
    chain_stats st;
    chain_get_stats(c, &st);
    CHECK(st.total_sides == 12 && st.by_type[CHAIN_INTERIOR] == 1);
    /* the two new chords are two-wall rupturable edges */
    CHECK(chain_count(c) == 2 && chain_check(c, msg, sizeof msg) == 0);
    chain_free(c);
    dcel_free(d);
}

/* The K4 island with a subdivided edge p, hung from (px, py) by a bridge to vertex w. */
static uint32_t island(foam_in *f, double cx, double cy, double s, uint32_t w)
{
    uint32_t q1 = fv(f, cx - s, cy), q2 = fv(f, cx + s, cy), p = fv(f, cx, cy - 0.2 * s);
    uint32_t q3 = fv(f, cx, cy + s), q4 = fv(f, cx, cy + 0.4 * s);
    fe(f, q1, p, 0, 0), fe(f, p, q2, 0, 0), fe(f, q1, q3, 0, 0), fe(f, q2, q3, 0, 0);
    fe(f, q1, q4, 0, 0), fe(f, q2, q4, 0, 0), fe(f, q3, q4, 0, 0);
    fe(f, p, w, 0, 0);
    return p;
}

/* Isthmus, its neighbours, 3-gon vertex neighbours and two 3-gon edge neighbours: all out. */
static void test_isthmus(void)
{
    memset(&F, 0, sizeof F);
    uint32_t c0 = fv(&F, 0, 0), w = fv(&F, 0.5, 0), c1 = fv(&F, 1, 0), c2 = fv(&F, 1, 1);
    uint32_t c3 = fv(&F, 0, 1);
    uint32_t ring[] = {c0, w, c1, c2, c3};
    square_walls(&F, ring, 5);
    uint32_t p = island(&F, 0.5, 0.5, 0.2, w);
    dcel *d = build(&F, DCEL_SQUARE, false);
    CHECK(valid(d));
    CHECK(d->live_f == 4 && count_sides(d, 11) == 1 && count_sides(d, 3) == 2);
    uint32_t bridge = edge_of(d, p, w);
    CHECK(d->he[2 * bridge].face == d->he[2 * bridge + 1].face);
    uint32_t q1 = p - 2, q3 = p + 1, q4 = p + 2; /* island() numbers q1 q2 p q3 q4 */
    /* isthmus neighbour: q1-p's vertex neighbour at p is the cell on both sides of the bridge */
    uint32_t e1 = edge_of(d, q1, p), h1 = 2 * e1;
    uint32_t vn = d->he[dcel_twin(d->he[h1].next)].face;
    CHECK(vn == d->he[h1].face || vn == d->he[h1 + 1].face);
    /* 3-gon vertex neighbour: q1-q3 has the triangle q2 q3 q4 at q3 (its edge neighbours
     * are the 11-gon and the triangle q1 q4 q3) */
    uint32_t e2 = edge_of(d, q1, q3), h2 = 2 * e2;
    CHECK(d->sides[d->he[dcel_twin(d->he[h2].next)].face] == 3);
    CHECK(d->sides[d->he[h2].face] + d->sides[d->he[h2 + 1].face] == 14);
    /* two 3-gon edge neighbours: q3-q4 */
    uint32_t e3 = edge_of(d, q3, q4);
    CHECK(d->sides[d->he[2 * e3].face] == 3 && d->sides[d->he[2 * e3 + 1].face] == 3);
    CHECK(chain_edge_status(d, e1) == CHAIN_NOT && chain_edge_status(d, e2) == CHAIN_NOT);
    CHECK(chain_edge_status(d, e3) == CHAIN_NOT && chain_edge_status(d, bridge) == CHAIN_NOT);
    for (uint32_t e = 0; e < d->nh / 2; e++)
        CHECK(chain_edge_status(d, e) == CHAIN_NOT);
    chain *c = chain_new(d);
    CHECK(chain_count(c) == 0);
    chain_free(c);
    dcel_free(d);
}

/* A pocket (diamond with a chord) beside e: both vertex neighbours are one cell. */
static void test_repeated(void)
{
    memset(&F, 0, sizeof F);
    uint32_t c0 = fv(&F, 0, 0), c1 = fv(&F, 1, 0), u2 = fv(&F, 1, 0.4), v2 = fv(&F, 1, 0.6);
    uint32_t c2 = fv(&F, 1, 1), c3 = fv(&F, 0, 1);
    uint32_t ring[] = {c0, c1, u2, v2, c2, c3};
    square_walls(&F, ring, 6);
    uint32_t u0 = fv(&F, 0.7, 0.4), v0 = fv(&F, 0.7, 0.6), u1 = fv(&F, 0.5, 0.4);
    uint32_t v1 = fv(&F, 0.5, 0.6), p = fv(&F, 0.3, 0.5), q = fv(&F, 0.55, 0.5);
    uint32_t e = fe(&F, u0, v0, 0, 0), e_u = fe(&F, u2, u0, 0, 0);
    fe(&F, v2, v0, 0, 0), fe(&F, u0, u1, 0, 0), fe(&F, v0, v1, 0, 0);
    fe(&F, u1, p, 0, 0), fe(&F, u1, q, 0, 0), fe(&F, v1, p, 0, 0), fe(&F, v1, q, 0, 0);
    fe(&F, p, q, 0, 0);
    dcel *d = build(&F, DCEL_SQUARE, false);
    CHECK(valid(d));
    CHECK(count_sides(d, 11) == 1 && count_sides(d, 5) == 1 && count_sides(d, 4) == 1);
    /* f1 = f2 = the 11-gon: not typical although all four are >= 4 or a 5-gon */
    CHECK(d->he[dcel_twin(d->he[2 * e].prev)].face == d->he[dcel_twin(d->he[2 * e].next)].face);
    CHECK(chain_edge_status(d, e) == CHAIN_NOT);
    CHECK(chain_edge_status(d, e_u) == CHAIN_RUPTURABLE); /* one wall endpoint, all fine */
    chain *c = chain_new(d);
    CHECK(chain_is_rupturable(c, e_u) && !chain_is_rupturable(c, e));
    chain_reaction rx;
    CHECK(chain_rupture(c, e_u, &rx) == 0 && rx.type == CHAIN_ONE_WALL && valid(d));
    CHECK(chain_check(c, msg, sizeof msg) == 0);
    chain_free(c);
    dcel_free(d);
}

/* Doubled edge: v1-v2 exist, v0 between them; f2 is the triangle v0 v1 v2 with an island
 * hung from v1 by an isthmus, so e is typical and every size condition holds. */
static void test_doubled(void)
{
    memset(&F, 0, sizeof F);
    uint32_t c0 = fv(&F, 0, 0), A = fv(&F, 0.3, 0), c1 = fv(&F, 1, 0), C = fv(&F, 1, 0.7);
    uint32_t c2 = fv(&F, 1, 1), B = fv(&F, 0.3, 1), c3 = fv(&F, 0, 1);
    uint32_t ring[] = {c0, A, c1, C, c2, B, c3};
    square_walls(&F, ring, 7);
    uint32_t u0 = fv(&F, 0.3, 0.5), v0 = fv(&F, 0.5, 0.5), v1 = fv(&F, 0.8, 0.3);
    uint32_t v2 = fv(&F, 0.8, 0.7);
    uint32_t e = fe(&F, u0, v0, 0, 0);
    fe(&F, u0, A, 0, 0), fe(&F, u0, B, 0, 0), fe(&F, v0, v1, 0, 0), fe(&F, v0, v2, 0, 0);
    uint32_t e12 = fe(&F, v1, v2, 0, 0);
    uint32_t eC = fe(&F, v2, C, 0, 0);
    island(&F, 0.7, 0.5, 0.05, v1);
    dcel *d = build(&F, DCEL_SQUARE, false);
    CHECK(valid(d));
    CHECK(count_sides(d, 9) == 1 && count_sides(d, 7) == 1 && count_sides(d, 6) == 1);
    CHECK(chain_edge_status(d, e) == CHAIN_DOUBLED);
    CHECK(chain_edge_status(d, e12) == CHAIN_NOT);
    chain *c = chain_new(d);
    chain_stats st;
    chain_get_stats(c, &st);
    /* v2-C is excluded too: smoothing v2 would join v0 and v1 a second time */
    CHECK(chain_edge_status(d, eC) == CHAIN_DOUBLED);
    CHECK(!chain_is_rupturable(c, e) && st.doubled_now == 2 && st.doubled_events == 2);
    CHECK(chain_rupture(c, e, NULL) == CHAIN_ENOTRUP);
    CHECK(chain_check(c, msg, sizeof msg) == 0);
    chain_free(c);
    dcel_free(d);
}

/* ---- randomised properties on brick walls ---- */

static void run_to_absorption(dcel_domain dom, uint32_t R, uint32_t kmin, uint32_t kmax,
                              uint64_t seed, bool every_step)
{
    dcel *d = brick(&F, R, kmin, kmax, dom, seed, false);
    CHECKF(valid(d), "brick R=%u seed=%llu", R, (unsigned long long)seed);
    chain *c = chain_new(d);
    rng *r = rng_alloc(seed);
    chain_stats st;
    chain_get_stats(c, &st);
    uint64_t sides = st.total_sides;
    for (int step = 0;; step++) {
        uint32_t V = d->live_v, E = d->live_e, Fc = d->live_f;
        if (chain_count(c) == 0) break;
        uint32_t e = chain_edge_at(c, (uint32_t)rng_below(r, chain_count(c)));
        chain_reaction rx;
        int rc = chain_rupture(c, e, &rx);
        CHECK(rc == 0);
        if (rc) break;
        chain_get_stats(c, &st);
        bool ok = d->live_v == V - 2 && d->live_e == E - 3 && d->live_f == Fc - 1 &&
                  st.total_sides == sides - (6 - rx.type);
        CHECKF(ok, "bookkeeping at step %d (type %d)", step, rx.type);
        sides = st.total_sides;
        CHECK(d->sides[rx.merged] == rx.s3 + rx.s4 - 4);
        if (every_step || step % 17 == 0) {
            bool v = valid(d);
            CHECKF(v, "seed %llu step %d", (unsigned long long)seed, step);
            int rcc = chain_check(c, msg, sizeof msg);
            CHECKF(rcc == 0, "seed %llu step %d: %s", (unsigned long long)seed, step, msg);
            if (!v || rcc) break;
        }
    }
    CHECK(valid(d) && chain_check(c, msg, sizeof msg) == 0);
    rng_free(r);
    chain_free(c);
    dcel_free(d);
}

static void test_random(void)
{
    for (uint64_t s = 1; s <= 60; s++) {
        run_to_absorption(DCEL_SQUARE, 2 + s % 6, 1, 2 + s % 5, s, true);
        run_to_absorption(DCEL_TORUS, 2 + 2 * (s % 4), 2, 3 + s % 5, s, true);
    }
    for (uint64_t s = 100; s < 106; s++) {
        run_to_absorption(DCEL_SQUARE, 30, 10, 40, s, false);
        run_to_absorption(DCEL_TORUS, 30, 10, 40, s, false);
    }
}

/* The edge a step ruptured: the deleted edge whose two endpoints were deleted too. */
static uint32_t ruptured_edge(const dcel *d, const uint32_t *origin_before)
{
    for (uint32_t e = 0; e < d->nh / 2; e++)
        if (origin_before[2 * e] != DCEL_NONE && d->he[2 * e].origin == DCEL_NONE &&
            d->vhalf[origin_before[2 * e]] == DCEL_NONE &&
            d->vhalf[origin_before[2 * e + 1]] == DCEL_NONE)
            return e;
    return DCEL_NONE;
}

/* Exact uniformity of chain_step's draws: the second step's edge, given the first step's,
 * is uniform over R after the first (chi-square). The second draw is the one made ahead
 * with a bound and kept or redrawn, so both paths are exercised. */
static void test_uniform(void)
{
    enum { RUNS = 30000 };
    static uint32_t first[RUNS], second[RUNS];
    uint32_t *orig = malloc(8192 * 2 * sizeof *orig);
    for (uint32_t s = 0; s < RUNS; s++) {
        dcel *d = brick(&F, 4, 3, 4, DCEL_SQUARE, 5, false);
        chain *c = chain_new(d);
        rng *r = rng_alloc(1000 + s);
        for (uint32_t h = 0; h < d->nh; h++)
            orig[h] = d->he[h].origin;
        chain_step(c, r, 1, NULL);
        first[s] = ruptured_edge(d, orig);
        for (uint32_t h = 0; h < d->nh; h++)
            orig[h] = d->he[h].origin;
        chain_step(c, r, 1, NULL);
        second[s] = ruptured_edge(d, orig);
        rng_free(r), chain_free(c), dcel_free(d);
    }
    /* the most frequent first edge, and R after it */
    static uint32_t freq[8192];
    memset(freq, 0, sizeof freq);
    uint32_t x = 0;
    for (uint32_t s = 0; s < RUNS; s++)
        if (++freq[first[s]] > freq[x]) x = first[s];
    dcel *d = brick(&F, 4, 3, 4, DCEL_SQUARE, 5, false);
    chain *c = chain_new(d);
    uint32_t n0 = chain_count(c);
    CHECK(chain_rupture(c, x, NULL) == 0);
    uint32_t k = chain_count(c);
    static uint32_t hits[8192];
    memset(hits, 0, sizeof hits);
    uint32_t total = 0, outside = 0;
    for (uint32_t s = 0; s < RUNS; s++) {
        if (first[s] != x) continue;
        total++;
        if (chain_is_rupturable(c, second[s]))
            hits[second[s]]++;
        else
            outside++;
    }
    CHECKF(outside == 0 && total > 500 && k >= 5, "outside %u total %u k %u n0 %u", outside, total,
           k, n0);
    double chi2 = 0, expect = (double)total / k;
    for (uint32_t i = 0; i < k; i++) {
        double o = hits[chain_edge_at(c, i)];
        chi2 += (o - expect) * (o - expect) / expect;
    }
    /* k - 1 degrees of freedom: mean k - 1, sd sqrt(2(k - 1)); 5 sd is a loose bound */
    CHECKF(chi2 < (k - 1) + 5 * sqrt(2.0 * (k - 1)), "chi2 %.1f with %u cells (n0 %u, %u runs)",
           chi2, k, n0, total);
    /* and the first draw is uniform too */
    chain_free(c), dcel_free(d);
    d = brick(&F, 4, 3, 4, DCEL_SQUARE, 5, false);
    c = chain_new(d);
    chi2 = 0, expect = (double)RUNS / n0;
    for (uint32_t i = 0; i < n0; i++) {
        double o = freq[chain_edge_at(c, i)];
        chi2 += (o - expect) * (o - expect) / expect;
    }
    CHECKF(chi2 < (n0 - 1) + 5 * sqrt(2.0 * (n0 - 1)), "first draw chi2 %.1f over %u", chi2, n0);
    chain_free(c), dcel_free(d);
    free(orig);
}

/* stepping k1 then k2 equals k1 + k2, bit for bit */
static void test_chunking(void)
{
    for (int dom = 0; dom < 2; dom++) {
        dcel *d1 = brick(&F, 20, 5, 25, (dcel_domain)dom, 7, true);
        dcel *d2 = brick(&F, 20, 5, 25, (dcel_domain)dom, 7, true);
        chain *c1 = chain_new(d1), *c2 = chain_new(d2);
        rng *r1 = rng_alloc(99), *r2 = rng_alloc(99);
        uint64_t p1 = 0, p2 = 0, p3 = 0;
        chain_step(c1, r1, 150, &p1);
        chain_step(c2, r2, 37, &p2);
        chain_step(c2, r2, 113, &p3);
        CHECK(p1 == 150 && p2 + p3 == 150);
        size_t nh = d1->nh;
        CHECK(memcmp(d1->he, d2->he, nh * sizeof *d1->he) == 0);
        CHECK(memcmp(d1->sides, d2->sides, d1->nf * 4) == 0);
        CHECK(chain_count(c1) == chain_count(c2));
        for (uint32_t i = 0; i < chain_count(c1); i++)
            CHECK(chain_edge_at(c1, i) == chain_edge_at(c2, i));
        CHECK(rng_u32(r1) == rng_u32(r2));
        chain_free(c1), chain_free(c2), dcel_free(d1), dcel_free(d2);
        rng_free(r1), rng_free(r2);
    }
}

/* chain_step has two copies of its hot path (chain.c): the plain one for a chain under
 * typical rules without the length tree, and the general one, which a chain takes as soon
 * as it keeps the tree, even when stepped by the uniform law. The same foam and seed stepped
 * both ways must give the same foam, set order, counters and stream, bit for bit, in
 * uneven chunks, at a size where the prefetch rings run (above 2^17 edge slots). */
static void test_plain_path(void)
{
    for (int dom = 0; dom < 2; dom++) {
        dcel *d1 = NULL, *d2 = NULL;
        CHECK(vor_generate(50000, 11, (dcel_domain)dom, true, &d1, msg, sizeof msg) == 0);
        CHECK(vor_generate(50000, 11, (dcel_domain)dom, true, &d2, msg, sizeof msg) == 0);
        if (!d1 || !d2) return;
        CHECK(d1->nh / 2 >= (1u << 17));
        chain *plain = chain_new(d1), *general = chain_new(d2);
        CHECK(chain_use_lengths(general) == 0); /* the tree: the general copy from now on */
        rng *r1 = rng_alloc(2026), *r2 = rng_alloc(2026);
        const uint64_t chunks[] = {1, 5, 994, 9000, 20000};
        uint64_t total = 0;
        for (size_t i = 0; i < sizeof chunks / sizeof *chunks; i++) {
            uint64_t p1 = 0, p2 = 0;
            CHECK(chain_step(plain, r1, chunks[i], &p1) == 0);
            CHECK(chain_step(general, r2, chunks[i], &p2) == 0);
            CHECK(p1 == chunks[i] && p2 == chunks[i]);
            total += p1;
        }
        CHECK(memcmp(d1->he, d2->he, d1->nh * sizeof *d1->he) == 0);
        CHECK(memcmp(d1->sides, d2->sides, d1->nf * sizeof *d1->sides) == 0);
        CHECK(memcmp(d1->fhalf, d2->fhalf, d1->nf * sizeof *d1->fhalf) == 0);
        CHECK(memcmp(d1->vhalf, d2->vhalf, d1->nv * sizeof *d1->vhalf) == 0);
        CHECK(chain_count(plain) == chain_count(general));
        bool same_order = true;
        for (uint32_t i = 0; i < chain_count(plain) && same_order; i++)
            same_order = chain_edge_at(plain, i) == chain_edge_at(general, i);
        CHECK(same_order);
        chain_stats s1, s2;
        chain_get_stats(plain, &s1);
        chain_get_stats(general, &s2);
        CHECK(s1.ruptures == total && s2.ruptures == total);
        CHECK(memcmp(s1.by_type, s2.by_type, sizeof s1.by_type) == 0);
        CHECK(s1.doubled_now == s2.doubled_now && s1.doubled_peak == s2.doubled_peak &&
              s1.doubled_events == s2.doubled_events && s1.relabel_halves == s2.relabel_halves);
        CHECK(s1.total_sides == s2.total_sides && s1.max_sides == s2.max_sides);
        CHECK(rng_u32(r1) == rng_u32(r2));
        CHECKF(chain_check(plain, msg, sizeof msg) == 0, "plain: %s", msg);
        CHECKF(chain_check(general, msg, sizeof msg) == 0, "general: %s", msg);
        chain_free(plain), chain_free(general), dcel_free(d1), dcel_free(d2);
        rng_free(r1), rng_free(r2);
    }
}

int main(void)
{
    test_one_wall();
    test_interior();
    test_isthmus();
    test_repeated();
    test_doubled();
    test_random();
    test_chunking();
    test_uniform();
    test_plain_path();
    return TEST_DONE();
}
