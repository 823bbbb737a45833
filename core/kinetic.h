/* kinetic.h -- the kinetic (mean-field hydrodynamic limit) model: class and test accessors.
 *
 * Presets: hex (u_6(0) = 1), voronoi (the Poisson-Voronoi n-gon law of the infinite plane,
 * pvlaw.h; with option sites = N, the n-gon frequencies of a Voronoi diagram of N sites drawn
 * from the seed and clipped to the square), custom (option histogram, normalised to sum 1).
 * `cells` (default KIN_CELLS_DEFAULT) is the time scale only: k ruptures advance t by k/cells.
 * Reported: summary.cells = cells m0, histogram counts = cells u_n for u_n >= 1e-15,
 * max_sides = largest n with cells u_n >= 0.5 (gel system: or the gel's cells G sides if
 * larger), gel_fraction = G / (S + G) (paper: lost / (S + lost)); diagnostics fields: see
 * kin_diagnostics in kinetic.c (status, stop_reason, moments, defects, solver counters,
 * gelation-time estimate). A singular state (S~ -> 0 / p3 -> 1, S -> 0, S/(S+G) -> 0), step
 * size underflow or a non-finite step ends the integration with MODEL_STOP_NUMERIC and a
 * "status" saying where and why; the instance stays queryable. GSL's error handler must be
 * off (gsl_set_error_handler_off) in the process: all GSL return codes are checked. */
#ifndef FOAM_KINETIC_H
#define FOAM_KINETIC_H

#include <stddef.h>
#include <stdint.h>

#include "kinetic_rhs.h"
#include "model.h"

#define KIN_NMAX_MAX 1048576 /* largest n_max accepted */
/* largest n_max for the dense-Jacobian steppers (msbdf, bsimp): their LU cannot poll the
 * cancel flag, and GSL's LU takes 0.19 s at 1024 against 2.1 s at 2048 (measured) */
#define KIN_IMPLICIT_NMAX 1024
#define KIN_CELLS_DEFAULT 1000000 /* time scale when the request gives cells = 0 */

extern const model_class kinetic_class;

/* The state layout is kinetic_rhs.h's. */

/* Length of the reported state: the n_max it was reported at (cvode's window may have halved
 * since; kin_width is what is integrated now). This function can't fail. */
size_t kin_dim(const model *m);
/* The reported state vector (kin_dim entries, layout above). This function can't fail. */
const double *kin_state(const model *m);
/* The n_max integrated now (n_active; cvode's window). This function can't fail. */
size_t kin_width(const model *m);
/* u_n (0 outside 3..n_max; may be slightly negative at the solver's error level). This
 * function can't fail. */
double kin_u(const model *m, int64_t n);
/* Right-hand side f (and, if jac is not NULL, the dense Jacobian jac[i * dim + j]) of the
 * instance's system at the state y of dimension dim = kin_width(m). Returns KIN_REGULAR or the
 * singularity code (then f and jac are unspecified). */
int kin_eval(model *m, const double *y, double *f, double *jac);

#endif
