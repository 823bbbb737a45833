/* make_foam_photo.c -- writes tests/data/foam-photo.json, the example measured foam of the
 * import preset: what segmenting a photograph of a dry foam gives, imitated. A Lloyd-relaxed
 * Voronoi foam (120 cells, 3 iterations, seed 2026) has its interior vertices jittered by up
 * to a fifth of their shortest film and its wall vertices slid along their walls, is written in
 * image pixels (800 px square, y down, so every loop runs clockwise) rounded to 0.01 px,
 * and is checked by import_build before it is written. Run once; the output is committed:
 *   build/make_foam_photo > tests/data/foam-photo.json */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dcel.h"
#include "import.h"
#include "lloyd.h"
#include "rng.h"

#define CELLS 120
#define ITERS 3
#define SEED 2026
#define PIXELS 800.0
#define JITTER 0.2 /* of the vertex's shortest film: no film can cross another */

/* The length of the shortest film at vertex v of d. */
static double shortest_film(const dcel *d, uint32_t v)
{
    double m = INFINITY;
    uint32_t h = d->vhalf[v];
    do {
        uint32_t w = dcel_dest(d, h);
        m = fmin(m, hypot(d->x[w] - d->x[v], d->y[w] - d->y[v]));
        h = d->he[dcel_twin(h)].next;
    } while (h != d->vhalf[v]);
    return m;
}

int main(void)
{
    rng *r = rng_alloc(SEED);
    dcel *d = NULL;
    char msg[256];
    if (!r || lloyd_generate(CELLS, r, DCEL_SQUARE, ITERS, true, &d, msg, sizeof msg)) {
        fprintf(stderr, "make_foam_photo: %s\n", msg);
        return 1;
    }
    model_foam f;
    if (import_export(d, &f)) return 1;
    double *x = (double *)f.x, *y = (double *)f.y;
    for (size_t v = 0; v < f.nv; v++) { /* every vertex is live: export keeps the numbering */
        double h = JITTER * shortest_film(d, (uint32_t)v) / sqrt(2.0);
        bool wx = x[v] == 0 || x[v] == 1, wy = y[v] == 0 || y[v] == 1;
        if (!wx) x[v] += h * (2 * rng_uniform(r) - 1);
        if (!wy) y[v] += h * (2 * rng_uniform(r) - 1);
        x[v] = round(PIXELS * x[v] * 100) / 100;
        y[v] = round(PIXELS * (1 - y[v]) * 100) / 100;
    }
    dcel *check = NULL;
    if (import_build(&f, false, &check, msg, sizeof msg)) {
        fprintf(stderr, "make_foam_photo: the jittered foam does not import: %s\n", msg);
        return 1;
    }
    printf("{\"vertices\": [");
    for (size_t v = 0; v < f.nv; v++)
        printf("%s[%.2f, %.2f]", v ? ", " : "", x[v], y[v]);
    printf("],\n \"cells\": [");
    for (size_t c = 0; c < f.ncells; c++) {
        printf("%s[", c ? ",\n  " : "");
        for (size_t k = f.start[c]; k < f.start[c + 1]; k++)
            printf("%s%u", k > f.start[c] ? ", " : "", f.loops[k]);
        printf("]");
    }
    printf("]}\n");
    dcel_free(check);
    dcel_free(d);
    import_export_free(&f);
    rng_free(r);
    return 0;
}
