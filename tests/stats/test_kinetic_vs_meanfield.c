/* test_kinetic_vs_meanfield.c -- the kinetic equations against the mean-field chain they are
 * the limit of (hex start): n-gon densities before gelation for both systems, and the 3-gon
 * and gel fractions past gelation for the gel system (docs/models.md §5), within the chain's
 * statistical error (measured over seeds) plus the kinetic truncation error (n_max halved). */
#include <stdint.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "kinetic.h"
#include "meanfield.h"
#include "model.h"
#include "test.h"

#define NT 4
#define NQ 14 /* per time: u_3..u_13 (11 densities), 3-gon fraction, gel fraction, cells */
static const double times[NT] = {0.5, 0.7, 0.85, 0.9};

/* Observables at each time: q[i][0..10] = u_{3..13}, q[i][11] = 3-gon fraction of cells,
 * q[i][12] = gel fraction. */
typedef double obs[NT][NQ];

static void record(const model *m, bool kinetic, double N, double *q)
{
    model_summary s;
    model_get_summary(m, &s);
    for (int n = 3; n <= 13; n++)
        q[n - 3] = kinetic ? kin_u(m, n) : (double)mf_count(m, (uint64_t)n) / N;
    q[11] = q[0] * N / s.cells;
    q[12] = s.gel_fraction;
    q[13] = s.cells / N;
}

static void run_kinetic(const char *eq, int64_t nmax, obs q)
{
    model_option_value o[4] = {
        {.name = "equations", .type = MODEL_OPT_STRING, .u.s = eq},
        {.name = "n_max", .type = MODEL_OPT_INT, .u.i = nmax},
        {.name = "rtol", .type = MODEL_OPT_REAL, .u.r = 1e-8},
        {.name = "atol", .type = MODEL_OPT_REAL, .u.r = 1e-12},
    };
    model_params p = {.preset = "hex", .cells = 1000000, .opts = o, .nopts = 4};
    model *m;
    model_error e;
    CHECK(model_create(&kinetic_class, &p, &m, &e) == MODEL_OK);
    for (int i = 0; i < NT; i++) {
        model_step_req rq = {.ruptures = UINT64_MAX, .until_time = times[i]};
        model_step_result r;
        CHECK(model_step(m, &rq, &r, &e) == MODEL_OK && r.stop == MODEL_STOP_TIME);
        record(m, true, 1e6, q[i]);
    }
    model_free(m);
}

static void run_chain(uint64_t N, uint64_t seed, obs q)
{
    model_params p = {.preset = "hex", .cells = N, .seed = seed};
    model *m;
    model_error e;
    CHECK(model_create(&meanfield_class, &p, &m, &e) == MODEL_OK);
    for (int i = 0; i < NT; i++) {
        model_step_req rq = {.ruptures = UINT64_MAX, .until_time = times[i]};
        model_step_result r;
        CHECK(model_step(m, &rq, &r, &e) == MODEL_OK && r.stop == MODEL_STOP_TIME);
        record(m, false, (double)N, q[i]);
    }
    model_free(m);
}

int main(void)
{
    gsl_set_error_handler_off();
    obs kin, kin_half, paper, big;
    run_kinetic("gel", 1024, kin);
    run_kinetic("gel", 512, kin_half);
    run_kinetic("paper", 512, paper);
    /* the chain's spread from 5 seeds at 10^6 cells, scaled to 10^7 by N^-1/2 */
    enum { SEEDS = 5 };
    static obs small[SEEDS];
    for (int k = 0; k < SEEDS; k++)
        run_chain(1000000, 100 + (uint64_t)k, small[k]);
    run_chain(10000000, 7, big);
    int compared = 0;
    for (int i = 0; i < NT; i++) {
        bool pregel = times[i] < 0.75; /* gelation near t = 0.79 (hex) */
        for (int j = 0; j < 13; j++) {
            double mean = 0, var = 0;
            for (int k = 0; k < SEEDS; k++)
                mean += small[k][i][j] / SEEDS;
            for (int k = 0; k < SEEDS; k++)
                var += pow(small[k][i][j] - mean, 2) / (SEEDS - 1);
            /* binomial floor: a fraction p of the cells (or density over N) */
            double p = j < 11 ? kin[i][j] / kin[i][13] : kin[i][j];
            double cellsN = 1e7 * kin[i][13];
            double binom = sqrt(fmax(p * (1 - p), 1e-12) / cellsN) * (j < 11 ? kin[i][13] : 1);
            double sigma = fmax(sqrt(var / 10), binom);
            double trunc = 3 * fabs(kin[i][j] - kin_half[i][j]);
            double tol = 5 * sigma + trunc;
            if (j == 12 && pregel) continue; /* the chain's largest cell is not a gel yet */
            double d = fabs(big[i][j] - kin[i][j]);
            CHECKF(d <= tol,
                   "t %.2f obs %d: chain %.6g kinetic %.6g (|d| %.3g > %.3g = 5 sigma %.3g + trunc "
                   "%.3g)",
                   times[i], j, big[i][j], kin[i][j], d, tol, sigma, trunc);
            compared++;
            if (pregel) { /* before gelation the paper system is the same limit */
                d = fabs(big[i][j] - paper[i][j]);
                CHECKF(d <= tol, "paper t %.2f obs %d: chain %.6g kinetic %.6g", times[i], j,
                       big[i][j], paper[i][j]);
            }
        }
        if (i >= 2)
            printf("t=%.2f 3-gon fraction: chain %.4f gel %.4f paper %.4f | gel fraction: chain "
                   "%.4f gel %.4f paper %.4f\n",
                   times[i], big[i][11], kin[i][11], paper[i][11], big[i][12], kin[i][12],
                   paper[i][12]);
    }
    CHECK(compared == 2 * 12 + 2 * 13);
    /* the test has power: past gelation the paper system's 3-gon fraction is off */
    CHECK(fabs(paper[3][11] - big[3][11]) > 0.01);
    return TEST_DONE();
}
