/* kinetic.c -- the kinetic model class: the kinetic equations of the mean-field chain
 * (kinetic_rhs.c) truncated at n_max, integrated with GSL odeiv2 (ode.c) along a trajectory
 * that no request's end can change, with an automatic n_max, statuses for singular and stiff
 * states, a gelation-time estimate and cancellation. */
#include "kinetic.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conv.h"
#include "geltime.h"
#include "kinetic_rhs.h"
#include "ode.h"
#include "pvlaw.h"
#include "voronoi.h"

#define KIN_HIST_MIN 1e-15    /* histogram: densities below this are not listed */
#define KIN_MAXSIDE_CELLS 0.5 /* max_sides: largest n holding at least half an expected cell */
#define KIN_ONSET_LOSS 1e-6   /* t_loss_onset: lost side mass reaches this fraction of S0 */
#define KIN_NMAX_AUTO0 32     /* smallest automatic n_max */
#define KIN_ATOL_SIDES 3.0    /* cvode: atol bounds n u_n / this (lin_atol_weight) */
/* cvode integrates a window n <= n_active of n_max (or of n_max_cap) (window_follow): it
 * doubles once a u_n in its top half exceeds KIN_WINDOW_GROW times its absolute tolerance, and
 * halves once every u_n above its first quarter is below KIN_WINDOW_SHRINK times it. Each resize
 * restarts CVODE at order 1; growing at 1 x atol, a run past gelation could grow within a few
 * steps of a halving and halve back a dozen steps later, four times over (n_max 65536: 1689
 * against 1509 steps, by the last bit of rtol); at 10 x it does not (docs/benchmarks.md) */
#define KIN_WINDOW_GROW 10.0
#define KIN_WINDOW_SHRINK 0.3
/* cvode with the window: Newton's convergence coefficient, against CVODE's default 0.1, at
 * which most of the G error at n_max 65536 was the iteration's (docs/benchmarks.md: Newton's
 * convergence coefficient). Over the whole n_max the far tail's noise makes 0.005 cost more
 * than it gains, so there it stays 0.1. */
#define KIN_NEWTON_COEF 0.005
#define KIN_GEL_DISP 1.8     /* gel-time fit starts once m2 m0 / m1^2 exceeds this */
#define KIN_STALL_H 1e-7     /* a step shorter than this (relative to 1 + t) is "stalled" ... */
#define KIN_STALL_STEPS 1000 /* ... and this many in a row end the integration */
#define KIN_NEAR_SING 1e-3   /* S~/(S+G) below this is next to the singular set S~ = 0 ... */
#define KIN_NEAR_STEPS 20    /* ... where this many stalled steps in a row end it */
#define KIN_LEG_EXPLICIT 64  /* explicit steps to a request's end before an implicit retry */
#define KIN_LEG_MAX 10000    /* steps a leg to a request's end may take at most */
#define KIN_FIT_TAIL 1e-2    /* ... and stops once n > n_max/2 holds this share of m2 */
#define KIN_NMAX_CAP_DEFAULT 4096 /* largest automatic n_max unless n_max_cap says otherwise */
/* the default stepper: 4.5x faster than rk8pd for `foamctl run kinetic hex` (docs/benchmarks.md) */
#define KIN_STEPPER_DEFAULT "cvode"

typedef struct kinetic kinetic;

/* A Newton-Krylov integrator's context: the instance and its own linearisation workspace. */
typedef struct kin_lin {
    kinetic *s;
    kin_rhs *at; /* the evaluation at the last state this integrator's right-hand side saw */
    double *y;   /* ... that state (CVODE linearises at the state it just evaluated) */
    bool valid;  /* at and y hold a regular evaluation */
} kin_lin;

struct kinetic {
    model base;
    kin_system sys;
    ode_method method;
    conv_method convm;
    double rtol, atol;
    double cells;      /* N: t advances 1/N per rupture */
    uint64_t ruptures; /* ruptures accounted so far */
    double t;
    size_t nmax, nmax_cap; /* the dimension integrated now (n_active), and its largest */
    bool nmax_auto;
    bool window;         /* cvode: nmax follows the tail up to nmax_cap (window_follow) ... */
    size_t nmax_floor;   /* ... never below this (the start's own size) */
    int resize_due;      /* cvode: +1 grow, -1 halve, done before the trajectory's next step */
    uint64_t dense_ends; /* cvode: request ends read off the trajectory's dense output */
    uint64_t max_steps;
    /* the running request's cancel flag (NULL outside kin_step, or never cancelled): polled
     * before every solver step and by every right-hand side and Jacobian call */
    const atomic_bool *cancel;
    /* The trajectory is the integrator's own steps from t = 0, whole steps only: (tc, yc) is
     * its last point. The reported state (t, y) at a request's end is, with cvode, the dense
     * output of the trajectory's step that holds it (the trajectory may be one step ahead);
     * with the GSL steppers, whose steps are taken only when they end by the requested time,
     * a separate integration from (tc, yc) that the trajectory never continues from. So where
     * requests end cannot change the trajectory, and stepping k1 then k2 gives bit for bit
     * what k1 + k2 gives. */
    double *y;       /* reported state, layout in kinetic.h, of ny entries (allocated: ycap) ... */
    size_t ny, ycap; /* ... ny is nmax when it was reported: the window may shrink since */
    double *yc;      /* the trajectory's last point, at time tc */
    double *yl;      /* scratch: the end leg's state */
    double tc;
    ode *leg;          /* the end leg's integrator, from (tc, yc) to a request's end: one-step */
    ode *leg_impl;     /* implicit steppers only: the trajectory's method, where leg stalls */
    double err_report; /* error estimate of the reported state */
    uint64_t legs, legs_implicit; /* end legs, and those leg_impl finished */
    /* workspace for nmax */
    kin_rhs *rhs;
    double *fj; /* the RHS the Jacobian call computes along (GSL wants only the matrix) */
    /* cvode only: the trajectory's integrator's linearisation (cvode has no end leg) */
    kin_lin lin_traj;
    ode *o;
    double m0_init, s_init, t_valid;
    /* gelation-time fit: samples of 1/m2, each 10% below the previous */
    double gt[3], gy[3];
    int ng;
    double tgel, tgel_err, t_onset;
    /* T_gel from the closed equation of m2 (geltime.c), fed u_3 along the trajectory */
    geltime m2eq;
    double gt_u3, gt_du3; /* u_3 and its derivative at the trajectory's last point */
    bool fit_frozen;
    /* status */
    int sing;        /* last singularity kin_eval met */
    uint64_t nstall; /* consecutive stalled steps */
    bool dead;       /* the system cannot be continued */
    char status[256];
    char reason[320];
};

#define KIN_STR_(x) #x
#define KIN_STR(x) KIN_STR_(x) /* a number's digits, for the option table's defaults */

static const char *const kin_presets[] = {"hex", "voronoi", "custom", NULL};

#define KIN_VOR_SIDES 256 /* voronoi preset: side counts tallied (a Voronoi cell has ~< 20) */
static const char *const kin_eqs[] = {"gel", "paper", NULL};
static const char *const kin_steppers[] = {"rk8pd", "rkf45", "rkck",  "msadams",
                                           "msbdf", "bsimp", "cvode", NULL};
static const char *const kin_convs[] = {"auto", "direct", "fft", NULL};

static const model_option_spec kin_options[] = {
    {"equations", MODEL_OPT_STRING, 0, 0, kin_eqs, "gel",
     "gel: docs/models.md §5, the gel is one cell in the draws; paper: Sec. 4, mass above n_max "
     "lost"},
    {"histogram", MODEL_OPT_HISTOGRAM, 3, KIN_NMAX_MAX, NULL, NULL,
     "preset custom: initial side number -> density (normalised to sum 1)"},
    {"stepper", MODEL_OPT_STRING, 0, 0, kin_steppers, KIN_STEPPER_DEFAULT,
     "GSL odeiv2 stepper (msbdf and bsimp: dense analytic Jacobian, n_max <= 1024), or cvode: "
     "SUNDIALS BDF, Newton-Krylov with the Jacobian-vector product by FFT (any n_max)"},
    {"rtol", MODEL_OPT_REAL, 1e-14, 0.1, NULL, "1e-8", "relative tolerance per step"},
    /* atol >= 1e-16: near the FFT's absolute floor (~1e-16 S^2) the step control stalls
     * (measured: atol 0 stops at t ~ 6e-8 after 5e4 steps, 1e-20 is 50x slower than 1e-16) */
    {"atol", MODEL_OPT_REAL, 1e-16, 1, NULL, "1e-12",
     "absolute tolerance per step (densities; cvode: on the side densities n u_n / 3)"},
    {"n_max", MODEL_OPT_INT, 0, KIN_NMAX_MAX, NULL, "0",
     "truncation; 0 = automatic: doubled while the side mass above n_max/2 exceeds the tolerance "
     "(cvode with window: n_max_cap, integrated over the window)"},
    {"n_max_cap", MODEL_OPT_INT, 16, KIN_NMAX_MAX, NULL, KIN_STR(KIN_NMAX_CAP_DEFAULT),
     "largest automatic n_max (at most 1024 for implicit steppers)"},
    {"window", MODEL_OPT_BOOL, 0, 0, NULL, "true",
     "cvode: integrate n up to where the densities fall below their atol (doubled and halved as "
     "the tail moves, up to n_max or n_max_cap; diagnostic n_active), not all n_max; false also "
     "keeps CVODE's Newton coefficient 0.1 (the window's is 0.005)"},
    {"convolution", MODEL_OPT_STRING, 0, 0, kin_convs, "auto",
     "creation term: direct sum, FFT, or auto (FFT from n_max = 130)"},
    {"max_steps", MODEL_OPT_INT, 1, 1e9, NULL, "20000",
     "solver steps allowed per step request (then it stops, resumable)"},
    {"sites", MODEL_OPT_INT, 0, VOR_CELLS_MAX, NULL, "0",
     "voronoi preset: 0 = the Poisson-Voronoi n-gon law of the infinite plane (Monte Carlo over "
     "2e9 torus cells, standard error <= 1.1e-5); N = the n-gon frequencies of one diagram of N "
     "sites drawn from the seed and clipped to the square, as meanfield's voronoi start"},
};

