/* test_voronoi.c -- Voronoi initial conditions: validity, Euler relations, hand-checked
 * small cases, exact detection of degenerate inputs, geometry, determinism, errors. */
#include "test.h"

#include <stdint.h>
#include <string.h>

#include "dcel.h"
#include "model.h"
#include "voronoi.h"

#define M VOR_M

static uint32_t degree(const dcel *g, uint32_t v)
{
    uint32_t h0 = g->vhalf[v], h = h0, k = 0;
    do {
        h = g->he[h ^ 1u].next; /* next outgoing half-edge around v */
        k++;
    } while (h != h0 && k < 10);
    return k;
}

/* Euler relations and degrees by the domain's formulas, independently of dcel_validate. */
static void check_counts(const dcel *g, const char *what)
{
    uint64_t V = g->live_v, E = g->live_e, F = g->live_f, W = 0, sides = 0, corners = 0;
    for (uint32_t h = 0; h < g->nh; h++)
        W += g->he[h].face == DCEL_OUTER;
    for (uint32_t f = 0; f < g->nf; f++) {
        sides += g->sides[f];
        CHECKF(g->sides[f] >= 3, "%s: cell %u has %u sides", what, f, g->sides[f]);
    }
    for (uint32_t v = 0; v < g->nv; v++) {
        uint32_t k = degree(g, v);
        if (k == 2)
            corners++;
        else
            CHECKF(k == 3, "%s: vertex %u has degree %u", what, v, k);
    }
    if (g->domain == DCEL_SQUARE) {
        CHECKF(V - E + F == 1, "%s: V-E+F = %lld", what, (long long)(V - E + F));
        CHECKF(2 * E == 3 * V - 4, "%s: 2E != 3V-4", what);
        CHECKF(sides == 2 * E - W, "%s: sides %llu, 2E-W %llu", what, (unsigned long long)sides,
               (unsigned long long)(2 * E - W));
        CHECKF(corners == 4, "%s: %llu degree-2 vertices", what, (unsigned long long)corners);
    } else {
        CHECKF(V == 2 * F && E == 3 * F, "%s: V=%llu E=%llu F=%llu", what, (unsigned long long)V,
               (unsigned long long)E, (unsigned long long)F);
        CHECKF(sides == 6 * F && W == 0 && corners == 0, "%s: torus sides/walls", what);
    }
}

/* Pictures: square vertices in [0,1]^2 on the walls exactly when flagged, cells counter-
 * clockwise with total area 1; torus cell loops close once shifts are applied. */
static void check_geometry(const dcel *g, const char *what)
{
    uint32_t bad = 0;
    if (g->domain == DCEL_SQUARE) {
        for (uint32_t v = 0; v < g->nv; v++) {
            double x = g->x[v], y = g->y[v];
            bool onwall = x == 0 || x == 1 || y == 0 || y == 1;
            bool inside = x > 0 && x < 1 && y > 0 && y < 1;
            if (g->vwall[v] ? !onwall || x < 0 || x > 1 || y < 0 || y > 1 : !inside) bad++;
        }
        CHECKF(bad == 0, "%s: %u misplaced vertices", what, bad);
        double total = 0;
        uint32_t cw = 0;
        for (uint32_t f = 0; f < g->nf; f++) {
            double a = 0;
            uint32_t h0 = g->fhalf[f], h = h0;
            do {
                uint32_t u = g->he[h].origin, w = g->he[h ^ 1u].origin;
                a += g->x[u] * g->y[w] - g->x[w] * g->y[u];
                h = g->he[h].next;
            } while (h != h0);
            cw += a <= 0;
            total += a / 2;
        }
        CHECKF(cw == 0, "%s: %u cells not counter-clockwise", what, cw);
        CHECK_NEAR(total, 1.0, 1e-9);
    } else {
        CHECK(g->shift_x && g->shift_y);
        uint32_t open = 0, far = 0, cw = 0;
        double total = 0;
        for (uint32_t f = 0; f < g->nf; f++) {
            int sx = 0, sy = 0;
            double a = 0, px = 0, py = 0; /* signed area of the unwrapped polygon */
            uint32_t h0 = g->fhalf[f], h = h0;
            do {
                uint32_t u = g->he[h].origin, w = g->he[h ^ 1u].origin;
                double dx = g->x[w] + g->shift_x[h] - g->x[u];
                double dy = g->y[w] + g->shift_y[h] - g->y[u];
                if (g->nf >= 100 && dx * dx + dy * dy > 0.25) far++;
                a += px * dy - py * dx;
                px += dx, py += dy;
                sx += g->shift_x[h];
                sy += g->shift_y[h];
                h = g->he[h].next;
            } while (h != h0);
            /* the loop closes (total shift zero) and runs counter-clockwise */
            if (sx != 0 || sy != 0) open++;
            if (a <= 0) cw++;
            total += a / 2;
        }
        CHECKF(cw == 0, "%s: %u cells not counter-clockwise", what, cw);
        CHECK_NEAR(total, 1.0, 1e-9);
        CHECKF(open == 0, "%s: %u cell loops do not close", what, open);
        CHECKF(far == 0, "%s: %u long edges", what, far);
    }
}

