/* test_series.c -- session time series against a real foamd: "record" at create and POST
 * .../record give the same points; any chunking of the steps records the same bytes; the
 * points equal a one-replica ensemble with the same seed; CSV parses back to the JSON
 * numbers; bad input creates nothing. */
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
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
