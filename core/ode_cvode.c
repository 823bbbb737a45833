/* ode_cvode.c -- ode.h's ODE_CVODE: SUNDIALS CVODE (6.x) BDF with SPGMR, one internal step per
 * cvb_step (CV_ONE_STEP), the Jacobian-vector product and a left preconditioner supplied by
 * the system, so no matrix is ever formed: memory and cost per step are O(dim) plus what the
 * system's jv and psolve cost.
 *
 * Step contract (as for GSL in ode.c): a step from *t never passes t1, and a step whose
 * attempted size st->h fits before t1 is taken exactly as it would be for any later t1 (CVODE's
 * stop time, which would also shorten the *next* step toward it, is set only when the step
 * would pass t1). CVODE keeps the state itself between steps (its Nordsieck history), so a
 * restart, a resize and any failure make the next step start afresh at order 1 from the state
 * the caller passes; on failure *t and y are unchanged. CVODE's messages are silenced: every
 * return code is mapped to an ODE_E* code. */
#include "ode_cvode.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#define CVB_MAXL 20       /* Krylov subspace dimension of SPGMR */
#define CVB_MAX_ORDER 5   /* BDF orders 1..5 */
#define CVB_FAIL_STEPS 50 /* error test or convergence failures in one step before giving up */

struct cvb {
    size_t dim;
    double atol, rtol;
    ode_rhs_fn rhs;
    ode_krylov_fns k;
    void *ctx;
    ode_stats *st;
    SUNContext sun;
    void *mem;       /* CVODE memory; NULL until the first step after a (re)start */
    N_Vector y, ele; /* CVODE's state and its local error estimate */
    SUNLinearSolver ls;
    double *ysave; /* the caller's state before a step, restored on failure */
    bool aborted;  /* a call returned ODE_CALL_ABORT during the current step */
    bool tstop;    /* CVODE's stop time is set (to the current t1) */
};

/* ---- callbacks: count, remember an abort, pass the sign convention through ---- */

static int status_of(cvb *c, int rc)
{
    if (rc == ODE_CALL_ABORT) c->aborted = true;
    return rc == 0 ? 0 : rc < 0 ? -1 : 1; /* CVODE: < 0 unrecoverable, > 0 retry shorter */
}

static int cb_rhs(sunrealtype t, N_Vector y, N_Vector f, void *ud)
{
    cvb *c = ud;
    if (c->aborted) return -1;
    c->st->rhs_evals++;
    return status_of(c, c->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(f), c->ctx));
}

static int cb_jtsetup(sunrealtype t, N_Vector y, N_Vector fy, void *ud)
{
    (void)t;
    cvb *c = ud;
    if (c->aborted) return -1;
    c->st->jac_evals++;
    return status_of(c, c->k.setup(N_VGetArrayPointer(y), N_VGetArrayPointer(fy), c->ctx));
}

static int cb_jtimes(N_Vector v, N_Vector jv, sunrealtype t, N_Vector y, N_Vector fy, void *ud,
                     N_Vector tmp)
{
    (void)t, (void)y, (void)fy, (void)tmp;
    cvb *c = ud;
    if (c->aborted) return -1;
    c->st->jv_evals++;
    return status_of(c, c->k.jv(N_VGetArrayPointer(v), N_VGetArrayPointer(jv), c->ctx));
}

/* The preconditioner shares the Jacobian-vector product's linearisation, which CVODE's linear
 * solver setup refreshes (jtsetup) just before it calls this: nothing to do here. */
static int cb_psetup(sunrealtype t, N_Vector y, N_Vector fy, sunbooleantype jok,
                     sunbooleantype *jcur, sunrealtype gamma, void *ud)
{
    (void)t, (void)y, (void)fy, (void)gamma, (void)ud;
    *jcur = jok ? SUNFALSE : SUNTRUE;
    return 0;
}

static int cb_psolve(sunrealtype t, N_Vector y, N_Vector fy, N_Vector r, N_Vector z,
                     sunrealtype gamma, sunrealtype delta, int lr, void *ud)
{
    (void)t, (void)y, (void)fy, (void)delta, (void)lr;
    cvb *c = ud;
    if (c->aborted) return -1;
    c->st->psolves++;
    return status_of(c, c->k.psolve(N_VGetArrayPointer(r), N_VGetArrayPointer(z), gamma, c->ctx));
}

