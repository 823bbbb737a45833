/* delaunay.h -- incremental Delaunay triangulation of integer points with exact predicates. */
#ifndef FOAM_DELAUNAY_H
#define FOAM_DELAUNAY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define DEL_NONE UINT32_MAX
/* Coordinates must satisfy |x|, |y| <= DEL_COORD_MAX so orient fits int64 and incircle
 * fits int128 (differences < 2^30). */
#define DEL_COORD_MAX (1 << 29)

__extension__ typedef __int128 del_i128;

/* Triangles are stored as corner triples: half-edge 3t+i runs from v[3t+i] to
 * v[3t+(i+1)%3], triangle t lies to its left (counter-clockwise), opp[h] is the oppositely
 * directed half-edge in the neighbouring triangle (DEL_NONE on the outer hull). */
typedef struct del {
    const int32_t *x, *y; /* borrowed, npts entries; the last 4 are the enclosing square */
    struct del_pt {
        int32_t x, y;
    } * xy;             /* private interleaved copy: one load per point */
    uint32_t npts;      /* points including the 4 enclosing corners */
    uint32_t nt, cap_t; /* triangles in use / allocated */
    uint32_t *v, *opp;  /* 3*cap_t each */
    uint32_t last;      /* triangle where the next point location starts */
    uint32_t *stack;    /* legalisation stack */
    size_t stack_cap;
} del;

static inline uint32_t del_nxt(uint32_t h)
{
    return h % 3 == 2 ? h - 2 : h + 1;
}
static inline uint32_t del_prv(uint32_t h)
{
    return h % 3 == 0 ? h + 2 : h - 1;
}

/* Sign of the orientation of (a, b, c): > 0 counter-clockwise. This function can't fail. */
int64_t del_orient(const del *d, uint32_t a, uint32_t b, uint32_t c);
/* > 0 if d lies strictly inside the circle through counter-clockwise a, b, c; 0 if on it.
 * This function can't fail. */
del_i128 del_incircle(const del *t, uint32_t a, uint32_t b, uint32_t c, uint32_t d);

/* Sign (-1, 0, 1) of del_incircle, with a floating-point filter before the exact
 * computation. This function can't fail. */
int del_incircle_sign(const del *t, uint32_t a, uint32_t b, uint32_t c, uint32_t d);

/* Start a triangulation of n points (x, y copied) inside the square [lo, hi]^2, whose
 * corners become points n .. n+3 (counter-clockwise from (lo, lo)); every point must lie
 * strictly inside it and |lo|, |hi| <= DEL_COORD_MAX. Allocates room for every point.
 * Returns 0 or -1 on allocation failure (d is then empty; del_free is still safe). */
int del_init(del *d, const int32_t *x, const int32_t *y, uint32_t n, int32_t lo, int32_t hi);
/* Insert point i (< n) and restore the Delaunay property. Returns 0 if inserted, 1 if
 * i coincides with an already inserted point (nothing changed), -1 if growing the flip
 * stack failed (the triangulation is then no longer Delaunay: only del_free it). */
int del_insert(del *d, uint32_t i);
/* One half-edge leaving each inserted point (out[i] = DEL_NONE for points not inserted).
 * out has npts entries. This function can't fail. */
void del_vertex_edges(const del *d, uint32_t *out);
void del_free(del *d); /* releases the arrays; d itself is the caller's */

#endif
