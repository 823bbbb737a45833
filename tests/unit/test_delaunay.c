/* test_delaunay.c -- exact predicates and the incremental Delaunay triangulation. */
#include "test.h"

#include <stdint.h>
#include <string.h>

#include "delaunay.h"
#include "hilbert.h"
#include "rng.h"

#define S (1 << 27)

/* Everything a triangulation of n points (plus the 4 far corners) must satisfy. */
static void check_tri(const del *d, uint32_t n, const char *what)
{
    uint32_t nh = 3 * d->nt, bad_orient = 0, bad_opp = 0, bad_delaunay = 0, hull = 0;
    CHECKF(d->nt == 2 + 2 * n, "%s: %u triangles for %u points", what, d->nt, n);
    for (uint32_t t = 0; t < d->nt; t++)
        if (del_orient(d, d->v[3 * t], d->v[3 * t + 1], d->v[3 * t + 2]) <= 0) bad_orient++;
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t o = d->opp[h];
        if (o == DEL_NONE) {
            hull++;
            continue;
        }
        if (d->opp[o] != h || d->v[o] != d->v[del_nxt(h)] || d->v[del_nxt(o)] != d->v[h]) bad_opp++;
        /* locally Delaunay: the apex across each edge is not inside the circle */
        if (del_incircle(d, d->v[h], d->v[del_nxt(h)], d->v[del_prv(h)], d->v[del_prv(o)]) > 0)
            bad_delaunay++;
    }
    CHECKF(bad_orient == 0, "%s: %u clockwise triangles", what, bad_orient);
    CHECKF(bad_opp == 0, "%s: %u bad opposite links", what, bad_opp);
    CHECKF(bad_delaunay == 0, "%s: %u non-Delaunay edges", what, bad_delaunay);
    CHECKF(hull == 4, "%s: %u hull edges", what, hull);
    /* every point is a vertex */
    uint32_t *vh = malloc((size_t)d->npts * sizeof *vh), missing = 0;
    del_vertex_edges(d, vh);
    for (uint32_t i = 0; i < d->npts; i++)
        missing += vh[i] == DEL_NONE;
    CHECKF(missing == 0, "%s: %u points missing", what, missing);
    free(vh);
}

static void test_predicates(void)
{
    int32_t x[5] = {0, 10, 0, 10, 3}, y[5] = {0, 0, 10, 10, 3};
    del d = {0};
    CHECK(del_init(&d, x, y, 5, -S, S) == 0); /* the corners are not used here */
    CHECK(del_orient(&d, 0, 1, 2) > 0);
    CHECK(del_orient(&d, 0, 2, 1) < 0);
    CHECK(del_orient(&d, 0, 1, 0) == 0);
    CHECK(del_incircle(&d, 0, 1, 2, 4) > 0);  /* (3,3) inside the circle of the corner */
    CHECK(del_incircle(&d, 0, 1, 2, 3) == 0); /* the square's four corners are cocircular */
    CHECK(del_incircle_sign(&d, 0, 1, 2, 3) == 0);
    del_free(&d);
    /* the filter agrees with the exact sign, including on and near circles at full range */
    rng *r = rng_alloc(5);
    uint32_t disagree = 0, zeros = 0;
    int32_t px[4], py[4];
    for (int it = 0; it < 20000; it++) {
        int64_t cx = (int64_t)rng_below(r, S) - S / 2, cy = (int64_t)rng_below(r, S) - S / 2;
        int64_t a = (int64_t)rng_below(r, 1u << 20) + 1, b = (int64_t)rng_below(r, 1u << 20) + 1;
        /* (cx +- a, cy +- b) are cocircular; jitter the fourth by -1, 0 or 1 */
        px[0] = (int32_t)(cx + a), py[0] = (int32_t)(cy + b);
        px[1] = (int32_t)(cx - a), py[1] = (int32_t)(cy + b);
        px[2] = (int32_t)(cx - a), py[2] = (int32_t)(cy - b);
        px[3] = (int32_t)(cx + a), py[3] = (int32_t)(cy - b + (int64_t)rng_below(r, 3) - 1);
        CHECK(del_init(&d, px, py, 4, -3 * S, 4 * S) == 0);
        del_i128 e = del_incircle(&d, 0, 1, 2, 3);
        int s = (e > 0) - (e < 0);
        zeros += s == 0;
        disagree += s != del_incircle_sign(&d, 0, 1, 2, 3);
        del_free(&d);
    }
    CHECKF(disagree == 0, "%u filter disagreements", disagree);
    CHECK(zeros > 5000 && zeros < 9000); /* about a third exactly cocircular */
    rng_free(r);
}

