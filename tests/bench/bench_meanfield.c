/* bench_meanfield.c -- mean-field chain throughput and memory, and the paper's experiment.
 * Usage: bench_meanfield [max_exponent]   (default 8: N = 10^6, 10^7, 10^8) */
#include "meanfield.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static long peak_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

static model *hex(uint64_t n, uint64_t seed)
{
    model_params p = {.preset = "hex", .cells = n, .seed = seed};
    model *m = NULL;
    model_error err;
    if (model_create(&meanfield_class, &p, &m, &err)) {
        fprintf(stderr, "create: %s\n", err.msg);
        exit(1);
    }
    return m;
}

int main(int argc, char **argv)
{
    int emax = argc > 1 ? atoi(argv[1]) : 8;
    printf("mean-field chain, hexagonal start, to t = 0.9\n");
    printf("%12s %12s %10s %14s %12s %14s %10s\n", "N", "ruptures", "seconds", "ruptures/s",
           "model bytes", "peak RSS KiB", "gel");
    for (int e = 6; e <= emax; e++) {
        uint64_t n = 1;
        for (int i = 0; i < e; i++)
            n *= 10;
        model *m = hex(n, 1);
        model_step_req q = {.ruptures = UINT64_MAX, .until_time = 0.9};
        model_step_result r;
        double t0 = now();
        model_step(m, &q, &r, NULL);
        double dt = now() - t0;
        model_summary s;
        model_get_summary(m, &s);
        printf("%12llu %12llu %10.3f %14.3e %12zu %14ld %10.4f\n", (unsigned long long)n,
               (unsigned long long)r.performed, dt, (double)r.performed / dt,
               model_get_mem_usage(m), peak_rss_kb(), s.gel_fraction);
        model_free(m);
    }
    /* the paper's experiment: 50 runs of 10^5 cells, 9x10^4 ruptures each */
    double t0 = now(), gel = 0, p3 = 0;
    for (uint64_t run = 0; run < 50; run++) {
        model *m = hex(100000, run);
        model_step_req q = {.ruptures = 90000, .until_time = -1};
        model_step_result r;
        model_step(m, &q, &r, NULL);
        model_summary s;
        model_get_summary(m, &s);
        gel += s.gel_fraction / 50;
        p3 += (double)mf_count(m, 3) / s.cells / 50;
        model_free(m);
    }
    printf("paper experiment: 50 runs x 10^5 cells x 9x10^4 ruptures: %.3f s "
           "(mean gel fraction %.4f, mean 3-gon fraction %.4f at t = 0.9)\n",
           now() - t0, gel, p3);
    return 0;
}
