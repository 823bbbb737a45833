/* pvlaw.h -- the Poisson-Voronoi n-gon law of the infinite plane: the fraction p_n of the
 * cells of a Voronoi diagram of a Poisson process that have n sides.
 *
 * No closed form of p_n is in use (Calka 2003 wrote one as an integral); the table in pvlaw.c
 * is a Monte Carlo estimate: the cells of 2000 Voronoi diagrams of 10^6 uniform sites on the
 * flat torus (2x10^9 cells, no walls), written by `build/bench_voronoi_law 2000 1000000 1 2`.
 * Its standard errors are 1.01e-5 or less (pv_law_se). The kinetic model's voronoi start uses it:
 * the infinite-cell limit in which a start drawn from one finite diagram carries sampling noise
 * (about 5e-4 in p_6 at 10^6 sites) and a wall bias (the clipped cells, 4 / sqrt(sites) of
 * them). */
#ifndef FOAM_PVLAW_H
#define FOAM_PVLAW_H

#include <stddef.h>
#include <stdint.h>

#define PV_LAW_MIN 3 /* fewest sides in the table */

/* p_n into u[PV_LAW_MIN .. pv_law_max()] (u[0..2] set to 0, entries above untouched): the
 * table's counts over their total, so the entries sum to 1 up to rounding. len is u's length
 * and must exceed pv_law_max() (asserted). This function can't fail. */
void pv_law(double *u, size_t len);

/* The largest side number in the table (no cell with more sides was drawn). This function
 * can't fail. */
size_t pv_law_max(void);

/* The standard error of the table's p_n (0 outside the table). This function can't fail. */
double pv_law_se(size_t n);

/* The table's cells, and their sides summed (6 per cell exactly, as on any torus). These
 * functions can't fail. */
uint64_t pv_law_cells(void);
uint64_t pv_law_sides(void);

#endif
