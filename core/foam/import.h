/* import.h -- a measured foam as a network start ("preset": "import"): vertices (x, y) and
 * cells as vertex loops, as segmenting a photograph gives them, validated completely and
 * built into a square-domain DCEL whose vertex and cell numbers are the input's.
 *
 * The domain is the vertices' bounding box: a square (within IMPORT_WALL_TOL) becomes the
 * unit square, a rectangle of width w and height h (at most IMPORT_ASPECT_MAX : 1) becomes
 * [0, W] x [0, H] with W = sqrt(w / h), H = sqrt(h / w), so that areas still sum to 1. Walls
 * are either inferred from the box (a vertex within IMPORT_WALL_TOL, relative to the box's
 * longer side, of a side of the box lies on that wall) or marked (model_foam.walls): then
 * exactly the listed vertices are on the walls, each moved onto its nearest side, or, for a
 * vertex in one cell only (a corner), onto its nearest corner, which must lie within
 * IMPORT_WALL_SNAP (relative to the longer side): a photograph's boundary vertices need not
 * lie exactly on a line. The rules, checked in this order, each with an error naming the
 * first offending cell or vertex:
 *  1. coordinates finite; the bounding box of positive width and height, at most
 *     IMPORT_ASPECT_MAX times as long as it is wide;
 *  2. every loop of 3 or more distinct vertex indices, each in range (a loop may repeat its
 *     first vertex at the end to close it explicitly; no other repeat);
 *  2b. marked walls: at least one, each index in range and listed once, each vertex near
 *     enough to its side (or corner) of the box;
 *  3. every cell of nonzero area and all cells of one orientation (counterclockwise, or all
 *     clockwise as in image coordinates with y down: then every loop is reversed);
 *  4. no side shared by two cells in the same direction (cells overlapping or wound the
 *     other way), and a side of only one cell lies along one wall of the box (both ends on
 *     that wall);
 *  5. every vertex in some cell; degree 3 (films), except at the box's corners (degree 2);
 *     a wall vertex has exactly two wall sides (a missing corner fails rule 4: the sides
 *     around it join two walls);
 *  6. no two sides cross or touch away from a shared vertex (planarity), by a bucket grid
 *     over the box: O(E) when sides are short beside the box and spread over it, as in a
 *     foam; a foam too crowded or too long-sided for the grid (import.c's named bounds on
 *     bucket entries and pair tests per side) is refused, never checked in O(E^2);
 *  7. the cells' areas sum to the box's within IMPORT_AREA_TOL (relative): they tile it;
 * and finally the built store passes dcel_validate (connected, one wall cycle, Euler). */
#ifndef FOAM_IMPORT_H
#define FOAM_IMPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "dcel.h"
#include "polygons.h"
#include "status.h"

#define IMPORT_CELLS_MAX 1000000u /* the "foam" option's bound on cells */
/* What import_build itself takes (the square tilings build through it): half-edge ids fit
 * 32 bits with room to spare, as for the network's NET_CELLS_MAX. */
#define IMPORT_BUILD_CELLS_MAX (1u << 28)
#define IMPORT_BUILD_SIDES_PER_CELL 8 /* sides in all loops, per cell (a foam has 6) */
#define IMPORT_WALL_TOL 1e-9          /* relative to the box's side: a vertex this near is on it */
#define IMPORT_AREA_TOL 1e-9          /* relative: the cells' areas sum to the box's within it */
#define IMPORT_WALL_SNAP                                                                           \
    0.01                     /* relative to the box's longer side: how far a marked wall may be    \
                              */
#define IMPORT_ASPECT_MAX 16 /* the box's longer side over its shorter, at most */
/* Bound on the scratch bytes per cell of an import beside the result: about 6 sides per
 * cell at 28 bytes (half-edge, twin, edge, sort key), 2 vertices at 25, the grid's 48. */
#define IMPORT_PEAK_BYTES_PER_CELL 320

/* Build the square-domain DCEL of f (borrowed), with domain coordinates when geometry.
 * Returns MODEL_OK with *out owned by the caller (dcel_free); else *out = NULL and
 * MODEL_EINVAL (a rule above fails; msg names the cell or vertex) or MODEL_ENOMEM. Expected
 * O(V + E) time and about 100 bytes per vertex of scratch beside the result. */
int import_build(const model_foam *f, bool geometry, dcel **out, char *msg, size_t msglen);

/* The other way round, for tests and example files: the live vertices and cells of d (which
 * has coordinates), renumbered densely in store order, into arrays malloc'd here: x, y (nv
 * each), loops and start (ncells + 1) as a model_foam describes them, and the wall vertices
 * marked (walls, after the loops in the same array); f points into them and
 * import_export_free frees them. MODEL_ENOTSUP without geometry or on the torus,
 * MODEL_ENOMEM. */
int import_export(const dcel *d, model_foam *f);
void import_export_free(model_foam *f);

#endif