static void check_one(uint32_t n, uint64_t seed, dcel_domain dom, bool geometry)
{
    char what[96], msg[256];
    snprintf(what, sizeof what, "%s n=%u seed=%llu", dom == DCEL_TORUS ? "torus" : "square", n,
             (unsigned long long)seed);
    dcel *g = NULL;
    int r = vor_generate(n, seed, dom, geometry, &g, msg, sizeof msg);
    CHECKF(r == MODEL_OK, "%s: %s", what, msg);
    if (r) return;
    CHECKF(g->live_f == n && g->domain == dom, "%s: %u cells", what, g->live_f);
    CHECKF(dcel_validate(g, msg, sizeof msg) == 0, "%s: %s", what, msg);
    check_counts(g, what);
    CHECK(geometry == (g->x != NULL));
    if (geometry) check_geometry(g, what);
    dcel_free(g);
}

static dcel *from_sites(const int32_t *x, const int32_t *y, uint32_t n, dcel_domain dom, int want)
{
    char msg[256];
    dcel *g = NULL;
    int r = vor_from_sites(x, y, n, dom, true, &g, msg, sizeof msg);
    CHECKF(r == want, "vor_from_sites(n=%u, site 0 at %d,%d): %d (want %d): %s", n, x[0], y[0], r,
           want, r ? msg : "");
    if (r) CHECK(g == NULL);
    if (g) {
        CHECKF(dcel_validate(g, msg, sizeof msg) == 0, "%s", msg);
        check_counts(g, "from_sites");
        check_geometry(g, "from_sites");
    }
    return g;
}

