/* test_smoluchowski.c -- the shared integrator (ode.c) and convolution (conv.c) on Smoluchowski
 * coagulation with exact solutions (docs/models.md §4): constant, additive and product kernels from
 * c_k(0) = delta_k1, to 1e-9 relative where the solution is smooth, with both convolutions,
 * explicit and implicit (analytic Jacobian) steppers, and CVODE's Newton-Krylov BDF with the
 * Jacobian-vector product by a cross convolution. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "conv.h"
#include "ode.h"
#include "test.h"

typedef enum { K_CONST, K_ADD, K_PROD } kernel;

typedef struct {
    kernel ker;
    size_t K; /* sizes 1..K; y[k-1] = c_k */
    conv *cv;
    double *a, *cc;
    double *ylin, *al, *b, *cx; /* Newton-Krylov: the linearisation state, its weights, work */
    double M0, M1;              /* ... and its moments */
} smol;

/* c_k' = 1/2 sum_{i+j=k} K_ij c_i c_j - c_k sum_j K_kj c_j on the truncated range. */
static int rhs(double t, const double *y, double *f, void *ctx)
{
    (void)t;
    smol *s = ctx;
    double M0 = 0, M1 = 0;
    for (size_t k = s->K; k >= 1; k--) {
        M0 += y[k - 1];
        M1 += (double)k * y[k - 1];
        s->a[k - 1] = s->ker == K_PROD ? (double)k * y[k - 1] : y[k - 1];
    }
    if (conv_self(s->cv, s->a, s->cc)) return -1;
    for (size_t k = 1; k <= s->K; k++) {
        double dk = (double)k, gain = k >= 2 ? 0.5 * s->cc[k - 2] : 0, loss;
        switch (s->ker) {
        case K_CONST:
            loss = M0;
            break;
        case K_ADD:
            gain *= dk;
            loss = dk * M0 + M1;
            break;
        default:
            loss = dk * M1;
            break;
        }
        f[k - 1] = gain - y[k - 1] * loss;
    }
    return 0;
}

/* Jacobian of the constant-kernel system: d/dc_m [1/2 (c*c)_k - c_k M0]. */
static int jac_const(double t, const double *y, double *J, void *ctx)
{
    (void)t;
    smol *s = ctx;
    size_t K = s->K;
    double M0 = 0;
    for (size_t k = 0; k < K; k++)
        M0 += y[k];
    for (size_t k = 1; k <= K; k++)
        for (size_t m = 1; m <= K; m++) {
            double v = (m < k ? y[k - m - 1] : 0) - y[k - 1] - (m == k ? M0 : 0);
            J[(k - 1) * K + (m - 1)] = v;
        }
    return 0;
}

/* The weights the kernel convolves: c_i, or i c_i for the product kernel. */
static double weight(const smol *s, size_t k, double c)
{
    return s->ker == K_PROD ? (double)k * c : c;
}

/* The loss rate of size k at moments M0, M1. */
static double loss_rate(const smol *s, size_t k, double M0, double M1)
{
    double dk = (double)k;
    return s->ker == K_CONST ? M0 : s->ker == K_ADD ? dk * M0 + M1 : dk * M1;
}

/* Newton-Krylov (cvode): linearise at y. */
static int kry_setup(const double *y, const double *f, void *ctx)
{
    (void)f;
    smol *s = ctx;
    s->M0 = s->M1 = 0;
    for (size_t k = s->K; k >= 1; k--) {
        s->ylin[k - 1] = y[k - 1];
        s->al[k - 1] = weight(s, k, y[k - 1]);
        s->M0 += y[k - 1];
        s->M1 += (double)k * y[k - 1];
    }
    return 0;
}

/* J v at the linearisation: the gain's derivative is one cross convolution (weights of y
 * against weights of v; times k for the additive kernel), the loss's is diagonal plus the
 * moments' change along v. */
static int kry_jv(const double *v, double *out, void *ctx)
{
    smol *s = ctx;
    double dM0 = 0, dM1 = 0;
    for (size_t k = s->K; k >= 1; k--) {
        s->b[k - 1] = weight(s, k, v[k - 1]);
        dM0 += v[k - 1];
        dM1 += (double)k * v[k - 1];
    }
    if (conv_cross(s->cv, s->al, s->b, s->cx)) return -1;
    for (size_t k = 1; k <= s->K; k++) {
        double dk = (double)k, gain = k >= 2 ? s->cx[k - 2] : 0;
        if (s->ker == K_ADD) gain *= dk;
        double dloss = s->ker == K_CONST ? dM0 : s->ker == K_ADD ? dk * dM0 + dM1 : dk * dM1;
        out[k - 1] = gain - v[k - 1] * loss_rate(s, k, s->M0, s->M1) - s->ylin[k - 1] * dloss;
    }
    return 0;
}