/* ---- right-hand side for the integrators ---- */

int kin_eval(model *m, const double *y, double *f, double *jac)
{
    kinetic *s = (kinetic *)m;
    int rc = kin_rhs_eval(s->rhs, y, f, jac);
    if (rc) s->sing = rc;
    return rc;
}

/* cvode: a request's end is read off the trajectory's step that holds it (dense_end), not
 * reached by an end leg. */
static bool dense(const kinetic *s)
{
    return ode_method_krylov(s->method);
}

/* The n_max in effect: with cvode's window its cap, else the dimension integrated. */
static size_t truncation(const kinetic *s)
{
    return s->window ? s->nmax_cap : s->nmax;
}

static bool cancelled(const kinetic *s)
{
    return s->cancel && atomic_load_explicit(s->cancel, memory_order_relaxed);
}

static int ode_rhs(double t, const double *y, double *f, void *ctx)
{
    (void)t;
    if (cancelled(ctx)) return ODE_CALL_ABORT;
    return kin_eval(ctx, y, f, NULL) ? ODE_CALL_DOMAIN : 0;
}

static int ode_jac(double t, const double *y, double *dfdy, void *ctx)
{
    (void)t;
    kinetic *s = ctx;
    if (cancelled(s)) return ODE_CALL_ABORT;
    return kin_eval(ctx, y, s->fj, dfdy) ? ODE_CALL_DOMAIN : 0;
}

/* Newton-Krylov callbacks (ode_krylov_fns): ctx is a kin_lin. The right-hand side is
 * evaluated in the integrator's own workspace and remembers its state, so linearising at the
 * state just evaluated (what CVODE does at every Newton iteration) costs no evaluation. */
static int lin_rhs(double t, const double *y, double *f, void *ctx)
{
    (void)t;
    kin_lin *l = ctx;
    l->valid = false;
    if (cancelled(l->s)) return ODE_CALL_ABORT;
    int rc = kin_rhs_eval(l->at, y, f, NULL);
    if (rc) {
        l->s->sing = rc;
        return ODE_CALL_DOMAIN;
    }
    memcpy(l->y, y, l->s->nmax * sizeof *y);
    l->valid = true;
    return 0;
}

static int lin_setup(const double *y, const double *f, void *ctx)
{
    kin_lin *l = ctx;
    (void)f; /* f(y) itself is not needed, only the coefficients its evaluation leaves */
    if (l->valid && memcmp(y, l->y, l->s->nmax * sizeof *y) == 0) return 0;
    return lin_rhs(0, y, l->s->fj, ctx);
}

static int lin_jv(const double *v, double *out, void *ctx)
{
    kin_lin *l = ctx;
    if (cancelled(l->s)) return ODE_CALL_ABORT;
    return kin_rhs_jv(l->at, v, out) ? ODE_CALL_DOMAIN : 0;
}

static int lin_psolve(const double *r, double *z, double gamma, void *ctx)
{
    kin_lin *l = ctx;
    return kin_rhs_psolve(l->at, r, z, gamma) ? ODE_CALL_DOMAIN : 0;
}

/* cvode's absolute tolerance on u_n is atol KIN_ATOL_SIDES / n (capped at atol): atol bounds
 * the side density n u_n / KIN_ATOL_SIDES (G and the lost cells get atol). The gel G is fed by
 * m2 = sum n^2 u_n and by the products of the tail: with one atol for all u_n, the tail's
 * densities were free to err by ~atol each, far above their values, and that reached G (1.9e-6
 * at t = 0.9, n_max 4096, rtol 1e-8; 2.6e-9 with this weight, and fewer steps: docs/benchmarks.md).
 */
static double lin_atol_weight(size_t i, size_t dim, void *ctx)
{
    (void)dim, (void)ctx;
    double n = (double)i + 1; /* y[n - 1] = u_n */
    return i < 2 || n <= KIN_ATOL_SIDES ? 1 : KIN_ATOL_SIDES / n;
}

static const ode_krylov_fns lin_fns = {lin_setup, lin_jv, lin_psolve, lin_atol_weight, 0};

/* ---- moments and derived quantities ---- */

typedef struct {
    double m0, m1, m2, G, cl, tail, tail2;
} kin_moments;

/* Moments of the state y of len entries (tail: n > len / 2). */
static void moments_of(const double *y, size_t len, kin_moments *o)
{
    memset(o, 0, sizeof *o);
    for (size_t n = len; n >= 3; n--) {
        double u = y[n - 1], dn = (double)n;
        o->m0 += u;
        o->m1 += dn * u;
        o->m2 += dn * dn * u;
        if (2 * n > len) {
            o->tail += dn * u;
            o->tail2 += dn * dn * u;
        }
    }
    o->G = y[0];
    o->cl = y[1];
}

/* Moments of the reported state. */
static void moments(const kinetic *s, kin_moments *o)
{
    moments_of(s->y, s->ny, o);
}

/* ---- workspace for a given n_max ---- */

static void lin_free(kin_lin *l)
{
    kin_rhs_free(l->at);
    free(l->y);
    l->at = NULL;
    l->y = NULL;
    l->valid = false;
}

/* A linearisation workspace for nmax N into *l (all or nothing). */
static int lin_alloc(kinetic *s, size_t N, kin_lin *l)
{
    kin_lin n = {s, kin_rhs_alloc(s->sys, N, s->convm), calloc(N, sizeof(double)), false};
    if (!n.at || !n.y || kin_rhs_want_jv(n.at)) {
        lin_free(&n);
        return MODEL_ENOMEM;
    }
    *l = n;
    return MODEL_OK;
}

static void work_free(kinetic *s)
{
    kin_rhs_free(s->rhs);
    free(s->fj);
    s->rhs = NULL;
    s->fj = NULL;
    lin_free(&s->lin_traj);
}

/* Allocate the workspace for nmax N (all or nothing). */
static int work_alloc(kinetic *s, size_t N)
{
    kin_rhs *r = kin_rhs_alloc(s->sys, N, s->convm);
    /* the GSL steppers' right-hand side keeps the plain transform: its clip zeroes the creation
     * of the far tail below its floor, and those densities stay 0; resolved by the tilted
     * transform, their stiff loss rates (~n) made msadams blow up at n_max 4096 (G nonzero from
     * t = 0.4, max_steps) and raised rk8pd's error at t = 0.7 from 4e-11 to 2e-7. cvode's
     * workspaces (lin_alloc) tilt. */
    if (r) kin_rhs_set_tilt(r, false);
    double *fj = calloc(N, sizeof *fj);
    kin_lin lt = {0};
    /* cvode reads request ends off its trajectory (dense_end): no end leg, one linearisation */
    if (!r || !fj || (dense(s) && lin_alloc(s, N, &lt))) {
        kin_rhs_free(r);
        free(fj);
        lin_free(&lt);
        return MODEL_ENOMEM;
    }
    work_free(s);
    s->rhs = r;
    s->fj = fj;
    s->lin_traj = lt;
    return MODEL_OK;
}

/* The integrators and the workspace from dimension N to N2 (all or nothing): on failure the
 * integrators go back to N, or the instance is given up (dead). */
static int resize_solvers(kinetic *s, size_t N, size_t N2)
{
    if (ode_resize(s->o, N2)) return MODEL_ENOMEM; /* nothing changed yet */
    if ((s->leg && ode_resize(s->leg, N2)) || (s->leg_impl && ode_resize(s->leg_impl, N2)) ||
        work_alloc(s, N2)) {
        if (ode_resize(s->o, N) || (s->leg && ode_resize(s->leg, N)) ||
            (s->leg_impl && ode_resize(s->leg_impl, N)))
            s->dead = true;
        return MODEL_ENOMEM;
    }
    return MODEL_OK;
}

