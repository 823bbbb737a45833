/* test_ensemble.c -- the recorder and the ensemble runner: points at exact rupture counts and
 * identical under any chunking; means and standard errors equal to the same replicas run one
 * by one with plain model_step; rows identical for 1, 2 and 4 threads and for split ranges;
 * the seed rule; kinetic (one replica, error estimate); cancellation; bad specs. */
#include "ensemble.h"
#include "rng.h"
#include "test.h"

#include <string.h>

extern const model_class meanfield_class, network_class, kinetic_class;

#define NT 10
static const double times10[NT] = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};

static ens_spec spec_for(const model_class *cls, const char *preset, uint64_t cells, uint64_t seed,
                         uint64_t R, unsigned K, unsigned threads)
{
    ens_spec s = {.cls = cls,
                  .params = {.preset = preset, .cells = cells, .seed = seed},
                  .replicas = R,
                  .times = times10,
                  .ntimes = NT,
                  .kmax = K,
                  .threads = threads};
    return s;
}

static double *run_rows(const ens_spec *s, uint64_t r0, uint64_t r1)
{
    double *rows = malloc((r1 - r0) * ens_row_len(s) * sizeof *rows);
    model_error err = {0};
    bool cancelled = true;
    int rc = ens_run(s, r0, r1, rows, &cancelled, &err);
    CHECKF(rc == MODEL_OK, "ens_run: %s", err.msg);
    CHECK(!cancelled);
    return rows;
}

