/* kinetic_rhs.h -- the right-hand side and Jacobian of the truncated kinetic equations, apart
 * from the model class that integrates them (kinetic.c). State layout (dimension n_max):
 * y[0] = gel side density G (system gel) or side density lost above n_max (system paper);
 * y[1] = cell density lost above n_max; y[n - 1] = u_n for n = 3..n_max. */
#ifndef FOAM_KINETIC_RHS_H
#define FOAM_KINETIC_RHS_H

#include <stdbool.h>
#include <stddef.h>

#include "conv.h"

#define KIN_SING_EPS 1e-6 /* relative size of S~ (or S) at which the system is singular */

typedef enum {
    KIN_SYS_GEL,  /* docs/models.md §5: the gel is one cell in the draws, valid past gelation */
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

/* du_3/dt alone at y (dimension nmax), in O(nmax) without the convolution (u_3's creation
 * needs only u_3 and u_4). Returns as kin_rhs_eval. */
int kin_rhs_du3(kin_system sys, const double *y, size_t nmax, double *du3);

/* Prepare r for kin_rhs_jv (its work arrays and the convolution's second buffer). Returns 0,
 * or -1 on allocation failure. */
int kin_rhs_want_jv(kin_rhs *r);
/* out = J v, J the Jacobian at the state of the last regular kin_rhs_eval on r, in
 * O(n_max log n_max) (one cross convolution) without forming J. Returns KIN_REGULAR, or a
 * singularity code when there is no regular evaluation to linearise at (or the FFT failed). */
int kin_rhs_jv(kin_rhs *r, const double *v, double *out);
/* z = P^-1 r for P = I - gamma (diagonal + superdiagonal of that J): the preconditioner of a
 * Newton-Krylov solve, O(n_max). Returns as kin_rhs_jv. */
int kin_rhs_psolve(kin_rhs *r, const double *rv, double *z, double gamma);

/* What a singularity code means, in words. This function can't fail. */
const char *kin_sing_text(int code);

/* Whether the creation term's FFT adds the tilted transform (default: yes; conv_set_tilt). This
 * function can't fail. */
void kin_rhs_set_tilt(kin_rhs *r, bool on);

/* The convolution plan (for its method and error floor). This function can't fail. */
const conv *kin_rhs_conv(const kin_rhs *r);

/* Truncate the state y (layout in kinetic.h) of nmax entries at n2 < nmax: the densities
 * u_n, n2 < n <= nmax, leave as the truncation's loss does in the right-hand side (their cells
 * to the lost count y[1], their sides to y[0]) and become 0, so m0 + y[1] and m1 + y[0] keep
 * their values. This function can't fail. */
void kin_truncate(double *y, size_t nmax, size_t n2);

#endif
