/* geltime.c -- x = 1/m2 integrated beside a trajectory, its zero located (geltime.h). */
#include "geltime.h"

#include <math.h>

static const int gt_substeps[3] = {8, 16, 16};
static const bool gt_hermite[3] = {true, true, false};

void gt_init(geltime *g, double t0, double x0)
{
    for (int i = 0; i < 3; i++) {
        g->x[i] = x0;
        g->root[i] = -1;
    }
    g->t = t0;
    g->done = g->failed = !(x0 > 0) || !isfinite(x0);
}

/* Inputs at s in [0, 1] of a step of length h: cubic Hermite, or linear. */
static void inputs_at(double s, double h, const double *a0, const double *d0, const double *a1,
                      const double *d1, size_t k, bool hermite, double *out)
{
    double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    for (size_t i = 0; i < k; i++)
        out[i] = hermite ? h00 * a0[i] + h10 * h * d0[i] + h01 * a1[i] + h11 * h * d1[i]
                         : (1 - s) * a0[i] + s * a1[i];
}

typedef struct {
    double t0, h;
    const double *a0, *d0, *a1, *d1;
    size_t k;
    bool hermite;
    gt_rate_fn f;
    void *ctx;
} gt_step;

static double rate(const gt_step *st, double t, double x)
{
    double in[GT_INPUTS];
    inputs_at((t - st->t0) / st->h, st->h, st->a0, st->d0, st->a1, st->d1, st->k, st->hermite, in);
    return st->f(t, x, in, st->ctx);
}

/* The zero of the cubic Hermite through (ta, xa, fa) and (tb, xb, fb), xa > 0 >= xb. */
static double cubic_root(double ta, double xa, double fa, double tb, double xb, double fb)
{
    double h = tb - ta, lo = 0, hi = 1;
    for (int it = 0; it < 60; it++) {
        double s = 0.5 * (lo + hi);
        double v = (1 + 2 * s) * (1 - s) * (1 - s) * xa + s * (1 - s) * (1 - s) * h * fa +
                   s * s * (3 - 2 * s) * xb + s * s * (s - 1) * h * fb;
        if (v > 0)
            lo = s;
        else
            hi = s;
    }
    return ta + 0.5 * (lo + hi) * h;
}

/* Integration i over the step; records its root at the first sign change. */
static void integrate(geltime *g, int i, const gt_step *st)
{
    int n = gt_substeps[i];
    double dt = st->h / n, x = g->x[i];
    for (int j = 0; j < n; j++) {
        double t = st->t0 + j * dt;
        double k1 = rate(st, t, x), k2 = rate(st, t + dt / 2, x + dt / 2 * k1);
        double k3 = rate(st, t + dt / 2, x + dt / 2 * k2), k4 = rate(st, t + dt, x + dt * k3);
        double xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        if (!isfinite(xn)) {
            g->failed = true;
            return;
        }
        if (xn <= 0) {
            g->root[i] = cubic_root(t, x, k1, t + dt, xn, rate(st, t + dt, xn));
            return;
        }
        x = xn;
    }
    g->x[i] = x;
}

void gt_advance(geltime *g, double t1, const double *a0, const double *d0, const double *a1,
                const double *d1, size_t k, gt_rate_fn f, void *ctx)
{
    if (g->done || !(t1 > g->t) || k > GT_INPUTS) return;
    gt_step st = {g->t, t1 - g->t, a0, d0, a1, d1, k, true, f, ctx};
    bool all = true;
    for (int i = 0; i < 3 && !g->failed; i++) {
        if (g->root[i] >= 0) continue;
        st.hermite = gt_hermite[i];
        integrate(g, i, &st);
        all = all && g->root[i] >= 0;
    }
    g->t = t1;
    g->done = g->failed || all;
}

bool gt_result(const geltime *g, double *t, double *err)
{
    if (g->failed || g->root[0] < 0 || g->root[1] < 0 || g->root[2] < 0) return false;
    *t = g->root[1];
    *err = fmax(fabs(g->root[1] - g->root[0]), fabs(g->root[1] - g->root[2]));
    return true;
}
