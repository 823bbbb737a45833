/* lattice.c -- honeycomb initial conditions, as Voronoi diagrams of triangular lattices.
 *
 * The honeycomb is the Voronoi diagram of a triangular lattice, whose Delaunay
 * triangulation has no four cocircular points, so vor_from_sites builds it exactly (sites
 * snapped to the integer grid move by at most half a unit, far below every feature).
 * Square: rows j at y = (j + 1/6) h, sites at x = a/4 + i a (even rows) or 3a/4 + i a (odd
 * rows), with the square [0, R h - 2h/3] x [0, C a/2] (R rows, C half-widths). Horizontal
 * walls then cross vertical edges a quarter from their ends, vertical walls cross slanted
 * edges at their midpoints, corners lie h/3 away from every edge, and sites just outside
 * the square whose cells reach into it are included (their cells are cut, not dropped). */
#include "lattice.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "bigmem.h"
#include "hilbert.h"
#include "status.h"
#include "voronoi.h"

void lat_hex_shape(uint32_t n, dcel_domain dom, uint32_t *rows, uint32_t *cols)
{
    /* Keep the hexagons as regular as whole rows allow and pick, among such shapes, the
     * cell count nearest n. Torus: R rows (even) of C cells with C ~ R sqrt(3)/2.
     * Square: R rows in height (R - 2/3) h, C half-widths with C ~ sqrt(3)(R - 2/3); two
     * consecutive rows hold C + 2 cells (the cut cells at the side walls included). */
    double N = n ? (double)n : 1.0, s3 = sqrt(3.0), best = INFINITY;
    uint32_t top = (uint32_t)(sqrt(2.0 * N) + 8.0);
    *rows = *cols = 0;
    for (uint32_t R = dom == DCEL_TORUS ? 4 : 2; R <= top; R += dom == DCEL_TORUS ? 2 : 1) {
        double c = dom == DCEL_TORUS ? R * s3 / 2.0 : s3 * (R - 2.0 / 3.0);
        uint32_t C = (uint32_t)lround(c), lim = dom == DCEL_TORUS ? 4 : 2;
        if (C < lim) C = lim;
        double cells = dom == DCEL_TORUS ? (double)R * C : R * (C + 2.0) / 2.0;
        if (fabs(cells - N) < best) {
            best = fabs(cells - N);
            *rows = R;
            *cols = C;
        }
    }
}

int lat_hex(uint32_t n, dcel_domain dom, bool geometry, dcel **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (n == 0 || n > LAT_CELLS_MAX) {
        if (msg && msglen) snprintf(msg, msglen, "%s", n ? "too many cells" : "no cells");
        return n ? MODEL_ELIMIT : MODEL_EINVAL;
    }
    uint32_t R, C;
    lat_hex_shape(n, dom, &R, &C);
    const double M = VOR_M;
    size_t cap = dom == DCEL_TORUS ? (size_t)R * C : (size_t)R * (C / 2 + 2);
    int32_t *x = big_alloc(cap * sizeof *x), *y = big_alloc(cap * sizeof *y);
    int32_t *sx = big_alloc(cap * sizeof *sx), *sy = big_alloc(cap * sizeof *sy);
    uint32_t *perm = big_alloc(cap * sizeof *perm);
    int ret = MODEL_ENOMEM;
    if (!x || !y || !sx || !sy || !perm) goto done;
    size_t k = 0;
    if (dom == DCEL_TORUS) {
        double a = M / C, h = M / R;
        for (uint32_t j = 0; j < R; j++)
            for (uint32_t i = 0; i < C; i++) {
                double px = (i + 0.5 + 0.5 * (j & 1)) * a, py = (j + 0.5) * h;
                int64_t ix = llround(px), iy = llround(py);
                x[k] = (int32_t)(ix >= VOR_M ? ix - VOR_M : ix);
                y[k++] = (int32_t)iy;
            }
    } else {
        double a = 2.0 * M / C, h = M / (R - 2.0 / 3.0);
        for (uint32_t j = 0; j < R; j++) {
            double py = (j + 1.0 / 6.0) * h;
            /* every site within a/2 of the square horizontally: its cell reaches inside */
            for (int64_t i = -1;; i++) {
                double px = (j & 1 ? 0.75 : 0.25) * a + (double)i * a;
                if (px <= -0.5 * a) continue;
                if (px >= M + 0.5 * a) break;
                x[k] = (int32_t)llround(px);
                y[k++] = (int32_t)llround(py);
            }
        }
    }
    int64_t lo = dom == DCEL_TORUS ? 0 : -VOR_M / 4,
            hi = dom == DCEL_TORUS ? VOR_M : VOR_M + VOR_M / 4;
    if (hil_sort(x, y, (uint32_t)k, lo, hi, perm, NULL)) goto done;
    for (size_t i = 0; i < k; i++) {
        sx[i] = x[perm[i]];
        sy[i] = y[perm[i]];
    }
    ret = vor_from_sites(sx, sy, (uint32_t)k, dom, geometry, out, msg, msglen);
done:
    if (ret == MODEL_ENOMEM && msg && msglen)
        snprintf(msg, msglen, "out of memory building a honeycomb");
    free(x);
    free(y);
    free(sx);
    free(sy);
    free(perm);
    return ret;
}
