/* bench_kinetic.c -- figures for the kinetic model: convolution crossover, work-precision of
 * every stepper, truncation convergence, gelation-time estimates, and the mean-field chain's
 * error against the kinetic solution as a function of N. Usage: bench_kinetic [quick], or
 * bench_kinetic gel N... for the work-precision table past gelation at the given n_max (each
 * stepper at rtol 1e-8 against cvode over the whole n_max at rtol 1e-12), or bench_kinetic
 * time N STEPPER (CPU seconds to t = 0.9 and G, u_3..u_20 there: for scipy_kinetic.py; N = 0
 * for the automatic n_max), or bench_kinetic conv (the convolution table alone: direct, FFTW,
 * and GSL's radix-2 FFT that conv.c used before), or bench_kinetic fftw (FFTW's real transforms in
 * place and out of place, what conv.c's buffers rest on). Environment: KIN_STATS=1 prints the work
 * counters of `time` on stderr, KIN_CONV=direct|fft sets the convolution option,
 * KIN_STEPPERS=cvode,rk8pd limits `gel` to the steppers named; for `time`: KIN_PRESET=voronoi
 * the start, KIN_RTOL and KIN_ATOL the tolerances (1e-8, 1e-12), KIN_WHOLE=1 cvode without its
 * window, KIN_TRACE=1 the work at every 0.05 of t (0.005 from 0.85), KIN_DUMP=1 the tail at the
 * end. bench_kinetic spread N [STEPPER]: the time mode at rtol 1e-8 (KIN_RTOL) x 0.9..1.1 and the
 * median (KIN_REF=1: with the error against a tight reference). bench_kinetic pseudogel [E]: the
 * mean-field chain's pseudo-gel time at 10^6..10^E cells (default 7) against T_gel.
 * bench_kinetic tgel: the T_gel table of docs/benchmarks.md (rk8pd at atol = rtol x 1e-4, and
 * cvode's bound beside it). bench_kinetic tgel-diagrams R SEED: T_gel and the gel at t = 0.9 from
 * the n-gon frequencies of R torus diagrams of 10^6 sites (seeds SEED..), their mean and spread,
 * and the spread over sqrt(2000): what the law's table (2000 such diagrams) leaves in them. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

#include "conv.h"
#include "kinetic.h"
#include "meanfield.h"
#include "model.h"
#include "voronoi.h"

#define NU 20 /* compare u_3..u_20 */

static double cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static double field(const model *m, const char *name)
{
    model_field f[64];
    size_t n = model_get_diagnostics(m, f, 64);
    for (size_t i = 0; i < n && i < 64; i++)
        if (strcmp(f[i].name, name) == 0)
            return f[i].type == MODEL_FIELD_REAL ? f[i].u.r : (double)f[i].u.i;
    return NAN;
}

/* true: cvode integrates the whole n_max (option window false), for references */
static bool whole_nmax;

/* A kinetic instance, or the process exits saying why. */
static model *create(const model_params *p)
{
    model *m = NULL;
    model_error e;
    if (model_create(&kinetic_class, p, &m, &e)) {
        fprintf(stderr, "create: %s\n", e.msg);
        exit(1);
    }
    return m;
}

static model *kinetic(const char *eq, const char *stepper, int64_t nmax, int64_t cap, double rtol,
                      double atol)
{
    model_option_value o[8] = {
        {.name = "equations", .type = MODEL_OPT_STRING, .u.s = eq},
        {.name = "stepper", .type = MODEL_OPT_STRING, .u.s = stepper},
        {.name = "n_max", .type = MODEL_OPT_INT, .u.i = nmax},
        {.name = "rtol", .type = MODEL_OPT_REAL, .u.r = rtol},
        {.name = "atol", .type = MODEL_OPT_REAL, .u.r = atol},
        {.name = "n_max_cap", .type = MODEL_OPT_INT, .u.i = cap},
        {.name = "convolution", .type = MODEL_OPT_STRING, .u.s = getenv("KIN_CONV")},
    };
    const char *preset = getenv("KIN_PRESET"); /* KIN_PRESET=voronoi: that start (seed 0) */
    model_params p = {
        .preset = preset ? preset : "hex", .cells = 1000000, .opts = o, .nopts = cap ? 6 : 5};
    if (getenv("KIN_CONV")) { /* KIN_CONV=direct|fft: the convolution option */
        if (!cap) o[5] = o[6];
        p.nopts = cap ? 7 : 6;
    }
    if (whole_nmax || getenv("KIN_WHOLE"))
        o[p.nopts++] = (model_option_value){.name = "window", .type = MODEL_OPT_BOOL, .u.b = false};
    return create(&p);
}

