/* geltime.h -- the blow-up time of a moment (the gelation time T_gel) from a closed scalar
 * equation integrated beside an ODE trajectory.
 *
 * Near gelation m2 -> infinity, but x = 1/m2 crosses zero at T_gel with a finite slope, so
 * the scalar equation for x is integrated instead, step by step of the trajectory that feeds
 * its inputs (for the foam: u_3, docs/models.md §4), with the inputs interpolated between the
 * trajectory's points by cubic Hermite from their values and derivatives. Three integrations
 * run side by side: RK4 with 8 and 16 substeps per trajectory step (Hermite inputs) and 16
 * substeps with linear inputs; the reported root is the finest one, its error bound the spread
 * of the three (integration and interpolation error). Deterministic: the result depends only
 * on the trajectory's points. */
#ifndef FOAM_GELTIME_H
#define FOAM_GELTIME_H

#include <stdbool.h>
#include <stddef.h>

#define GT_INPUTS 4 /* inputs the rate may read */

/* dx/dt at time t, x, and the interpolated inputs in[0..k-1]. Must be finite where x > 0. */
typedef double (*gt_rate_fn)(double t, double x, const double *in, void *ctx);

typedef struct geltime {
    double x[3];    /* x of the three integrations at t */
    double root[3]; /* their roots, < 0 until found */
    double t;       /* time reached */
    bool done;      /* every integration found its root (or failed: nonfinite rate) */
    bool failed;
} geltime;

/* Start at t0 with x0 = 1/m2(t0) > 0. This function can't fail. */
void gt_init(geltime *g, double t0, double x0);

/* The trajectory moved from g->t to t1 > g->t; its inputs (k <= GT_INPUTS) were a0 there with
 * derivatives d0, and are a1, d1 at t1. A no-op once done. This function can't fail. */
void gt_advance(geltime *g, double t1, const double *a0, const double *d0, const double *a1,
                const double *d1, size_t k, gt_rate_fn f, void *ctx);

/* True once the root is found: *t = T_gel, *err its error bound (spread of the three). */
bool gt_result(const geltime *g, double *t, double *err);

#endif
