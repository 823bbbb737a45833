/* ode.h -- one adaptive step at a time of an autonomous ODE system (shared by the kinetic
 * model and its Smoluchowski validation): GSL odeiv2's steppers, and SUNDIALS CVODE's BDF with
 * a matrix-free Newton-Krylov solve for large stiff systems whose Jacobian-vector product is
 * cheap (ode_cvode.c). */
#ifndef FOAM_ODE_H
#define FOAM_ODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef enum {
    ODE_RK8PD,   /* explicit Runge-Kutta Prince-Dormand (8,9) */
    ODE_RKF45,   /* explicit Runge-Kutta-Fehlberg (4,5) */
    ODE_RKCK,    /* explicit Runge-Kutta Cash-Karp (4,5) */
    ODE_MSADAMS, /* explicit/implicit Adams multistep, functional iteration */
    ODE_MSBDF,   /* implicit BDF multistep, needs the Jacobian */
    ODE_BSIMP,   /* implicit Bulirsch-Stoer (Bader-Deuflhard), needs the Jacobian */
    ODE_CVODE,   /* CVODE BDF orders 1-5, Newton-Krylov (SPGMR): needs ode_krylov_fns */
    ODE_NMETHODS
} ode_method;

/* Return codes of ode_step and ode_resize. */
enum {
    ODE_OK = 0,
    ODE_ENOMEM,     /* allocation failed */
    ODE_EFUNC,      /* the system refused every trial state down to the minimum step */
    ODE_EUNDERFLOW, /* the tolerance cannot be met: step size underflow */
    ODE_ENONFINITE, /* a step produced a non-finite value */
    ODE_EFAIL,      /* any other solver failure */
    ODE_ECANCELLED, /* the right-hand side or Jacobian asked to stop (ODE_CALL_ABORT) */
};

/* What a right-hand side or Jacobian call returns besides 0: ODE_CALL_DOMAIN when y is outside
 * the system's domain (the step is then retried shorter), ODE_CALL_ABORT to stop the step at
 * once (ode_step then returns ODE_ECANCELLED with *t and y unchanged). */
enum { ODE_CALL_DOMAIN = 1, ODE_CALL_ABORT = -1 };

/* f = dy/dt at y (autonomous, t is passed for GSL). Returns 0, ODE_CALL_DOMAIN or
 * ODE_CALL_ABORT (any other positive value counts as DOMAIN). Must not call GSL's error
 * handler. */
typedef int (*ode_rhs_fn)(double t, const double *y, double *f, void *ctx);
/* dfdy[i * dim + j] = d f_i / d y_j at y. Returns as ode_rhs_fn does. */
typedef int (*ode_jac_fn)(double t, const double *y, double *dfdy, void *ctx);

/* The linear algebra a Newton-Krylov method (ODE_CVODE) asks of the system. Each returns as
 * ode_rhs_fn does. */
typedef struct ode_krylov_fns {
    /* Linearise at y (f = the right-hand side there): jv and psolve use this point until the
     * next setup. */
    int (*setup)(const double *y, const double *f, void *ctx);
    /* out = J v, J the Jacobian at the linearisation point. */
    int (*jv)(const double *v, double *out, void *ctx);
    /* z = P^-1 r with P ~ I - gamma J, cheap to solve (the preconditioner). */
    int (*psolve)(const double *r, double *z, double gamma, void *ctx);
    /* Optional (NULL: 1 for all): component i of dim gets the absolute tolerance atol times
     * this weight, in (0, 1]. Called when the integrator (re)starts. */
    double (*atol_weight)(size_t i, size_t dim, void *ctx);
    /* Newton's convergence coefficient: the iteration stops once its error estimate is below
     * this fraction of the local error test. 0 for CVODE's default, 0.1. Raised, never past
     * 0.1, where coef x rtol would fall below 1e-13 (ode_cvode.c). */
    double newton_coef;
} ode_krylov_fns;

typedef struct ode_stats {
    uint64_t steps;     /* accepted steps */
    uint64_t failed;    /* rejected trial steps */
    uint64_t rhs_evals; /* calls of the right-hand side */
    uint64_t jac_evals; /* calls of the Jacobian (ODE_CVODE: linearisations) */
    uint64_t jv_evals;  /* ODE_CVODE: Jacobian-vector products (Krylov iterations) */
    uint64_t psolves;   /* ODE_CVODE: preconditioner solves */
    double h;           /* step size the next step will try */
    double err_last;    /* last accepted step: max_i |yerr_i| / (atol + rtol |y_i|) (<= ~1) */
    double err_abs;     /* sum over accepted steps of max_i |yerr_i|: a crude global bound */
    double err_run;     /* the same sum since ode_alloc or the last ode_restart */
} ode_stats;

