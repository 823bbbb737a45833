/* lattice.h -- ordered initial conditions for the network model: the honeycomb lattice. */
#ifndef FOAM_LATTICE_H
#define FOAM_LATTICE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"

#define LAT_CELLS_MAX 100000000u /* hard limit on the requested cell count */

/* A honeycomb with about n cells, as a DCEL in *out (cells numbered along a Hilbert curve).
 *  - DCEL_SQUARE: R rows of pointy-top hexagons cut by the unit square so that the walls
 *    cross edges at a quarter or half of their length, never at vertices (bottom and top
 *    rows are 5-gons, the half-cells along the left and right walls 4- or 5-gons, every
 *    other cell a 6-gon; the corners are degree-2 vertices of 4- or 5-gons). Hexagons are
 *    stretched by a few percent so that whole rows fit; the count is the one nearest n
 *    such a shape allows (at least 4; within a few percent of n for n >= 100).
 *  - DCEL_TORUS: a perfect honeycomb, every cell a 6-gon: R rows (R even, >= 4) of C >= 4
 *    cells with C/R near sqrt(3)/2; R*C is the count nearest n such shapes allow (>= 16).
 * The actual count is (*out)->live_f. geometry: fill x/y (torus: in [0,1), with shifts).
 * Returns MODEL_OK with *out owned by the caller (free with dcel_free); else *out = NULL
 * and MODEL_EINVAL (n = 0), MODEL_ELIMIT (n > LAT_CELLS_MAX) or MODEL_ENOMEM, msg set.
 * Memory as vor_generate_rng (114 bytes per cell kept, at most VOR_PEAK_BYTES_PER_SITE at the
 * peak). */
int lat_hex(uint32_t n, dcel_domain dom, bool geometry, dcel **out, char *msg, size_t msglen);

/* The rows and row length lat_hex uses for n cells (square: rows and half-cell columns
 * across the square, i.e. the square is cols/2 hexagon widths wide). This function can't
 * fail; n = 0 is treated as 1. */
void lat_hex_shape(uint32_t n, dcel_domain dom, uint32_t *rows, uint32_t *cols);

#endif
