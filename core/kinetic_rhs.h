/* kinetic_rhs.h -- the right-hand side and Jacobian of the truncated kinetic equations, apart
 * from the model class that integrates them (kinetic.c). State layout (dimension n_max):
 * y[0] = gel side density G (system gel) or side density lost above n_max (system paper);
 * y[1] = cell density lost above n_max; y[n - 1] = u_n for n = 3..n_max. */
#ifndef FOAM_KINETIC_RHS_H
#define FOAM_KINETIC_RHS_H

#include <stddef.h>

#include "conv.h"

#define KIN_SING_EPS 1e-6 /* relative size of S~ (or S) at which the system is singular */

typedef enum {
    KIN_SYS_GEL,  /* MODEL.md 5: the gel is one cell in the draws, valid past gelation */
    KIN_SYS_PAPER /* paper Sec. 4: side mass above n_max is lost */
} kin_system;

/* Singularity codes kin_rhs_eval returns (0 = regular state). */
enum { KIN_REGULAR = 0, KIN_SING_S, KIN_SING_STILDE, KIN_SING_SOL, KIN_SING_FFT };

typedef struct kin_rhs kin_rhs;

/* Workspace for system sys truncated at nmax >= 6, creation term by convolution cm. Returns
 * NULL on allocation failure or nmax < 6. */
kin_rhs *kin_rhs_alloc(kin_system sys, size_t nmax, conv_method cm);
void kin_rhs_free(kin_rhs *r); /* NULL is a no-op */

/* f = dy/dt at y (dimension nmax) and, if jac is not NULL, the dense Jacobian
 * jac[i * nmax + j] = d f_i / d y_j. Returns KIN_REGULAR or the singularity code (then f and
 * jac are unspecified). */
int kin_rhs_eval(kin_rhs *r, const double *y, double *f, double *jac);

/* What a singularity code means, in words. This function can't fail. */
const char *kin_sing_text(int code);

/* The convolution plan (for its method and error floor). This function can't fail. */
const conv *kin_rhs_conv(const kin_rhs *r);

#endif