static model_stop to(model *m, double t)
{
    model_step_req rq = {.ruptures = UINT64_MAX, .until_time = t};
    model_step_result r;
    model_error e;
    if (model_step(m, &rq, &r, &e)) fprintf(stderr, "step: %s\n", e.msg);
    return r.stop;
}

/* Microseconds per self-convolution of a (n entries, n+1 outputs) the way conv.c did it before
 * FFTW: GSL's radix-2 real transform of the zero-padded input, squared, transformed back. */
static double gsl_self_us(const double *a, size_t n)
{
    size_t L = 2;
    while (L < 2 * n - 1 || L < n + 1)
        L *= 2;
    double *b = malloc(L * sizeof *b);
    int reps = 0;
    double t0 = cpu(), t1;
    do {
        for (size_t i = 0; i < L; i++)
            b[i] = i < n ? a[i] : 0;
        gsl_fft_real_radix2_transform(b, 1, L);
        b[0] *= b[0];
        b[L / 2] *= b[L / 2];
        for (size_t k = 1; k < L / 2; k++) {
            double re = b[k], im = b[L - k];
            b[k] = re * re - im * im;
            b[L - k] = 2 * re * im;
        }
        gsl_fft_halfcomplex_radix2_inverse(b, 1, L);
        reps++;
        t1 = cpu();
    } while (t1 - t0 < 0.05);
    free(b);
    return 1e6 * (t1 - t0) / reps;
}

static void conv_table(void)
{
    printf("## Convolution: microseconds per self-convolution (n inputs, n+1 outputs)\n");
    printf("%8s %12s %12s %12s %8s\n", "n", "direct", "fft (FFTW)", "GSL radix-2", "GSL/FFTW");
    size_t ns[] = {16, 32, 64, 96, 128, 160, 192, 256, 512, 1024, 4096, 16384, 65536};
    for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        size_t n = ns[k];
        double *a = malloc(n * sizeof *a), *out = malloc((n + 1) * sizeof *out);
        for (size_t i = 0; i < n; i++)
            a[i] = exp(-0.1 * (double)i);
        double us[2];
        for (int mth = 0; mth < 2; mth++) {
            conv *c = conv_alloc(n, n + 1, mth ? CONV_FFT : CONV_DIRECT);
            int reps = 0;
            double t0 = cpu(), t1;
            do {
                for (int r = 0; r < 16; r++)
                    conv_self(c, a, out);
                reps += 16;
                t1 = cpu();
            } while (t1 - t0 < 0.05);
            us[mth] = 1e6 * (t1 - t0) / reps;
            conv_free(c);
        }
        double ug = gsl_self_us(a, n);
        printf("%8zu %12.2f %12.2f %12.2f %8.2f\n", n, us[0], us[1], ug, ug / us[1]);
        free(a);
        free(out);
    }
}

/* Microseconds per FFTW_ESTIMATE real transform of length L, in place or not (what conv.c's
 * choice of in-place transforms rests on). */
