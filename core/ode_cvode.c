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
/* CVODE keeps h unless it may change by at least this factor (its default 1.5): past gelation
 * the error test sits on tail densities near their atol, and at 1.5 a run could stay at order 5
 * with a step that shrank after a failure and never grew back (n_max 4096: 1169..1534 steps for
 * rtol 1e-8 x 0.9..1.1, the Voronoi start 1096..2672); at 1.1, 970..990 and 932..940, with the
 * error at most 7.5e-10 (bench_kinetic spread) */
#define CVB_ETA_KEEP 1.1

/* Newton's convergence coefficient (ode_krylov_fns.newton_coef): CVODE's default, and the
 * floor of coef x rtol. The floor raises a coefficient (at most to the default) where the
 * iteration would have to converge near rounding: the kinetic window at n_max 65536, rtol
 * 1e-12, atol 1e-16 took 1.38x the CPU at 0.005 that it takes at 0.1, for the same G to 3e-12
 * (docs/benchmarks.md). */
#define CVB_NEWTON_COEF_DEFAULT 0.1
#define CVB_NEWTON_FLOOR 1e-13

static double newton_coef(double coef, double rtol)
{
    double c = coef > 0 ? coef : CVB_NEWTON_COEF_DEFAULT;
    return fmax(c, fmin(CVB_NEWTON_COEF_DEFAULT, CVB_NEWTON_FLOOR / rtol));
}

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
    bool stepped;    /* CVODE holds an accepted step (its history interpolates within it) */
    N_Vector atv;    /* absolute tolerances per component (k.atol_weight), else NULL */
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

/* ---- vector operations ----
 *
 * CVODE and SPGMR do all their O(dim) work through the N_Vector operations. Debian's SUNDIALS
 * 6.4 is built without optimisation (its N_VDotProd_Serial keeps every operand on the stack:
 * about 20 instructions per entry), so at n_max 4096 those operations were over half of
 * cvode's time (callgrind). The state vector's operation table is set to these plain loops,
 * compiled with the project; every vector CVODE and SPGMR clone from it inherits them. The
 * fused operations (linear combination, scale-add and dot products of several vectors) are
 * provided too, so CVODE makes one pass where its fallback makes several. A sum runs in
 * NV_LANES interleaved partial sums (entry i into lane i mod NV_LANES, the lanes added in a
 * fixed tree): one chain of dependent additions cost about 4 cycles an entry, and the order
 * is the code's, so every build and run adds the same way. */

#define NV_N(v) ((size_t)N_VGetLength(v))
#define NV_D(v) N_VGetArrayPointer(v)

static void nv_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const double *xd = NV_D(x), *yd = NV_D(y);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = a * xd[i] + b * yd[i];
}

static void nv_const(sunrealtype c, N_Vector z)
{
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = c;
}

static void nv_prod(N_Vector x, N_Vector y, N_Vector z)
{
    const double *xd = NV_D(x), *yd = NV_D(y);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = xd[i] * yd[i];
}

static void nv_div(N_Vector x, N_Vector y, N_Vector z)
{
    const double *xd = NV_D(x), *yd = NV_D(y);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = xd[i] / yd[i];
}

static void nv_scale(sunrealtype c, N_Vector x, N_Vector z)
{
    const double *xd = NV_D(x);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = c * xd[i];
}

static void nv_abs(N_Vector x, N_Vector z)
{
    const double *xd = NV_D(x);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = fabs(xd[i]);
}

static void nv_inv(N_Vector x, N_Vector z)
{
    const double *xd = NV_D(x);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = 1 / xd[i];
}

static void nv_addconst(N_Vector x, sunrealtype b, N_Vector z)
{
    const double *xd = NV_D(x);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = xd[i] + b;
}

#define NV_LANES 4

static double lanes_total(const double l[NV_LANES])
{
    return (l[0] + l[1]) + (l[2] + l[3]);
}

static sunrealtype nv_dotprod(N_Vector x, N_Vector y)
{
    const double *xd = NV_D(x), *yd = NV_D(y);
    double l[NV_LANES] = {0, 0, 0, 0};
    size_t n = NV_N(x), i = 0;
    for (; i + NV_LANES <= n; i += NV_LANES)
        for (int k = 0; k < NV_LANES; k++)
            l[k] += xd[i + k] * yd[i + k];
    for (int k = 0; i < n; i++, k++)
        l[k] += xd[i] * yd[i];
    return lanes_total(l);
}