static void cb_silent(int code, const char *module, const char *fn, char *msg, void *ud)
{
    (void)code, (void)module, (void)fn, (void)msg, (void)ud;
}

/* ---- life cycle ---- */

static void drop_solver(cvb *c)
{
    if (c->mem) CVodeFree(&c->mem);
    if (c->ls) SUNLinSolFree(c->ls);
    c->mem = NULL;
    c->ls = NULL;
}

static void drop_vectors(cvb *c)
{
    if (c->y) N_VDestroy(c->y);
    if (c->ele) N_VDestroy(c->ele);
    free(c->ysave);
    c->y = c->ele = NULL;
    c->ysave = NULL;
}

/* Vectors for dim (all or nothing; the old ones are kept on failure). */
static int make_vectors(cvb *c, size_t dim)
{
    N_Vector y = N_VNew_Serial((sunindextype)dim, c->sun);
    N_Vector e = N_VNew_Serial((sunindextype)dim, c->sun);
    double *ys = malloc(dim * sizeof *ys);
    if (!y || !e || !ys) {
        if (y) N_VDestroy(y);
        if (e) N_VDestroy(e);
        free(ys);
        return ODE_ENOMEM;
    }
    drop_solver(c);
    drop_vectors(c);
    c->y = y;
    c->ele = e;
    c->ysave = ys;
    c->dim = dim;
    return ODE_OK;
}

cvb *cvb_alloc(size_t dim, double atol, double rtol, ode_rhs_fn rhs, const ode_krylov_fns *k,
               void *ctx, ode_stats *st)
{
    if (dim < 1 || !rhs || !k || !k->setup || !k->jv || !k->psolve) return NULL;
    cvb *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->atol = atol;
    c->rtol = rtol;
    c->rhs = rhs;
    c->k = *k;
    c->ctx = ctx;
    c->st = st;
    if (SUNContext_Create(NULL, &c->sun) != 0) {
        free(c);
        return NULL;
    }
    if (make_vectors(c, dim)) {
        cvb_free(c);
        return NULL;
    }
    return c;
}

void cvb_free(cvb *c)
{
    if (!c) return;
    drop_solver(c);
    drop_vectors(c);
    if (c->sun) SUNContext_Free(&c->sun);
    free(c);
}

void cvb_restart(cvb *c)
{
    drop_solver(c);
}

int cvb_resize(cvb *c, size_t dim)
{
    return dim == c->dim ? ODE_OK : make_vectors(c, dim);
}

/* A fresh CVODE at (t, y) trying the step c->st->h first. */
static int start(cvb *c, double t, const double *y)
{
    memcpy(N_VGetArrayPointer(c->y), y, c->dim * sizeof *y);
    c->mem = CVodeCreate(CV_BDF, c->sun);
    c->ls = SUNLinSol_SPGMR(c->y, SUN_PREC_LEFT, CVB_MAXL, c->sun);
    if (!c->mem || !c->ls) {
        drop_solver(c);
        return ODE_ENOMEM;
    }
    int rc = CVodeInit(c->mem, cb_rhs, t, c->y);
    if (rc == CV_SUCCESS) rc = CVodeSetErrHandlerFn(c->mem, cb_silent, NULL);
    if (rc == CV_SUCCESS) rc = CVodeSetUserData(c->mem, c);
    /* CVODE tests the weighted RMS norm; tolerances divided by sqrt(dim) make it the weighted
     * 2-norm, which bounds GSL's max norm: the same meaning of atol and rtol for all methods */
    double sq = sqrt((double)c->dim);
    if (rc == CV_SUCCESS) rc = CVodeSStolerances(c->mem, c->rtol / sq, c->atol / sq);
    if (rc == CV_SUCCESS) rc = CVodeSetMaxOrd(c->mem, CVB_MAX_ORDER);
    if (rc == CV_SUCCESS) rc = CVodeSetMaxErrTestFails(c->mem, CVB_FAIL_STEPS);
    if (rc == CV_SUCCESS) rc = CVodeSetMaxConvFails(c->mem, CVB_FAIL_STEPS);
    if (rc == CV_SUCCESS) rc = CVodeSetInitStep(c->mem, c->st->h);
    if (rc == CV_SUCCESS) rc = CVodeSetLinearSolver(c->mem, c->ls, NULL);
    if (rc == CV_SUCCESS) rc = CVodeSetJacTimes(c->mem, cb_jtsetup, cb_jtimes);
    if (rc == CV_SUCCESS) rc = CVodeSetPreconditioner(c->mem, cb_psetup, cb_psolve);
    if (rc != CV_SUCCESS) {
        drop_solver(c);
        return rc == CV_MEM_FAIL ? ODE_ENOMEM : ODE_EFAIL;
    }
    c->tstop = false;
    return ODE_OK;
}

