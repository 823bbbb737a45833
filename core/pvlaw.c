/* pvlaw.c -- the Poisson-Voronoi n-gon law of the infinite plane (pvlaw.h): the side counts of
 * 2000 Voronoi diagrams of 10^6 uniform sites on the flat torus, seeds 1..2000, 2x10^9 cells
 * in all, none with more than 17 sides, as `build/bench_voronoi_law 2000 1000000 1 2`
 * (tests/bench/bench_voronoi_law.c) prints them. mu2 = sum (n - 6)^2 p_n = 1.780785 +- 5.8e-5.
 * The standard errors come from the spread between the diagrams: the spread of one diagram's
 * p_6 is 4.5e-4, the binomial value at 10^6 cells, so the cells of a diagram are close to
 * independent draws. tests/stats/test_voronoi_law.c holds the table against the three
 * decimals of docs/models.md §4 and against fresh diagrams. */
#include "pvlaw.h"

#include <assert.h>
#include <stdint.h>

#define PV_LAW_CELLS 2000000000ull /* cells counted */
#define PV_LAW_TOP 17              /* most sides drawn */

/* cells with n sides, n = PV_LAW_MIN .. PV_LAW_TOP */
static const uint64_t pv_count[PV_LAW_TOP - PV_LAW_MIN + 1] = {
    22482596, 213683633, 518890183, 589475102, 397505488, 180250347, 59302768, 14892866,
    2964045,  480598,    64381,     7202,      721,       68,        2,
};

/* their standard errors as fractions */
static const double pv_se[PV_LAW_TOP - PV_LAW_MIN + 1] = {
    2.27e-06, 5.88e-06, 8.75e-06, 1.01e-05, 8.21e-06, 5.61e-06, 3.49e-06, 1.82e-06,
    8.76e-07, 3.46e-07, 1.32e-07, 4.28e-08, 1.36e-08, 4.11e-09, 7.07e-10,
};

void pv_law(double *u, size_t len)
{
    assert(len > PV_LAW_TOP);
    for (size_t n = 0; n < PV_LAW_MIN && n < len; n++)
        u[n] = 0;
    for (size_t n = PV_LAW_MIN; n <= PV_LAW_TOP && n < len; n++)
        u[n] = (double)pv_count[n - PV_LAW_MIN] / (double)PV_LAW_CELLS;
}

size_t pv_law_max(void)
{
    return PV_LAW_TOP;
}

double pv_law_se(size_t n)
{
    return n >= PV_LAW_MIN && n <= PV_LAW_TOP ? pv_se[n - PV_LAW_MIN] : 0;
}

uint64_t pv_law_cells(void)
{
    return PV_LAW_CELLS;
}

uint64_t pv_law_sides(void)
{
    uint64_t sides = 0;
    for (size_t n = PV_LAW_MIN; n <= PV_LAW_TOP; n++)
        sides += n * pv_count[n - PV_LAW_MIN];
    return sides;
}