static double fftw_us(int L, bool in_place, bool inverse)
{
    double *r = fftw_malloc((size_t)(L + 2) * sizeof *r);
    fftw_complex *z = in_place ? (fftw_complex *)r : fftw_malloc((size_t)(L / 2 + 1) * sizeof *z);
    for (int i = 0; i < L + 2; i++)
        r[i] = i < L / 2 ? 1.0 / (i + 1) : 0;
    if (!in_place)
        for (int i = 0; i <= L / 2; i++)
            z[i][0] = z[i][1] = 0;
    fftw_plan p = inverse ? fftw_plan_dft_c2r_1d(L, z, r, FFTW_ESTIMATE)
                          : fftw_plan_dft_r2c_1d(L, r, z, FFTW_ESTIMATE);
    int reps = 0;
    double t0 = cpu(), t1;
    do {
        for (int k = 0; k < 8; k++)
            fftw_execute(p);
        reps += 8;
        t1 = cpu();
    } while (t1 - t0 < 0.1);
    fftw_destroy_plan(p);
    if (!in_place) fftw_free(z);
    fftw_free(r);
    return 1e6 * (t1 - t0) / reps;
}

static void fftw_table(void)
{
    printf("## FFTW_ESTIMATE real transforms: microseconds each\n");
    printf("%8s %14s %14s %14s %14s\n", "L", "fwd in place", "fwd out", "inv in place", "inv out");
    for (int L = 1 << 13; L <= 1 << 18; L *= 2)
        printf("%8d %14.1f %14.1f %14.1f %14.1f\n", L, fftw_us(L, true, false),
               fftw_us(L, false, false), fftw_us(L, true, true), fftw_us(L, false, true));
}

#define NIMPL 128 /* n_max of the implicit steppers' runs (dense Jacobian, LU per step) */

/* u_3..u_NU at t = 0.5 and 0.7 from rk8pd at rtol 1e-13 with the given n_max. */
static void reference(int64_t nmax, double ref[2][NU + 1])
{
    model *r = kinetic("gel", "rk8pd", nmax, 0, 1e-13, 1e-16);
    for (int i = 0; i < 2; i++) {
        to(r, i ? 0.7 : 0.5);
        for (int n = 3; n <= NU; n++)
            ref[i][n] = kin_u(r, n);
    }
    model_free(r);
}

static void work_precision(bool quick)
{
    const double ts[2] = {0.5, 0.7};
    double ref[2][NU + 1], refi[2][NU + 1];
    reference(4096, ref);
    reference(NIMPL, refi);
    double tr[2] = {0, 0};
    for (int i = 0; i < 2; i++)
        for (int n = 3; n <= NU; n++)
            tr[i] = fmax(tr[i], fabs(ref[i][n] - refi[i][n]));
    printf("\n## Work-precision: hex start, gel system; max |u_n - ref| over n <= %d\n", NU);
    printf("reference: rk8pd, rtol 1e-13, atol 1e-16, n_max 4096; atol = rtol * 1e-3 below.\n");
    printf("explicit steppers: automatic n_max (cap 4096), error against that reference.\n");
    printf(
        "implicit steppers: n_max fixed %d (dense LU), error against the rk8pd reference at the\n"
        "same n_max (solver error only); truncation error of n_max %d itself: %.2e, %.2e\n",
        NIMPL, NIMPL, tr[0], tr[1]);
    printf("%-8s %6s %6s %11s %11s %9s %9s %8s %7s %7s\n", "stepper", "rtol", "n_max", "err t=0.5",
           "err t=0.7", "cpu s", "rhs", "jac", "steps", "failed");
    const char *st[] = {"rk8pd", "rkf45", "rkck", "msadams", "msbdf", "bsimp"};
    for (int k = 0; k < 6; k++) {
        bool impl = k >= 4;
        for (int e = 3; e <= 12; e += quick ? 3 : 1) {
            double tol = pow(10, -e);
            model *m = kinetic("gel", st[k], impl ? NIMPL : 0, 4096, tol, tol * 1e-3);
            double err[2], c0 = cpu();
            for (int i = 0; i < 2; i++) {
                to(m, ts[i]);
                err[i] = 0;
                for (int n = 3; n <= NU; n++)
                    err[i] = fmax(err[i], fabs(kin_u(m, n) - (impl ? refi : ref)[i][n]));
            }
            double c1 = cpu();
            printf("%-8s %6.0e %6.0f %11.3e %11.3e %9.4f %9.0f %8.0f %7.0f %7.0f\n", st[k], tol,
                   field(m, "n_max"), err[0], err[1], c1 - c0, field(m, "rhs_evals"),
                   field(m, "jac_evals"), field(m, "steps"), field(m, "failed_steps"));
            model_free(m);
        }
    }
}