static int grow(kinetic *s)
{
    size_t N = s->nmax, N2 = 2 * N < s->nmax_cap ? 2 * N : s->nmax_cap;
    if (N2 > s->ycap) { /* y keeps what it reports (ny entries, up to ycap) */
        double *y = realloc(s->y, N2 * sizeof *y);
        if (!y) return MODEL_ENOMEM;
        for (size_t i = s->ycap; i < N2; i++)
            y[i] = 0;
        s->y = y;
        s->ycap = N2;
    }
    double *yc = realloc(s->yc, N2 * sizeof *yc);
    if (!yc) return MODEL_ENOMEM; /* y is only longer: nothing else changed */
    s->yc = yc;
    double *yl = realloc(s->yl, N2 * sizeof *yl);
    if (!yl) return MODEL_ENOMEM;
    s->yl = yl;
    for (size_t i = N; i < N2; i++)
        yc[i] = yl[i] = 0;
    int rc = resize_solvers(s, N, N2);
    if (rc == MODEL_OK) s->nmax = N2;
    return rc;
}

/* Halve the window: the densities of the trajectory's point above the new n_max leave the
 * system as the truncation's loss does (kin_truncate: cells to the lost count y[1], sides to
 * y[0]), so m0 and m1 + G stay conserved; window_follow drops only densities below
 * KIN_WINDOW_SHRINK times their atol. The reported state is not touched (it keeps its ny
 * entries until the next report). If memory fails, nothing is cut and the window stays. */
static int shrink(kinetic *s)
{
    size_t N = s->nmax, N2 = N / 2;
    int rc = resize_solvers(s, N, N2);
    if (rc) return rc;
    kin_truncate(s->yc, N, N2);
    memset(s->yl + N2, 0, (N - N2) * sizeof *s->yl);
    s->nmax = N2;
    return MODEL_OK;
}

/* The largest |u_n| / atol_n over n in (from, to] of the trajectory's point. */
static double tail_over_atol(const kinetic *s, size_t from, size_t to)
{
    double r = 0; /* max |u_n| n / KIN_ATOL_SIDES where that is the weight, else max |u_n| */
    size_t n = to;
    for (; n > from && n > KIN_ATOL_SIDES; n--) {
        double v = fabs(s->yc[n - 1]) * (double)n;
        r = v > r ? v : r;
    }
    r /= KIN_ATOL_SIDES;
    for (; n > from; n--)
        r = fmax(r, fabs(s->yc[n - 1]) / lin_atol_weight(n - 1, s->nmax, NULL));
    return r / s->atol;
}

/* cvode: the window n <= nmax (up to n_max, or n_max_cap when automatic) covers every density the
 * error test sees (above its atol) with room above, and drops what sits far below it: before
 * gelation the tail falls off exponentially and the densities far out are zero or noise, which the
 * tail's growth (rates ~n) would amplify and the error test then chase (n_max 65536: 4086 steps
 * against 1067 at 4096); after it the gel eats the large cells and the window shrinks again. */
static void window_follow(kinetic *s)
{
    const size_t N = s->nmax;
    double top = tail_over_atol(s, N / 2, N); /* the second quarter only if the top stays */
    if (N < s->nmax_cap && top > KIN_WINDOW_GROW)
        s->resize_due = 1;
    else if (N / 2 >= s->nmax_floor &&
             fmax(top, tail_over_atol(s, N / 4, N / 2)) < KIN_WINDOW_SHRINK)
        s->resize_due = -1;
}

/* cvode's resize (the window's, or the automatic n_max's without it), due since the last step:
 * done only when the trajectory moves on, so the last step's history (its dense output,
 * dense_end) is kept while requests end in it. */
static int window_resize(kinetic *s)
{
    int d = s->resize_due;
    int rc = d > 0 ? grow(s) : d < 0 ? shrink(s) : MODEL_OK;
    if (rc == MODEL_OK) s->resize_due = 0; /* else still due: the retry resizes here too */
    return rc;
}

/* ---- gelation time: 1/m2 extrapolated to zero ---- */

static void gel_fit(kinetic *s, const kin_moments *mo)
{
    if (mo->m0 <= 0 || mo->m1 <= 0) return;
    if (s->t_onset < 0 && mo->G > KIN_ONSET_LOSS * s->s_init) s->t_onset = s->tc;
    /* once the tail is truncated for good, m2 no longer follows the infinite system */
    if (s->nmax >= s->nmax_cap && mo->tail2 > KIN_FIT_TAIL * mo->m2) s->fit_frozen = true;
    if (s->fit_frozen || mo->m2 * mo->m0 / (mo->m1 * mo->m1) < KIN_GEL_DISP) return;
    double yv = 1 / mo->m2;
    if (s->ng > 0 && yv > 0.95 * s->gy[s->ng - 1]) return; /* samples 5% apart in 1/m2 */
    if (s->ng == 3) {
        memmove(s->gt, s->gt + 1, 2 * sizeof *s->gt);
        memmove(s->gy, s->gy + 1, 2 * sizeof *s->gy);
        s->ng = 2;
    }
    s->gt[s->ng] = s->tc;
    s->gy[s->ng] = yv;
    s->ng++;
    if (s->ng < 2) return;
    const double *t = s->gt + s->ng - 2, *g = s->gy + s->ng - 2;
    double slope = (g[1] - g[0]) / (t[1] - t[0]);
    if (!(slope < 0)) return;
    double tl = t[1] - g[1] / slope, est = tl;
    double err = fabs(tl - t[1]);
    /* 1/m2 is concave here, so the chord overshoots: prefer the quadratic through the three
     * samples (its first root beyond the last sample), the chord's distance the uncertainty */
    if (s->ng == 3) {
        const double *T3 = s->gt, *Y3 = s->gy;
        double d01 = (Y3[1] - Y3[0]) / (T3[1] - T3[0]), d12 = (Y3[2] - Y3[1]) / (T3[2] - T3[1]);
        double a = (d12 - d01) / (T3[2] - T3[0]);
        double b = d12 - a * (T3[2] + T3[1]) + 2 * a * T3[2]; /* derivative at T3[2] */
        /* y(t) = Y3[2] + b (t - T3[2]) + a (t - T3[2])^2 */
        double disc = b * b - 4 * a * Y3[2];
        if (disc >= 0 && a != 0) {
            double r1 = (-b - sqrt(disc)) / (2 * a), r2 = (-b + sqrt(disc)) / (2 * a);
            double r = r1 > 0 && (r2 <= 0 || r1 < r2) ? r1 : r2;
            if (r > 0) {
                est = T3[2] + r;
                err = fabs(est - tl);
            }
        }
    }
    if (s->tgel > 0) err = fmax(err, fabs(est - s->tgel)); /* drift of successive estimates */
    s->tgel = est;
    s->tgel_err = err;
}

/* ---- gelation time: the closed equation of m2 (docs/models.md §4: the paper's equation with +126
 * u_3^2) ---- In x = 1/m2, with m1 = m1(0) - 6 t (exact before gelation) and p3 = 3 u_3 / m1: x' =
 * -(2 - 16 m1 x + (16 m1^2 + 126 u3^2) x^2) / (m1^2 (1 - p3^2))
 *        + (4 x - (2 m1 + 30 u3) x^2) / (m1 - 3 u3). */
static double m2_rate(double t, double x, const double *in, void *ctx)
{
    const kinetic *s = ctx;
    double m1 = s->s_init - 6 * t, u3 = in[0], p3 = 3 * u3 / m1;
    return -(2 - 16 * m1 * x + (16 * m1 * m1 + 126 * u3 * u3) * x * x) / (m1 * m1 * (1 - p3 * p3)) +
           (4 * x - (2 * m1 + 30 * u3) * x * x) / (m1 - 3 * u3);
}

/* Start the m2 equation at the initial state (m2 = sum n^2 u_n). */
static void geltime_start(kinetic *s, double m2)
{
    gt_init(&s->m2eq, 0, 1 / m2);
    s->gt_u3 = s->yc[2];
    if (kin_rhs_du3(s->sys, s->yc, s->nmax, &s->gt_du3)) s->m2eq.done = s->m2eq.failed = true;
}

/* The trajectory reached (tc, yc): carry the m2 equation along. */
static void geltime_follow(kinetic *s)
{
    if (s->m2eq.done) return;
    double u3 = s->yc[2], du3;
    if (kin_rhs_du3(s->sys, s->yc, s->nmax, &du3)) {
        s->m2eq.done = s->m2eq.failed = true;
        return;
    }
    gt_advance(&s->m2eq, s->tc, &s->gt_u3, &s->gt_du3, &u3, &du3, 1, m2_rate, s);
    s->gt_u3 = u3;
    s->gt_du3 = du3;
}

/* ---- model methods ---- */

