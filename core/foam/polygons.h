/* polygons.h -- a foam given by its polygons: the shape an imported foam arrives in.
 *
 * The JSON layer fills one from a create request's "foam" option, model_params_check checks
 * its counts, and the import (core/foam/import.h) builds a half-edge foam from it. It lives
 * with the foam geometry, below the model interface that carries it as an option value. */
#ifndef FOAM_POLYGONS_H
#define FOAM_POLYGONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Bounds of a FOAM value besides its spec's [min, max] on the number of cells: at most
 * MODEL_FOAM_VERTICES_PER_CELL vertices per cell max allows, and loops of at most
 * MODEL_FOAM_LOOP_MAX vertices. */
#define MODEL_FOAM_VERTICES_PER_CELL 4
#define MODEL_FOAM_LOOP_MAX 1024

/* A FOAM value: nv vertices (x, y) and ncells cells, cell c being the loop of vertex indices
 * loops[start[c]] .. loops[start[c + 1] - 1] (start has ncells + 1 entries). Only the shape
 * is checked by model_params_check (counts and loop lengths within the bounds); what the
 * polygons mean (indices in range, a tiling, ...) is the model's to validate. */
typedef struct model_foam {
    const double *x, *y;
    size_t nv;
    const uint32_t *loops;
    const size_t *start;
    size_t ncells;
    /* Wall vertices marked explicitly (walls_marked; at most nv of them), else inferred by
     * the model (import.h says how). */
    bool walls_marked;
    const uint32_t *walls;
    size_t nwalls;
} model_foam;

#endif