static void truncation(bool quick)
{
    printf("\n## Truncation: gel system, hex start, rk8pd rtol 1e-8, fixed n_max\n");
    printf("%6s %10s %10s %10s %10s %9s\n", "n_max", "u3/m0 .85", "gel .85", "u3/m0 .90", "gel .90",
           "cpu s");
    for (int64_t N = 64; N <= (quick ? 2048 : 8192); N *= 2) {
        model *m = kinetic("gel", "rk8pd", N, 0, 1e-8, 1e-12);
        double c0 = cpu(), q[4];
        for (int i = 0; i < 2; i++) {
            to(m, i ? 0.9 : 0.85);
            model_summary s;
            model_get_summary(m, &s);
            q[2 * i] = kin_u(m, 3) * 1e6 / s.cells;
            q[2 * i + 1] = s.gel_fraction;
        }
        printf("%6lld %10.6f %10.6f %10.6f %10.6f %9.3f\n", (long long)N, q[0], q[1], q[2], q[3],
               cpu() - c0);
        model_free(m);
    }
    printf("docs/models.md §5 (chain, 10^7 cells): t=0.85: 0.597, 0.231; t=0.9: 0.806, 0.376\n");

    printf("\n## Gelation time (paper system): 1/m2 extrapolated, and onset of mass loss\n");
    printf("%6s %10s %10s %12s %9s\n", "n_max", "t_gel", "+-", "loss onset", "cpu s");
    for (int64_t N = 256; N <= (quick ? 2048 : 16384); N *= 2) {
        model *m = kinetic("paper", "rk8pd", N, 0, 1e-8, 1e-12);
        double c0 = cpu();
        to(m, 0.8);
        printf("%6lld %10.4f %10.4f %12.4f %9.3f\n", (long long)N, field(m, "t_gel_estimate"),
               field(m, "t_gel_uncertainty"), field(m, "t_loss_onset"), cpu() - c0);
        model_free(m);
    }
}

static void chain_error(bool quick)
{
    const double ts[2] = {0.5, 0.7};
    double ref[2][NU + 1];
    reference(4096, ref);
    printf("\n## Mean-field chain (hex) against the kinetic solution: max_n<=%d |L_n/N - u_n|\n",
           NU);
    printf("%10s %11s %11s %12s %9s\n", "N", "err t=0.5", "err t=0.7", "err*sqrt(N)", "cpu s");
    for (uint64_t N = 10000; N <= (quick ? 10000000ULL : 100000000ULL); N *= 10) {
        model_params p = {.preset = "hex", .cells = N, .seed = 42};
        model *m;
        model_error e;
        if (model_create(&meanfield_class, &p, &m, &e)) continue;
        double c0 = cpu(), err[2];
        for (int i = 0; i < 2; i++) {
            to(m, ts[i]);
            err[i] = 0;
            for (int n = 3; n <= NU; n++)
                err[i] =
                    fmax(err[i], fabs((double)mf_count(m, (uint64_t)n) / (double)N - ref[i][n]));
        }
        printf("%10llu %11.3e %11.3e %12.3f %9.3f\n", (unsigned long long)N, err[0], err[1],
               fmax(err[0], err[1]) * sqrt((double)N), cpu() - c0);
        model_free(m);
    }
}

