/* test_record_stats.c -- statistics recorded in series and ensembles (rec_set_stats,
 * ens_spec.stats) against known answers: a regular hexagonal lattice has mu2 = 0 at t = 0;
 * on the torus Weaire's identity (the mean of n m(n) is 36 + mu2) holds at every recorded
 * time; a recorded value is the statistic a session has at that time; an ensemble's mean and
 * standard error are those of its replicas' recorded values; undefined values are NaN; the
 * names and the limits are checked. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ensemble.h"
#include "model.h"
#include "network.h"
#include "record.h"
#include "test.h"

static const double times[] = {0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9};
#define NT (sizeof times / sizeof times[0])

static model *make(const char *preset, const char *domain, bool geometry, uint64_t cells,
                   uint64_t seed)
{
    model_option_value opts[2] = {
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = domain},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = geometry},
    };
    model_params p = {.preset = preset, .cells = cells, .seed = seed, .opts = opts, .nopts = 2};
    model *m = NULL;
    model_error err;
    CHECKF(model_create(&network_class, &p, &m, &err) == MODEL_OK, "%s: %s", preset, err.msg);
    return m;
}

/* The recorded names are the class's static strings. */
static const char *name(const char *s)
{
    const char *n = model_stat_name(&network_class, s);
    CHECKF(n != NULL, "%s is recordable", s);
    return n;
}

/* Step m through a recorder of the statistics names[0..k), to the last time. */
static recorder *record(model *m, const char *const *names, size_t k)
{
    recorder *r = NULL;
    model_error err;
    CHECK(rec_new(times, NT, 8, &r, &err) == MODEL_OK);
    CHECK(rec_set_stats(r, names, k, &err) == MODEL_OK);
    CHECK(rec_stride(r) == rec_width(8) + k && rec_nstats(r) == k);
    CHECK(rec_catch_up(r, m, &err) == MODEL_OK);
    model_step_result res;
    CHECK(rec_step(r, m, &(model_step_req){.ruptures = UINT64_MAX, .until_time = times[NT - 1]},
                   &res, &err) == MODEL_OK);
    CHECK(rec_count(r) == NT);
    return r;
}

/* Hex lattice on the torus: every cell a hexagon at t = 0, so mu2 = 0 and mean_sides = 6
 * exactly; the Aboav fit (one distinct n) is undefined then: NaN, not a number made up. */
static void test_hex(void)
{
    model *m = make("hex", "torus", true, 400, 1);
    const char *names[] = {name("mu2"), name("mean_sides"), name("aboav_a"), name("area_gini")};
    recorder *r = record(m, names, 4);
    const double *p0 = rec_point(r, 0) + rec_width(8);
    CHECKF(p0[0] == 0 && p0[1] == 6, "hex: mu2 %g, mean sides %g", p0[0], p0[1]);
    CHECK(isnan(p0[2]));
    CHECKF(fabs(p0[3]) < 1e-6, "hex: area Gini %g (cells equal to ~1e-8)", p0[3]);
    const double *p1 = rec_point(r, 1) + rec_width(8); /* after ruptures: sides vary */
    CHECK(p1[0] > 0 && !isnan(p1[2]) && p1[3] > 0);
    rec_free(r);
    model_free(m);
}

/* Poisson-Voronoi on the torus: the mean of n m(n) equals 36 + mu2 at every time (Weaire's
 * identity, exact up to rounding: every side counted from both of its cells), and each
 * recorded value is what a twin session stepped to that time reports. */
static void test_weaire_and_twin(void)
{
    model *m = make("voronoi", "torus", false, 3000, 7);
    const char *names[] = {name("weaire_mean_n_m"), name("mu2"), name("aboav_a")};
    recorder *r = record(m, names, 3);
    model *twin = make("voronoi", "torus", false, 3000, 7);
    int bad = 0, differ = 0;
    for (size_t i = 0; i < NT; i++) {
        const double *q = rec_point(r, i) + rec_width(8);
        if (!(fabs(q[0] - (36 + q[1])) <= 1e-9 * (36 + q[1]))) {
            fprintf(stderr, "t = %g: mean n m(n) %.17g, 36 + mu2 %.17g\n", times[i], q[0],
                    36 + q[1]);
            bad++;
        }
        model_step_result res;
        model_error err;
        model_step(twin, &(model_step_req){.ruptures = UINT64_MAX, .until_time = times[i]}, &res,
                   &err);
        model_stats st;
        CHECK(model_get_statistics(twin, &st, &err) == MODEL_OK);
        for (size_t j = 0; j < 3; j++)
            differ += model_stats_value(&st, names[j]) != q[j];
        model_stats_free(&st);
    }
    CHECK(bad == 0 && differ == 0);
    CHECK(rec_point(r, NT - 1)[rec_width(8) + 1] > rec_point(r, 0)[rec_width(8) + 1]);
    model_free(twin);
    rec_free(r);
    model_free(m);
}

