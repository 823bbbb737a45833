/* test_voronoi_law.c -- n-gon frequencies of the initial Voronoi diagrams against the
 * Poisson-Voronoi law (docs/models.md §4), on the torus (no boundary) and, excluding the cells
 * that touch a wall, in the square. Fixed seeds.
 *
 * Tolerance: a frequency from F cells has standard deviation sqrt(p(1-p)/F) (measured over
 * 30 seeds at 1e5 torus sites, the spread is 0.9-1.2 times this binomial value), so we
 * allow 4 of those, times 1.3 for the cell correlations, plus 0.0005 because the reference
 * values are rounded to three decimals. The kinetic model's table of the law (pvlaw.c, 2x10^9
 * torus cells) is held exactly to the torus's mean of 6 sides, its standard errors to within
 * 0.7-1.3 of the binomial value, its p_n to those decimals within 0.0005 plus 4 of its
 * standard errors, and to the torus diagrams here with the binomial allowance plus 4 of them. */
#include "test.h"

#include <stdint.h>

#include "dcel.h"
#include "model.h"
#include "pvlaw.h"
#include "voronoi.h"

static const double pv[11] = {0, 0, 0, .011, .107, .259, .295, .199, .090, .030, .007};

/* Add the side counts of g's cells (only those off the walls if interior) to c. */
static uint64_t tally(const dcel *g, bool interior, uint64_t c[16])
{
    uint64_t F = 0;
    for (uint32_t f = 0; f < g->nf; f++) {
        if (interior) {
            uint32_t h0 = g->fhalf[f], h = h0;
            bool wall = false;
            do {
                wall |= g->vwall[g->he[h].origin] != 0;
                h = g->he[h].next;
            } while (h != h0);
            if (wall) continue;
        }
        c[g->sides[f] < 15 ? g->sides[f] : 15]++;
        F++;
    }
    return F;
}

/* 4 binomial standard deviations of a frequency p from F cells, times 1.3 (see above) */
static double spread(double p, uint64_t F)
{
    return 4 * 1.3 * sqrt(p * (1 - p) / (double)F);
}

static void compare(const uint64_t c[16], uint64_t F, const char *what)
{
    printf("%s: %llu cells\n", what, (unsigned long long)F);
    for (int k = 3; k <= 10; k++) {
        double p = (double)c[k] / (double)F, q = pv[k];
        double tol = spread(q, F) + 0.0005;
        printf("  p%-2d %.5f  law %.3f  tol %.5f\n", k, p, q, tol);
        CHECKF(fabs(p - q) <= tol, "%s: p%d = %.5f vs %.3f (tol %.5f)", what, k, p, q, tol);
    }
}

/* pvlaw.c's table: against the three decimals, and against the torus counts c of F cells. */
static void check_table(const uint64_t c[16], uint64_t F)
{
    double law[32], sum = 0;
    pv_law(law, 32);
    CHECK(pv_law_max() >= 15 && pv_law_max() < 32);
    for (size_t k = 3; k <= pv_law_max(); k++) {
        CHECKF(law[k] > 0 && pv_law_se(k) > 0 && pv_law_se(k) < 2e-5, "p%zu %g se %g", k, law[k],
               pv_law_se(k));
        sum += law[k];
    }
    CHECK_NEAR(sum, 1, 1e-14);
    /* the table's cells are torus cells: their mean side number is 6 exactly (Euler), an exact
     * check of the counts (a cell moved from one side number to another breaks it) */
    CHECKF(pv_law_sides() == 6 * pv_law_cells(), "sides %llu, cells %llu",
           (unsigned long long)pv_law_sides(), (unsigned long long)pv_law_cells());
    for (int k = 3; k <= 10; k++) {
        /* one diagram's frequencies spread about as binomial ones (0.9-1.2 times, above), so
         * the standard error over the table's cells is near the binomial value */
        double se = pv_law_se((size_t)k), bin = sqrt(law[k] * (1 - law[k]) / pv_law_cells());
        CHECKF(se > 0.7 * bin && se < 1.3 * bin, "p%d: se %.3g, binomial %.3g", k, se, bin);
    }
    for (int k = 3; k <= 10; k++) {
        double se = pv_law_se((size_t)k), p = (double)c[k] / (double)F;
        printf("  table p%-2d %.7f (se %.1e)  decimals %.3f  torus %.5f\n", k, law[k], se, pv[k],
               p);
        CHECKF(fabs(law[k] - pv[k]) <= 0.0005 + 4 * se, "table p%d = %.7f vs %.3f", k, law[k],
               pv[k]);
        CHECKF(fabs(law[k] - p) <= spread(law[k], F) + 4 * se, "table p%d = %.7f vs torus %.5f", k,
               law[k], p);
    }
}

int main(void)
{
    char msg[256];
    uint64_t c[16] = {0}, F = 0, sides = 0;
    for (uint64_t seed = 1; seed <= 2; seed++) {
        dcel *g;
        int r = vor_generate(100000, seed, DCEL_TORUS, false, &g, msg, sizeof msg);
        CHECKF(r == MODEL_OK, "%s", msg);
        if (r) return TEST_DONE();
        F += tally(g, false, c);
        for (uint32_t f = 0; f < g->nf; f++)
            sides += g->sides[f];
        dcel_free(g);
    }
    CHECK(sides == 6 * F); /* mean exactly 6 on the torus */
    CHECK(c[0] + c[1] + c[2] == 0);
    compare(c, F, "torus, 2 x 1e5 sites");
    check_table(c, F);

    uint64_t ci[16] = {0}, ca[16] = {0};
    dcel *g;
    CHECK(vor_generate(100000, 3, DCEL_SQUARE, false, &g, msg, sizeof msg) == MODEL_OK);
    uint64_t Fi = tally(g, true, ci), Fa = tally(g, false, ca);
    compare(ci, Fi, "square, 1e5 sites, cells off the walls");
    /* the wall cells are what biases the square: by Euler, sum |f| = 6F + 2 - W exactly */
    uint64_t si = 0, sa = 0, W = 0;
    for (int k = 3; k < 15; k++) {
        si += k * ci[k];
        sa += k * ca[k];
    }
    CHECK(ca[15] == 0);
    for (uint32_t h = 0; h < g->nh; h++)
        W += g->he[h].face == DCEL_OUTER;
    printf("mean sides: off the walls %.4f, all %.4f (W = %llu)\n", (double)si / Fi,
           (double)sa / Fa, (unsigned long long)W);
    CHECK(sa == 6 * Fa + 2 - W);
    CHECK((double)si / Fi > (double)sa / Fa && fabs((double)si / Fi - 6) < 0.03);
    dcel_free(g);
    return TEST_DONE();
}
