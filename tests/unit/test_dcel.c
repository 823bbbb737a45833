/* test_dcel.c -- the half-edge store: allocation, byte counts, and the validator catching each
 * kind of corruption. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dcel.h"
#include "lattice.h"
#include "test.h"
#include "voronoi.h"

static char msg[256];

/* The square split by a vertical chord 1-4: cells L = [0,1,4,5] and R = [1,2,3,4]. */
static dcel *chord_square(void)
{
    static const uint32_t ep[7][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 0}, {1, 4}};
    static const double xy[6][2] = {{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0.5, 1}, {0, 1}};
    static const uint32_t loops[3][7] = {
        {0, 12, 8, 10, DCEL_NONE},      /* L */
        {2, 4, 6, 13, DCEL_NONE},       /* R */
        {11, 9, 7, 5, 3, 1, DCEL_NONE}, /* outer, clockwise */
    };
    dcel *d = dcel_alloc(6, 7, 2, true, false);
    if (!d) return NULL;
    d->domain = DCEL_SQUARE;
    for (uint32_t e = 0; e < 7; e++)
        d->he[2 * e].origin = ep[e][0], d->he[2 * e + 1].origin = ep[e][1];
    for (uint32_t f = 0; f < 3; f++) {
        uint32_t n = 0;
        while (loops[f][n] != DCEL_NONE)
            n++;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t h = loops[f][i], nx = loops[f][(i + 1) % n];
            d->he[h].next = nx, d->he[nx].prev = h;
            d->he[h].face = f == 2 ? DCEL_OUTER : f;
        }
        if (f < 2) d->sides[f] = n, d->fhalf[f] = loops[f][0];
    }
    for (uint32_t v = 0; v < 6; v++) {
        d->x[v] = xy[v][0], d->y[v] = xy[v][1], d->vwall[v] = 1;
        for (uint32_t h = 0; h < 14; h++)
            if (d->he[h].origin == v) d->vhalf[v] = h;
    }
    d->live_v = 6, d->live_e = 7, d->live_f = 2;
    return d;
}

static bool invalid_with(dcel *d, const char *what)
{
    int rc = dcel_validate(d, msg, sizeof msg);
    bool ok = rc == -1 && strstr(msg, what) != NULL;
    if (!ok) fprintf(stderr, "expected '%s', got rc %d '%s'\n", what, rc, msg);
    return ok;
}

static void test_alloc(void)
{
    dcel *d = dcel_alloc(10, 15, 5, false, false);
    CHECK(d && d->nv == 10 && d->nh == 30 && d->nf == 5 && !d->x && !d->shift_x);
    for (uint32_t f = 0; f < 5; f++)
        CHECK(d->sides[f] == 0);
    size_t b0 = dcel_bytes(d);
    CHECK(b0 >= 30 * 16 + 5 * 8 + 10 * 5);
    dcel_free(d);
    d = dcel_alloc(10, 15, 5, true, true);
    CHECK(d && d->x && d->y && d->shift_x && d->shift_y);
    CHECK(dcel_bytes(d) == b0 + 10 * 16 + 30 * 2);
    dcel_free(d);
    dcel_free(NULL);
    CHECK(dcel_alloc(1, UINT32_MAX / 2, 1, false, false) == NULL); /* ids would overflow */
    CHECK(dcel_validate(NULL, msg, sizeof msg) == -1);
}