/* Bytes an instance with n_max N holds, its integrators included: measured (malloc
 * statistics after create and a step) at n_max 16..4096 (cvode: ..65536) and rounded up.
 * Doubles per N: rk8pd 60, rkf45/rkck 46, msadams 78 (each with its end-leg integrator and an
 * FFT plan of 8 N doubles); cvode 140 (two CVODE integrators with 21 Krylov vectors each, two
 * linearisations with their own FFT plans) plus about 70 KB of SUNDIALS structures; msbdf and
 * bsimp hold dense matrices, 4.1 N^2 doubles with their fallback integrator. */
static size_t kin_bytes(size_t N, ode_method m)
{
    /* doubles per n_max; each convolution plan's tilt tables (conv.c) add about 1.2 */
    size_t per = m == ODE_RKF45 || m == ODE_RKCK ? 50
                 : m == ODE_MSADAMS              ? 82
                 : m == ODE_CVODE                ? 100
                                                 : 66;
    size_t b = sizeof(kinetic) + 16384 + N * sizeof(double) * per;
    if (m == ODE_CVODE) b += 98304;
    if (ode_method_implicit(m)) b += (5 * N * N + 100 * N) * sizeof(double);
    return b;
}

/* The truncation options of p for stepper meth: *fixed = n_max (0 = automatic) and *cap = the
 * largest automatic n_max, clamped to KIN_IMPLICIT_NMAX for the dense-Jacobian steppers.
 * Returns the largest n_max an instance from p reaches, or 0 when create refuses p (a fixed
 * n_max too large for a dense Jacobian). This function can't fail. */
static size_t nmax_reach(const model_params *p, ode_method meth, size_t *fixed, size_t *cap)
{
    *fixed = (size_t)model_params_int(p, "n_max", 0);
    *cap = (size_t)model_params_int(p, "n_max_cap", KIN_NMAX_CAP_DEFAULT);
    if (ode_method_implicit(meth)) {
        if (*cap > KIN_IMPLICIT_NMAX) *cap = KIN_IMPLICIT_NMAX;
        if (*fixed > KIN_IMPLICIT_NMAX) return 0;
    }
    return *fixed ? *fixed : *cap;
}

static size_t kin_mem_estimate(const model_params *p)
{
    ode_method meth = ODE_RK8PD;
    if (ode_method_parse(model_params_string(p, "stepper", KIN_STEPPER_DEFAULT), &meth)) return 0;
    size_t fixed, cap, N = nmax_reach(p, meth, &fixed, &cap);
    if (N == 0 || N > KIN_NMAX_MAX) return 0;
    size_t b = kin_bytes(N, meth);
    if (p->preset && strcmp(p->preset, "voronoi") == 0) {
        /* transient: the diagram is freed after counting */
        b += (size_t)model_params_int(p, "sites", 0) * VOR_PEAK_BYTES_PER_SITE;
    }
    return b;
}

static void kin_free(model *m)
{
    kinetic *s = (kinetic *)m;
    if (!s) return;
    ode_free(s->o);
    ode_free(s->leg);
    ode_free(s->leg_impl);
    work_free(s);
    free(s->y);
    free(s->yc);
    free(s->yl);
    free(s);
}

/* u[n] = n-gon frequency of a Voronoi diagram of `sites` sites (drawn from the session seed)
 * clipped to the square, for n < KIN_VOR_SIDES (u has that many entries). */
static int voronoi_sample(const model_params *p, uint32_t sites, double *u, size_t len,
                          model_error *err)
{
    uint64_t *counts = calloc(len + 1, sizeof *counts), over = 0;
    if (!counts) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    char msg[200];
    int rc = vor_histogram(sites, p->seed, DCEL_SQUARE, counts, len + 1, &over, msg, sizeof msg);
    if (!rc && over)
        rc = model_error_set(err, MODEL_ELIMIT, "voronoi: a cell with >= %zu sides", len + 1);
    else if (rc)
        model_error_set(err, rc, "voronoi: %s", msg);
    for (size_t k = 3; k <= len && !rc; k++)
        u[k] = (double)counts[k] / (double)sites;
    free(counts);
    return rc;
}

/* The voronoi preset: the infinite-plane law (option sites 0) or one diagram's frequencies. */
static int voronoi_start(const model_params *p, double *u, size_t len, model_error *err)
{
    uint32_t sites = (uint32_t)model_params_int(p, "sites", 0);
    if (sites) return voronoi_sample(p, sites, u, len, err);
    pv_law(u, len + 1);
    return MODEL_OK;
}

/* Initial densities from the preset into a fresh array (caller frees) of smax + 1 entries. */
static int initial(const model_params *p, size_t *smax_out, double **u_out, model_error *err)
{
    const model_option_value *hist = model_params_get(p, "histogram");
    bool custom = strcmp(p->preset, "custom") == 0, voronoi = strcmp(p->preset, "voronoi") == 0;
    if (custom && !hist)
        return model_error_set(err, MODEL_EINVAL, "preset 'custom' needs a 'histogram'");
    if (!custom && hist)
        return model_error_set(err, MODEL_EINVAL, "'histogram' is only for preset 'custom'");
    if (!voronoi && model_params_get(p, "sites"))
        return model_error_set(err, MODEL_EINVAL, "'sites' is only for preset 'voronoi'");
    size_t smax = voronoi ? KIN_VOR_SIDES - 1 : 6;
    double total = 0;
    if (custom) {
        smax = 0;
        for (size_t i = 0; i < hist->u.h.n; i++)
            if (hist->u.h.v[i].count > 0) {
                total += hist->u.h.v[i].count;
                smax = (size_t)hist->u.h.v[i].sides;
            }
        if (!(total > 0) || !isfinite(total))
            return model_error_set(err, MODEL_EINVAL,
                                   "histogram must hold a positive finite total");
    }
    double *u = calloc(smax + 1, sizeof *u);
    if (!u) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    if (custom) {
        for (size_t i = 0; i < hist->u.h.n; i++)
            if (hist->u.h.v[i].count > 0) u[hist->u.h.v[i].sides] = hist->u.h.v[i].count / total;
    } else if (voronoi) {
        int rc = voronoi_start(p, u, smax, err);
        if (rc) {
            free(u);
            return rc;
        }
        for (smax = KIN_VOR_SIDES - 1; smax > 3 && u[smax] == 0; smax--)
            continue;
    } else {
        u[6] = 1; /* hex: all 6-gons */
    }
    *smax_out = smax;
    *u_out = u;
    return MODEL_OK;
}

/* An end leg starts afresh at every request. A multistep or implicit GSL method would
 * restart at order 1 with tiny steps and a new dense Jacobian each: it first tries the
 * explicit one-step rk8pd (the explicit Runge-Kutta steppers use themselves), and an
 * implicit trajectory falls back to its own method (leg_impl) only where that stalls.
 * cvode has no leg: it reads request ends off its trajectory's last step (dense_end). */
static ode_method leg_method(ode_method m)
{
    return m == ODE_RKF45 || m == ODE_RKCK ? m : ODE_RK8PD;
}

/* The integrator of method meth for the instance (ctx: its own linearisation for cvode). */
static ode *integrator(kinetic *s, ode_method meth, size_t N, bool jac, kin_lin *lin)
{
    if (ode_method_krylov(meth)) {
        ode_krylov_fns k = lin_fns;
        k.newton_coef = s->window ? KIN_NEWTON_COEF : 0;
        return ode_alloc_krylov(N, s->atol, s->rtol, 1e-4, lin_rhs, &k, lin);
    }
    return ode_alloc(meth, N, s->atol, s->rtol, 1e-4, ode_rhs, jac ? ode_jac : NULL, s);
}

/* The automatic n_max a start of largest side smax begins at (before any cap). */
static size_t auto_start(size_t smax)
{
    size_t N = KIN_NMAX_AUTO0;
    while (N < 2 * smax)
        N *= 2;
    return N;
}