/* The mean-field chain's pseudo-gel time against T_gel (finite-size scaling): for N cells
 * (hex start, one seed each) the time at which the reduced second moment of the side numbers,
 * chi = sum' n^2 L_n / sum' n L_n without the largest cell, peaks (sampled every 0.0005 from
 * t = 0.74 to 0.84), for N = 10^6 .. 10^emax, and the exponent of |t_pg - T_gel| ~ N^-s
 * between successive N. T_gel from the kinetic model's closed m2 equation (n_max 1024). */
static void pseudo_gel(int emax)
{
    model *k = kinetic("gel", "cvode", 1024, 0, 1e-10, 1e-14);
    to(k, 0.8);
    double tgel = field(k, "t_gel"), tgel_err = field(k, "t_gel_error");
    model_free(k);
    printf("## Mean-field chain: pseudo-gel time (peak of chi) against T_gel = %.6f +- %.1g\n",
           tgel, tgel_err);
    printf("%12s %10s %12s %8s %9s\n", "N", "t_pg", "t_pg - T_gel", "slope s", "cpu s");
    double prev = NAN;
    for (int e = 6; e <= emax; e++) {
        uint64_t N = 1;
        for (int i = 0; i < e; i++)
            N *= 10;
        model_params p = {.preset = "hex", .cells = N, .seed = 42};
        model *m;
        model_error er;
        if (model_create(&meanfield_class, &p, &m, &er)) continue;
        double c0 = cpu(), best = -1, tbest = NAN;
        for (double t = 0.74; t <= 0.84 + 1e-12; t += 0.0005) {
            if (to(m, t) != MODEL_STOP_TIME) break;
            model_hist h = {0};
            if (model_get_histogram(m, &h, NULL) != MODEL_OK || h.n == 0) break;
            double s1 = 0, s2 = 0;
            for (size_t i = 0; i < h.n; i++) {
                double n = (double)h.v[i].sides, c = h.v[i].count - (i + 1 == h.n ? 1 : 0);
                s1 += n * c;
                s2 += n * n * c;
            }
            model_hist_free(&h);
            if (s1 > 0 && s2 / s1 > best) {
                best = s2 / s1;
                tbest = t;
            }
        }
        double d = tbest - tgel;
        double slope = isnan(prev) ? NAN : -log10(fabs(d) / fabs(prev));
        printf("%12llu %10.4f %12.4f %8.2f %9.2f\n", (unsigned long long)N, tbest, d, slope,
               cpu() - c0);
        fflush(stdout);
        prev = d;
        model_free(m);
    }
}

/* Past gelation, hex start, fixed n_max N: CPU seconds to t = 0.9 and the error at t = 0.7,
 * 0.8, 0.9 (max over n <= 20 of |u_n - ref| and |G - ref|) of every stepper that takes N. */
static void gel_table(int64_t N)
{
    static const double ts[3] = {0.7, 0.8, 0.9};
    double ref[3][NU + 2];
    whole_nmax = true; /* the reference: cvode over all of n_max */
    model *r = kinetic("gel", "cvode", N, 0, 1e-12, 1e-16);
    whole_nmax = false;
    for (int i = 0; i < 3; i++) {
        to(r, ts[i]);
        for (int n = 3; n <= NU; n++)
            ref[i][n] = kin_u(r, n);
        ref[i][NU + 1] = field(r, "gel");
    }
    model_free(r);
    static const char *const st[] = {"rk8pd", "rkf45", "rkck", "msadams", "msbdf", "cvode"};
    const char *only = getenv("KIN_STEPPERS"); /* e.g. "cvode,rk8pd": only these */
    for (int k = 0; k < 6; k++) {
        if (N > KIN_IMPLICIT_NMAX && k == 4) continue;
        if (only && !strstr(only, st[k])) continue;
        model *m = kinetic("gel", st[k], N, 0, 1e-8, 1e-12);
        double err[3], c0 = cpu();
        for (int i = 0; i < 3; i++) {
            to(m, ts[i]);
            err[i] = fabs(field(m, "gel") - ref[i][NU + 1]);
            for (int n = 3; n <= NU; n++)
                err[i] = fmax(err[i], fabs(kin_u(m, n) - ref[i][n]));
        }
        printf("| %s | %lld | %.2g | %.2g | %.2g | %.3g | %.0f | %.0f | %.0f |\n", st[k],
               (long long)N, err[0], err[1], err[2], cpu() - c0, field(m, "rhs_evals"),
               field(m, "jv_evals"), field(m, "steps"));
        fflush(stdout);
        model_free(m);
    }
}

