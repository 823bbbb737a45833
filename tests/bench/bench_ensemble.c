/* bench_ensemble.c -- figures for ensembles (core/ensemble.h): the paper's mean-field and
 * network experiments as one ensemble each (wall time, goals 1 s and 2 s), the cost of
 * recording 91 points against recording one, and the error-against-run-time table: for a
 * fixed total of cells N x R, the standard error of p_3 at t = 0.5, 0.9 and of the gel
 * fraction at 0.9, with the bias of the mean against the kinetic (N -> infinity) limit.
 * Usage: bench_ensemble [threads] [goals|meanfield|network] (default: all) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "ensemble.h"

extern const model_class meanfield_class, network_class, kinetic_class;

#define NT 91

static double times91[NT];

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run one ensemble; fills res (if not NULL) and returns wall seconds (*cpu_s: CPU seconds). */
static double run(const model_class *cls, const char *preset, uint64_t N, uint64_t R,
                  const double *times, size_t nt, unsigned threads, ens_result *res, double *cpu_s)
{
    ens_spec s = {.cls = cls,
                  .params = {.preset = preset, .cells = N, .seed = 2026},
                  .replicas = R,
                  .times = times,
                  .ntimes = nt,
                  .kmax = 12,
                  .threads = threads};
    model_error err;
    if (ens_check(&s, &err)) {
        fprintf(stderr, "bad spec: %s\n", err.msg);
        exit(1);
    }
    double *rows = malloc(R * ens_row_len(&s) * sizeof *rows);
    bool cancelled;
    double w0 = wall(), c0 = cpu();
    int rc = ens_run(&s, 0, R, rows, &cancelled, &err);
    ens_result r;
    if (!rc) rc = ens_reduce(&s, rows, false, &r, &err);
    double w = wall() - w0;
    if (cpu_s) *cpu_s = cpu() - c0;
    if (rc) {
        fprintf(stderr, "ensemble failed: %s\n", err.msg);
        exit(1);
    }
    if (res)
        *res = r;
    else
        ens_result_free(&r);
    free(rows);
    return w;
}

static double at(const ens_result *r, const double *v, size_t i, size_t q)
{
    return v[i * r->nq + q];
}

/* Best of k runs: wall and CPU seconds. */
static void best_of(int k, const model_class *cls, const char *preset, uint64_t N, uint64_t R,
                    const double *times, size_t nt, unsigned threads, double *w, double *c)
{
    *w = *c = 1e300;
    for (int i = 0; i < k; i++) {
        double ci, wi = run(cls, preset, N, R, times, nt, threads, NULL, &ci);
        if (wi < *w) *w = wi;
        if (ci < *c) *c = ci;
    }
}

/* One experiment with 91 points and with the last point only. */
static void experiment(const char *label, const model_class *cls, const char *preset, uint64_t N,
                       int k, unsigned threads, double goal)
{
    double one = 0.9, w, c, w1, c1;
    best_of(k, cls, preset, N, 50, times91, NT, threads, &w, &c);
    best_of(k, cls, preset, N, 50, &one, 1, threads, &w1, &c1);
    printf("%-26s wall %6.3f s (goal < %g s), CPU %6.3f s, %5.1f replicas/s\n", label, w, goal, c,
           50 / w);
    printf("  recording t = 0.9 only:  wall %6.3f s, CPU %6.3f s: 91 points cost %+.1f%% CPU "
           "(goal < 5%%)\n",
           w1, c1, 100 * (c / c1 - 1));
}

static void goals(unsigned threads)
{
    printf("== the paper's experiments as one ensemble (%u threads, 91 times 0..0.9, best of "
           "runs) ==\n",
           threads);
    experiment("meanfield 50 x 1e5 hex", &meanfield_class, "hex", 100000, 3, threads, 1);
    experiment("network 50 x 3e4 Voronoi", &network_class, "voronoi", 30000, 2, threads, 2);
    printf("\n");
}

/* The kinetic limit at the table's times: p_3(0.5), p_3(0.9), gel(0.9). */
static void kinetic_limit(const char *preset, double *p3a, double *p3b, double *gel)
{
    double t3[3] = {0.5, 0.9};
    ens_result r;
    run(&kinetic_class, preset, 10000000, 1, t3, 2, 1, &r, NULL);
    size_t p3 = ens_q_p(12, 3);
    *p3a = at(&r, r.mean, 0, p3);
    *p3b = at(&r, r.mean, 1, p3);
    *gel = at(&r, r.mean, 1, ENS_Q_GEL);
    ens_result_free(&r);
}

static void table(const model_class *cls, const char *preset, const char *kin_preset,
                  unsigned threads)
{
    double k3a, k3b, kgel;
    kinetic_limit(kin_preset, &k3a, &k3b, &kgel);
    printf("== %s (%s start): error against run time, N x R = 4e5 cells ==\n", cls->name, preset);
    printf("kinetic limit: p3(0.5) = %.5f, p3(0.9) = %.5f, gel(0.9) = %.5f\n", k3a, k3b, kgel);
    printf("%8s %5s %8s | %9s %9s | %9s %9s %9s | %9s %9s\n", "N", "R", "cpu s", "SE p3.5",
           "bias p3.5", "SE p3.9", "bias p3.9", "total .9", "SE gel.9", "bias gel");
    const uint64_t split[][2] = {{200000, 2}, {40000, 10}, {8000, 50}, {2000, 200}, {500, 800}};
    double t3[2] = {0.5, 0.9};
    size_t p3 = ens_q_p(12, 3);
    for (size_t k = 0; k < sizeof split / sizeof *split; k++) {
        ens_result r;
        double c;
        run(cls, preset, split[k][0], split[k][1], t3, 2, threads, &r, &c);
        double se3a = at(&r, r.se, 0, p3), se3b = at(&r, r.se, 1, p3);
        double b3a = at(&r, r.mean, 0, p3) - k3a, b3b = at(&r, r.mean, 1, p3) - k3b;
        double seg = at(&r, r.se, 1, ENS_Q_GEL), bg = at(&r, r.mean, 1, ENS_Q_GEL) - kgel;
        printf("%8llu %5llu %8.2f | %9.2e %+9.2e | %9.2e %+9.2e %9.2e | %9.2e %+9.2e\n",
               (unsigned long long)split[k][0], (unsigned long long)split[k][1], c, se3a, b3a, se3b,
               b3b, sqrt(se3b * se3b + b3b * b3b), seg, bg);
        ens_result_free(&r);
    }
    printf("\n");
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    unsigned threads = argc > 1 ? (unsigned)atoi(argv[1]) : 2;
    if (threads < 1) threads = 1;
    for (int i = 0; i < NT; i++)
        times91[i] = i / 100.0;
    const char *part = argc > 2 ? argv[2] : "all";
    bool all = strcmp(part, "all") == 0;
    if (all || strcmp(part, "goals") == 0) goals(threads);
    if (all || strcmp(part, "meanfield") == 0) table(&meanfield_class, "hex", "hex", threads);
    if (all || strcmp(part, "network") == 0) table(&network_class, "voronoi", "voronoi", threads);
    return 0;
}