/* An ensemble's statistics: mean and SE over the replicas' own recorded values. */
static void test_ensemble(void)
{
    model_option_value opts[1] = {{.name = "domain", .type = MODEL_OPT_STRING, .u.s = "torus"}};
    ens_spec s = {
        .cls = &network_class,
        .params = {.preset = "voronoi", .cells = 1000, .seed = 11, .opts = opts, .nopts = 1},
        .replicas = 4,
        .times = times,
        .ntimes = NT,
        .kmax = 8,
        .threads = 2,
        .stats = {name("mu2"), name("aboav_a")},
        .nstats = 2,
    };
    model_error err;
    CHECK(ens_check(&s, &err) == MODEL_OK);
    double *rows = malloc(s.replicas * ens_row_len(&s) * sizeof *rows);
    bool cancelled;
    CHECK(ens_run(&s, 0, s.replicas, rows, &cancelled, &err) == MODEL_OK && !cancelled);
    ens_result res;
    CHECK(ens_reduce(&s, rows, false, &res, &err) == MODEL_OK);
    CHECK(res.nq == ens_nq(8) + 2 && ens_spec_nq(&s) == res.nq);
    int bad = 0;
    for (size_t i = 0; i < NT; i++)
        for (size_t j = 0; j < 2; j++) {
            double v[4], mean = 0, ss = 0;
            for (uint64_t k = 0; k < 4; k++) {
                model_option_value o = opts[0];
                model_params p = s.params;
                p.opts = &o;
                p.seed = ens_replica_seed(s.params.seed, k);
                model *m = NULL;
                CHECK(model_create(&network_class, &p, &m, &err) == MODEL_OK);
                model_step_result sr;
                model_step(m, &(model_step_req){.ruptures = UINT64_MAX, .until_time = times[i]},
                           &sr, &err);
                model_stats st;
                CHECK(model_get_statistics(m, &st, &err) == MODEL_OK);
                v[k] = model_stats_value(&st, s.stats[j]);
                model_stats_free(&st);
                model_free(m);
                mean += v[k];
            }
            mean /= 4;
            for (int k = 0; k < 4; k++)
                ss += (v[k] - mean) * (v[k] - mean);
            double se = sqrt(ss / 3 / 4), gm = res.mean[i * res.nq + ens_nq(8) + j],
                   gs = res.se[i * res.nq + ens_nq(8) + j];
            if (!(fabs(gm - mean) <= 1e-12 * fabs(mean)) || !(fabs(gs - se) <= 1e-9 * se)) {
                fprintf(stderr, "t = %g %s: mean %g (want %g), se %g (want %g)\n", times[i],
                        s.stats[j], gm, mean, gs, se);
                bad++;
            }
        }
    CHECK(bad == 0);
    ens_result_free(&res);
    free(rows);
    /* a name that is not the class's static one, and too many */
    char other[] = "aboav_a";
    s.stats[1] = other;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL && strstr(err.msg, "statistic 1"));
    s.stats[1] = name("aboav_a");
    s.nstats = REC_STATS_MAX + 1;
    CHECK(ens_check(&s, &err) == MODEL_EINVAL);
}

static void test_names_and_limits(void)
{
    CHECK(model_stat_name(&network_class, "mu2") != NULL);
    CHECK(model_stat_name(&network_class, "area_gini") != NULL);
    CHECK(model_stat_name(&network_class, "cells") == NULL); /* a column already */
    CHECK(model_stat_name(&network_class, "gini") == NULL);
    model_stats st = {0};
    model_stats_real(&st, "x", 2.5);
    model_stats_int(&st, "k", 3);
    CHECK(model_stats_value(&st, "x") == 2.5 && model_stats_value(&st, "k") == 3 &&
          isnan(model_stats_value(&st, "y")));
    model_stats_free(&st);
    recorder *r;
    model_error err;
    CHECK(rec_new(times, NT, 8, &r, &err) == MODEL_OK);
    const char *many[REC_STATS_MAX + 1] = {0};
    CHECK(rec_set_stats(r, many, REC_STATS_MAX + 1, &err) == MODEL_EINVAL);
    model *m = make("voronoi", "square", false, 200, 2);
    CHECK(rec_catch_up(r, m, &err) == MODEL_OK && rec_count(r) == 1);
    const char *one[] = {name("mu2")};
    CHECK(rec_set_stats(r, one, 1, &err) == MODEL_EINVAL); /* points taken already */
    CHECK(rec_stride(r) == rec_width(8));
    model_free(m);
    rec_free(r);
}

int main(void)
{
    test_hex();
    test_weaire_and_twin();
    test_ensemble();
    test_names_and_limits();
    return TEST_DONE();
}