/* T_gel, its bound and the gel at t_end for a start (preset, with sites or a histogram). */
static void tgel_run(const char *preset, int64_t sites, const model_hist_entry *h, size_t nh,
                     const char *stepper, int64_t nmax, double rtol, double t_end, double *tg,
                     double *tg_err, double *gel)
{
    model_option_value o[5] = {{.name = "stepper", .type = MODEL_OPT_STRING, .u.s = stepper},
                               {.name = "n_max", .type = MODEL_OPT_INT, .u.i = nmax},
                               {.name = "rtol", .type = MODEL_OPT_REAL, .u.r = rtol},
                               {.name = "atol", .type = MODEL_OPT_REAL, .u.r = rtol * 1e-4}};
    size_t no = 4;
    if (sites) o[no++] = (model_option_value){.name = "sites", .type = MODEL_OPT_INT, .u.i = sites};
    if (h)
        o[no++] = (model_option_value){
            .name = "histogram", .type = MODEL_OPT_HISTOGRAM, .u.h = {.v = h, .n = nh}};
    model_params p = {.preset = preset, .cells = 1000000, .seed = 0, .opts = o, .nopts = no};
    model *m = create(&p);
    to(m, t_end);
    *tg = field(m, "t_gel");
    *tg_err = field(m, "t_gel_error");
    *gel = field(m, "gel");
    model_free(m);
}

static void tgel_table(void)
{
    static const struct {
        const char *preset, *label;
        int64_t sites, nmax;
        double rtol;
    } rows[] = {
        {"hex", "hex", 0, 256, 1e-8},
        {"hex", "hex", 0, 1024, 1e-8},
        {"hex", "hex", 0, 1024, 1e-12},
        {"hex", "hex", 0, 4096, 1e-10},
        {"voronoi", "voronoi (the Poisson-Voronoi law)", 0, 256, 1e-8},
        {"voronoi", "voronoi (the Poisson-Voronoi law)", 0, 1024, 1e-10},
        {"voronoi", "voronoi (the Poisson-Voronoi law)", 0, 4096, 1e-10},
        {"voronoi", "voronoi (`sites` 10^6, seed 0)", 1000000, 256, 1e-8},
        {"voronoi", "voronoi (`sites` 10^6, seed 0)", 1000000, 1024, 1e-10},
    };
    printf("| start | n_max | rtol | t_gel | t_gel_error | cvode's t_gel_error |\n"
           "|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        double t, err, g, tc, errc;
        tgel_run(rows[i].preset, rows[i].sites, NULL, 0, "rk8pd", rows[i].nmax, rows[i].rtol, 0.8,
                 &t, &err, &g);
        tgel_run(rows[i].preset, rows[i].sites, NULL, 0, "cvode", rows[i].nmax, rows[i].rtol, 0.8,
                 &tc, &errc, &g);
        printf("| %s | %lld | %.0e | %.8f | %.2g | %.2g (t_gel %.8f) |\n", rows[i].label,
               (long long)rows[i].nmax, rows[i].rtol, t, err, errc, tc);
        fflush(stdout);
    }
}

