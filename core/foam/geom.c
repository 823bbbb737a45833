/* geom.c -- edge lengths, cell areas and perimeters, and spring relaxation (see geom.h). */
#include "geom.h"

#include <math.h>

double geom_edge_length(const dcel *d, uint32_t e)
{
    double dx, dy;
    geom_half_vec(d, 2 * e, &dx, &dy);
    return sqrt(dx * dx + dy * dy);
}

double geom_cell_area(const dcel *d, uint32_t f)
{
    /* shoelace relative to the loop's first vertex, which keeps the terms small */
    uint32_t h0 = d->fhalf[f], h = h0;
    double px = 0, py = 0, twice = 0;
    do {
        double dx, dy;
        geom_half_vec(d, h, &dx, &dy);
        twice += px * (py + dy) - (px + dx) * py;
        px += dx, py += dy;
        h = d->he[h].next;
    } while (h != h0);
    return 0.5 * twice;
}

double geom_cell_perimeter(const dcel *d, uint32_t f)
{
    uint32_t h0 = d->fhalf[f], h = h0;
    double p = 0;
    do {
        p += geom_edge_length(d, h / 2);
        h = d->he[h].next;
    } while (h != h0);
    return p;
}

/* Move vertex v of the torus back into [0,1)^2 by whole periods; the shifts of its
 * half-edges change so that every edge vector stays the same. */
static void wrap_torus(dcel *d, uint32_t v)
{
    int kx = (int)floor(d->x[v]), ky = (int)floor(d->y[v]);
    if (!kx && !ky) return;
    d->x[v] -= kx, d->y[v] -= ky;
    uint32_t h0 = d->vhalf[v], h = h0;
    do { /* h leaves v: its origin's label moved -kx, -ky periods, the vector stays */
        d->shift_x[h] = (int8_t)(d->shift_x[h] - kx), d->shift_y[h] = (int8_t)(d->shift_y[h] - ky);
        d->shift_x[h ^ 1u] = (int8_t)-d->shift_x[h], d->shift_y[h ^ 1u] = (int8_t)-d->shift_y[h];
        h = d->he[h ^ 1u].next;
    } while (h != h0);
}

void geom_relax(dcel *d, uint32_t sweeps)
{
    for (uint32_t s = 0; s < sweeps; s++)
        for (uint32_t v = 0; v < d->nv; v++) {
            uint32_t h0 = d->vhalf[v], h = h0, k = 0;
            if (h0 == DCEL_NONE || d->vwall[v]) continue;
            double mx = 0, my = 0;
            do {
                double dx, dy;
                geom_half_vec(d, h, &dx, &dy);
                mx += dx, my += dy, k++;
                h = d->he[h ^ 1u].next;
            } while (h != h0);
            d->x[v] += mx / k, d->y[v] += my / k;
            if (d->shift_x) wrap_torus(d, v);
        }
}
