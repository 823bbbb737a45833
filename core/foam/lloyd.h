/* lloyd.h -- Lloyd-relaxed (centroidal) Voronoi starts: each iteration moves every site to
 * the centroid of its cell and rebuilds the diagram, which takes a Poisson-Voronoi foam
 * (mu2 = 1.78) toward the honeycomb within a few iterations, closer to a real dry foam. */
#ifndef FOAM_LLOYD_H
#define FOAM_LLOYD_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"
#include "rng.h"

#define LLOYD_ITERS_MAX 100 /* the "lloyd" option's bound */

/* The Voronoi diagram of n random sites drawn from r (as vor_generate_rng), then iters Lloyd
 * iterations: sites to their cells' centroids (on the torus taken on the unwrapped loop and
 * wrapped back), rounded to the integer site grid, and the diagram rebuilt by
 * vor_from_sites (cells keep the sites' order). Deterministic from r. Cost: iters + 1
 * diagrams (about 1 s per 10^6 sites each); peak memory one diagram with geometry plus 8
 * bytes per site. Returns the codes of vor_generate_rng (MODEL_ENUMERIC also if an
 * iteration's sites are degenerate: two rounded to the same grid point, four cocircular),
 * with *out = NULL and msg set on failure. */
int lloyd_generate(uint32_t n, rng *r, dcel_domain dom, uint32_t iters, bool geometry, dcel **out,
                   char *msg, size_t msglen);
/* The same, polling cancel (NULL: never) before each iteration: set, it stops with
 * MODEL_ECANCELLED (within one diagram's build). */
int lloyd_generate_cancel(uint32_t n, rng *r, dcel_domain dom, uint32_t iters, bool geometry,
                          const atomic_bool *cancel, dcel **out, char *msg, size_t msglen);

#endif