/* Error summary of the step just accepted (as ode.c's for GSL). */
static void record_error(cvb *c, const double *y)
{
    if (CVodeGetEstLocalErrors(c->mem, c->ele) != CV_SUCCESS) return;
    const double *e = N_VGetArrayPointer(c->ele);
    double rel = 0, mx = 0;
    for (size_t i = 0; i < c->dim; i++) {
        double a = fabs(e[i]);
        double r = a / (c->atol + c->rtol * fabs(y[i]));
        if (a > mx) mx = a;
        if (r > rel) rel = r;
    }
    c->st->err_last = rel;
    c->st->err_abs += mx;
    c->st->err_run += mx;
}

static int code_of(int rc)
{
    switch (rc) {
    case CV_MEM_FAIL:
        return ODE_ENOMEM;
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
        return ODE_EFUNC;
    case CV_TOO_MUCH_ACC:
    case CV_ERR_FAILURE:
    case CV_CONV_FAILURE:
        return ODE_EUNDERFLOW;
    }
    return ODE_EFAIL;
}

int cvb_step(cvb *c, double *t, double t1, double *y)
{
    memcpy(c->ysave, y, c->dim * sizeof *y);
    c->aborted = false;
    int rc = c->mem ? ODE_OK : start(c, *t, y);
    if (rc) return rc;
    /* a stop time only where this step would pass t1 (it shortens the next step too) */
    bool need = c->st->h > t1 - *t || *t + c->st->h > t1;
    if (need || c->tstop) {
        if (CVodeSetStopTime(c->mem, need ? t1 : INFINITY) != CV_SUCCESS) return ODE_EFAIL;
        c->tstop = need;
    }
    long ef0 = 0, cf0 = 0, ef = 0, cf = 0;
    CVodeGetNumErrTestFails(c->mem, &ef0);
    CVodeGetNumNonlinSolvConvFails(c->mem, &cf0);
    sunrealtype tret = *t;
    int cr = CVode(c->mem, t1, c->y, &tret, CV_ONE_STEP);
    CVodeGetNumErrTestFails(c->mem, &ef);
    CVodeGetNumNonlinSolvConvFails(c->mem, &cf);
    c->st->failed += (uint64_t)(ef - ef0 + cf - cf0);
    const double *yn = N_VGetArrayPointer(c->y);
    bool ok = (cr == CV_SUCCESS || cr == CV_TSTOP_RETURN) && !c->aborted && isfinite(tret);
    for (size_t i = 0; i < c->dim && ok; i++)
        ok = isfinite(yn[i]);
    if (!ok) {
        int code = c->aborted                                  ? ODE_ECANCELLED
                   : cr == CV_SUCCESS || cr == CV_TSTOP_RETURN ? ODE_ENONFINITE
                                                               : code_of(cr);
        memcpy(y, c->ysave, c->dim * sizeof *y);
        drop_solver(c); /* the next step starts afresh from the caller's state */
        return code;
    }
    memcpy(y, yn, c->dim * sizeof *y);
    *t = tret > t1 ? t1 : tret;
    if (cr == CV_TSTOP_RETURN) c->tstop = false;
    sunrealtype h = 0;
    CVodeGetCurrentStep(c->mem, &h);
    c->st->h = h;
    c->st->steps++;
    record_error(c, y);
    return ODE_OK;
}