static void test_hand(void)
{
    char msg[256];
    dcel *g;
    /* N = 1: the square itself */
    CHECK(vor_generate(1, 3, DCEL_SQUARE, true, &g, msg, sizeof msg) == MODEL_OK);
    CHECK(g->live_f == 1 && g->live_v == 4 && g->live_e == 4 && g->sides[0] == 4);
    dcel_free(g);
    /* N = 2: one edge from wall to wall; 8 sides in all (4+4 or 3+5) */
    for (uint64_t seed = 0; seed < 50; seed++) {
        CHECK(vor_generate(2, seed, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_OK);
        CHECK(g->live_v == 6 && g->live_e == 7);
        CHECK(g->sides[0] + g->sides[1] == 8 && g->sides[0] >= 3 && g->sides[1] >= 3);
        dcel_free(g);
    }
    /* three sites in a row: three rectangles; walls cut at x = 1/3, 2/3 */
    int32_t x3[3] = {M / 6, M / 2, 5 * (M / 6)}, y3[3] = {M / 2, M / 2, M / 2};
    g = from_sites(x3, y3, 3, DCEL_SQUARE, MODEL_OK);
    if (g) {
        CHECK(g->live_v == 8 && g->live_e == 10);
        for (uint32_t f = 0; f < 3; f++)
            CHECK(g->sides[f] == 4);
        uint32_t near13 = 0;
        for (uint32_t v = 0; v < g->nv; v++)
            near13 += fabs(g->x[v] - 1.0 / 3) < 1e-6 || fabs(g->x[v] - 2.0 / 3) < 1e-6;
        CHECK(near13 == 4);
        dcel_free(g);
    }
    /* a 3 x 2 grid of sites: each 2 x 2 block is cocircular, giving two degree-4 vertices */
    int32_t xg[6] = {M / 6, M / 2, 5 * (M / 6), M / 6, M / 2, 5 * (M / 6)};
    int32_t yg[6] = {M / 4, M / 4, M / 4, 3 * (M / 4), 3 * (M / 4), 3 * (M / 4)};
    g = from_sites(xg, yg, 6, DCEL_SQUARE, MODEL_ENUMERIC); /* two degree-4 vertices */
    /* shift the middle column up: the degree-4 vertices split into pairs of degree 3 */
    int32_t yb[6] = {M / 4, M / 4 + 1000, M / 4, 3 * (M / 4), 3 * (M / 4) + 1000, 3 * (M / 4)};
    g = from_sites(xg, yb, 6, DCEL_SQUARE, MODEL_OK);
    if (g) {
        CHECK(g->live_f == 6 && g->live_v == 4 + 6 + 4); /* corners, wall points, interior */
        dcel_free(g);
    }
    /* a bisector through two corners: (a,b), (b,a) are symmetric about y = x */
    int32_t xc[2] = {M / 3, M / 2}, yc[2] = {M / 2, M / 3};
    from_sites(xc, yc, 2, DCEL_SQUARE, MODEL_ENUMERIC);
    /* a Voronoi vertex exactly on the bottom wall: centre (M/2, 0), radius 5k */
    int32_t k = M / 64, xo_dummy[3] = {M / 2, M / 2, M / 2};
    int32_t xw[3] = {M / 2 - 3 * k, M / 2 + 3 * k, M / 2}, yw[3] = {4 * k, 4 * k, 5 * k};
    from_sites(xw, yw, 3, DCEL_SQUARE, MODEL_ENUMERIC);
    yw[2] = 5 * k + 1; /* now the vertex is just inside: valid */
    g = from_sites(xw, yw, 3, DCEL_SQUARE, MODEL_OK);
    dcel_free(g);
    /* a corner cell cut off by one edge: a 3-gon */
    int32_t xt[2] = {M / 100, M / 2}, yt[2] = {M / 100, M / 2 + 12345};
    g = from_sites(xt, yt, 2, DCEL_SQUARE, MODEL_OK);
    if (g) {
        CHECK(g->sides[0] == 3 && g->sides[1] == 5);
        dcel_free(g);
    }
    /* a bisector on a wall line is degenerate */
    int32_t yo2[3] = {M / 4, 3 * (M / 4), -M / 4};
    from_sites(xo_dummy, yo2, 3, DCEL_SQUARE, MODEL_ENUMERIC);
    /* sites outside the square whose cells do not reach it get no face */
    int32_t xo[3] = {M / 2, M / 2, M / 2}, yo[3] = {M / 5, 3 * (M / 4), -M / 4};
    g = from_sites(xo, yo, 3, DCEL_SQUARE, MODEL_OK);
    if (g) {
        CHECK(g->live_f == 2 && g->sides[0] == 4 && g->sides[1] == 4);
        dcel_free(g);
    }
    /* duplicates and out-of-range sites are refused */
    int32_t xd[2] = {5, 5}, yd[2] = {7, 7};
    from_sites(xd, yd, 2, DCEL_SQUARE, MODEL_EINVAL);
    int32_t xr[1] = {2 * M};
    from_sites(xr, yd, 1, DCEL_SQUARE, MODEL_EINVAL);
    from_sites(xd, yd, 2, DCEL_TORUS, MODEL_EINVAL);
}

static void test_errors(void)
{
    char msg[256];
    dcel *g = (dcel *)&g;
    CHECK(vor_generate(0, 1, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_EINVAL);
    CHECK(g == NULL && strlen(msg) > 0);
    g = (dcel *)&g;
    CHECK(vor_generate(VOR_CELLS_MAX + 1, 1, DCEL_SQUARE, false, &g, msg, sizeof msg) ==
          MODEL_ELIMIT);
    CHECK(g == NULL);
    CHECK(vor_generate(10, RNG_SEED_MAX + 1, DCEL_SQUARE, false, &g, msg, sizeof msg) ==
          MODEL_EINVAL);
    CHECK(vor_generate(VOR_TORUS_MIN - 1, 1, DCEL_TORUS, false, &g, msg, sizeof msg) ==
          MODEL_EINVAL);
    CHECK(g == NULL);
    /* msg may be NULL */
    CHECK(vor_generate(0, 1, DCEL_SQUARE, false, &g, NULL, 0) == MODEL_EINVAL);
}

static bool same(const dcel *a, const dcel *b)
{
    return a->nv == b->nv && a->nh == b->nh && a->nf == b->nf &&
           !memcmp(a->he, b->he, a->nh * sizeof *a->he) && !memcmp(a->sides, b->sides, a->nf * 4);
}

static void test_determinism(void)
{
    char msg[256];
    for (int dom = 0; dom < 2; dom++) {
        dcel *a, *b, *c;
        CHECK(vor_generate(5000, 7, (dcel_domain)dom, false, &a, msg, sizeof msg) == 0);
        CHECK(vor_generate(5000, 7, (dcel_domain)dom, false, &b, msg, sizeof msg) == 0);
        CHECK(vor_generate(5000, 8, (dcel_domain)dom, false, &c, msg, sizeof msg) == 0);
        CHECK(same(a, b));
        CHECK(!same(a, c));
        /* spatial layout: the two faces of an edge are mostly close in numbering */
        uint64_t close = 0, interior = 0;
        for (uint32_t h = 0; h < a->nh; h += 2) {
            uint32_t f = a->he[h].face, g2 = a->he[h + 1].face;
            if (f == DCEL_OUTER || g2 == DCEL_OUTER) continue;
            interior++;
            close += (f > g2 ? f - g2 : g2 - f) < 500;
        }
        CHECKF(close > interior * 3 / 4, "only %llu of %llu edges local", (unsigned long long)close,
               (unsigned long long)interior);
        dcel_free(a);
        dcel_free(b);
        dcel_free(c);
    }
}

static void test_histogram(void)
{
    char msg[256];
    uint64_t counts[16], over;
    CHECK(vor_histogram(3000, 11, DCEL_SQUARE, counts, 16, &over, msg, sizeof msg) == MODEL_OK);
    dcel *g;
    CHECK(vor_generate(3000, 11, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_OK);
    uint64_t want[16] = {0}, wover = 0, tot = over;
    for (uint32_t f = 0; f < g->nf; f++) {
        if (g->sides[f] < 16)
            want[g->sides[f]]++;
        else
            wover++;
    }
    for (int k = 0; k < 16; k++) {
        CHECK(counts[k] == want[k]);
        tot += counts[k];
    }
    CHECK(over == wover && tot == 3000 && counts[0] + counts[1] + counts[2] == 0);
    dcel_free(g);
    /* a small maxsides puts the rest in over */
    CHECK(vor_histogram(3000, 11, DCEL_SQUARE, counts, 6, &over, msg, sizeof msg) == MODEL_OK);
    CHECK(over == 3000 - counts[3] - counts[4] - counts[5]);
    CHECK(vor_histogram(0, 11, DCEL_SQUARE, counts, 6, &over, msg, sizeof msg) == MODEL_EINVAL);
    /* the torus: no walls, so the mean side number is 6 exactly (Euler), which the square's
     * clipped cells break */
    uint64_t sides = 0, cells = 0;
    CHECK(vor_histogram(3000, 11, DCEL_TORUS, counts, 16, &over, msg, sizeof msg) == MODEL_OK);
    for (uint64_t k = 0; k < 16; k++)
        sides += k * counts[k], cells += counts[k];
    CHECKF(over == 0 && cells == 3000 && sides == 6 * cells, "torus: %llu cells, %llu sides",
           (unsigned long long)cells, (unsigned long long)sides);
    CHECK(vor_histogram(3000, 11, DCEL_SQUARE, counts, 16, &over, msg, sizeof msg) == MODEL_OK);
    sides = 0;
    for (uint64_t k = 0; k < 16; k++)
        sides += k * counts[k];
    CHECK(over == 0 && sides < 6 * 3000);
}

/* Coarse grids: coincident sites (redrawn), cocircular quadruples, vertices on walls and
 * bisectors through corners are frequent. Every success must be a valid foam with all its
 * sites; every failure must be the documented MODEL_ENUMERIC. */
static void test_coarse(void)
{
    char msg[256];
    uint32_t ok = 0, degenerate = 0, other = 0;
    for (int bits = 2; bits <= 5; bits++)
        for (uint32_t n = 1; n <= 24 && n <= (1u << (2 * bits)) / 4; n++)
            for (uint64_t seed = 0; seed < 40; seed++)
                for (int dom = 0; dom < 2; dom++) {
                    if (dom == DCEL_TORUS && n < VOR_TORUS_MIN) continue;
                    rng *r = rng_alloc(seed);
                    dcel *g = NULL;
                    int rc = vor_generate_grid(n, r, (dcel_domain)dom, bits, seed % 2, &g, msg,
                                               sizeof msg);
                    rng_free(r);
                    if (rc == MODEL_OK) {
                        ok++;
                        CHECKF(dcel_validate(g, msg, sizeof msg) == 0, "bits=%d n=%u: %s", bits, n,
                               msg);
                        CHECK(g->live_f == n);
                        check_counts(g, "coarse");
                        if (g->x) check_geometry(g, "coarse");
                    } else if (rc == MODEL_ENUMERIC) {
                        degenerate++;
                        CHECK(g == NULL);
                    } else {
                        other++;
                    }
                    dcel_free(g);
                }
    printf("coarse grids: %u valid, %u degenerate after retries\n", ok, degenerate);
    CHECK(other == 0);
    CHECK(ok > 1000 && degenerate > 10); /* both paths are exercised */
    rng *r = rng_alloc(1);
    dcel *g;
    CHECK(vor_generate_grid(5, r, DCEL_SQUARE, 1, false, &g, msg, sizeof msg) == MODEL_EINVAL);
    rng_free(r);
}

int main(void)
{
    test_coarse();
    test_hand();
    test_errors();
    for (uint32_t n = 1; n <= 10; n++)
        for (uint64_t seed = 0; seed < 200; seed++)
            check_one(n, seed, DCEL_SQUARE, seed % 2);
    for (uint32_t n = VOR_TORUS_MIN; n <= 40; n++)
        for (uint64_t seed = 0; seed < 20; seed++)
            check_one(n, seed, DCEL_TORUS, seed % 2);
    for (uint64_t seed = 0; seed < 50; seed++) {
        check_one(100, seed, DCEL_SQUARE, seed % 2);
        check_one(100, seed, DCEL_TORUS, seed % 2);
    }
    for (uint64_t seed = 0; seed < 3; seed++) {
        check_one(10000, seed, DCEL_SQUARE, true);
        check_one(10000, seed, DCEL_TORUS, true);
    }
    check_one(100000, 1, DCEL_SQUARE, true);
    check_one(100000, 1, DCEL_TORUS, true);
    test_determinism();
    test_histogram();
    return TEST_DONE();
}
