/* test_geltime.c -- the gelation time from the closed equation of m2 (geltime.c), on cases
 * with known answers, and the kinetic model's t_gel: the product-kernel Smoluchowski moment
 * equation M2' = M2^2 from M2(0) = 1 (monodisperse start) blows up at exactly 1; an equation
 * whose input varies along the trajectory, with a root known to 1e-15; and the hex and
 * Voronoi starts' T_gel, stable to 1e-6 in n_max, tolerance and stepper, and consistent with
 * the 1/m2 extrapolation. */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "geltime.h"
#include "kinetic_test.h"
#include "test.h"

/* Product kernel: M2' = M2^2, so x = 1/M2 has x' = -1 whatever the inputs. */
static double rate_product(double t, double x, const double *in, void *ctx)
{
    (void)t, (void)x, (void)in, (void)ctx;
    return -1;
}

/* x' = -(1 + a(t) x) with the input a(t) = sin t. */
static double rate_input(double t, double x, const double *in, void *ctx)
{
    (void)t, (void)ctx;
    return -(1 + in[0] * x);
}

/* Feed g along steps 0 = t_0 < t_1 < ... of irregular sizes, input sin t, until done. */
static void feed(geltime *g, gt_rate_fn f)
{
    double t = 0, h = 0.013;
    for (int i = 0; i < 1000 && !g->done; i++) {
        double t1 = t + h, a0 = sin(t), d0 = cos(t), a1 = sin(t1), d1 = cos(t1);
        gt_advance(g, t1, &a0, &d0, &a1, &d1, 1, f, NULL);
        t = t1;
        h = h * 1.37 > 0.05 ? 0.007 : h * 1.37;
    }
}

/* The root of x' = -(1 + sin(t) x), x(0) = x0, by RK4 with tiny steps and a final linear
 * interpolation (x is smooth and its slope near -1 there): an independent reference. */
static double reference_root(double x0)
{
    double t = 0, x = x0, dt = 1e-5;
    for (;;) {
        double k1 = -(1 + sin(t) * x), k2 = -(1 + sin(t + dt / 2) * (x + dt / 2 * k1));
        double k3 = -(1 + sin(t + dt / 2) * (x + dt / 2 * k2)),
               k4 = -(1 + sin(t + dt) * (x + dt * k3));
        double xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        if (xn <= 0) return t + dt * x / (x - xn);
        x = xn;
        t += dt;
    }
}

static void check_known(void)
{
    geltime g;
    double tg, err;
    gt_init(&g, 0, 1); /* monodisperse: M2(0) = 1 */
    CHECK(!gt_result(&g, &tg, &err));
    feed(&g, rate_product);
    CHECK(gt_result(&g, &tg, &err));
    CHECKF(fabs(tg - 1) < 1e-12 && err < 1e-12, "product kernel: T_gel %.15g +- %.3g", tg, err);
    gt_init(&g, 0, 0.8);
    feed(&g, rate_input);
    CHECK(gt_result(&g, &tg, &err));
    double ref = reference_root(0.8);
    CHECKF(fabs(tg - ref) < 1e-8 && fabs(tg - ref) <= err + 1e-10,
           "input case: T_gel %.12f +- %.2g, reference %.12f", tg, err, ref);
    gt_init(&g, 0, 0); /* no finite m2: refused, never a root */
    feed(&g, rate_product);
    CHECK(!gt_result(&g, &tg, &err) && g.failed);
}

/* The kinetic model's t_gel for a start: -1 before the root, then stable. */
static double tgel(const char *preset, const char *stepper, int64_t nmax, double rtol)
{
    model_option_value o[4] = {{.name = "stepper", .type = MODEL_OPT_STRING, .u.s = stepper},
                               {.name = "n_max", .type = MODEL_OPT_INT, .u.i = nmax},
                               {.name = "rtol", .type = MODEL_OPT_REAL, .u.r = rtol},
                               {.name = "atol", .type = MODEL_OPT_REAL, .u.r = rtol * 1e-4}};
    model_params p = {.preset = preset, .cells = 20000, .seed = 5, .opts = o, .nopts = 4};
    model *m = NULL;
    model_error e;
    CHECKF(model_create(&kinetic_class, &p, &m, &e) == MODEL_OK, "%s", e.msg);
    if (!m) return -1;
    CHECK(go(m, 0.6) == MODEL_STOP_TIME && dg(m, "t_gel") == -1);
    CHECK(go(m, 0.82) == MODEL_STOP_TIME);
    double t = dg(m, "t_gel"), err = dg(m, "t_gel_error");
    CHECKF(t > 0.6 && t < 0.82 && err >= 0 && err < 1e-5, "%s %s n_max %lld: %.9f +- %.2g", preset,
           stepper, (long long)nmax, t, err);
    /* the 1/m2 extrapolation of the truncated system agrees within its uncertainty */
    double fit = dg(m, "t_gel_estimate"), fu = dg(m, "t_gel_uncertainty");
    if (fit > 0) CHECKF(fabs(fit - t) <= fu + 1e-3, "fit %.5f +- %.4f vs %.7f", fit, fu, t);
    check_sane(m);
    model_free(m);
    return t;
}

static void check_foam(void)
{
    double a = tgel("hex", "rk8pd", 256, 1e-8), b = tgel("hex", "rk8pd", 1024, 1e-10);
    double c = tgel("hex", "cvode", 512, 1e-9);
    CHECKF(fabs(a - b) < 1e-6 && fabs(b - c) < 1e-6, "hex: %.9f %.9f %.9f", a, b, c);
    CHECKF(fabs(b - 0.7856) < 0.003, "hex T_gel %.7f vs the extrapolation 0.7856 +- 0.003", b);
    double v1 = tgel("voronoi", "rk8pd", 256, 1e-8), v2 = tgel("voronoi", "rk8pd", 1024, 1e-10);
    CHECKF(fabs(v1 - v2) < 1e-6 && v1 < a, "voronoi: %.9f %.9f (hex %.9f)", v1, v2, a);
}

int main(void)
{
    gsl_set_error_handler_off();
    check_known();
    check_foam();
    return TEST_DONE();
}