typedef struct ode ode;

/* Method by name ("rk8pd", "rkf45", "rkck", "msadams", "msbdf", "bsimp", "cvode"); returns 0,
 * or -1 for an unknown name (then *out is unchanged). */
int ode_method_parse(const char *name, ode_method *out);
/* The method's name. This function can't fail. */
const char *ode_method_name(ode_method m);
/* True for the methods that call the dense Jacobian (msbdf, bsimp). This function can't fail. */
bool ode_method_implicit(ode_method m);
/* True for the Newton-Krylov methods (ode_alloc_krylov). This function can't fail. */
bool ode_method_krylov(ode_method m);

/* New integrator for a system of dim >= 1 equations with the standard GSL error control
 * |err_i| <= atol + rtol |y_i| (atol >= 0, rtol >= 0, not both 0). jac may be NULL only for
 * explicit methods. h0 > 0 is the first trial step. Returns NULL on allocation failure or
 * invalid arguments. ctx is passed to rhs and jac. */
ode *ode_alloc(ode_method m, size_t dim, double atol, double rtol, double h0, ode_rhs_fn rhs,
               ode_jac_fn jac, void *ctx);
/* The same for ODE_CVODE: the linear algebra comes from k (copied), which must set setup, jv
 * and psolve. The error test is the weighted 2-norm, sqrt(sum_i (err_i / (atol_i + rtol
 * |y_i|))^2) <= 1 with atol_i = atol k->atol_weight(i) (atol without it), which implies the
 * max-norm test of the GSL methods. */
ode *ode_alloc_krylov(size_t dim, double atol, double rtol, double h0, ode_rhs_fn rhs,
                      const ode_krylov_fns *k, void *ctx);
void ode_free(ode *o); /* NULL is a no-op */

/* Change the dimension (the caller extends its state vector). Multistep history is lost;
 * statistics and the step size are kept. ODE_OK or ODE_ENOMEM (then o is unchanged). */
int ode_resize(ode *o, size_t dim);

/* One accepted step from *t toward t1 > *t (never past t1), updating *t and y. Trial states
 * the system refuses are retried with halved steps down to hmin = 1e-14 (1 + |t|); failure
 * then is ODE_EFUNC. On any failure *t and y are unchanged. After ODE_ECANCELLED the step
 * size is unchanged, so a one-step method (rk8pd, rkf45, rkck) continues exactly as if the
 * step had not been tried; multistep history (msadams, msbdf) and bsimp's state restart. */
int ode_step(ode *o, double *t, double t1, double *y);

/* ODE_CVODE: the state at t within the last accepted step, [t_n - h_n, t_n], by the method's
 * own interpolating polynomial (CVODE's dense output, of the order of that step), into y: a
 * function of the steps taken alone. ODE_OK, or ODE_EFAIL when there is no such step (another
 * method, no step since a start, a restart, a resize or a failure; t outside it). */
int ode_interpolate(ode *o, double t, double *y);

/* Start afresh, as a new integrator would: the next ode_step is not a continuation (GSL's
 * step and evolve objects are reset, multistep history dropped) and tries h0 > 0 first.
 * Statistics are kept, except err_run, which restarts at 0. This function can't fail. */
void ode_restart(ode *o, double h0);

/* Statistics so far. This function can't fail. */
const ode_stats *ode_get_stats(const ode *o);
/* True for the one-step methods (rk8pd, rkf45, rkck): what an ode_step does depends on t, y
 * and the statistics' step size h alone, so an integrator is continued exactly by a new one
 * given those (ode_resume). This function can't fail. */
bool ode_method_one_step(ode_method m);
/* Checkpoints of a one-step integrator. ode_carries_derivative: whether the next step starts
 * from the derivative the last one ended with (GSL keeps it from step to step; it evaluates
 * afresh after allocation, resize or restart). ode_resume: take the statistics st (its h, the
 * next trial step, > 0 and finite) and, if carried, the derivative at (t, y), recomputed here
 * (not counted: the saved integrator counted it). Then it steps bit for bit, its counters
 * included, as the saved one. ODE_OK, or the right-hand side's refusal (ODE_EFUNC,
 * ODE_ECANCELLED). These need a one-step method. */
bool ode_carries_derivative(const ode *o);
int ode_resume(ode *o, const ode_stats *st, bool carried, double t, const double *y);

#endif
