/* record.h -- a time-series recorder: steps a model while taking a point (t, cells, gel, the
 * solver's error estimate, L_3..L_K) each time it reaches one of a list of recording times.
 *
 * Used by ensembles (every replica records the same times) and by session series. A step is
 * split at the recording times it crosses, and every split is an until_time request, so a
 * stochastic model is stopped at the exact rupture count model_ruptures_until gives for that
 * time: how a caller chunks its steps (rupture counts, time targets, cancellation) never
 * changes what is recorded, because model.h guarantees k1 then k2 ruptures equal k1 + k2.
 *
 * A point is a row of rec_stride(r) doubles: rec_width(kmax) indexed by the REC_* columns
 * below (L_n for n > kmax is not kept), then the chosen statistics (rec_set_stats), NaN
 * where the state leaves one undefined. The recorder owns room for all its points from rec_new on,
 * so taking a point never allocates except for the histogram scratch (reused across points). A
 * recorder is used by one thread at a time (the one stepping its model). */
#ifndef FOAM_RECORD_H
#define FOAM_RECORD_H

#include "model.h"

/* Columns of a point. */
enum {
    REC_T = 0,     /* the model's reported time when the point was taken */
    REC_CELLS = 1, /* current cells */
    REC_GEL = 2,   /* gel fraction */
    REC_ERR = 3,   /* the solver's error estimate ("err_estimate" diagnostic), NaN if none */
    REC_L3 = 4     /* L_3; L_n is column REC_L3 + n - 3, n = 3..kmax */
};

/* Side counts recorded: 3..kmax with kmax in [3, REC_KMAX_MAX]. */
#define REC_KMAX_MAX 1000

/* Doubles per point for a given kmax. This function can't fail. */
static inline size_t rec_width(unsigned kmax)
{
    return (size_t)REC_L3 + kmax - 2;
}

typedef struct recorder recorder;

/* Check a list of recording times: finite, >= 0, strictly ascending, at least one. Returns
 * MODEL_OK or MODEL_EINVAL with a message naming the offending entry. */
int rec_check_times(const double *times, size_t n, model_error *err);

/* A recorder for times[0..n) (copied) and L_3..L_kmax. MODEL_EINVAL for bad times or kmax,
 * MODEL_ENOMEM; *out is NULL on failure. */
int rec_new(const double *times, size_t n, unsigned kmax, recorder **out, model_error *err);
void rec_free(recorder *r); /* NULL is a no-op */

/* Bytes a recorder for n times and kmax holds (for memory budgets). This can't fail. */
size_t rec_mem_estimate(size_t n, unsigned kmax);

/* Record also the scalar statistics names[0..n) (model_stat_name's static names, borrowed;
 * at most REC_STATS_MAX) at every point, from model_get_statistics, as columns
 * rec_width(kmax) + j. Only before the first point; MODEL_EINVAL (too many, or points taken
 * already), MODEL_ENOMEM (r unchanged then). */
#define REC_STATS_MAX 16
int rec_set_stats(recorder *r, const char *const *names, size_t n, model_error *err);
/* Doubles per point; the statistics recorded and the name of statistic j. These can't fail. */
size_t rec_stride(const recorder *r);
size_t rec_nstats(const recorder *r);
const char *rec_stat_name(const recorder *r, size_t j);

/* Called after each point is taken (index i, row of rec_stride doubles), from the stepping
 * thread. May be NULL. */
typedef void (*rec_notify)(void *ctx, size_t i, const double *point);
void rec_set_notify(recorder *r, rec_notify fn, void *ctx);

/* Take every point whose time the model has reached, then step m as req asks, split at the
 * recording times on the way, taking each point as its time is reached. When the model is
 * absorbed (no step can change it) every remaining point is taken from the final state.
 * res and the return value are as model_step's for the whole request; req->cancel is also
 * read before every split (MODEL_STOP_CANCELLED). On an error return the points taken so far
 * are kept and the model is consistent. */
int rec_step(recorder *r, model *m, const model_step_req *req, model_step_result *res,
             model_error *err);

/* Take the points already reached without stepping (e.g. right after create). */
int rec_catch_up(recorder *r, const model *m, model_error *err);

/* Points taken so far, and all recording times. Valid until the next rec_step/rec_free. */
size_t rec_count(const recorder *r);
size_t rec_ntimes(const recorder *r);
const double *rec_times(const recorder *r);
const double *rec_point(const recorder *r, size_t i);

#endif