/* T_gel and gel(0.9) over R torus diagrams of 10^6 sites (cvode, n_max 256, rtol 1e-8). */
static void tgel_diagrams(int R, uint64_t seed0)
{
    double st = 0, st2 = 0, sg = 0, sg2 = 0, tl, el, gl;
    tgel_run("voronoi", 0, NULL, 0, "cvode", 256, 1e-8, 0.9, &tl, &el, &gl);
    for (int d = 0; d < R; d++) {
        char msg[200];
        uint64_t c[40], over;
        if (vor_histogram(1000000, seed0 + (uint64_t)d, DCEL_TORUS, c, 40, &over, msg,
                          sizeof msg) ||
            over) {
            fprintf(stderr, "diagram: %s\n", over ? "a cell with 40 or more sides" : msg);
            exit(1);
        }
        model_hist_entry h[40];
        size_t nh = 0;
        for (int k = 3; k < 40; k++)
            if (c[k]) h[nh++] = (model_hist_entry){.sides = k, .count = (double)c[k]};
        double t, e, gel;
        tgel_run("custom", 0, h, nh, "cvode", 256, 1e-8, 0.9, &t, &e, &gel);
        printf("seed %llu: t_gel %.8f, gel(0.9) %.8f\n", (unsigned long long)(seed0 + d), t, gel);
        st += t, st2 += t * t, sg += gel, sg2 += gel * gel;
    }
    double mt = st / R, sdt = sqrt((st2 - R * mt * mt) / (R - 1));
    double mg = sg / R, sdg = sqrt((sg2 - R * mg * mg) / (R - 1));
    printf("%d diagrams: t_gel %.8f +- %.2g (spread %.3g), gel(0.9) %.8f +- %.2g (spread %.3g)\n",
           R, mt, sdt / sqrt(R), sdt, mg, sdg / sqrt(R), sdg);
    printf("the law: t_gel %.8f, gel(0.9) %.8f; over 2000 diagrams the spread leaves %.2g and "
           "%.2g\n",
           tl, gl, sdt / sqrt(2000.0), sdg / sqrt(2000.0));
}

/* The tolerances of `time` and `spread`: KIN_RTOL and KIN_ATOL, else rtol 1e-8, atol 1e-12. */
static void env_tolerances(double *rtol, double *atol)
{
    const char *rt = getenv("KIN_RTOL"), *at = getenv("KIN_ATOL");
    *rtol = rt ? atof(rt) : 1e-8;
    *atol = at ? atof(at) : 1e-12;
}