static sunrealtype nv_maxnorm(N_Vector x)
{
    const double *xd = NV_D(x);
    double m = 0;
    for (size_t i = 0, n = NV_N(x); i < n; i++)
        m = fabs(xd[i]) > m ? fabs(xd[i]) : m;
    return m;
}

static sunrealtype nv_wsqrsum(N_Vector x, N_Vector w)
{
    const double *xd = NV_D(x), *wd = NV_D(w);
    double l[NV_LANES] = {0, 0, 0, 0};
    size_t n = NV_N(x), i = 0;
    for (; i + NV_LANES <= n; i += NV_LANES)
        for (int k = 0; k < NV_LANES; k++) {
            double p = xd[i + k] * wd[i + k];
            l[k] += p * p;
        }
    for (int k = 0; i < n; i++, k++) {
        double p = xd[i] * wd[i];
        l[k] += p * p;
    }
    return lanes_total(l);
}

static sunrealtype nv_wrmsnorm(N_Vector x, N_Vector w)
{
    return sqrt(nv_wsqrsum(x, w) / (double)NV_N(x));
}

static sunrealtype nv_min(N_Vector x)
{
    const double *xd = NV_D(x);
    double m = xd[0];
    for (size_t i = 1, n = NV_N(x); i < n; i++)
        m = xd[i] < m ? xd[i] : m;
    return m;
}

static void nv_compare(sunrealtype c, N_Vector x, N_Vector z)
{
    const double *xd = NV_D(x);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++)
        zd[i] = fabs(xd[i]) >= c ? 1 : 0;
}

/* z = sum_j c_j X_j; z may be one of the X_j (each entry reads its own index only). */
static int nv_linearcombination(int nv, sunrealtype *c, N_Vector *X, N_Vector z)
{
    enum { MAXV = 16 };
    if (nv > MAXV) { /* CVODE asks for at most q + 1 <= 6 */
        nv_scale(c[0], X[0], z);
        for (int j = 1; j < nv; j++)
            nv_linearsum(c[j], X[j], 1, z, z);
        return 0;
    }
    const double *xd[MAXV];
    for (int j = 0; j < nv; j++)
        xd[j] = NV_D(X[j]);
    double *zd = NV_D(z);
    for (size_t i = 0, n = NV_N(z); i < n; i++) {
        double s = c[0] * xd[0][i];
        for (int j = 1; j < nv; j++)
            s += c[j] * xd[j][i];
        zd[i] = s;
    }
    return 0;
}

/* Z_j = a_j x + Y_j. */
static int nv_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    const double *xd = NV_D(x);
    for (int j = 0; j < nv; j++) {
        const double *yd = NV_D(Y[j]);
        double *zd = NV_D(Z[j]);
        for (size_t i = 0, n = NV_N(x); i < n; i++)
            zd[i] = a[j] * xd[i] + yd[i];
    }
    return 0;
}

static int nv_dotprodmulti(int nv, N_Vector x, N_Vector *Y, sunrealtype *d)
{
    for (int j = 0; j < nv; j++)
        d[j] = nv_dotprod(x, Y[j]);
    return 0;
}

static void fast_ops(N_Vector v)
{
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = nv_linearsum;
    o->nvconst = nv_const;
    o->nvprod = nv_prod;
    o->nvdiv = nv_div;
    o->nvscale = nv_scale;
    o->nvabs = nv_abs;
    o->nvinv = nv_inv;
    o->nvaddconst = nv_addconst;
    o->nvdotprod = nv_dotprod;
    o->nvdotprodlocal = nv_dotprod;
    o->nvmaxnorm = nv_maxnorm;
    o->nvmaxnormlocal = nv_maxnorm;
    o->nvwrmsnorm = nv_wrmsnorm;
    o->nvwsqrsumlocal = nv_wsqrsum;
    o->nvmin = nv_min;
    o->nvminlocal = nv_min;
    o->nvcompare = nv_compare;
    o->nvlinearcombination = nv_linearcombination;
    o->nvscaleaddmulti = nv_scaleaddmulti;
    o->nvdotprodmulti = nv_dotprodmulti;
}

/* ---- life cycle ---- */

static void drop_solver(cvb *c)
{
    c->stepped = false;
    if (c->mem) CVodeFree(&c->mem);
    if (c->ls) SUNLinSolFree(c->ls);
    c->mem = NULL;
    c->ls = NULL;
}

static void drop_vectors(cvb *c)
{
    if (c->y) N_VDestroy(c->y);
    if (c->ele) N_VDestroy(c->ele);
    if (c->atv) N_VDestroy(c->atv);
    free(c->ysave);
    c->y = c->ele = c->atv = NULL;
    c->ysave = NULL;
}

