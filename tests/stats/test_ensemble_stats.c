/* test_ensemble_stats.c -- the ensemble's standard errors are the right size: two ensembles
 * from different seeds agree within their combined SE, their SEs agree with each other, and
 * the mean-field ensemble's densities agree with the kinetic (N -> infinity) limit within its SE.
 * Fixed seeds: the outcome is deterministic; the bounds (4 to 5 SE, SE ratio in [0.6, 1.6]
 * for R = 25, whose SE estimate has a relative spread of 1/sqrt(2 (R - 1)) = 0.14) would
 * fail by chance with probability under 10^-3 for other seeds. */
#include "ensemble.h"
#include "test.h"

extern const model_class meanfield_class, kinetic_class;

#define NT 2
static const double times[NT] = {0.3, 0.5};

static void run(const model_class *cls, uint64_t N, uint64_t R, uint64_t seed, ens_result *res)
{
    ens_spec s = {.cls = cls,
                  .params = {.preset = "hex", .cells = N, .seed = seed},
                  .replicas = R,
                  .times = times,
                  .ntimes = NT,
                  .kmax = 8,
                  .threads = 2};
    double *rows = malloc(R * ens_row_len(&s) * sizeof *rows);
    model_error err;
    bool cancelled;
    CHECK(ens_run(&s, 0, R, rows, &cancelled, &err) == MODEL_OK && !cancelled);
    CHECK(ens_reduce(&s, rows, false, res, &err) == MODEL_OK);
    free(rows);
}

int main(void)
{
    ens_result a, b, k;
    run(&meanfield_class, 20000, 25, 1, &a);
    run(&meanfield_class, 20000, 25, 1000003, &b);
    run(&kinetic_class, 10000000, 1, 0, &k);
    size_t nq = a.nq;
    const size_t qs[] = {ENS_Q_GEL,     ens_q_p(8, 3), ens_q_p(8, 4),
                         ens_q_p(8, 5), ens_q_p(8, 6), ens_q_u(8, 3)};
    for (size_t i = 0; i < NT; i++)
        for (size_t j = 0; j < sizeof qs / sizeof *qs; j++) {
            size_t q = i * nq + qs[j];
            double se = sqrt(a.se[q] * a.se[q] + b.se[q] * b.se[q]);
            CHECKF(se > 0 && fabs(a.mean[q] - b.mean[q]) < 4 * se,
                   "t = %g, quantity %zu: %.6g vs %.6g, combined SE %.3g", times[i], qs[j],
                   a.mean[q], b.mean[q], se);
            if (qs[j] == ENS_Q_GEL)
                continue; /* the largest cell's share: not near-normal, its
                           * SE estimate spreads more; and the chain's
                           * gel measure is not the kinetic G */
            double ratio = a.se[q] / b.se[q];
            CHECKF(ratio > 0.6 && ratio < 1.6, "t = %g, quantity %zu: SE ratio %.3f", times[i],
                   qs[j], ratio);
            CHECKF(fabs(a.mean[q] - k.mean[q]) < 5 * a.se[q],
                   "t = %g, quantity %zu: chain %.6g vs kinetic %.6g, SE %.3g", times[i], qs[j],
                   a.mean[q], k.mean[q], a.se[q]);
        }
    ens_result_free(&a);
    ens_result_free(&b);
    ens_result_free(&k);
    return TEST_DONE();
}