static int kin_create(const model_params *p, model **out, model_error *err)
{
    ode_method meth;
    if (ode_method_parse(model_params_string(p, "stepper", KIN_STEPPER_DEFAULT), &meth))
        return model_error_set(err, MODEL_EINVAL, "unknown stepper");
    const char *cvs = model_params_string(p, "convolution", "auto");
    conv_method cm = strcmp(cvs, "direct") == 0 ? CONV_DIRECT
                     : strcmp(cvs, "fft") == 0  ? CONV_FFT
                                                : CONV_AUTO;
    size_t nfix, cap;
    bool impl = ode_method_implicit(meth);
    if (nmax_reach(p, meth, &nfix, &cap) == 0)
        return model_error_set(err, MODEL_ELIMIT, "stepper '%s' needs n_max <= %d (dense Jacobian)",
                               ode_method_name(meth), KIN_IMPLICIT_NMAX);
    size_t smax = 0;
    double *u0 = NULL;
    int rc = initial(p, &smax, &u0, err);
    if (rc) return rc;
    size_t N;
    bool window = ode_method_krylov(meth) && model_params_bool(p, "window", true);
    if (nfix) {
        N = nfix;
        if (N < smax || N < 6) {
            free(u0);
            return model_error_set(err, MODEL_EINVAL,
                                   "n_max = %zu is below the largest initial side %zu (or 6)", N,
                                   smax);
        }
    } else {
        N = auto_start(smax);
        if (N > cap) N = cap;
        if (N < smax) {
            free(u0);
            return model_error_set(err, MODEL_EINVAL,
                                   "n_max_cap = %zu is below the largest initial side %zu", cap,
                                   smax);
        }
    }
    kinetic *s = calloc(1, sizeof *s);
    if (!s) {
        free(u0);
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    s->base.cls = &kinetic_class;
    s->sys = strcmp(model_params_string(p, "equations", "gel"), "paper") == 0 ? KIN_SYS_PAPER
                                                                              : KIN_SYS_GEL;
    s->method = meth;
    s->convm = cm;
    s->rtol = model_params_real(p, "rtol", 1e-8);
    s->atol = model_params_real(p, "atol", 1e-12);
    s->cells = p->cells ? (double)p->cells : KIN_CELLS_DEFAULT;
    s->nmax = N;
    s->nmax_auto = nfix == 0;
    s->nmax_cap = nfix ? N : cap;
    if (window) { /* start at the size an automatic n_max would, grow up to nmax_cap */
        s->window = true;
        s->nmax = auto_start(smax);
        if (s->nmax > N) s->nmax = N;
        s->nmax_floor = s->nmax;
        N = s->nmax;
    }
    s->max_steps = (uint64_t)model_params_int(p, "max_steps", 20000);
    s->tgel = s->tgel_err = s->t_onset = -1;
    s->ny = s->ycap = N;
    s->y = calloc(N, sizeof *s->y);
    s->yc = calloc(N, sizeof *s->yc);
    s->yl = calloc(N, sizeof *s->yl);
    rc = s->y && s->yc && s->yl ? work_alloc(s, N) : MODEL_ENOMEM;
    if (!rc) {
        for (size_t n = 3; n <= smax; n++)
            s->y[n - 1] = s->yc[n - 1] = u0[n];
        s->o = integrator(s, meth, N, impl, &s->lin_traj);
        if (!dense(s)) s->leg = integrator(s, leg_method(meth), N, false, NULL);
        if (impl) s->leg_impl = ode_alloc(meth, N, s->atol, s->rtol, 1e-4, ode_rhs, ode_jac, s);
        if (!s->o || (!dense(s) && !s->leg) || (impl && !s->leg_impl)) rc = MODEL_ENOMEM;
    }
    free(u0);
    if (rc) {
        kin_free(&s->base);
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    kin_moments mo;
    moments(s, &mo);
    s->m0_init = mo.m0;
    s->s_init = mo.m1;
    s->t_valid = fmin(mo.m0, mo.m1 / 6); /* no cells, or no sides, left after this */
    geltime_start(s, mo.m2);
    snprintf(s->status, sizeof s->status, "ok");
    /* a start already on a singular set cannot move: say so now */
    double *f = malloc(N * sizeof *f);
    if (!f) {
        kin_free(&s->base);
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    int sg = kin_eval(&s->base, s->y, f, NULL);
    free(f);
    if (sg) {
        s->dead = true;
        snprintf(s->status, sizeof s->status, "singular at t = 0: %s", kin_sing_text(sg));
    }
    *out = &s->base;
    return MODEL_OK;
}

/* After an accepted step: the gel-time fit and the automatic n_max. */
static int after_step(kinetic *s)
{
    geltime_follow(s);
    kin_moments mo;
    moments_of(s->yc, s->nmax, &mo);
    gel_fit(s, &mo);
    if (s->window) {
        window_follow(s);
        return MODEL_OK;
    }
    double tol = fmax(s->rtol, s->atol);
    if (s->nmax_auto && s->nmax < s->nmax_cap && mo.tail > tol * s->s_init) {
        if (!dense(s)) return grow(s);
        s->resize_due = 1; /* cvode without its window: as the window's (window_resize) */
    }
    return MODEL_OK;
}

/* An integrator failure (orc) at time t: the instance cannot continue (or, ENOMEM, the
 * request fails). Sets the status, the stop and *rc. */
static void solver_failed(kinetic *s, int orc, double t, model_step_result *res, model_error *err,
                          int *rc)
{
    res->stop = MODEL_STOP_NUMERIC;
    if (orc == ODE_ENOMEM) {
        *rc = model_error_set(err, MODEL_ENOMEM, "out of memory");
        return;
    }
    s->dead = true;
    if (orc == ODE_EFUNC)
        snprintf(s->status, sizeof s->status, "singular at t = %.17g: %s", t,
                 kin_sing_text(s->sing));
    else if (orc == ODE_EUNDERFLOW)
        snprintf(s->status, sizeof s->status,
                 "step size underflow at t = %.17g (stiff or near-singular; last: %s)", t,
                 kin_sing_text(s->sing));
    else if (orc == ODE_ENONFINITE)
        snprintf(s->status, sizeof s->status, "non-finite solution rejected at t = %.17g", t);
    else
        snprintf(s->status, sizeof s->status, "solver failure at t = %.17g", t);
    snprintf(s->reason, sizeof s->reason, "%s", s->status);
}

static void budget_used(kinetic *s, double t, model_step_result *res)
{
    res->stop = MODEL_STOP_NUMERIC;
    snprintf(s->reason, sizeof s->reason,
             "step budget of %llu solver steps used at t = %.17g; step again to continue",
             (unsigned long long)s->max_steps, t);
}

/* After a trajectory step from t_prev: true (the instance stops, status set) when the steps
 * have stalled. Near the singular set S~ -> 0 (every sol cell a 3-gon, the hex start near
 * t = 0.933) the edge merging of the last 4-gons at rate ~1/S~ makes the system so stiff that
 * the steps shrink without end while S~ stays just above the singular threshold: there a few
 * stalled steps suffice to say so (at n_max 4096 the 1000 of the general rule took seconds,
 * tests/fuzz/findings/kinetic-step-past-all-cells.json). Elsewhere KIN_STALL_STEPS. */
static bool stalled(kinetic *s, double t_prev, model_step_result *res)
{
    s->nstall = s->tc - t_prev < KIN_STALL_H * (1 + s->tc) ? s->nstall + 1 : 0;
    if (s->nstall < KIN_NEAR_STEPS) return false;
    kin_moments mo;
    moments_of(s->yc, s->nmax, &mo);
    double G = s->sys == KIN_SYS_GEL ? fmax(mo.G, 0) : 0;
    double near = (mo.m1 - 3 * s->yc[2]) / (mo.m1 + G), p3 = 3 * s->yc[2] / (mo.m1 + G);
    if (near < KIN_NEAR_SING)
        snprintf(s->status, sizeof s->status,
                 "singular at t = %.17g: %s (reached S~/(S+G) = %.3g, %d steps in a row shorter "
                 "than %g)",
                 s->tc, kin_sing_text(KIN_SING_STILDE), near, (int)s->nstall, KIN_STALL_H);
    else if (s->nstall >= KIN_STALL_STEPS)
        snprintf(s->status, sizeof s->status,
                 "stalled at t = %.17g: %d steps shorter than %g (stiff, nearly singular: "
                 "S~/(S+G) = %.3g, p3 = %.6f)",
                 s->tc, KIN_STALL_STEPS, KIN_STALL_H, near, p3);
    else
        return false;
    s->dead = true;
    res->stop = MODEL_STOP_NUMERIC;
    snprintf(s->reason, sizeof s->reason, "%s", s->status);
    return true;
}

/* The reported state becomes src (nmax entries) at time t. */
static void report(kinetic *s, const double *src, double t)
{
    if (src != s->y) memcpy(s->y, src, s->nmax * sizeof *s->y);
    s->ny = s->nmax;
    s->t = t;
}

/* Will the trajectory's next step be taken for target? The GSL steppers: only if it ends by
 * the target as GSL computes it (h <= target - tc, else GSL shortens it) and as the sum rounds
 * (else ode_step clips it). cvode (dense): while the trajectory is short of the target, each
 * step whole, as far as it goes (ode_step toward the end of validity), and the request's end is
 * read off the last one's dense output. Either way no step depends on the target, and no split
 * of the requests changes the trajectory. */
static bool step_due(const kinetic *s, double target)
{
    if (dense(s)) return s->tc < target;
    double h = ode_get_stats(s->o)->h;
    return h <= target - s->tc && s->tc + h <= target;
}

/* Extend the trajectory by the whole steps step_due asks for. Returns false when the request
 * must stop here (budget, failure, stall; res, status and *rc say why). */
static bool advance_trajectory(kinetic *s, double target, uint64_t *nsteps, model_step_result *res,
                               model_error *err, int *rc)
{
    while (step_due(s, target)) {
        if (cancelled(s)) {
            res->stop = MODEL_STOP_CANCELLED;
            return false;
        }
        if ((*nsteps)++ >= s->max_steps) {
            budget_used(s, s->tc, res);
            return false;
        }
        if (s->resize_due && (*rc = window_resize(s)) != MODEL_OK) {
            model_error_set(err, *rc, "out of memory resizing n_max at t = %.17g", s->tc);
            res->stop = MODEL_STOP_NUMERIC;
            return false;
        }
        s->sing = KIN_REGULAR;
        double t_prev = s->tc;
        int orc = ode_step(s->o, &s->tc, dense(s) ? s->t_valid : target, s->yc);
        if (orc == ODE_ECANCELLED) {
            res->stop = MODEL_STOP_CANCELLED; /* the step was not taken: tc, yc unchanged */
            return false;
        }
        if (orc) {
            solver_failed(s, orc, s->tc, res, err, rc);
            return false;
        }
        if (stalled(s, t_prev, res)) return false;
        if ((*rc = after_step(s)) != MODEL_OK) {
            model_error_set(err, *rc, "out of memory growing n_max at t = %.17g", s->tc);
            res->stop = MODEL_STOP_NUMERIC;
            return false;
        }
    }
    return true;
}

/* cvode: the reported state at target, inside the trajectory's last step, from that step's
 * interpolating polynomial (ode_interpolate): no end leg, so a request costs only the steps
 * it adds to the trajectory. */
static void dense_end(kinetic *s, double target, model_step_result *res)
{
    if (ode_interpolate(s->o, target, s->yl) != ODE_OK) {
        res->stop = MODEL_STOP_NUMERIC; /* not expected: the step's history is kept */
        snprintf(s->reason, sizeof s->reason,
                 "no dense output for t = %.17g; the state stays at t = %.17g", target, s->t);
        return;
    }
    report(s, s->yl, target);
    s->err_report = ode_get_stats(s->o)->err_abs;
    s->dense_ends++;
}

enum { LEG_OK = 0, LEG_CAP = -1 };

/* Integrate yl from the trajectory's last point (tc, yc) to target with o restarted, at
 * most cap steps. Returns LEG_OK with *ts = target, LEG_CAP or an ODE_E* code, with *ts
 * the time reached. Legs are not charged to the request's step budget: a leg spans less
 * than one trajectory step, and a budget cut would be redone from tc by every retry. */
static int end_leg(kinetic *s, ode *o, double target, uint64_t cap, double *ts)
{
    *ts = s->tc;
    memcpy(s->yl, s->yc, s->nmax * sizeof *s->yl);
    ode_restart(o, fmin(ode_get_stats(s->o)->h, target - s->tc));
    for (uint64_t k = 0; *ts < target; k++) {
        if (k >= cap) return LEG_CAP;
        if (cancelled(s)) return ODE_ECANCELLED;
        s->sing = KIN_REGULAR;
        int orc = ode_step(o, ts, target, s->yl);
        if (orc) return orc;
    }
    return LEG_OK;
}

/* The rest of the way to target from the trajectory's last point: an end leg, reported
 * (as far as it got) and never continued from. Sets res->stop, the reason and *rc when it
 * stops short. */
static void finish_request(kinetic *s, double target, model_step_result *res, model_error *err,
                           int *rc)
{
    double ts;
    ode *o = s->leg;
    if (!o) { /* cvode ends requests by dense_end: not reached */
        res->stop = MODEL_STOP_NUMERIC;
        snprintf(s->reason, sizeof s->reason, "no end leg to t = %.17g", target);
        return;
    }
    int sr = end_leg(s, o, target, s->leg_impl ? KIN_LEG_EXPLICIT : KIN_LEG_MAX, &ts);
    s->legs++;
    if (s->leg_impl && sr != LEG_OK && sr != ODE_ECANCELLED) {
        o = s->leg_impl; /* stiff here: the implicit method, restarted */
        s->legs_implicit++;
        sr = end_leg(s, o, target, KIN_LEG_MAX, &ts);
    }
    if (sr == LEG_CAP) {
        res->stop = MODEL_STOP_NUMERIC;
        snprintf(s->reason, sizeof s->reason,
                 "the last %.3g of the way to t = %.17g needs more than %d solver steps "
                 "(stiff); the state stays at t = %.17g",
                 target - s->tc, target, KIN_LEG_MAX, ts > s->t ? ts : s->t);
    } else if (sr == ODE_ECANCELLED) {
        res->stop = MODEL_STOP_CANCELLED;
    } else if (sr != LEG_OK) {
        solver_failed(s, sr, ts, res, err, rc);
    }
    if (ts > s->t) {
        report(s, s->yl, ts);
        s->err_report = ode_get_stats(s->o)->err_abs + ode_get_stats(o)->err_run;
    }
}

static int kin_step(model *m, const model_step_req *req, model_step_result *res, model_error *err)
{
    kinetic *s = (kinetic *)m;
    res->performed = 0;
    res->stop = MODEL_STOP_DONE;
    if (s->dead) {
        res->stop = MODEL_STOP_NUMERIC;
        snprintf(s->reason, sizeof s->reason, "no step: %s", s->status);
        return MODEL_OK;
    }
    s->cancel = req->cancel;
    double target = ((double)s->ruptures + (double)req->ruptures) / s->cells;
    model_stop kind = MODEL_STOP_DONE;
    if (req->until_time >= 0 && req->until_time <= target) {
        target = req->until_time;
        kind = MODEL_STOP_TIME;
    }
    bool past = false;
    if (target > s->t_valid) {
        target = s->t_valid;
        past = true;
    }
    snprintf(s->reason, sizeof s->reason, "%s", "done");
    uint64_t done_before = s->ruptures;
    uint64_t nsteps = 0;
    int rc = MODEL_OK;
    if (s->t < target) {
        bool go = advance_trajectory(s, target, &nsteps, res, err, &rc);
        if (go && s->tc > target) {
            dense_end(s, target, res);
        } else {
            /* the reported state only moves forward: an early stop (budget, failure) can
             * leave the trajectory behind the previous request's end */
            if (s->tc >= s->t) {
                report(s, s->yc, s->tc);
                s->err_report = ode_get_stats(s->o)->err_abs;
            }
            if (go && s->tc < target) finish_request(s, target, res, err, &rc);
        }
    }
    if (s->t >= target && res->stop == MODEL_STOP_DONE) {
        res->stop = kind;
        if (past) {
            s->dead = true;
            res->stop = MODEL_STOP_NUMERIC;
            snprintf(s->status, sizeof s->status,
                     "end of validity at t = %.17g: no cells or no sides left", s->t);
            snprintf(s->reason, sizeof s->reason, "%s", s->status);
        }
    }
    /* ruptures: exact when the whole request was done, else the time in rupture units */
    if (res->stop == MODEL_STOP_DONE) {
        s->ruptures += req->ruptures;
    } else {
        double mt = floor(s->t * s->cells);
        uint64_t whole = mt >= 1.8e19 ? UINT64_MAX : (uint64_t)mt;
        if (whole > s->ruptures) s->ruptures = whole;
    }
    res->performed = s->ruptures - done_before;
    if (res->stop == MODEL_STOP_CANCELLED)
        snprintf(s->reason, sizeof s->reason, "cancelled at t = %.17g", s->t);
    s->cancel = NULL;
    if (s->sys == KIN_SYS_PAPER && s->t_onset >= 0 && !s->dead)
        snprintf(s->status, sizeof s->status,
                 "losing side mass above n_max since t = %.6g (past gelation, or n_max too "
                 "small): the paper equations do not hold past gelation; the lost mass is the "
                 "truncated system's gel",
                 s->t_onset);
    return rc;
}

static double max_sides(const kinetic *s)
{
    for (size_t n = s->ny; n >= 3; n--)
        if (s->y[n - 1] * s->cells >= KIN_MAXSIDE_CELLS) return (double)n;
    return 0;
}

static void kin_summary(const model *m, model_summary *o)
{
    const kinetic *s = (const kinetic *)m;
    kin_moments mo;
    moments(s, &mo);
    double G = fmax(mo.G, 0);
    o->initial_cells = (uint64_t)s->cells;
    o->cells = s->cells * fmax(mo.m0, 0);
    o->ruptures = s->ruptures;
    o->time = s->t;
    o->absorbed = s->dead;
    o->total_sides = s->cells * (mo.m1 + (s->sys == KIN_SYS_GEL ? G : 0));
    o->max_sides = max_sides(s);
    if (s->sys == KIN_SYS_GEL && s->cells * G > o->max_sides) o->max_sides = s->cells * G;
    o->gel_fraction = mo.m1 + G > 0 ? G / (mo.m1 + G) : 0;
    o->integral = false;
}

static int kin_histogram(const model *m, model_hist *h, model_error *err)
{
    const kinetic *s = (const kinetic *)m;
    for (size_t n = 3; n <= s->ny; n++) {
        double u = s->y[n - 1];
        if (u >= KIN_HIST_MIN && model_hist_push(h, (int64_t)n, s->cells * u))
            return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    return MODEL_OK;
}

static size_t kin_diagnostics(const model *m, model_field *out, size_t cap)
{
    const kinetic *s = (const kinetic *)m;
    kin_moments mo;
    moments(s, &mo);
    static const ode_stats no_leg = {0};
    const ode_stats *st = ode_get_stats(s->o), *sd = s->leg ? ode_get_stats(s->leg) : &no_leg;
    double tg = -1, tge = -1; /* the m2 equation's T_gel, -1 until its root is passed */
    if (!gt_result(&s->m2eq, &tg, &tge)) tg = tge = -1;
    ode_stats si = {0};
    if (s->leg_impl) si = *ode_get_stats(s->leg_impl);
    double G = mo.G;
    double p3 = mo.m1 > 0 ? 3 * s->y[2] / (mo.m1 + (s->sys == KIN_SYS_GEL ? fmax(G, 0) : 0)) : 0;
#define R(nm, val) {.name = nm, .type = MODEL_FIELD_REAL, .u.r = (val)}
#define I(nm, val)                                                                                 \
    {                                                                                              \
        .name = nm, .type = MODEL_FIELD_INT, .u.i = (int64_t)(val)                                 \
    }
#define STR(nm, val)                                                                               \
    {                                                                                              \
        .name = nm, .type = MODEL_FIELD_STR, .u.s = (val)                                          \
    }
    model_field f[] = {
        STR("equations", s->sys == KIN_SYS_GEL ? "gel" : "paper"),
        STR("stepper", ode_method_name(s->method)),
        STR("convolution", conv_used(kin_rhs_conv(s->rhs)) == CONV_FFT ? "fft" : "direct"),
        STR("status", s->status),
        STR("stop_reason", s->reason),
        R("t", s->t),
        R("m0", mo.m0),
        R("m1", mo.m1),
        R("m2", mo.m2),
        R("gel", G),
        R("gel_fraction", mo.m1 + G > 0 ? fmax(G, 0) / (mo.m1 + fmax(G, 0)) : 0),
        R("cells_lost", mo.cl),
        R("m0_defect", mo.m0 - (s->m0_init - s->t)),
        R("side_defect", mo.m1 + G - (s->s_init - 6 * s->t)),
        R("p3", p3),
        R("s_tilde", mo.m1 - 3 * s->y[2]),
        R("tail_mass", mo.tail),
        I("n_max", truncation(s)),
        I("n_active", s->nmax),
        I("n_max_cap", s->nmax_cap),
        R("rtol", s->rtol),
        R("atol", s->atol),
        R("err_estimate", s->err_report),
        R("err_last_step", st->err_last),
        /* work counters include the steps to each request's end (from the trajectory) */
        I("steps", st->steps + sd->steps + si.steps),
        I("failed_steps", st->failed + sd->failed + si.failed),
        I("rhs_evals", st->rhs_evals + sd->rhs_evals + si.rhs_evals),
        I("jac_evals", st->jac_evals + sd->jac_evals + si.jac_evals),
        I("jv_evals", st->jv_evals + sd->jv_evals),
        I("psolves", st->psolves + sd->psolves),
        I("end_legs", s->legs),
        I("end_dense", s->dense_ends),
        I("end_legs_implicit", s->legs_implicit),
        R("t_gel_estimate", s->tgel),
        R("t_gel_uncertainty", s->tgel_err),
        R("t_gel", tg),
        R("t_gel_error", tge),
        R("t_loss_onset", s->t_onset),
        R("fft_floor", conv_floor(kin_rhs_conv(s->rhs))),
    };
#undef R
#undef I
#undef STR
    return model_fields_copy(f, sizeof f / sizeof f[0], out, cap);
}

static size_t kin_mem_usage(const model *m)
{
    const kinetic *s = (const kinetic *)m;
    /* cvode's window may grow back to its cap (and its arrays keep their largest size) */
    return kin_bytes(truncation(s), s->method);
}

size_t kin_dim(const model *m)
{
    return ((const kinetic *)m)->ny;
}
size_t kin_width(const model *m)
{
    return ((const kinetic *)m)->nmax;
}
const double *kin_state(const model *m)
{
    return ((const kinetic *)m)->y;
}

double kin_u(const model *m, int64_t n)
{
    const kinetic *s = (const kinetic *)m;
    return n >= 3 && (uint64_t)n <= s->ny ? s->y[n - 1] : 0;
}

/* ---- checkpoints ----
 * The trajectory's integrator is continued from (tc, yc) and its step size, and an end leg
 * restarts at every request: for the one-step steppers (rk8pd, rkf45, rkck: no multistep
 * history, no linearisation kept) that is all there is, and a loaded instance steps bit for
 * bit as the saved one. The multistep and implicit steppers (msadams, msbdf, bsimp) and cvode
 * (the default) carry a history inside GSL or SUNDIALS that cannot be read out and put back,
 * and their trajectory is never restarted after its first step: save refuses them
 * (MODEL_ENOTSUP) and such sessions are restored by replaying their steps.
 *
 * Payload v1 (u64 little-endian; reals as IEEE-754 bits): version; the integers of
 * kin_ints (options, counters, gel-fit and status flags); the reals of kin_reals (tolerances,
 * N, t, tc, error estimate, initial moments, gel-fit samples and estimates, the m2 equation's
 * state); for the trajectory's and the end leg's integrators the ode_stats (steps, failed,
 * rhs_evals, jac_evals, jv_evals, psolves, h, err_last, err_abs, err_run); whether the trajectory's
 * next step starts from the derivative its last one ended with (then recomputed on load, exactly
 * the same: it is f(tc, yc)); the reported state y and the trajectory's yc (n_max reals each);
 * status and reason (u64 length, bytes). The workspace (right-hand side, scratch) is rebuilt for
 * n_max. */

#define KIN_CKPT_VERSION 2 /* 2: jv_evals and psolves in the integrators' statistics */
#define KIN_NINTS 17
#define KIN_NREALS 26

/* The integers of s in payload order, as u64. */
static void kin_ints(const kinetic *s, uint64_t *v)
{
    uint64_t w[KIN_NINTS] = {s->sys,         s->method,        s->convm,          s->nmax,
                             s->nmax_cap,    s->nmax_auto,     s->max_steps,      s->ruptures,
                             s->legs,        s->legs_implicit, (uint64_t)s->ng,   s->m2eq.done,
                             s->m2eq.failed, s->fit_frozen,    (uint64_t)s->sing, s->nstall,
                             s->dead};
    memcpy(v, w, sizeof w);
}

/* The reals of s in payload order (pointers, for save and load alike). */
static void kin_reals(kinetic *s, double **v)
{
    double *w[KIN_NREALS] = {&s->rtol,      &s->atol,         &s->cells,        &s->t,
                             &s->tc,        &s->err_report,   &s->m0_init,      &s->s_init,
                             &s->t_valid,   &s->gt[0],        &s->gt[1],        &s->gt[2],
                             &s->gy[0],     &s->gy[1],        &s->gy[2],        &s->tgel,
                             &s->tgel_err,  &s->t_onset,      &s->m2eq.x[0],    &s->m2eq.x[1],
                             &s->m2eq.x[2], &s->m2eq.root[0], &s->m2eq.root[1], &s->m2eq.root[2],
                             &s->m2eq.t,    &s->gt_u3};
    memcpy(v, w, sizeof w);
}

static int put_real(model_buf *b, double x)
{
    uint64_t v;
    memcpy(&v, &x, sizeof v);
    return model_buf_put_u64(b, v);
}

static int put_text(model_buf *b, const char *t)
{
    size_t n = strlen(t);
    int rc = model_buf_put_u64(b, n);
    return rc ? rc : model_buf_append(b, t, n);
}

static int put_stats(model_buf *b, const ode_stats *st)
{
    uint64_t v[] = {st->steps, st->failed, st->rhs_evals, st->jac_evals, st->jv_evals, st->psolves};
    double r[] = {st->h, st->err_last, st->err_abs, st->err_run};
    int rc = MODEL_OK;
    for (size_t i = 0; i < 6 && !rc; i++)
        rc = model_buf_put_u64(b, v[i]);
    for (size_t i = 0; i < 4 && !rc; i++)
        rc = put_real(b, r[i]);
    return rc;
}

static int kin_save(const model *m, model_buf *b, model_error *err)
{
    const kinetic *s = (const kinetic *)m;
    if (!ode_method_one_step(s->method))
        return model_error_set(err, MODEL_ENOTSUP,
                               "stepper '%s' keeps a solver history a checkpoint cannot carry",
                               ode_method_name(s->method));
    uint64_t iv[KIN_NINTS];
    double *rv[KIN_NREALS];
    kin_ints(s, iv);
    kin_reals((kinetic *)s, rv);
    int rc = model_buf_put_u64(b, KIN_CKPT_VERSION);
    for (size_t i = 0; i < KIN_NINTS && !rc; i++)
        rc = model_buf_put_u64(b, iv[i]);
    rc = rc ? rc : put_real(b, s->gt_du3);
    for (size_t i = 0; i < KIN_NREALS && !rc; i++)
        rc = put_real(b, *rv[i]);
    rc = rc ? rc : put_stats(b, ode_get_stats(s->o));
    rc = rc ? rc : put_stats(b, ode_get_stats(s->leg));
    rc = rc ? rc : model_buf_put_u64(b, ode_carries_derivative(s->o));
    for (size_t i = 0; i < s->nmax && !rc; i++)
        rc = put_real(b, i < s->ny ? s->y[i] : 0);
    for (size_t i = 0; i < s->nmax && !rc; i++)
        rc = put_real(b, s->yc[i]);
    rc = rc ? rc : put_text(b, s->status);
    return rc ? rc : put_text(b, s->reason);
}

/* n finite reals into v; a message naming field otherwise. */
static int get_reals(model_reader *r, double *v, size_t n, const char *field, model_error *err)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t u;
        if (model_get_u64(r, &u))
            return model_error_set(err, MODEL_EINVAL, "truncated in %s", field);
        memcpy(&v[i], &u, sizeof u);
        if (!isfinite(v[i]))
            return model_error_set(err, MODEL_EINVAL, "%s: entry %zu is not finite", field, i);
    }
    return MODEL_OK;
}

static int get_text(model_reader *r, char *t, size_t cap, const char *field, model_error *err)
{
    uint64_t n;
    if (model_get_u64(r, &n) || n >= cap || model_get_bytes(r, t, (size_t)n))
        return model_error_set(err, MODEL_EINVAL, "%s truncated or over %zu bytes", field, cap - 1);
    t[n] = '\0';
    if (strlen(t) != n) return model_error_set(err, MODEL_EINVAL, "%s holds a NUL byte", field);
    return MODEL_OK;
}

static int get_stats(model_reader *r, ode_stats *st, const char *field, model_error *err)
{
    uint64_t v[6];
    double x[4];
    for (size_t i = 0; i < 6; i++)
        if (model_get_u64(r, &v[i]))
            return model_error_set(err, MODEL_EINVAL, "truncated in %s", field);
    if (get_reals(r, x, 4, field, err)) return MODEL_EINVAL;
    if (!(x[0] > 0))
        return model_error_set(err, MODEL_EINVAL, "%s: step size %g (must be > 0)", field, x[0]);
    *st = (ode_stats){.steps = v[0],
                      .failed = v[1],
                      .rhs_evals = v[2],
                      .jac_evals = v[3],
                      .jv_evals = v[4],
                      .psolves = v[5],
                      .h = x[0],
                      .err_last = x[1],
                      .err_abs = x[2],
                      .err_run = x[3]};
    return MODEL_OK;
}

/* The options and counters, checked against the class's bounds. */
static int load_ints(kinetic *s, const uint64_t *v, model_error *err)
{
    if (v[0] > KIN_SYS_PAPER || v[1] >= ODE_NMETHODS || !ode_method_one_step((ode_method)v[1]) ||
        v[2] > CONV_FFT || v[3] < 6 || v[3] > KIN_NMAX_MAX || v[4] < v[3] || v[4] > KIN_NMAX_MAX ||
        v[5] > 1 || v[6] < 1 || v[6] > 1000000000 || v[10] > 3 || v[11] > 1 || v[12] > 1 ||
        v[13] > 1 || v[14] > KIN_SING_FFT || v[16] > 1)
        return model_error_set(
            err, MODEL_EINVAL,
            "options out of range: equations %llu, stepper %llu (one-step only), "
            "convolution %llu, n_max %llu, n_max_cap %llu, max_steps %llu, "
            "gel samples %llu, singularity %llu",
            (unsigned long long)v[0], (unsigned long long)v[1], (unsigned long long)v[2],
            (unsigned long long)v[3], (unsigned long long)v[4], (unsigned long long)v[6],
            (unsigned long long)v[10], (unsigned long long)v[14]);
    s->sys = (kin_system)v[0];
    s->method = (ode_method)v[1];
    s->convm = (conv_method)v[2];
    s->nmax = v[3];
    s->nmax_cap = v[4];
    s->nmax_auto = v[5];
    s->max_steps = v[6];
    s->ruptures = v[7];
    s->legs = v[8];
    s->legs_implicit = v[9];
    s->ng = (int)v[10];
    s->m2eq.done = v[11];
    s->m2eq.failed = v[12];
    s->fit_frozen = v[13];
    s->sing = (int)v[14];
    s->nstall = v[15];
    s->dead = v[16];
    return MODEL_OK;
}

/* The reals, checked where a step divides by them or compares times. */
static int load_reals(kinetic *s, model_reader *r, model_error *err)
{
    double x[KIN_NREALS + 1];
    double *rv[KIN_NREALS];
    if (get_reals(r, x, KIN_NREALS + 1, "scalars", err)) return MODEL_EINVAL;
    s->gt_du3 = x[0];
    kin_reals(s, rv);
    for (size_t i = 0; i < KIN_NREALS; i++)
        *rv[i] = x[i + 1];
    if (s->rtol < 1e-14 || s->rtol > 0.1 || s->atol < 1e-16 || s->atol > 1 || s->cells < 1 ||
        s->cells > (double)kinetic_class.max_cells_ceiling || s->t < 0 || s->tc < 0 || s->tc > s->t)
        return model_error_set(err, MODEL_EINVAL,
                               "rtol %g, atol %g, N %g, t %g, trajectory at %g (tolerances within "
                               "the options' bounds, 0 <= trajectory <= t)",
                               s->rtol, s->atol, s->cells, s->t, s->tc);
    return MODEL_OK;
}

static int load_state(kinetic *s, model_reader *r, model_error *err)
{
    uint64_t v[KIN_NINTS + 1];
    for (size_t i = 0; i < KIN_NINTS + 1; i++)
        if (model_get_u64(r, &v[i]))
            return model_error_set(err, MODEL_EINVAL, "truncated in the header");
    if (v[0] != KIN_CKPT_VERSION)
        return model_error_set(err, MODEL_EINVAL, "payload version %llu unknown (reads %d)",
                               (unsigned long long)v[0], KIN_CKPT_VERSION);
    if (load_ints(s, v + 1, err) || load_reals(s, r, err)) return MODEL_EINVAL;
    ode_stats so, sl;
    if (get_stats(r, &so, "trajectory integrator", err) ||
        get_stats(r, &sl, "end-leg integrator", err))
        return MODEL_EINVAL;
    uint64_t carried;
    if (model_get_u64(r, &carried) || carried > 1)
        return model_error_set(err, MODEL_EINVAL, "derivative flag truncated or not 0/1");
    size_t N = s->nmax;
    if (r->left / 16 < N) return model_error_set(err, MODEL_EINVAL, "truncated in the densities");
    s->y = calloc(N, sizeof *s->y);
    s->yc = calloc(N, sizeof *s->yc);
    s->yl = calloc(N, sizeof *s->yl);
    s->ny = s->ycap = N;
    if (!s->y || !s->yc || !s->yl || work_alloc(s, N))
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    if (get_reals(r, s->y, N, "reported densities", err) ||
        get_reals(r, s->yc, N, "trajectory densities", err) ||
        get_text(r, s->status, sizeof s->status, "status", err) ||
        get_text(r, s->reason, sizeof s->reason, "stop reason", err))
        return MODEL_EINVAL;
    if (r->left)
        return model_error_set(err, MODEL_EINVAL, "%zu bytes after the stop reason", r->left);
    s->o = integrator(s, s->method, N, false, &s->lin_traj);
    s->leg = integrator(s, leg_method(s->method), N, false, NULL);
    if (!s->o || !s->leg) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    /* the end leg restarts at every request: only its counters continue */
    if (ode_resume(s->leg, &sl, false, 0, NULL) || ode_resume(s->o, &so, carried, s->tc, s->yc))
        return model_error_set(err, MODEL_EINVAL, "the trajectory's state at t = %g is singular",
                               s->tc);
    return MODEL_OK;
}

static int kin_load(const void *data, size_t len, model **out, model_error *err)
{
    *out = NULL;
    kinetic *s = calloc(1, sizeof *s);
    if (!s) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    s->base.cls = &kinetic_class;
    model_reader r = {data, len};
    int rc = load_state(s, &r, err);
    if (rc) {
        kin_free(&s->base);
        return rc;
    }
    *out = &s->base;
    return MODEL_OK;
}

const model_class kinetic_class = {
    .name = "kinetic",
    .presets = kin_presets,
    .options = kin_options,
    .noptions = sizeof kin_options / sizeof kin_options[0],
    .max_cells_default = 1000000000000ULL,
    .max_cells_ceiling = 1000000000000000ULL,
    .deterministic = true,
    .mem_estimate = kin_mem_estimate,
    .create = kin_create,
    .free = kin_free,
    .step = kin_step,
    .summary = kin_summary,
    .histogram = kin_histogram,
    .diagnostics = kin_diagnostics,
    .mem_usage = kin_mem_usage,
    .svg = NULL,
    .save = kin_save,
    .load = kin_load,
};