static void test_random(uint32_t n, uint64_t seed)
{
    rng *r = rng_alloc(seed);
    int32_t *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (uint32_t i = 0; i < n; i++) {
        x[i] = (int32_t)rng_below(r, S);
        y[i] = (int32_t)rng_below(r, S);
    }
    del d;
    CHECK(del_init(&d, x, y, n, -3 * S, 4 * S) == 0);
    for (uint32_t i = 0; i < n; i++)
        CHECK(del_insert(&d, i) == 0);
    char what[64];
    snprintf(what, sizeof what, "random n=%u seed=%llu", n, (unsigned long long)seed);
    check_tri(&d, n, what);
    del_free(&d);
    free(x);
    free(y);
    rng_free(r);
}

/* A full integer grid: collinear rows and columns, cocircular squares, points on the
 * initial diagonal. */
static void test_grid(uint32_t k)
{
    uint32_t n = k * k;
    int32_t *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (uint32_t i = 0; i < n; i++) {
        x[i] = (int32_t)(i % k) * 1000;
        y[i] = (int32_t)(i / k) * 1000;
    }
    del d;
    CHECK(del_init(&d, x, y, n, -3 * S, 4 * S) == 0);
    for (uint32_t i = 0; i < n; i++)
        CHECK(del_insert(&d, i) == 0);
    check_tri(&d, n, "grid");
    del_free(&d);
    free(x);
    free(y);
}

static void test_duplicates(void)
{
    int32_t x[3] = {5, 100, 5}, y[3] = {5, 7, 5};
    del d;
    CHECK(del_init(&d, x, y, 3, -3 * S, 4 * S) == 0);
    CHECK(del_insert(&d, 0) == 0);
    CHECK(del_insert(&d, 1) == 0);
    CHECK(del_insert(&d, 2) == 1); /* coincides with point 0: refused, nothing changed */
    CHECK(d.nt == 6);
    del_free(&d);
}

/* The Hilbert index is a bijection whose consecutive cells are grid neighbours, starting
 * at (0,0) and ending at (2^k - 1, 0); hil_sort orders points by it. */
static void test_hilbert(void)
{
    for (int order = 1; order <= 6; order++) {
        uint32_t side = 1u << order, cells = side * side;
        uint32_t *cx = malloc(cells * sizeof *cx), *cy = malloc(cells * sizeof *cy);
        uint32_t bad = 0, seen = 0;
        for (uint32_t i = 0; i < cells; i++)
            cx[i] = UINT32_MAX;
        for (uint32_t x = 0; x < side; x++)
            for (uint32_t y = 0; y < side; y++) {
                uint32_t d = hil_index(x, y, order);
                if (d >= cells || cx[d] != UINT32_MAX) {
                    bad++;
                    continue;
                }
                cx[d] = x, cy[d] = y;
                seen++;
            }
        for (uint32_t d = 1; d < seen; d++) {
            uint32_t dx = cx[d] > cx[d - 1] ? cx[d] - cx[d - 1] : cx[d - 1] - cx[d];
            uint32_t dy = cy[d] > cy[d - 1] ? cy[d] - cy[d - 1] : cy[d - 1] - cy[d];
            bad += dx + dy != 1;
        }
        CHECKF(bad == 0 && seen == cells, "order %d: %u bad", order, bad);
        CHECK(cx[0] == 0 && cy[0] == 0 && cx[cells - 1] == side - 1 && cy[cells - 1] == 0);
        free(cx);
        free(cy);
    }
    CHECK(hil_index(65535, 0, 16) == 0xffffffffu);
    /* sorting: keys ascending, perm a permutation */
    enum { N = 5000 };
    int32_t x[N], y[N];
    uint32_t perm[N], keys[N], hit[N] = {0}, unsorted = 0, missing = 0;
    rng *r = rng_alloc(9);
    for (int i = 0; i < N; i++) {
        x[i] = (int32_t)rng_below(r, 1000) - 500;
        y[i] = (int32_t)rng_below(r, 1000) - 500;
    }
    rng_free(r);
    CHECK(hil_sort(x, y, N, -500, 500, perm, keys) == 0);
    for (int i = 0; i < N; i++) {
        hit[perm[i]]++;
        if (i && keys[i] < keys[i - 1]) unsorted++;
    }
    for (int i = 0; i < N; i++)
        missing += hit[i] != 1;
    CHECK(unsorted == 0 && missing == 0);
}

int main(void)
{
    test_hilbert();
    test_predicates();
    for (uint32_t n = 1; n <= 12; n++)
        for (uint64_t seed = 0; seed < 20; seed++)
            test_random(n, seed);
    test_random(1000, 1);
    test_random(100000, 2);
    test_grid(2);
    test_grid(7);
    test_grid(40);
    test_duplicates();
    return TEST_DONE();
}
