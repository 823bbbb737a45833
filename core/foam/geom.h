/* geom.h -- the geometry of a foam with coordinates: edge vectors and lengths, cell areas and
 * perimeters, and the spring (Tutte) relaxation that keeps them meaningful through ruptures.
 *
 * Positions live on through ruptures: a rupture deletes the edge's two endpoints (degree 2
 * once the edge is gone) and joins the two edges left at each into one straight film
 * between the surviving vertices, whose coordinates do not move (chain.c; on the torus the
 * joined film's lattice shift is the sum of the two it replaces). Areas are the shoelace
 * formula over a cell's loop, unwrapped on the torus by the half-edge shifts, so they are
 * exact from the coordinates: the signed areas of all cells sum to the domain's area (1)
 * after any number of ruptures, even where a straight film crosses another (a crossing
 * makes one cell's signed area smaller and its neighbour's larger by the same amount).
 * Relaxation is a spring (Tutte) sweep: each vertex off the walls moves to the mean of its
 * neighbours, which minimises the sum of squared edge lengths in that vertex's coordinates,
 * so the spring energy never rises. It straightens films and spreads crowded vertices, but it
 * conserves no cell's area: small cells shrink (far below their share, as in any Tutte
 * embedding) and a foam that is not 3-connected has no planar fixed point, so cells may
 * collapse to zero area. Areas stay exact and keep summing to the domain's area. */
#ifndef FOAM_GEOM_H
#define FOAM_GEOM_H

#include <stdint.h>

#include "dcel.h"

/* Every function needs d->x (and on the torus d->shift_x); callers check geom_present. */
static inline int geom_present(const dcel *d)
{
    return d->x != NULL && (d->domain == DCEL_SQUARE || d->shift_x != NULL);
}

/* The vector from the origin of half-edge h to its destination (unwrapped on the torus).
 * This function can't fail. */
static inline void geom_half_vec(const dcel *d, uint32_t h, double *dx, double *dy)
{
    uint32_t a = d->he[h].origin, b = d->he[h ^ 1u].origin;
    *dx = d->x[b] - d->x[a];
    *dy = d->y[b] - d->y[a];
    if (d->shift_x) {
        *dx += d->shift_x[h];
        *dy += d->shift_y[h];
    }
}

/* Euclidean length of live edge e. This function can't fail. */
double geom_edge_length(const dcel *d, uint32_t e);
/* Signed area of live cell f (positive: its loop runs counterclockwise, as every cell's
 * does in a planar embedding), and its perimeter (the sum of its sides' lengths; an
 * isthmus counts twice). O(|f|). These functions can't fail. */
double geom_cell_area(const dcel *d, uint32_t f);
double geom_cell_perimeter(const dcel *d, uint32_t f);

/* sweeps Gauss-Seidel sweeps in vertex order: each vertex off the walls moves to the mean
 * of its neighbours' (unwrapped) positions; wall vertices and corners stay where they are.
 * On the torus a vertex that leaves [0,1)^2 is wrapped back and its half-edges' shifts
 * follow, so every edge vector is what the move made it. O(sweeps x V), deterministic.
 * This function can't fail. */
void geom_relax(dcel *d, uint32_t sweeps);

#endif
