/* hilbert.h -- Hilbert-curve order of points, for cache-friendly construction and layout. */
#ifndef FOAM_HILBERT_H
#define FOAM_HILBERT_H

#include <stdint.h>

/* Index of cell (x, y) along the Hilbert curve over a 2^order x 2^order grid (x, y <
 * 2^order, 1 <= order <= 16). This function can't fail. */
uint32_t hil_index(uint32_t x, uint32_t y, int order);

/* Sort n points with coordinates in [lo, hi) along the Hilbert curve (on a grid of about
 * 4 cells per point, at most 2^16 per side): writes into perm a
 * permutation of 0..n-1 (stable for equal curve cells) and, if keys is not NULL, the curve
 * index of each sorted point (keys[i] for point perm[i]; equal keys = same grid cell).
 * Returns 0, or -1 on allocation failure (perm, keys unspecified). Memory: 16 bytes per
 * point, freed before returning. */
int hil_sort(const int32_t *x, const int32_t *y, uint32_t n, int64_t lo, int64_t hi, uint32_t *perm,
             uint32_t *keys);

#endif
