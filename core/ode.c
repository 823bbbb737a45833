/* ode.c -- adaptive single steps over GSL odeiv2 with failure recovery and statistics; the
 * Newton-Krylov method is ode_cvode.c's, behind the same calls. */
#include "ode.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "ode_cvode.h"

struct ode {
    ode_method method;
    size_t dim;
    double atol, rtol;
    ode_rhs_fn rhs;
    ode_jac_fn jac;
    void *ctx;
    bool aborted;           /* a call returned ODE_CALL_ABORT during the current ode_step */
    gsl_odeiv2_system sys;  /* the driver keeps a pointer to it: the address must not move */
    gsl_odeiv2_driver *drv; /* GSL methods */
    cvb *cv;                /* ODE_CVODE */
    double *ysave;
    ode_stats st;
};

static const char *const method_names[ODE_NMETHODS] = {"rk8pd", "rkf45", "rkck", "msadams",
                                                       "msbdf", "bsimp", "cvode"};

int ode_method_parse(const char *name, ode_method *out)
{
    for (int i = 0; i < ODE_NMETHODS && name; i++)
        if (strcmp(name, method_names[i]) == 0) {
            *out = (ode_method)i;
            return 0;
        }
    return -1;
}

const char *ode_method_name(ode_method m)
{
    return (unsigned)m < ODE_NMETHODS ? method_names[m] : "?";
}

bool ode_method_implicit(ode_method m)
{
    return m == ODE_MSBDF || m == ODE_BSIMP;
}

bool ode_method_krylov(ode_method m)
{
    return m == ODE_CVODE;
}

static const gsl_odeiv2_step_type *gsl_type(ode_method m)
{
    switch (m) {
    case ODE_RK8PD:
        return gsl_odeiv2_step_rk8pd;
    case ODE_RKF45:
        return gsl_odeiv2_step_rkf45;
    case ODE_RKCK:
        return gsl_odeiv2_step_rkck;
    case ODE_MSADAMS:
        return gsl_odeiv2_step_msadams;
    case ODE_MSBDF:
        return gsl_odeiv2_step_msbdf;
    case ODE_BSIMP:
        return gsl_odeiv2_step_bsimp;
    case ODE_CVODE:
    case ODE_NMETHODS:
        break;
    }
    return NULL;
}

/* GSL trampolines: count calls and turn any refusal into GSL_EBADFUNC (GSL then restores y);
 * an abort is remembered so that ode_step stops instead of retrying. */
static int call_status(ode *o, int rc)
{
    if (rc == ODE_CALL_ABORT) o->aborted = true;
    return rc ? GSL_EBADFUNC : GSL_SUCCESS;
}

static int tramp_rhs(double t, const double y[], double f[], void *params)
{
    ode *o = params;
    if (o->aborted) return GSL_EBADFUNC;
    o->st.rhs_evals++;
    return call_status(o, o->rhs(t, y, f, o->ctx));
}

static int tramp_jac(double t, const double y[], double *dfdy, double dfdt[], void *params)
{
    ode *o = params;
    o->st.jac_evals++;
    if (o->aborted) return GSL_EBADFUNC;
    memset(dfdt, 0, o->dim * sizeof *dfdt); /* autonomous */
    return call_status(o, o->jac(t, y, dfdy, o->ctx));
}

/* (Re)build the GSL objects for o->dim; on failure the old ones are kept. */
static int build(ode *o, size_t dim)
{
    double *ys = malloc(dim * sizeof *ys);
    if (!ys) return ODE_ENOMEM;
    gsl_odeiv2_system old = o->sys;
    o->sys.dimension = dim;
    /* the "standard" control with a_y = 1, a_dydt = 0: |err_i| <= atol + rtol |y_i| */
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_standard_new(
        &o->sys, gsl_type(o->method), o->st.h, o->atol, o->rtol, 1.0, 0.0);
    if (!d) {
        o->sys = old;
        free(ys);
        return ODE_ENOMEM;
    }
    if (o->drv) gsl_odeiv2_driver_free(o->drv);
    free(o->ysave);
    o->drv = d;
    o->ysave = ys;
    o->dim = dim;
    return ODE_OK;
}

ode *ode_alloc(ode_method m, size_t dim, double atol, double rtol, double h0, ode_rhs_fn rhs,
               ode_jac_fn jac, void *ctx)
{
    if ((unsigned)m >= ODE_NMETHODS || ode_method_krylov(m) || dim < 1 || !rhs ||
        (ode_method_implicit(m) && !jac) || !(atol >= 0) || !(rtol >= 0) || atol + rtol <= 0 ||
        !(h0 > 0) || !isfinite(h0))
        return NULL;
    ode *o = calloc(1, sizeof *o);
    if (!o) return NULL;
    o->method = m;
    o->atol = atol;
    o->rtol = rtol;
    o->rhs = rhs;
    o->jac = jac;
    o->ctx = ctx;
    o->sys.function = tramp_rhs;
    o->sys.jacobian = jac ? tramp_jac : NULL;
    o->sys.params = o;
    o->st.h = h0;
    if (build(o, dim)) {
        free(o);
        return NULL;
    }
    return o;
}

