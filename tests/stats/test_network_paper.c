/* test_network_paper.c -- the network model against the paper (Sec. 5): Voronoi start, 3x10^4
 * cells, several seeds; at t = 0.9 about 70% of cells are 3-gons and the gel fraction stays
 * small. Tolerances come from the spread over the seeds. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "test.h"

#define SEEDS 12
#define CELLS 30000

static double count_of(const model_hist *h, int64_t n)
{
    for (size_t i = 0; i < h->n; i++)
        if (h->v[i].sides == n) return h->v[i].count;
    return 0;
}

int main(void)
{
    const model_class *cls = model_find("network");
    CHECK(cls != NULL);
    if (!cls) return TEST_DONE();
    double p3[SEEDS], gel[SEEDS], p6_0[SEEDS];
    for (int s = 0; s < SEEDS; s++) {
        model_params p = {.preset = "voronoi", .cells = CELLS, .seed = 1000 + (uint64_t)s};
        model *m = NULL;
        model_error err;
        int rc = model_create(cls, &p, &m, &err);
        CHECKF(rc == MODEL_OK, "%s", err.msg);
        if (rc) return TEST_DONE();
        model_hist h = {0};
        model_get_histogram(m, &h, NULL);
        p6_0[s] = count_of(&h, 6) / CELLS;
        model_step_req rq = {.ruptures = UINT64_MAX, .until_time = 0.9};
        model_step_result res;
        CHECK(model_step(m, &rq, &res, &err) == MODEL_OK && res.stop == MODEL_STOP_TIME);
        model_summary sum;
        model_get_summary(m, &sum);
        CHECK(sum.ruptures == 27000 && sum.cells == CELLS - 27000);
        model_get_histogram(m, &h, NULL);
        p3[s] = count_of(&h, 3) / sum.cells;
        gel[s] = sum.gel_fraction;
        model_hist_free(&h);
        model_free(m);
    }
    double m3 = 0, s3 = 0, mg = 0, sg = 0, gmax = 0, m6 = 0;
    for (int s = 0; s < SEEDS; s++)
        m3 += p3[s] / SEEDS, mg += gel[s] / SEEDS, m6 += p6_0[s] / SEEDS;
    for (int s = 0; s < SEEDS; s++) {
        s3 += (p3[s] - m3) * (p3[s] - m3) / (SEEDS - 1);
        sg += (gel[s] - mg) * (gel[s] - mg) / (SEEDS - 1);
        if (gel[s] > gmax) gmax = gel[s];
    }
    s3 = sqrt(s3), sg = sqrt(sg);
    printf("t=0.9: 3-gon fraction %.4f (sd %.4f), gel fraction %.4f (sd %.4f, max %.4f); "
           "t=0: 6-gons %.4f\n",
           m3, s3, mg, sg, gmax, m6);
    /* the paper reads "about 70%" off a figure: allow 0.02 for that plus 4 standard errors */
    CHECKF(fabs(m3 - 0.70) < 0.02 + 4 * s3 / sqrt(SEEDS), "3-gon fraction %.4f", m3);
    CHECKF(s3 < 0.02, "3-gon spread %.4f", s3); /* seeds agree */
    CHECKF(mg + 4 * sg / sqrt(SEEDS) < 0.03, "gel fraction %.4f", mg);
    CHECKF(gmax < 0.04, "largest gel fraction %.4f", gmax);
    /* the start is a Poisson-Voronoi diagram (p6 = 0.295 in the plane; walls lower it) */
    CHECKF(fabs(m6 - 0.295) < 0.01, "6-gon fraction at t = 0: %.4f", m6);
    return TEST_DONE();
}
