/* test_series.c -- session time series against a real foamd: "record" at create and POST
 * .../record give the same points; any chunking of the steps records the same bytes; the
 * points equal a one-replica ensemble with the same seed; CSV parses back to the JSON
 * numbers; bad input creates nothing; recorded statistics (Weaire's identity on the torus at
 * every time, the same values in an ensemble of one replica, each bad list refused). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daemon.h"
#include "test.h"

static test_resp series(const char *id, const char *query)
{
    char p[160];
    snprintf(p, sizeof p, "/v1/sessions/%s/series%s", id, query);
    return call("GET", p, NULL);
}

static double col(json_t *o, const char *q, size_t i)
{
    json_t *v = json_array_get(json_object_get(o, q), i);
    return json_is_null(v) ? NAN : json_number_value(v);
}

static void check_csv(json_t *js, const char *csv)
{
    char *text = strdup(csv), *save = NULL, *hs = NULL;
    char *line = strtok_r(text, "\n", &save), *names[32];
    int nc = 0;
    for (char *f = strtok_r(line, ",", &hs); f && nc < 32; f = strtok_r(NULL, ",", &hs))
        names[nc++] = f;
    CHECK(nc == 1 + 3 + 8 - 2); /* time, t, cells, gel_fraction, p3..p8 */
    int rows = 0, bad = 0;
    while ((line = strtok_r(NULL, "\n", &save))) {
        char *p = line;
        for (int c = 0; c < nc; c++) {
            char *end = strchr(p, ',');
            if (end) *end = '\0';
            double v = strtod(p, NULL);
            double want = c == 0 ? col(js, "times", (size_t)rows) : col(js, names[c], (size_t)rows);
            bad += v != want;
            p = end ? end + 1 : p + strlen(p);
        }
        rows++;
    }
    CHECK(rows == 10);
    CHECKF(bad == 0, "%d CSV fields differ from the JSON", bad);
    free(text);
}