ode *ode_alloc_krylov(size_t dim, double atol, double rtol, double h0, ode_rhs_fn rhs,
                      const ode_krylov_fns *k, void *ctx)
{
    if (!(atol >= 0) || !(rtol >= 0) || atol + rtol <= 0 || !(h0 > 0) || !isfinite(h0)) return NULL;
    ode *o = calloc(1, sizeof *o);
    if (!o) return NULL;
    o->method = ODE_CVODE;
    o->atol = atol;
    o->rtol = rtol;
    o->st.h = h0;
    o->cv = cvb_alloc(dim, atol, rtol, rhs, k, ctx, &o->st);
    if (!o->cv) {
        free(o);
        return NULL;
    }
    o->dim = dim;
    return o;
}

void ode_free(ode *o)
{
    if (!o) return;
    cvb_free(o->cv);
    if (o->drv) gsl_odeiv2_driver_free(o->drv);
    free(o->ysave);
    free(o);
}

static void reset(ode *o)
{
    gsl_odeiv2_step_reset(o->drv->s);
    gsl_odeiv2_evolve_reset(o->drv->e);
}

void ode_restart(ode *o, double h0)
{
    assert(h0 > 0);
    if (o->cv)
        cvb_restart(o->cv);
    else
        reset(o);
    o->st.h = h0;
    o->st.err_run = 0;
}

int ode_resize(ode *o, size_t dim)
{
    if (dim < 1) return ODE_EFAIL;
    if (dim == o->dim) return ODE_OK;
    if (o->cv) {
        int rc = cvb_resize(o->cv, dim);
        if (!rc) o->dim = dim;
        return rc;
    }
    return build(o, dim);
}

const ode_stats *ode_get_stats(const ode *o)
{
    return &o->st;
}

bool ode_method_one_step(ode_method m)
{
    return m == ODE_RK8PD || m == ODE_RKF45 || m == ODE_RKCK;
}

bool ode_carries_derivative(const ode *o)
{
    return o->drv && o->drv->e->count > 0;
}

int ode_resume(ode *o, const ode_stats *st, bool carried, double t, const double *y)
{
    assert(st->h > 0 && isfinite(st->h) && ode_method_one_step(o->method));
    o->st = *st;
    if (!carried) return ODE_OK;
    /* GSL evaluates dydt_in afresh only on the first apply after a reset (count 0), then
     * carries each step's exact dydt_out over */
    gsl_odeiv2_evolve *e = o->drv->e;
    o->aborted = false;
    int rc = o->rhs(t, y, e->dydt_out, o->ctx);
    if (rc) return rc == ODE_CALL_ABORT ? ODE_ECANCELLED : ODE_EFUNC;
    memcpy(e->dydt_in, e->dydt_out, o->dim * sizeof *y);
    e->count = 1;
    return ODE_OK;
}

/* Error summary of the step just accepted. */
static void record_error(ode *o, const double *y)
{
    const double *e = o->drv->e->yerr;
    double rel = 0, mx = 0;
    for (size_t i = 0; i < o->dim; i++) {
        double a = fabs(e[i]);
        double r = a / (o->atol + o->rtol * fabs(y[i]));
        if (a > mx) mx = a;
        if (r > rel) rel = r;
    }
    o->st.err_last = rel;
    o->st.err_abs += mx;
    o->st.err_run += mx;
}

int ode_step(ode *o, double *t, double t1, double *y)
{
    assert(t1 > *t);
    if (o->cv) return cvb_step(o->cv, t, t1, y);
    memcpy(o->ysave, y, o->dim * sizeof *y);
    const double t0 = *t;
    const double hmin = 1e-14 * (1 + fabs(t0));
    double h = o->st.h;
    if (!(h > hmin)) h = 2 * hmin;
    o->aborted = false;
    for (;;) {
        unsigned long fails0 = o->drv->e->failed_steps;
        double tt = t0;
        int rc = gsl_odeiv2_evolve_apply(o->drv->e, o->drv->c, o->drv->s, &o->sys, &tt, t1, &h, y);
        o->st.failed += o->drv->e->failed_steps - fails0;
        if (rc == GSL_SUCCESS && o->aborted) rc = GSL_EBADFUNC; /* a stepper that went on */
        if (rc == GSL_SUCCESS) {
            bool finite = isfinite(tt);
            for (size_t i = 0; i < o->dim && finite; i++)
                finite = isfinite(y[i]);
            if (!finite) {
                memcpy(y, o->ysave, o->dim * sizeof *y);
                reset(o);
                return ODE_ENONFINITE;
            }
            *t = tt > t1 ? t1 : tt;
            o->st.steps++;
            o->st.h = h;
            record_error(o, y);
            return ODE_OK;
        }
        /* failure: GSL restores y for function failures; restore anyway for the others */
        memcpy(y, o->ysave, o->dim * sizeof *y);
        reset(o);
        if (o->aborted) {
            o->aborted = false;
            return ODE_ECANCELLED; /* st.h untouched: the next step tries the same size */
        }
        if (rc == GSL_EBADFUNC) {
            /* a trial state left the domain: shorter steps locate the boundary */
            o->st.failed++;
            h *= 0.25;
            if (h < hmin) {
                o->st.h = hmin;
                return ODE_EFUNC;
            }
            continue;
        }
        o->st.h = h > hmin ? h : hmin;
        return rc == GSL_FAILURE ? ODE_EUNDERFLOW : ODE_EFAIL;
    }
}

int ode_interpolate(ode *o, double t, double *y)
{
    return o->cv ? cvb_interpolate(o->cv, t, y) : ODE_EFAIL;
}
