/* voronoi.h -- Voronoi initial conditions for the network model: random sites clipped to
 * the unit square, or on the flat torus, built as a DCEL (see dcel.h). */
#ifndef FOAM_VORONOI_H
#define FOAM_VORONOI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"
#include "rng.h"

/* Sites live on an integer grid: the unit square is [0, VOR_M]^2 in grid units and random
 * sites are drawn at odd coordinates 2k+1, k < 2^26 (VOR_M = 2^27), so all predicates are
 * exact in 64/128-bit integers. */
#define VOR_M (1 << 27)
#define VOR_GRID_BITS 26         /* 2^26 possible site coordinates per side */
#define VOR_CELLS_MAX 100000000u /* hard limit on N (32-bit half-edge ids, memory) */
/* Peak bytes per site while a diagram is built (the triangulation plus the DCEL it becomes,
 * without geometry; geometry adds 32): the bound every memory estimate of a Voronoi start
 * uses. Measured peak RSS 212 MB at 1e6 sites on the square (about 215 bytes per site),
 * about the same on the torus; the bound leaves about 20% for the allocator. */
#define VOR_PEAK_BYTES_PER_SITE 256
/* Torus minimum: a draw of n sites gives a non-simple periodic graph with probability
 * about 0.73, 0.31, 0.11, 0.03, 0.002 for n = 3..8 (measured), and is then redrawn. */
#define VOR_TORUS_MIN 5u

/* Voronoi diagram of n uniform random sites drawn from r (the caller's stream; about 2n
 * draws, more if sites must be redrawn), as a DCEL in *out:
 *  - DCEL_SQUARE: clipped to the unit square; cells = n (one per site), four degree-2
 *    corners, every other vertex degree 3; n = 1 gives the square itself;
 *  - DCEL_TORUS: on the flat unit torus (n >= VOR_TORUS_MIN); V = 2n, E = 3n; small n
 *    are conditioned on the diagram being a simple graph (redrawn, see VOR_TORUS_MIN).
 * Cells are numbered along a Hilbert curve through the sites (vertices and edges follow),
 * so neighbours are near in memory. Duplicate sites are redrawn; a degenerate draw (four
 * cocircular sites, a Voronoi vertex on a wall, a wall vertex at a corner, a non-simple
 * torus graph) is redrawn in full from r, at most 8 times. geometry: fill x/y (unit
 * square coordinates; on the torus in [0,1) with per-half-edge shifts).
 * Returns MODEL_OK with *out owned by the caller (free with dcel_free); else *out = NULL
 * and MODEL_EINVAL (n = 0, or n too small for the torus), MODEL_ELIMIT (n > VOR_CELLS_MAX),
 * MODEL_ENOMEM or MODEL_ENUMERIC (8 degenerate draws in a row), with msg set.
 * The result holds 114 bytes per cell (dcel_bytes; +32 with geometry, +12 more on the
 * torus). Peak memory while building: VOR_PEAK_BYTES_PER_SITE.
 * CPU time: about 1 s per 1e6 sites (square; 1.3 s torus). */
int vor_generate_rng(uint32_t n, rng *r, dcel_domain dom, bool geometry, dcel **out, char *msg,
                     size_t msglen);

/* vor_generate_rng with sites drawn from a coarser 2^bits x 2^bits grid (1 <= bits <=
 * VOR_GRID_BITS; n <= 4^bits / 4, else MODEL_EINVAL), for tests: coarse grids make
 * coincident, cocircular and wall-touching configurations frequent, so a call either
 * returns a valid foam or, after 8 degenerate draws, MODEL_ENUMERIC. */
int vor_generate_grid(uint32_t n, rng *r, dcel_domain dom, int bits, bool geometry, dcel **out,
                      char *msg, size_t msglen);

/* Same, from a fresh stream seeded with seed (<= RNG_SEED_MAX, else MODEL_EINVAL). */
int vor_generate(uint32_t n, uint64_t seed, dcel_domain dom, bool geometry, dcel **out, char *msg,
                 size_t msglen);

/* Voronoi diagram of n given sites (grid units, distinct; borrowed for the call), cells in
 * the order of the sites.
 *  - DCEL_SQUARE: sites within [-VOR_M/4, 5*VOR_M/4]^2, at least one inside the open
 *    square; only sites whose cells meet the square get a face (face ids follow the site
 *    order, skipping the others);
 *  - DCEL_TORUS: sites in [0, VOR_M)^2 (coordinates mod VOR_M), face i = site i.
 * Returns MODEL_OK with *out owned by the caller; MODEL_EINVAL for out-of-range or
 * duplicate sites, MODEL_ENUMERIC if the diagram is degenerate (see vor_generate_rng),
 * MODEL_ENOMEM; *out = NULL on failure, msg says why. */
int vor_from_sites(const int32_t *x, const int32_t *y, uint32_t n, dcel_domain dom, bool geometry,
                   dcel **out, char *msg, size_t msglen);

/* n-gon counts of the Voronoi diagram of n random sites drawn from seed on domain dom (as
 * vor_generate): counts[k] = number of k-sided cells for k < maxsides,
 * *over (may be NULL) = number of cells with >= maxsides sides. The diagram is freed
 * before returning; peak memory VOR_PEAK_BYTES_PER_SITE.
 * Returns the codes of vor_generate; counts are zeroed first and undefined on failure. */
int vor_histogram(uint32_t n, uint64_t seed, dcel_domain dom, uint64_t *counts, size_t maxsides,
                  uint64_t *over, char *msg, size_t msglen);

#endif
