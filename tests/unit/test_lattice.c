/* test_lattice.c -- honeycomb initial conditions: validity, side counts, the perfect torus
 * honeycomb, wall cuts away from vertices, geometry. */
#include "test.h"

#include <stdint.h>
#include <string.h>

#include "dcel.h"
#include "lattice.h"
#include "model.h"

static void check_square(uint32_t n)
{
    char msg[256];
    dcel *g = NULL;
    int r = lat_hex(n, DCEL_SQUARE, true, &g, msg, sizeof msg);
    CHECKF(r == MODEL_OK, "hex square n=%u: %s", n, msg);
    if (r) return;
    CHECKF(dcel_validate(g, msg, sizeof msg) == 0, "hex square n=%u: %s", n, msg);
    uint64_t V = g->live_v, E = g->live_e, F = g->live_f, hist[16] = {0};
    CHECK(V - E + F == 1 && 2 * E == 3 * V - 4);
    for (uint32_t f = 0; f < g->nf; f++)
        hist[g->sides[f] < 15 ? g->sides[f] : 15]++;
    /* boundary cells are 4- and 5-gons, the rest 6-gons */
    CHECKF(hist[3] == 0 && hist[4] + hist[5] + hist[6] == F, "hex square n=%u: sides", n);
    if (n >= 100) {
        /* shapes come in steps of about 2/sqrt(n) in relative count */
        double tol = 1.2 / sqrt((double)n) + 0.01;
        CHECKF(fabs((double)F / n - 1) < tol, "hex square n=%u: %llu cells", n,
               (unsigned long long)F);
        /* boundary cells: about the perimeter in cells */
        CHECKF((double)(hist[4] + hist[5]) < 6.0 * sqrt((double)n), "n=%u", n);
    }
    /* no short edges: every edge at least a fifth of the mean length; corners exact */
    double sum = 0, mn = 1e9;
    for (uint32_t h = 0; h < g->nh; h += 2) {
        uint32_t u = g->he[h].origin, w = g->he[h + 1].origin;
        double l = hypot(g->x[w] - g->x[u], g->y[w] - g->y[u]);
        sum += l;
        mn = l < mn ? l : mn;
    }
    CHECKF(mn > 0.2 * sum / (g->nh / 2), "hex square n=%u: shortest edge %.3g, mean %.3g", n, mn,
           sum / (g->nh / 2));
    uint32_t corners = 0;
    for (uint32_t v = 0; v < g->nv; v++)
        corners += (g->x[v] == 0 || g->x[v] == 1) && (g->y[v] == 0 || g->y[v] == 1);
    CHECK(corners == 4);
    dcel_free(g);
}

static void check_torus(uint32_t n)
{
    char msg[256];
    dcel *g = NULL;
    int r = lat_hex(n, DCEL_TORUS, n % 2 == 0, &g, msg, sizeof msg);
    CHECKF(r == MODEL_OK, "hex torus n=%u: %s", n, msg);
    if (r) return;
    CHECKF(dcel_validate(g, msg, sizeof msg) == 0, "hex torus n=%u: %s", n, msg);
    uint32_t R, C, not6 = 0;
    lat_hex_shape(n, DCEL_TORUS, &R, &C);
    CHECK(R % 2 == 0 && R >= 4 && C >= 4);
    CHECKF(g->live_f == R * C, "hex torus n=%u: %u cells, shape %ux%u", n, g->live_f, R, C);
    CHECK(g->live_v == 2 * g->live_f && g->live_e == 3 * g->live_f);
    for (uint32_t f = 0; f < g->nf; f++)
        not6 += g->sides[f] != 6;
    CHECKF(not6 == 0, "hex torus n=%u: %u cells not 6-gons", n, not6);
    if (n >= 100)
        CHECKF(fabs((double)g->live_f / n - 1) < 2.0 / sqrt((double)n) + 0.01,
               "hex torus n=%u: %u cells", n, g->live_f);
    if (g->x) { /* equal edges up to the stretch: lengths within 25% of each other */
        double mn = 1e9, mx = 0;
        for (uint32_t h = 0; h < g->nh; h++) {
            uint32_t u = g->he[h].origin, w = g->he[h ^ 1u].origin;
            double l = hypot(g->x[w] + g->shift_x[h] - g->x[u], g->y[w] + g->shift_y[h] - g->y[u]);
            mn = l < mn ? l : mn;
            mx = l > mx ? l : mx;
        }
        CHECKF(mx < (n >= 100 ? 1.1 : 1.5) * mn, "hex torus n=%u: edge lengths %.4g..%.4g", n, mn,
               mx);
    }
    dcel_free(g);
}

int main(void)
{
    for (uint32_t n = 1; n <= 60; n++)
        check_square(n);
    uint32_t sizes[] = {100, 250, 1000, 2500, 10000, 100000};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        check_square(sizes[i]);
        check_torus(sizes[i]);
    }
    for (uint32_t n = 1; n <= 60; n++)
        check_torus(n);
    /* the paper's ~2500-cell hexagonal start */
    dcel *g;
    char msg[256];
    CHECK(lat_hex(2500, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_OK);
    CHECK(g->x == NULL && g->live_f > 2400 && g->live_f < 2700);
    dcel_free(g);
    g = (dcel *)&g;
    CHECK(lat_hex(0, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_EINVAL && g == NULL);
    CHECK(lat_hex(LAT_CELLS_MAX + 1, DCEL_TORUS, false, &g, msg, sizeof msg) == MODEL_ELIMIT);
    return TEST_DONE();
}
