/* ensemble.h -- R replicas of one model spec, each recorded at the same times (record.h),
 * reduced to the mean and standard error of every recorded quantity.
 *
 * The paper's figures are means over 50 runs; this is that experiment as one call. Used by
 * the daemon (ensembles resource) and by the MPI batch program, which is why the run and the
 * reduction are separate calls: ranks run disjoint replica ranges into rows of the same
 * layout, rank 0 gathers the rows and reduces them exactly as the daemon does.
 *
 * Reproducibility: replica r is the model created from the spec with seed
 * ens_replica_seed(seed, r) (so it equals a session created with that seed) and stepped
 * through the recorder; the reduction sums replicas in replica order 0..R-1 after all have
 * run. Neither the thread count, nor the split into ranges, nor timing changes a result bit.
 *
 * Cost: a worker thread holds one model at a time, so memory is threads x the model's
 * estimate plus R x times x rec_width(K) doubles of raw points (ens_mem_estimate). */
#ifndef FOAM_ENSEMBLE_H
#define FOAM_ENSEMBLE_H

#include "record.h"

#include <stdatomic.h>

/* Most replicas one ensemble may ask for (the seed rule mixes r as a 32-bit value). */
#define ENS_REPLICAS_MAX 4294967295ULL

/* Replica r's seed: r = 0 gives seed itself; r >= 1 gives splitmix64's output function
 * applied to seed * 2^32 + r, reduced mod RNG_SEED_MAX + 1. seed must be <= RNG_SEED_MAX.
 * This function can't fail. */
uint64_t ens_replica_seed(uint64_t seed, uint64_t r);

typedef struct ens_spec {
    const model_class *cls;
    model_params params; /* params.seed is the base seed; borrowed for the run */
    uint64_t replicas;   /* R >= 1 (exactly 1 for a deterministic model: kinetic) */
    const double *times; /* ntimes recording times (rec_check_times) */
    size_t ntimes;
    unsigned kmax; /* L_3..L_kmax */
    /* Scalar statistics recorded at every time too (model_stat_name's static names), reduced
     * like the other quantities; nstats <= REC_STATS_MAX. */
    const char *stats[REC_STATS_MAX];
    size_t nstats;
    unsigned threads; /* worker threads, >= 1; never changes a result */
    /* A replica with more initial cells fails with MODEL_ELIMIT (presets that imply their
     * size, custom histograms); 0: no limit. */
    uint64_t max_cells;
    const atomic_bool *cancel; /* polled by the models (model_step_req.cancel); NULL: never */
    /* Optional progress: incremented once per recorded point of any replica. */
    atomic_uint_fast64_t *points_done;
    /* Optional: called (from a worker thread) when replica r has all its points, row =
     * ntimes x (rec_width(kmax) + nstats) doubles. Calls for distinct replicas may run
     * concurrently. */
    void (*on_replica)(void *ctx, uint64_t r, const double *rows);
    void *ctx;
} ens_spec;

/* Check a spec without running it: model params (model_params_check), R, times, K, threads,
 * R = 1 for non-stochastic models. MODEL_OK or MODEL_EINVAL with a message. */
int ens_check(const ens_spec *s, model_error *err);

/* Bytes a run of replicas [0, R) needs at most: threads models, the recorders, raw rows and
 * the reduced result (without paths). 0 if the model's estimate is 0. This can't fail. */
size_t ens_mem_estimate(const ens_spec *s);

/* Raw doubles per replica: the replica's initial cells N, then ntimes points of
 * rec_width(kmax) + nstats (ENS_ROW_POINTS on). */
#define ENS_ROW_POINTS 1
size_t ens_row_len(const ens_spec *s);

/* Run replicas [r0, r1) of s into rows (r1 - r0) x ens_row_len doubles, row i for replica
 * r0 + i; a point a replica never reached (numerical stop) is NaN. Returns MODEL_OK, the
 * error of the lowest failing replica (create or step), or MODEL_OK with *cancelled set when
 * s->cancel stopped it (rows then incomplete). Blocks until every worker has finished. */
int ens_run(const ens_spec *s, uint64_t r0, uint64_t r1, double *rows, bool *cancelled,
            model_error *err);

/* Reduced quantities per time, in this order (ens_nq of them): */
enum {
    ENS_Q_T = 0, /* reported time */
    ENS_Q_CELLS, /* cells */
    ENS_Q_GEL,   /* gel fraction */
    ENS_Q_ERR,   /* solver error estimate (NaN for the chains) */
    ENS_Q_P3     /* p_n = L_n / cells for n = 3..K, then u_n = L_n / N for n = 3..K */
    /* then the spec's statistics, from ens_nq(kmax) on (ens_spec_nq in all) */
};
static inline size_t ens_nq(unsigned kmax)
{
    return ENS_Q_P3 + 2 * ((size_t)kmax - 2);
}
static inline size_t ens_spec_nq(const ens_spec *s)
{
    return ens_nq(s->kmax) + s->nstats;
}
static inline size_t ens_q_p(unsigned kmax, unsigned n)
{
    (void)kmax;
    return ENS_Q_P3 + n - 3;
}
static inline size_t ens_q_u(unsigned kmax, unsigned n)
{
    return ENS_Q_P3 + (kmax - 2) + n - 3;
}

/* The reduced result: mean[i * nq + q], se[i * nq + q] for time i and quantity q. se is NaN
 * for R = 1; a quantity with a NaN in any replica is NaN. values (if asked for) holds every
 * replica's derived quantities: values[(r * ntimes + i) * nq + q]. */
typedef struct ens_result {
    uint64_t replicas;
    double initial_cells;
    size_t ntimes, nq;
    unsigned kmax;
    double *mean, *se, *values;
} ens_result;

/* Reduce the rows of replicas 0..R-1 (as ens_run fills them) in replica order; u_n uses
 * each replica's own N, initial_cells is replica 0's. keep_values also fills out->values.
 * MODEL_ENOMEM leaves out empty. */
int ens_reduce(const ens_spec *s, const double *rows, bool keep_values, ens_result *out,
               model_error *err);
void ens_result_free(ens_result *r); /* frees the arrays; a zeroed result is a no-op */

#endif