/* Preconditioner: the loss diagonal, (1 + gamma loss_k) z_k = r_k. */
static int kry_psolve(const double *r, double *z, double gamma, void *ctx)
{
    smol *s = ctx;
    for (size_t k = 1; k <= s->K; k++)
        z[k - 1] = r[k - 1] / (1 + gamma * loss_rate(s, k, s->M0, s->M1));
    return 0;
}

static double exact(kernel ker, size_t k, double t)
{
    double dk = (double)k;
    switch (ker) {
    case K_CONST:
        return exp((dk - 1) * log(t / 2) - (dk + 1) * log1p(t / 2));
    case K_ADD: {
        double tau = -expm1(-t);
        return exp(-t + (dk - 1) * log(dk * tau) - dk * tau - lgamma(dk + 1));
    }
    case K_PROD:
        return exp((dk - 2) * log(dk) + (dk - 1) * log(t) - dk * t - lgamma(dk + 1));
    }
    return 0;
}

static void smol_init(smol *s, kernel ker, size_t K, conv_method cm)
{
    *s = (smol){.ker = ker, .K = K};
    s->cv = conv_alloc(K, K - 1, cm);
    s->a = malloc(K * sizeof *s->a);
    s->cc = malloc(K * sizeof *s->cc);
    s->ylin = malloc(K * sizeof *s->ylin);
    s->al = malloc(K * sizeof *s->al);
    s->b = malloc(K * sizeof *s->b);
    s->cx = malloc(K * sizeof *s->cx);
    CHECK(s->a && s->cc && s->ylin && s->al && s->b && s->cx);
}

static void smol_free(smol *s)
{
    conv_free(s->cv);
    free(s->a);
    free(s->cc);
    free(s->ylin);
    free(s->al);
    free(s->b);
    free(s->cx);
}

/* Integrate to each time in ts and compare c_k with the exact law where c_k > 1e9 atol (values
 * near atol are only controlled absolutely) and > 1e10 times the FFT floor. With the FFT, atol may
 * not go far below its error floor (~1e-16 here): the noisy right-hand side then stalls the
 * step-size control. */
static void run(kernel ker, size_t K, conv_method cm, ode_method om, const double *ts, int nts,
                double atol, double rtol, double tol)
{
    smol s;
    smol_init(&s, ker, K, cm);
    double *y = calloc(K, sizeof *y);
    y[0] = 1;
    const ode_krylov_fns kf = {kry_setup, kry_jv, kry_psolve, NULL, 0};
    ode *o = ode_method_krylov(om)
                 ? ode_alloc_krylov(K, atol, rtol, 1e-6, rhs, &kf, &s)
                 : ode_alloc(om, K, atol, rtol, 1e-6, rhs, ker == K_CONST ? jac_const : NULL, &s);
    CHECK(o && s.cv && y);
    double t = 0;
    for (int i = 0; i < nts; i++) {
        int rc = ODE_OK;
        while (t < ts[i] && rc == ODE_OK)
            rc = ode_step(o, &t, ts[i], y);
        CHECKF(rc == ODE_OK && t == ts[i], "kernel %d K %zu %s: rc %d at t %g", ker, K,
               ode_method_name(om), rc, t);
        double worst = 0, M2 = 0;
        size_t compared = 0;
        /* the FFT's absolute floor is part of every gain term: compare only well above it */
        double thr = fmax(1e9 * atol, 1e10 * conv_floor(s.cv));
        for (size_t k = 1; k <= K; k++) {
            M2 += (double)k * (double)k * y[k - 1];
            double ex = exact(ker, k, t);
            if (ex < thr) continue;
            worst = fmax(worst, fabs(y[k - 1] - ex) / ex);
            compared++;
        }
        CHECKF(worst <= tol && compared >= 5,
               "kernel %d K %zu %s conv %d t %g: rel err %.3g (%zu sizes)", ker, K,
               ode_method_name(om), cm, t, worst, compared);
        if (ker == K_PROD) /* M2 = 1/(1-t) before gelation at T = 1 */
            CHECKF(fabs(M2 * (1 - t) - 1) <= tol, "product M2 %.15g vs %.15g", M2, 1 / (1 - t));
    }
    const ode_stats *st = ode_get_stats(o);
    CHECK(st->steps > 0 && st->rhs_evals >= st->steps);
    if (ode_method_implicit(om) || ode_method_krylov(om)) CHECK(st->jac_evals > 0);
    ode_free(o);
    smol_free(&s);
    free(y);
}

/* Newton's convergence coefficient reaches CVODE (ode_krylov_fns.newton_coef), floored at
 * coefficient x rtol >= 1e-13 (ode_cvode.c): the constant kernel, K = 128, to t = 2 with cvode
 * at 0 (CVODE's 0.1) and at 0.005. At rtol 1e-8 the tighter iteration takes more right-hand
 * sides per step, and both stay within 1e-6 of the exact law; at rtol 1e-12 the floor makes
 * both 0.1, so the two runs are the same bit for bit. */
