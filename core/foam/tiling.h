/* tiling.h -- the trivalent Archimedean tilings 4.8.8, 4.6.12 and 3.12.12 as network starts on
 * the torus (a DCEL from convex polygons given by coordinates) and on the square (the
 * polygons clipped to the box and imported). */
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

/* Square tilings lay out a margin around the box, then clip and import (import.h): up to
 * about three times the torus's polygons per cell (the sheared rows of a triangular lattice
 * at a few thousand cells; 1.6 times at large counts), plus the import's scratch. */
#define TILING_SQUARE_PEAK_BYTES_PER_CELL (3 * TILING_PEAK_BYTES_PER_CELL + 512)

/* The tiling named name ("4.8.8": octagons and squares on a k x k square lattice, 2k^2
 * cells; "4.6.12": 12-gons, hexagons and squares on an R x C triangular lattice, 6RC cells;
 * "3.12.12": 12-gons and triangles, 3RC cells; R even) with about n cells:
 *  - DCEL_TORUS: on the unit torus, stretched by a few percent where a triangular lattice
 *    does not fit the square exactly. The count is the nearest such a lattice allows, with
 *    at least 2 (square) or 4 (triangular) repeats per side so the graph is simple;
 *  - DCEL_SQUARE: the tiling at its own proportions over a box of the area n cells fill,
 *    shifted by an irrational offset (no tiling vertex or film on a wall), the polygons the
 *    box cuts clipped to it (those pieces count as cells: about 4 sqrt(n) more than n), and
 *    the result built and validated as an imported foam (import.h).
 * geometry: coordinates (and on the torus shifts). Returns MODEL_OK with *out, or
 * MODEL_EINVAL (unknown name, n = 0), MODEL_ELIMIT (n > TILING_CELLS_MAX), MODEL_ENOMEM,
 * with msg set. */
int tiling_build(const char *name, uint32_t n, dcel_domain dom, bool geometry, dcel **out,
                 char *msg, size_t msglen);

#endif
