/* ode_cvode.h -- the SUNDIALS CVODE back end of ode.h (internal to ode.c): variable-order BDF
 * with a matrix-free Newton-Krylov (SPGMR) solve, the Jacobian-vector product and the
 * preconditioner given by the system (ode_krylov_fns). Same step contract as ode.h. */
#ifndef FOAM_ODE_CVODE_H
#define FOAM_ODE_CVODE_H

#include <stddef.h>

#include "ode.h"

typedef struct cvb cvb;

/* New integrator; NULL on allocation failure. st is the owning ode's statistics (updated in
 * place: steps, failed, rhs_evals, jac_evals = linearisations, h, errors). */
cvb *cvb_alloc(size_t dim, double atol, double rtol, ode_rhs_fn rhs, const ode_krylov_fns *k,
               void *ctx, ode_stats *st);
void cvb_free(cvb *c); /* NULL is a no-op */
/* The next cvb_step starts afresh (order 1, step st->h) from the state it is given. */
void cvb_restart(cvb *c);
/* New dimension: history is lost. ODE_OK or ODE_ENOMEM (then c is unchanged). */
int cvb_resize(cvb *c, size_t dim);
/* One accepted step as ode_step does. */
int cvb_step(cvb *c, double *t, double t1, double *y);
/* As ode_interpolate. */
int cvb_interpolate(cvb *c, double t, double *y);

#endif
