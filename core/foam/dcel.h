/* dcel.h -- the half-edge (DCEL) store of a combinatorial foam, and its validator.
 *
 * Layout (32-bit indices, structure of arrays):
 *  - half-edges come in pairs: twin(h) = h ^ 1, so no twin array is stored; edge e owns
 *    half-edges 2e and 2e+1. A rupture deletes five edges and creates two, so it reuses two
 *    of the deleted pairs and the arrays never grow after generation;
 *  - per half-edge (array of structs, dcel_half): origin vertex, next and prev in its face
 *    loop, face (DCEL_OUTER for the outside of the square);
 *  - per face (cell): side count (the length of its loop; an isthmus counts twice) and one
 *    half-edge of its loop;
 *  - per vertex: wall flag (vertex lies on the square's boundary), one outgoing half-edge;
 *  - coordinates (x, y per vertex) only when the session asked for pictures (geometry);
 *  - holes, only on a store that allows them (relaxed rules, dcel_holes_enable): a cell
 *    holding islands (components left inside it by ruptured isthmuses) has one boundary
 *    loop per component it touches; fhalf names one loop, a hole record each other one.
 * Deleted elements are marked DCEL_NONE in origin (half-edges), sides = 0 (faces) and
 * vhalf = DCEL_NONE (vertices). */
#ifndef FOAM_DCEL_H
#define FOAM_DCEL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define DCEL_NONE UINT32_MAX
#define DCEL_OUTER (UINT32_MAX - 1) /* face id of the outside of the square */

typedef enum { DCEL_SQUARE = 0, DCEL_TORUS = 1 } dcel_domain;

/* One half-edge: what a rupture reads of it sits in 16 bytes, and a pair (an edge) in one
 * 32-byte-aligned block, so touching an edge costs one cache line. */
typedef struct dcel_half {
    uint32_t origin, next, prev, face;
} dcel_half;

/* A boundary loop of a cell other than its fhalf loop: the loop through half, in the face's
 * doubly linked list of holes (next/prev record ids, DCEL_NONE at the ends). */
typedef struct dcel_hole {
    uint32_t half, face, next, prev;
} dcel_hole;

typedef struct dcel {
    dcel_domain domain;
    uint32_t nv, nh, nf;             /* allocated vertices, half-edges (even), faces */
    uint32_t live_v, live_e, live_f; /* current counts of vertices, edges, cells */
    dcel_half *he;                   /* per half-edge, twins side by side */
    uint32_t *sides, *fhalf;         /* per face */
    uint32_t *vhalf;                 /* per vertex: an outgoing half-edge */
    uint8_t *vwall;                  /* per vertex: 1 if on the boundary */
    double *x, *y;                   /* per vertex, NULL without geometry */
    /* torus pictures only: per half-edge, the lattice shift (in periods, -1..1) of its
     * destination relative to its origin; NULL otherwise */
    int8_t *shift_x, *shift_y;
    /* holes (NULL unless dcel_holes_enable): per face the first hole record or DCEL_NONE;
     * per half-edge the record whose loop it names, or DCEL_NONE; the records, hole_cap of
     * them, free ones chained through next from hole_free; live_holes in use (= the number
     * of islands: components without the walls) */
    uint32_t *fhole, *hhole;
    dcel_hole *hole;
    uint32_t hole_cap, hole_free, live_holes;
    /* the square domain's extent with geometry: [0, width] x [0, height], of area 1 (1 x 1
     * but for an imported rectangle); the torus is always 1 x 1 */
    double width, height;
} dcel;

static inline uint32_t dcel_twin(uint32_t h)
{
    return h ^ 1u;
}
static inline uint32_t dcel_dest(const dcel *d, uint32_t h)
{
    return d->he[h ^ 1u].origin;
}

/* Allocate a store for nv vertices, ne edges and nf faces, arrays uninitialised except
 * sides/vwall (zeroed). geometry adds x/y; torus_shifts adds shift_x/shift_y.
 * Returns NULL on allocation failure (nothing to free). Free with dcel_free. */
dcel *dcel_alloc(uint32_t nv, uint32_t ne, uint32_t nf, bool geometry, bool torus_shifts);
void dcel_free(dcel *d); /* NULL is a no-op */
/* Bytes held by d. This function can't fail. */
size_t dcel_bytes(const dcel *d);

/* Let cells of d (a square) have more than one boundary loop: allocate the hole lists, all
 * empty (a store that has them is valid only with its islands recorded). Capacity: an
 * island is a trivalent component with at least 4 vertices, hence at least 3 cells of its
 * own, so there are never more than nf / 3 of them. Returns 0, or -1 on allocation failure
 * (d unchanged). Idempotent. */
int dcel_holes_enable(dcel *d);
/* Record the loop through half-edge h as a hole of face f; returns the record (the store
 * must have room: see the capacity above). dcel_hole_del frees record r. Both O(1). */
uint32_t dcel_hole_add(dcel *d, uint32_t f, uint32_t h);
void dcel_hole_del(dcel *d, uint32_t r);

/* Check every invariant: twin/next/prev/face consistency, loops and side counts, vertex
 * degrees (3, or 2 at the square's four corners), walls, simple graph (no loops, no multi-
 * edges), every cell >= 3 sides, Euler relations for the domain, live counts, and
 * connectivity; with holes enabled instead: every loop of every cell named exactly once
 * (fhalf or a hole record), a cell's loops in distinct components, one component per
 * island plus the walls' own, and Euler (V - E + L = 2) for each component. Returns 0 if
 * valid, else -1 with a description in msg (msglen bytes), or -2 if it ran out of memory
 * for its scratch (msg says so). O(V + E). */
int dcel_validate(const dcel *d, char *msg, size_t msglen);

#endif