static void test_corruptions(void)
{
    dcel *d = chord_square();
    CHECK(dcel_validate(d, msg, sizeof msg) == 0);
    if (msg[0]) fprintf(stderr, "%s\n", msg);
    dcel_free(d);

    d = chord_square();
    d->he[0].next = 8; /* L skips the chord */
    CHECK(invalid_with(d, "next/prev"));
    dcel_free(d);

    d = chord_square();
    d->he[8].face = 1; /* half-edge 4->5 claims to be on R */
    CHECK(invalid_with(d, "different faces"));
    dcel_free(d);

    d = chord_square();
    d->sides[0] = 5;
    CHECK(invalid_with(d, "sides"));
    dcel_free(d);

    d = chord_square();
    d->vwall[1] = 0; /* a wall vertex not flagged */
    CHECK(invalid_with(d, "wall"));
    dcel_free(d);

    d = chord_square();
    d->live_e = 8;
    CHECK(invalid_with(d, "live counts"));
    dcel_free(d);

    d = chord_square();
    d->y[1] = 0.5; /* a wall vertex off the square */
    CHECK(invalid_with(d, "off the square"));
    dcel_free(d);

    d = chord_square();
    d->he[12].origin = 0; /* chord leaves from vertex 0: next no longer starts at dest */
    CHECK(invalid_with(d, "does not start"));
    dcel_free(d);

    d = chord_square();
    d->domain = DCEL_TORUS; /* the outer face does not exist on a torus */
    CHECK(invalid_with(d, "outer face of a torus"));
    dcel_free(d);

    d = chord_square();
    d->vhalf[3] = 0; /* vhalf must leave the vertex */
    CHECK(invalid_with(d, "vhalf"));
    dcel_free(d);

    /* delete the chord and merge the cells by hand: a single 6-sided cell on six wall
     * vertices of which only four may be degree 2 */
    d = chord_square();
    d->he[12].origin = d->he[13].origin = DCEL_NONE;
    d->he[0].next = 2, d->he[2].prev = 0, d->he[6].next = 8, d->he[8].prev = 6;
    for (uint32_t h = 0; h < 14; h++)
        if (d->he[h].face == 1) d->he[h].face = 0;
    d->sides[0] = 6, d->sides[1] = 0, d->live_e = 6, d->live_f = 1;
    d->vhalf[1] = 2, d->vhalf[4] = 8;
    CHECK(invalid_with(d, "corners"));
    dcel_free(d);

    /* a torus store claiming a wall */
    d = NULL;
    CHECK(lat_hex(64, DCEL_TORUS, false, &d, msg, sizeof msg) == 0 && d);
    if (d) {
        CHECK(dcel_validate(d, msg, sizeof msg) == 0);
        d->vwall[0] = 1;
        CHECK(invalid_with(d, "marked as wall"));
        dcel_free(d);
    }
    /* a multi-edge: reroute one torus half-edge pair onto a neighbour's endpoints is caught
     * by some check (degree, next/dest or multi-edge) */
    CHECK(vor_generate(200, 3, DCEL_SQUARE, false, &d, msg, sizeof msg) == 0 && d);
    if (d) {
        CHECK(dcel_validate(d, msg, sizeof msg) == 0);
        uint32_t h = 2 * (d->nh / 4);
        d->he[h].origin = d->he[d->he[h].prev].origin;
        CHECK(dcel_validate(d, msg, sizeof msg) == -1);
        dcel_free(d);
    }
}

/* generated foams of many sizes pass */
static void test_generated(void)
{
    for (uint32_t n = 2; n < 300; n += 13) {
        for (int dom = 0; dom < 2; dom++) {
            dcel *d = NULL;
            if (dom == 1 && n < VOR_TORUS_MIN) continue;
            int rc = vor_generate(n, n, (dcel_domain)dom, dom == 0, &d, msg, sizeof msg);
            CHECKF(rc == 0, "vor %u: %s", n, msg);
            if (rc) continue;
            rc = dcel_validate(d, msg, sizeof msg);
            CHECKF(rc == 0, "vor %u dom %d: %s", n, dom, msg);
            dcel_free(d);
            rc = lat_hex(n, (dcel_domain)dom, true, &d, msg, sizeof msg);
            CHECKF(rc == 0, "hex %u: %s", n, msg);
            if (rc) continue;
            rc = dcel_validate(d, msg, sizeof msg);
            CHECKF(rc == 0, "hex %u dom %d: %s", n, dom, msg);
            dcel_free(d);
        }
    }
}

int main(void)
{
    test_alloc();
    test_corruptions();
    test_generated();
    return TEST_DONE();
}