#define NEWTON_K 128 /* sizes of check_newton_coef's runs */

static void cvode_run(double rtol, double coef, ode_stats *st, double *y)
{
    const size_t K = NEWTON_K;
    smol s;
    smol_init(&s, K_CONST, K, CONV_DIRECT);
    memset(y, 0, K * sizeof *y);
    y[0] = 1;
    const ode_krylov_fns kf = {kry_setup, kry_jv, kry_psolve, NULL, coef};
    ode *o = ode_alloc_krylov(K, 1e-22, rtol, 1e-6, rhs, &kf, &s);
    CHECK(o && s.cv);
    double t = 0;
    int rc = ODE_OK;
    while (o && t < 2 && rc == ODE_OK)
        rc = ode_step(o, &t, 2, y);
    CHECKF(rc == ODE_OK && t == 2, "rtol %g coefficient %g: rc %d at t %g", rtol, coef, rc, t);
    if (o) *st = *ode_get_stats(o);
    ode_free(o);
    smol_free(&s);
}

static void check_newton_coef(void)
{
    double y0[NEWTON_K], y1[NEWTON_K], worst = 0;
    ode_stats a = {0}, b = {0};
    cvode_run(1e-8, 0, &a, y0);
    cvode_run(1e-8, 0.005, &b, y1);
    for (size_t k = 1; k <= 10; k++) {
        double ex = exact(K_CONST, k, 2);
        worst = fmax(worst, fmax(fabs(y0[k - 1] - ex), fabs(y1[k - 1] - ex)) / ex);
    }
    CHECKF(worst <= 1e-6, "rtol 1e-8: rel err %.3g", worst);
    double ra = (double)a.rhs_evals / (double)a.steps, rb = (double)b.rhs_evals / (double)b.steps;
    CHECKF(a.steps > 0 && rb > ra, "right-hand sides per step: %.3f at 0.1, %.3f at 0.005", ra, rb);
    cvode_run(1e-12, 0, &a, y0);
    cvode_run(1e-12, 0.005, &b, y1);
    CHECK(a.steps == b.steps && a.rhs_evals == b.rhs_evals && a.jv_evals == b.jv_evals &&
          memcmp(y0, y1, sizeof y0) == 0);
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    int only = argc > 1 ? atoi(argv[1]) : -1;
/* a case can be run alone by its line number (for timing) */
#define run(...)                                                                                   \
    if (only < 0 || only == __LINE__) run(__VA_ARGS__)
    const double tc[] = {0.5, 1, 2}, ta[] = {0.25, 0.5, 1}, tp[] = {0.3, 0.6, 0.8};
    run(K_CONST, 128, CONV_DIRECT, ODE_RK8PD, tc, 3, 1e-22, 1e-13, 1e-9);
    run(K_CONST, 128, CONV_FFT, ODE_RK8PD, tc, 3, 1e-18, 1e-13, 1e-9);
    run(K_CONST, 128, CONV_DIRECT, ODE_MSBDF, tc, 3, 1e-22, 1e-14, 1e-9);
    run(K_CONST, 64, CONV_DIRECT, ODE_BSIMP, tc, 2, 1e-22, 1e-13,
        1e-9); /* bsimp: O(K^3) per step */
    run(K_ADD, 384, CONV_DIRECT, ODE_RK8PD, ta, 3, 1e-22, 1e-13, 1e-9);
    run(K_ADD, 256, CONV_AUTO, ODE_RK8PD, ta, 2, 1e-18, 1e-13, 1e-9); /* AUTO = FFT here */
    run(K_PROD, 512, CONV_DIRECT, ODE_RK8PD, tp, 2, 1e-22, 1e-13, 1e-9);
    run(K_PROD, 1024, CONV_FFT, ODE_RK8PD, tp, 2, 1e-18, 1e-13, 1e-9);
    run(K_PROD, 256, CONV_DIRECT, ODE_RKCK, tp, 2, 1e-22, 1e-13, 1e-9);
    /* cvode: BDF with the Jacobian-vector product by a cross convolution */
    run(K_CONST, 128, CONV_DIRECT, ODE_CVODE, tc, 3, 1e-22, 1e-13, 1e-9);
    run(K_CONST, 128, CONV_FFT, ODE_CVODE, tc, 3, 1e-18, 1e-13, 1e-9);
    run(K_ADD, 256, CONV_FFT, ODE_CVODE, ta, 3, 1e-18, 1e-13, 1e-9);
    run(K_PROD, 1024, CONV_FFT, ODE_CVODE, tp, 2, 1e-18, 1e-13, 1e-9);
    if (only < 0) check_newton_coef();
    return TEST_DONE();
}