/* Rows compared bit for bit (NaN equals NaN). */
static bool same_rows(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

static void test_seed_rule(void)
{
    CHECK(ens_replica_seed(12345, 0) == 12345);
    uint64_t prev = ens_replica_seed(7, 1);
    int distinct = 0;
    for (uint64_t r = 1; r < 1000; r++) {
        uint64_t x = ens_replica_seed(7, r);
        CHECK(x <= RNG_SEED_MAX);
        distinct += x != prev;
        prev = x;
    }
    CHECK(distinct == 998);
    CHECK(ens_replica_seed(7, 1) != ens_replica_seed(8, 1));
    CHECK(ens_replica_seed(RNG_SEED_MAX, 4294967295ULL) <= RNG_SEED_MAX);
}

/* Record one model with steps of the given rupture chunk (0: one request to the end). */
static recorder *record_chunked(const model_class *cls, const char *preset, uint64_t cells,
                                uint64_t seed, uint64_t chunk, unsigned K)
{
    model_params p = {.preset = preset, .cells = cells, .seed = seed};
    model *m = NULL;
    recorder *rec = NULL;
    model_error err;
    CHECK(model_create(cls, &p, &m, &err) == MODEL_OK);
    CHECK(rec_new(times10, NT, K, &rec, &err) == MODEL_OK);
    uint64_t x = 88172645463325252ULL; /* xorshift for chunk sizes: 1..2*chunk */
    for (int guard = 0; rec_count(rec) < NT && guard < 1000000; guard++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        model_step_req req = {.ruptures = chunk ? 1 + x % (2 * chunk) : UINT64_MAX / 2,
                              .until_time = chunk ? -1 : 0.9};
        model_step_result res;
        CHECK(rec_step(rec, m, &req, &res, &err) == MODEL_OK);
        if (res.stop == MODEL_STOP_ABSORBED) break;
    }
    model_free(m);
    return rec;
}

static void test_chunking(const model_class *cls, const char *preset, uint64_t cells)
{
    unsigned K = 10;
    recorder *a = record_chunked(cls, preset, cells, 42, 0, K);
    size_t w = rec_width(K);
    CHECK(rec_count(a) == NT);
    for (size_t i = 0; i < rec_count(a); i++) {
        /* the point is at the first rupture count whose reported time reaches t_i */
        uint64_t k = model_ruptures_until(cells, 0, times10[i]);
        CHECKF(rec_point(a, i)[REC_T] == (double)k / (double)cells, "%s point %zu", cls->name, i);
    }
    uint64_t chunks[] = {1, 7, 333, 5000};
    for (size_t c = 0; c < sizeof chunks / sizeof *chunks; c++) {
        recorder *b = record_chunked(cls, preset, cells, 42, chunks[c], K);
        CHECK(rec_count(b) == NT);
        bool same = true;
        for (size_t i = 0; i < rec_count(b) && i < rec_count(a); i++)
            same = same && memcmp(rec_point(a, i), rec_point(b, i), w * sizeof(double)) == 0;
        CHECKF(same, "%s: chunks of ~%llu record the same points", cls->name,
               (unsigned long long)chunks[c]);
        rec_free(b);
    }
    rec_free(a);
}

/* The reduction against replicas run one by one with plain model_step and histograms. */
static void test_against_one_by_one(void)
{
    const uint64_t R = 6, N = 3000;
    const unsigned K = 9;
    ens_spec s = spec_for(&meanfield_class, "hex", N, 99, R, K, 2);
    double *rows = run_rows(&s, 0, R);
    ens_result res;
    model_error err;
    CHECK(ens_reduce(&s, rows, true, &res, &err) == MODEL_OK);
    CHECK(res.replicas == R && res.ntimes == NT && res.nq == ens_nq(K));
    CHECK(res.initial_cells == (double)N);
    size_t nq = ens_nq(K);
    double *v = calloc(R * NT * nq, sizeof *v);
    for (uint64_t r = 0; r < R; r++) {
        model_params p = {.preset = "hex", .cells = N, .seed = ens_replica_seed(99, r)};
        model *m = NULL;
        CHECK(model_create(&meanfield_class, &p, &m, &err) == MODEL_OK);
        model_hist h = {0};
        for (size_t i = 0; i < NT; i++) {
            model_step_req req = {.ruptures = UINT64_MAX / 2, .until_time = times10[i]};
            model_step_result sr;
            CHECK(model_step(m, &req, &sr, &err) == MODEL_OK);
            model_summary sum;
            model_get_summary(m, &sum);
            CHECK(model_get_histogram(m, &h, &err) == MODEL_OK);
            double *q = v + (r * NT + i) * nq;
            q[ENS_Q_T] = sum.time;
            q[ENS_Q_CELLS] = sum.cells;
            q[ENS_Q_GEL] = sum.gel_fraction;
            q[ENS_Q_ERR] = NAN;
            for (size_t j = 0; j < h.n; j++) {
                unsigned n = (unsigned)h.v[j].sides;
                if (n > K) continue;
                q[ens_q_p(K, n)] = h.v[j].count / sum.cells;
                q[ens_q_u(K, n)] = h.v[j].count / (double)N;
            }
        }
        model_hist_free(&h);
        model_free(m);
    }
    CHECK(memcmp(v, res.values, R * NT * nq * sizeof *v) == 0);
    int bad = 0;
    for (size_t i = 0; i < NT; i++)
        for (size_t k = 0; k < nq; k++) {
            if (k == ENS_Q_ERR) {
                bad += !isnan(res.mean[i * nq + k]);
                continue;
            }
            double sum = 0, ss = 0;
            for (uint64_t r = 0; r < R; r++)
                sum += v[(r * NT + i) * nq + k];
            double mean = sum / (double)R;
            for (uint64_t r = 0; r < R; r++) {
                double d = v[(r * NT + i) * nq + k] - mean;
                ss += d * d;
            }
            double se = sqrt(ss / (double)(R - 1) / (double)R);
            bad += res.mean[i * nq + k] != mean || res.se[i * nq + k] != se;
        }
    CHECKF(bad == 0, "%d means/SEs differ from the one-by-one runs", bad);
    /* sanity of the numbers themselves: t = 0 is the hex start, p_6 = 1, no error bar */
    CHECK(res.mean[ens_q_p(K, 6)] == 1 && res.se[ens_q_p(K, 6)] == 0);
    CHECK(res.mean[ENS_Q_CELLS] == (double)N);
    /* at t = 0.5 the replicas differ: a positive SE below the mean */
    double se3 = res.se[5 * nq + ens_q_p(K, 3)], m3 = res.mean[5 * nq + ens_q_p(K, 3)];
    CHECK(se3 > 0 && se3 < m3);
    /* cells = N (1 - t) exactly for the mean-field chain (one cell lost per rupture) */
    CHECK(res.mean[9 * nq + ENS_Q_CELLS] == (double)(N - model_ruptures_until(N, 0, 0.9)));
    ens_result_free(&res);
    free(v);
    free(rows);
}

static void test_threads_and_ranges(const model_class *cls, const char *preset, uint64_t N)
{
    const uint64_t R = 7;
    ens_spec s1 = spec_for(cls, preset, N, 5, R, 12, 1);
    double *a = run_rows(&s1, 0, R);
    size_t len = ens_row_len(&s1);
    unsigned th[] = {2, 4};
    for (size_t i = 0; i < 2; i++) {
        ens_spec s = spec_for(cls, preset, N, 5, R, 12, th[i]);
        double *b = run_rows(&s, 0, R);
        CHECKF(same_rows(a, b, R * len), "%s: %u threads give the rows of 1", cls->name, th[i]);
        free(b);
    }
    /* ranges as MPI ranks run them: [0, 3) and [3, 7) */
    double *lo = run_rows(&s1, 0, 3), *hi = run_rows(&s1, 3, R);
    CHECK(same_rows(a, lo, 3 * len) && same_rows(a + 3 * len, hi, 4 * len));
    free(lo);
    free(hi);
    free(a);
}

static void test_kinetic(void)
{
    model_error err;
    ens_spec s = spec_for(&kinetic_class, "hex", 1000000, 1, 2, 12, 1);
    CHECK(ens_check(&s, &err) == MODEL_EINVAL && strstr(err.msg, "replicas must be 1"));
    s.replicas = 1;
    CHECK(ens_check(&s, &err) == MODEL_OK);
    s.ntimes = 6; /* to t = 0.5: the solver's work grows fast towards gelation */
    double *rows = run_rows(&s, 0, 1);
    ens_result res;
    CHECK(ens_reduce(&s, rows, false, &res, &err) == MODEL_OK);
    size_t nq = res.nq;
    for (size_t i = 0; i < s.ntimes; i++) {
        CHECK(res.mean[i * nq + ENS_Q_T] == times10[i]);
        CHECK(isnan(res.se[i * nq + ENS_Q_GEL]));
        double e = res.mean[i * nq + ENS_Q_ERR];
        CHECKF(isfinite(e) && e >= 0 && e < 1e-6, "error estimate %g at t = %g", e, times10[i]);
    }
    /* the one replica is the model stepped straight to t = 0.5 */
    model *m = NULL;
    CHECK(model_create(&kinetic_class, &s.params, &m, &err) == MODEL_OK);
    model_step_req req = {.ruptures = 500000, .until_time = 0.5};
    model_step_result sr;
    CHECK(model_step(m, &req, &sr, &err) == MODEL_OK);
    model_summary sum;
    model_get_summary(m, &sum);
    CHECK(res.mean[5 * nq + ENS_Q_CELLS] == sum.cells);
    CHECK(res.mean[5 * nq + ENS_Q_GEL] == sum.gel_fraction);
    model_free(m);
    ens_result_free(&res);
    free(rows);
}

static void test_cancel_and_bad_specs(void)
{
    model_error err;
    atomic_bool stop;
    atomic_init(&stop, true);
    ens_spec s = spec_for(&meanfield_class, "hex", 2000, 1, 4, 12, 2);
    s.cancel = &stop;
    double *rows = malloc(4 * ens_row_len(&s) * sizeof *rows);
    bool cancelled = false;
    CHECK(ens_run(&s, 0, 4, rows, &cancelled, &err) == MODEL_OK && cancelled);
    free(rows);

    /* the recorder reads the flag before every split */
    model *m = NULL;
    recorder *rec = NULL;
    CHECK(model_create(&meanfield_class, &s.params, &m, &err) == MODEL_OK);
    CHECK(rec_new(times10, NT, 12, &rec, &err) == MODEL_OK);
    model_step_req req = {.ruptures = 100000, .until_time = -1, .cancel = &stop};
    model_step_result sr;
    CHECK(rec_step(rec, m, &req, &sr, &err) == MODEL_OK);
    CHECK(sr.stop == MODEL_STOP_CANCELLED && sr.performed == 0 && rec_count(rec) == 1);
    rec_free(rec);
    model_free(m);

    double bad[] = {0.1, 0.1};
    s.times = bad;
    s.ntimes = 2;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL && strstr(err.msg, "ascending"));
    double neg[] = {-0.1};
    s.times = neg;
    s.ntimes = 1;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
    s.times = times10;
    s.ntimes = 0;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
    s.ntimes = NT;
    s.kmax = 2;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
    s.kmax = 12;
    s.replicas = 0;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
    s.replicas = 3;
    s.params.preset = "square";
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
    s.params.preset = "hex";
    CHECK(ens_check(&s, &err) == MODEL_OK);
    /* a replica over max_cells fails with the model limit */
    s.max_cells = 1000;
    rows = malloc(3 * ens_row_len(&s) * sizeof *rows);
    CHECK(ens_run(&s, 0, 3, rows, &cancelled, &err) == MODEL_ELIMIT && !cancelled);
    CHECK(strstr(err.msg, "exceeds the limit 1000") != NULL);
    free(rows);
    s.max_cells = 0;
    /* the estimate counts one model per worker and the rows */
    size_t one = meanfield_class.mem_estimate(&s.params);
    CHECK(ens_mem_estimate(&s) >= 2 * one + 3 * ens_row_len(&s) * sizeof(double));
}

/* A last recording time far beyond any foam's life (1e300: model_ruptures_until saturates at
 * UINT64_MAX - m): the replica still steps to its end, and the points it reaches are taken,
 * the first at exactly t = 0.5 (the step count wrapped to 0 and no point was taken). */
static void test_huge_last_time(void)
{
    static const double times[] = {0.5, 1e300};
    ens_spec s = spec_for(&meanfield_class, "hex", 2000, 1, 1, 12, 1);
    s.times = times;
    s.ntimes = 2;
    double *rows = run_rows(&s, 0, 1);
    CHECKF(rows[ENS_ROW_POINTS + REC_T] == 0.5, "first point at t = %g",
           rows[ENS_ROW_POINTS + REC_T]);
    free(rows);
}

int main(void)
{
    test_huge_last_time();
    test_seed_rule();
    test_chunking(&meanfield_class, "hex", 5000);
    test_chunking(&network_class, "voronoi", 2000);
    test_against_one_by_one();
    test_threads_and_ranges(&meanfield_class, "voronoi", 4000);
    test_threads_and_ranges(&network_class, "voronoi", 1500);
    test_kinetic();
    test_cancel_and_bad_specs();
    return TEST_DONE();
}