/* Vectors for dim (all or nothing; the old ones are kept on failure). */
static int make_vectors(cvb *c, size_t dim)
{
    N_Vector y = N_VNew_Serial((sunindextype)dim, c->sun);
    N_Vector e = N_VNew_Serial((sunindextype)dim, c->sun);
    N_Vector a = c->k.atol_weight ? N_VNew_Serial((sunindextype)dim, c->sun) : NULL;
    double *ys = malloc(dim * sizeof *ys);
    if (!y || !e || !ys || (c->k.atol_weight && !a)) {
        if (y) N_VDestroy(y);
        if (e) N_VDestroy(e);
        if (a) N_VDestroy(a);
        free(ys);
        return ODE_ENOMEM;
    }
    fast_ops(y);
    fast_ops(e);
    drop_solver(c);
    drop_vectors(c);
    c->y = y;
    c->ele = e;
    c->atv = a;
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
    if (c->atv) {
        double *a = N_VGetArrayPointer(c->atv);
        for (size_t i = 0; i < c->dim; i++)
            a[i] = c->atol * c->k.atol_weight(i, c->dim, c->ctx) / sq;
        if (rc == CV_SUCCESS) rc = CVodeSVtolerances(c->mem, c->rtol / sq, c->atv);
    } else if (rc == CV_SUCCESS) {
        rc = CVodeSStolerances(c->mem, c->rtol / sq, c->atol / sq);
    }
    if (rc == CV_SUCCESS) rc = CVodeSetMaxOrd(c->mem, CVB_MAX_ORDER);
    if (rc == CV_SUCCESS) rc = CVodeSetEtaFixedStepBounds(c->mem, 0, CVB_ETA_KEEP);
    if (rc == CV_SUCCESS) rc = CVodeSetMaxErrTestFails(c->mem, CVB_FAIL_STEPS);
    if (rc == CV_SUCCESS) rc = CVodeSetMaxConvFails(c->mem, CVB_FAIL_STEPS);
    if (rc == CV_SUCCESS) rc = CVodeSetInitStep(c->mem, c->st->h);
    if (rc == CV_SUCCESS) rc = CVodeSetLinearSolver(c->mem, c->ls, NULL);
    if (rc == CV_SUCCESS) rc = CVodeSetJacTimes(c->mem, cb_jtsetup, cb_jtimes);
    if (rc == CV_SUCCESS) rc = CVodeSetPreconditioner(c->mem, cb_psetup, cb_psolve);
    if (rc == CV_SUCCESS)
        rc = CVodeSetNonlinConvCoef(c->mem, newton_coef(c->k.newton_coef, c->rtol));
    if (rc != CV_SUCCESS) {
        drop_solver(c);
        return rc == CV_MEM_FAIL ? ODE_ENOMEM : ODE_EFAIL;
    }
    c->tstop = false;
    c->stepped = false;
    return ODE_OK;
}

/* Error summary of the step just accepted (as ode.c's for GSL). */
static void record_error(cvb *c, const double *y)
{
    if (CVodeGetEstLocalErrors(c->mem, c->ele) != CV_SUCCESS) return;
    const double *e = N_VGetArrayPointer(c->ele), *at = c->atv ? N_VGetArrayPointer(c->atv) : NULL;
    double rel = 0, mx = 0, sq = sqrt((double)c->dim);
    for (size_t i = 0; i < c->dim; i++) {
        double a = fabs(e[i]);
        double r = a / ((at ? at[i] * sq : c->atol) + c->rtol * fabs(y[i]));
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
    c->stepped = true;
    record_error(c, y);
    return ODE_OK;
}

int cvb_interpolate(cvb *c, double t, double *y)
{
    if (!c->mem || !c->stepped) return ODE_EFAIL;
    /* CVODE checks t against its last step [tn - hu, tn], with its own rounding allowance (after
     * a stop time, tn may sit a few ulps from the time cvb_step returned). The error
     * estimate's vector is free between steps (record_error refills it after each one). */
    if (CVodeGetDky(c->mem, t, 0, c->ele) != CV_SUCCESS) return ODE_EFAIL;
    const double *v = N_VGetArrayPointer(c->ele);
    for (size_t i = 0; i < c->dim; i++)
        if (!isfinite(v[i])) return ODE_EFAIL;
    memcpy(y, v, c->dim * sizeof *y);
    return ODE_OK;
}