/* cvode's work depends on the tolerance in jumps (past gelation the error test follows tail
 * densities near their atol): the same run at rtol 1e-8 x 0.9 .. 1.1 (KIN_RTOL and KIN_ATOL
 * set the rtol scaled and the atol, 1e-12), hexagonal (KIN_PRESET)
 * start, n_max N, to t = 0.9, with the median CPU time; KIN_REF=1 adds the error (gel and
 * u_3..u_20) against cvode over the whole n_max at rtol 1e-12, atol 1e-16. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void spread(int64_t N, const char *stepper)
{
    double ref[NU + 2] = {0};
    bool with_ref = getenv("KIN_REF") != NULL;
    if (with_ref) {
        whole_nmax = true;
        model *r = kinetic("gel", "cvode", N, 0, 1e-12, 1e-16);
        whole_nmax = false;
        to(r, 0.9);
        for (int n = 3; n <= NU; n++)
            ref[n] = kin_u(r, n);
        ref[NU + 1] = field(r, "gel");
        model_free(r);
    }
    static const double f[5] = {0.9, 0.95, 1, 1.05, 1.1};
    double rtol, atol;
    env_tolerances(&rtol, &atol);
    double cpus[5], steps[5], worst = 0;
    printf("| rtol | steps | CPU s | gel at t = 0.9 | error |\n|---|---|---|---|---|\n");
    for (int i = 0; i < 5; i++) {
        model *m = kinetic("gel", stepper, N, 0, rtol * f[i], atol);
        double c0 = cpu();
        to(m, 0.9);
        cpus[i] = cpu() - c0;
        steps[i] = field(m, "steps");
        double e = fabs(field(m, "gel") - ref[NU + 1]);
        for (int n = 3; n <= NU; n++)
            e = fmax(e, fabs(kin_u(m, n) - ref[n]));
        worst = fmax(worst, e);
        printf("| %.3g | %.0f | %.3f | %.12f | %s%.2g |\n", rtol * f[i], steps[i], cpus[i],
               field(m, "gel"), with_ref ? "" : "(no reference) ", with_ref ? e : 0.0);
        fflush(stdout);
        model_free(m);
    }
    qsort(cpus, 5, sizeof *cpus, cmp_double);
    qsort(steps, 5, sizeof *steps, cmp_double);
    printf("n_max %lld %s: median %.3f s CPU, %.0f steps (range %.0f..%.0f)", (long long)N, stepper,
           cpus[2], steps[2], steps[0], steps[4]);
    if (with_ref) printf(", largest error %.2g", worst);
    printf("\n");
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    if (argc == 4 && strcmp(argv[1], "time") == 0) { /* for scipy_kinetic.py */
        double rtol, atol;
        env_tolerances(&rtol, &atol);
        model *m = kinetic("gel", argv[3], atoll(argv[2]), 0, rtol, atol);
        double c0 = cpu();
        if (getenv("KIN_TRACE")) /* the work up to every 0.05 of model time */
            for (int i = 1; i < 18 + 9; i++) {
                double t = i < 18 ? 0.05 * i : 0.85 + 0.005 * (i - 17);
                to(m, t);
                fprintf(stderr, "t %.3f steps %g failed %g jac %g jv %g cpu %.3f\n", t,
                        field(m, "steps"), field(m, "failed_steps"), field(m, "jac_evals"),
                        field(m, "jv_evals"), cpu() - c0);
                fprintf(stderr, "   n_active %g\n", field(m, "n_active"));
            }
        to(m, 0.9);
        printf("%.6f %.17g", cpu() - c0, field(m, "gel"));
        if (getenv("KIN_DUMP")) /* the tail at t = 0.9 */
            for (int64_t n = 8; n <= atoll(argv[2]); n = n * 5 / 4)
                fprintf(stderr, "u_%lld %.3e\n", (long long)n, kin_u(m, (int)n));
        if (getenv("KIN_STATS"))
            fprintf(stderr, "steps %g failed %g rhs %g jac %g jv %g psolve %g legs %g n_max %g\n",
                    field(m, "steps"), field(m, "failed_steps"), field(m, "rhs_evals"),
                    field(m, "jac_evals"), field(m, "jv_evals"), field(m, "psolves"),
                    field(m, "end_legs"), field(m, "n_max"));
        for (int n = 3; n <= NU; n++)
            printf(" %.17g", kin_u(m, n));
        printf("\n");
        model_free(m);
        return 0;
    }
    if (argc >= 3 && strcmp(argv[1], "spread") == 0) {
        spread(atoll(argv[2]), argc > 3 ? argv[3] : "cvode");
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "gel") == 0) {
        printf("| stepper | n_max | error t = 0.7 | error t = 0.8 | error t = 0.9 | CPU s | RHS "
               "evaluations | Jv products | steps |\n|---|---|---|---|---|---|---|---|---|\n");
        for (int i = 2; i < argc; i++)
            gel_table(atoll(argv[i]));
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "tgel") == 0) {
        tgel_table();
        return 0;
    }
    if (argc == 4 && strcmp(argv[1], "tgel-diagrams") == 0 && atoi(argv[2]) >= 2) {
        tgel_diagrams(atoi(argv[2]), strtoull(argv[3], NULL, 10));
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "pseudogel") == 0) {
        pseudo_gel(argc > 2 ? atoi(argv[2]) : 7);
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "conv") == 0) {
        conv_table();
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "fftw") == 0) {
        fftw_table();
        return 0;
    }
    bool quick = argc > 1 && strcmp(argv[1], "quick") == 0;
    conv_table();
    work_precision(quick);
    truncation(quick);
    chain_error(quick);
    return 0;
}
