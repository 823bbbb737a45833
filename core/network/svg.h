/* svg.h -- SVG snapshot of a foam with geometry: cells filled by side number, walls, legend. */
#ifndef FOAM_SVG_H
#define FOAM_SVG_H

#include "dcel.h"
#include "model.h"

#define SVG_UNITS                                                                                  \
    10000 /* the domain's longer side, in user units (the unit square: [0, SVG_UNITS]^2) */

/* Append to out an SVG document drawing d with its initial vertex positions and straight
 * edges: one <path> per side class (3..11, 12+) holding every such cell as a subpath,
 * integer coordinates (relative moves), the square's walls, and a legend with counts.
 * Torus: each cell is unwrapped with the half-edge shifts and drawn with the copies
 * shifted by whole periods that meet the square, clipped to it. title (may be NULL) is
 * shown at the top. Returns MODEL_OK; MODEL_ENOTSUP if d has no coordinates (or a torus
 * without shifts); MODEL_ENOMEM (out holds a partial document; the caller frees it). */
int svg_draw(const dcel *d, const char *title, model_buf *out);

#endif
