/* tiling.h -- the trivalent Archimedean tilings 4.8.8, 4.6.12 and 3.12.12 as network starts on
 * the torus, and the builder they share: a DCEL from convex polygons given by coordinates. */
#ifndef FOAM_TILING_H
#define FOAM_TILING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"

#define TILING_CELLS_MAX 100000000u /* hard limit on the requested cell count */
/* Bound on the bytes per cell while a tiling is built: up to 6 polygon points per cell at
 * 40 bytes, and two hash maps of up to 4 slots per point at 12 bytes (816), plus the DCEL. */
#define TILING_PEAK_BYTES_PER_CELL 1024

/* The tiling named name ("4.8.8": octagons and squares on a k x k square lattice, 2k^2
 * cells; "4.6.12": 12-gons, hexagons and squares on an R x C triangular lattice, 6RC cells;
 * "3.12.12": 12-gons and triangles, 3RC cells; R even) with about n cells on the unit
 * torus, stretched by a few percent where a triangular lattice does not fit the square
 * exactly (geometry: coordinates and shifts). The count is the nearest such a lattice
 * allows, with at least 2 (square) or 4 (triangular) repeats per side so the graph is
 * simple. Returns MODEL_OK with *out, or MODEL_EINVAL (unknown name, n = 0, a square
 * domain: the tilings are built on the torus only), MODEL_ELIMIT (n > TILING_CELLS_MAX),
 * MODEL_ENOMEM, with msg set. */
int tiling_build(const char *name, uint32_t n, dcel_domain dom, bool geometry, dcel **out,
                 char *msg, size_t msglen);

#endif