/* An ensemble's result, waiting for it. */
static test_resp ensemble_result(const char *spec, const char *query)
{
    test_resp e = call("POST", "/v1/ensembles", spec);
    CHECKF(e.status == 202, "ensemble %s: %ld %s", spec, e.status, e.body);
    char ep[200];
    snprintf(ep, sizeof ep, "/v1/ensembles/%s/result%s",
             e.json ? json_string_value(json_object_get(e.json, "id")) : "", query);
    test_resp_free(&e);
    test_resp er = {0};
    for (int i = 0; i < 1000; i++) {
        er = call("GET", ep, NULL);
        if (er.status == 200) break;
        test_resp_free(&er);
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    CHECK(er.status == 200);
    return er;
}

/* "statistics" in "record" and in an ensemble: columns named after them, known answers. */
static void test_statistics(void)
{
    char id[64], p[128];
    create("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":2000,\"seed\":5,"
           "\"domain\":\"torus\",\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8,"
           "\"statistics\":[\"mu2\",\"weaire_mean_n_m\",\"aboav_a\",\"area_gini\"]}}",
           id);
    step(id, "{\"until_time\":0.9}");
    test_resp r = series(id, "");
    CHECK(r.status == 200);
    json_t *names = json_object_get(r.json, "statistics");
    CHECK(json_array_size(names) == 4 &&
          strcmp(json_string_value(json_array_get(names, 3)), "area_gini") == 0);
    int bad = 0;
    for (size_t i = 0; i < 10; i++) {
        double mu2 = col(r.json, "mu2", i), w = col(r.json, "weaire_mean_n_m", i);
        bad += !(fabs(w - (36 + mu2)) <= 1e-9 * w); /* Weaire's identity on the torus */
        bad += isnan(col(r.json, "aboav_a", i));    /* a fit over many n: a value throughout */
        bad += !isnan(col(r.json, "area_gini", i)); /* no geometry: null, not a number */
    }
    CHECKF(bad == 0, "%d recorded statistics wrong:\n%s", bad, r.body);
    CHECK(col(r.json, "mu2", 9) > col(r.json, "mu2", 0));
    /* the same values as a one-replica ensemble of the seed, which reduces them too */
    test_resp er = ensemble_result(
        "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":2000,\"seed\":5,"
        "\"domain\":\"torus\",\"replicas\":1,\"K\":8,\"times\":{\"from\":0,\"to\":0.9,"
        "\"every\":0.1},\"statistics\":[\"weaire_mean_n_m\",\"mu2\"]}",
        "");
    json_t *mean = json_object_get(er.json, "mean"), *se = json_object_get(er.json, "se");
    CHECK(col(r.json, "aboav_a", 0) > 0.5); /* Voronoi: a about 0.65 */
    for (size_t i = 0; i < 10; i++) {
        bad += col(mean, "mu2", i) != col(r.json, "mu2", i);
        bad += col(mean, "weaire_mean_n_m", i) != col(r.json, "weaire_mean_n_m", i);
        bad += !isnan(col(se, "mu2", i)); /* one replica: no error bar */
    }
    CHECKF(bad == 0, "%d ensemble statistics differ from the series':\n%s", bad, er.body);
    CHECK(!json_object_get(mean, "aboav_a"));
    test_resp_free(&er);
    /* two replicas: standard errors; CSV columns mu2_mean, mu2_se */
    er = ensemble_result("{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":3000,"
                         "\"seed\":2,\"replicas\":3,\"K\":8,\"times\":[0,0.5],"
                         "\"statistics\":[\"mu2\"]}",
                         "?format=csv");
    CHECK(strstr(er.body, ",mu2_mean,mu2_se\n") != NULL);
    test_resp_free(&er);
    test_resp csv = series(id, "?format=csv");
    CHECK(csv.status == 200 && strstr(csv.body, ",p8,mu2,weaire_mean_n_m,aboav_a,area_gini\n"));
    test_resp_free(&csv);
    test_resp_free(&r);
    /* refused, each with a detail naming the entry; nothing created */
    size_t before = count_sessions();
    struct {
        const char *model, *stats, *detail;
    } cases[] = {
        {"network", "[\"gini\"]", "no statistic 'gini'"},
        {"network", "[\"mu2\",\"mu2\"]", "'mu2' is listed twice"},
        {"network", "\"mu2\"", "must be a list"},
        {"network", "[3]", "[0] must be a statistic's name"},
        {"network", "[\"cells\"]", "no statistic 'cells'"},
        {"meanfield", "[\"area_gini\"]", "the meanfield model records no statistic"},
        {"network",
         "[\"mu2\",\"mean_sides\",\"aboav_a\",\"aboav_mu2\",\"weaire_mean_n_m\","
         "\"m_uncorrelated\",\"neighbour_side_correlation\",\"lewis_slope\","
         "\"lewis_intercept\",\"area_total\",\"area_gini\",\"cells_nonpositive_area\","
         "\"perimeter_mean\",\"mu2\",\"mu2\",\"mu2\",\"mu2\"]",
         "at most 16"},
    };
    char body[1024];
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        snprintf(body, sizeof body,
                 "{\"model\":\"%s\",\"preset\":\"hex\",\"cells\":100,\"record\":"
                 "{\"every\":0.5,\"statistics\":%s}}",
                 cases[i].model, cases[i].stats);
        test_resp b = call("POST", "/v1/sessions", body);
        const char *detail = json_string_value(json_object_get(b.json, "detail"));
        CHECKF(b.status == 422 && detail && strstr(detail, cases[i].detail), "%s: %ld %s", body,
               b.status, b.body);
        test_resp_free(&b);
        snprintf(body, sizeof body,
                 "{\"model\":\"%s\",\"preset\":\"hex\",\"cells\":100,\"times\":[0,0.5],"
                 "\"statistics\":%s}",
                 cases[i].model, cases[i].stats);
        b = call("POST", "/v1/ensembles", body);
        detail = json_string_value(json_object_get(b.json, "detail"));
        CHECKF(b.status == 422 && detail && strstr(detail, cases[i].detail), "%s: %ld %s", body,
               b.status, b.body);
        test_resp_free(&b);
    }
    snprintf(p, sizeof p, "/v1/sessions/%s/record", id);
    r = call("POST", p, "{\"times\":[1],\"statistics\":[\"nope\"]}");
    CHECK(r.status == 422);
    test_resp_free(&r);
    CHECK(count_sessions() == before);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) return 1;
    const char *rec = "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}";
    char a[64], b[64], body[256];
    /* a: recording from creation, stepped in odd chunks of ruptures */
    snprintf(body, sizeof body,
             "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":5000,\"seed\":3,%s}", rec);
    create(body, a);
    test_resp r0 = series(a, "");
    CHECK(r0.status == 200 && json_integer_value(json_object_get(r0.json, "points")) == 1);
    test_resp_free(&r0);
    for (int i = 0; i < 6; i++)
        step(a, "{\"ruptures\":777}");
    step(a, "{\"until_time\":0.95}");
    /* b: recording started later, one step */
    create("{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":5000,\"seed\":3}", b);
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/record", b);
    test_resp rr = call("POST", p, "{\"every\":0.1,\"to\":0.9,\"K\":8}");
    CHECK(rr.status == 200);
    test_resp_free(&rr);
    step(b, "{\"until_time\":0.9}");
    test_resp sa = series(a, ""), sb = series(b, "");
    CHECK(sa.status == 200 && sb.status == 200 && strcmp(sa.ctype, "application/json") == 0);
    /* the same points; the provenances differ (b's spec has no "record") */
    json_t *pa = json_object_get(sa.json, "provenance"),
           *pb = json_object_get(sb.json, "provenance");
    CHECK(json_is_object(pa) && json_is_object(pb) && !json_equal(pa, pb));
    json_object_del(sa.json, "provenance");
    json_object_del(sb.json, "provenance");
    CHECKF(json_equal(sa.json, sb.json), "chunked and one-step series differ:\n%s\n%s", sa.body,
           sb.body);
    CHECK(json_integer_value(json_object_get(sa.json, "points")) == 10);
    /* the same points as a one-replica ensemble with the seed (replica 0 is the seed) */
    test_resp e = call("POST", "/v1/ensembles",
                       "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":5000,"
                       "\"seed\":3,\"replicas\":1,\"K\":8,"
                       "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.1}}");
    CHECK(e.status == 202);
    char eid[64], ep[160];
    snprintf(eid, sizeof eid, "%s", json_string_value(json_object_get(e.json, "id")));
    test_resp_free(&e);
    snprintf(ep, sizeof ep, "/v1/ensembles/%s/result", eid);
    test_resp er = {0};
    for (int i = 0; i < 500; i++) {
        er = call("GET", ep, NULL);
        if (er.status == 200) break;
        test_resp_free(&er);
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    CHECK(er.status == 200);
    json_t *mean = json_object_get(er.json, "mean");
    int bad = 0;
    const char *qs[] = {"t", "cells", "gel_fraction", "p3", "p5", "p8"};
    for (size_t i = 0; i < 10; i++)
        for (size_t k = 0; k < 6; k++)
            bad += col(sa.json, qs[k], i) != col(mean, qs[k], i);
    CHECKF(bad == 0, "%d series values differ from the ensemble's", bad);
    test_resp_free(&er);
    /* CSV */
    const char *accept[] = {"Accept: text/csv", NULL};
    test_resp c1 = series(a, "?format=csv"), c2;
    snprintf(p, sizeof p, "/v1/sessions/%s/series", a);
    CHECK(http_call(D.url, "GET", p, NULL, accept, &c2) == 0);
    CHECK(c1.status == 200 && strncmp(c1.ctype, "text/csv", 8) == 0 &&
          strcmp(c1.body, c2.body) == 0);
    check_csv(sa.json, c1.body);
    test_resp_free(&c1);
    test_resp_free(&c2);
    test_resp_free(&sa);
    test_resp_free(&sb);

    /* bad input: problem+json, nothing created or changed */
    size_t before = count_sessions();
    const char *bad_rec[] = {"[]",
                             "[0.2,0.1]",
                             "{\"every\":0}",
                             "{\"every\":-1}",
                             "{\"every\":0.1,\"K\":2}",
                             "{\"every\":0.1,\"x\":1}",
                             "{\"times\":\"a\"}",
                             "\"often\"",
                             "{\"every\":1e-9,\"to\":1}"};
    for (size_t i = 0; i < sizeof bad_rec / sizeof *bad_rec; i++) {
        snprintf(body, sizeof body,
                 "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"record\":%s}",
                 bad_rec[i]);
        test_resp r = call("POST", "/v1/sessions", body);
        CHECKF((r.status == 422 || r.status == 413) &&
                   strcmp(r.ctype, "application/problem+json") == 0,
               "%s: %ld", body, r.status);
        test_resp_free(&r);
        snprintf(p, sizeof p, "/v1/sessions/%s/record", b);
        if (bad_rec[i][0] == '{') {
            r = call("POST", p, bad_rec[i]);
            CHECKF(r.status == 422 || r.status == 413, "record %s: %ld", bad_rec[i], r.status);
            test_resp_free(&r);
        }
    }
    CHECK(count_sessions() == before);
    test_resp sb2 = series(b, "");
    CHECK(sb2.status == 200 && json_integer_value(json_object_get(sb2.json, "points")) == 10);
    test_resp_free(&sb2);
    char c[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", c);
    test_resp none = series(c, "");
    CHECK(none.status == 404 && strcmp(none.ctype, "application/problem+json") == 0);
    test_resp_free(&none);
    test_resp fmt = series(a, "?format=xml");
    CHECK(fmt.status == 400);
    test_resp_free(&fmt);
    test_statistics();
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
