/* vor_build.h -- what the two Voronoi builders (vor_square.c, vor_torus.c) share with the
 * public entry points (voronoi.c): the builder calls and a few helpers. Internal to
 * core/network; the public interface is voronoi.h. */
#ifndef FOAM_VOR_BUILD_H
#define FOAM_VOR_BUILD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"
#include "delaunay.h"

#define NONE DEL_NONE
typedef del_i128 i128;

/* The builders: the Voronoi diagram of n distinct sites in grid units, already range-checked
 * (and, on the torus, checked for duplicates) by the caller, with the contract of
 * vor_from_sites (voronoi.h). */
int vor_square_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
                   char *msg, size_t msglen);
int vor_torus_run(const int32_t *x, const int32_t *y, uint32_t n, bool geometry, dcel **out,
                  char *msg, size_t msglen);

/* Copy s into msg (either may be absent). */
void vor_setmsg(char *msg, size_t msglen, const char *s);
/* Circumcentre of Delaunay triangle t in grid units (double; for coordinates only). */
void vor_circumcentre(const del *d, uint32_t t, double *cx, double *cy);

#endif
