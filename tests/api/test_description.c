/* test_description.c -- what api/openapi.yaml promises and a description-driven client
 * relies on, held by a real foamd: POST .../record takes the list of times its schema allows;
 * a recording grid {"every", "to"} gives the decimal times it names (0.3, not
 * 0.30000000000000004) and takes each point at that time's rupture count, in a session and in
 * an ensemble; CSV prints numbers as JSON does (shortest round-trip); a cancel body is checked
 * (malformed 400, a field 422, {} or none accepted); the daemon's version is the description's
 * info.version; HEAD answers a GET route's status and headers without a body. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "test.h"

static json_t *member(json_t *o, const char *k)
{
    return json_object_get(o, k);
}

/* The decimal times 0.1, 0.2, ..., 0.8 exactly (as strtod reads them). */
static double decimal_tenth(size_t i)
{
    char buf[16];
    snprintf(buf, sizeof buf, "0.%zu", i);
    return i ? strtod(buf, NULL) : 0;
}

/* A series or ensemble column o[q] against the grid 0, 0.1, ..., 0.8: its times are those
 * decimals, and (stochastic, N cells) the time column is the rupture count of each over N,
 * which for these N is the decimal itself. */
static void check_grid(json_t *times, json_t *t, const char *what)
{
    CHECKF(json_array_size(times) == 9, "%s: %zu times", what, json_array_size(times));
    int bad = 0;
    for (size_t i = 0; i < 9; i++) {
        double want = decimal_tenth(i);
        bad += json_number_value(json_array_get(times, i)) != want;
        bad += json_number_value(json_array_get(t, i)) != want;
    }
    CHECKF(bad == 0, "%s: %d grid values are not the decimals 0, 0.1, ..., 0.8", what, bad);
}

static void test_grid(void)
{
    const long cells[] = {1000, 100000};
    for (size_t c = 0; c < 2; c++) {
        char body[256], id[32], p[96], what[64];
        snprintf(body, sizeof body,
                 "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":%ld,\"seed\":5,"
                 "\"record\":{\"every\":0.1,\"to\":0.8}}",
                 cells[c]);
        create(body, id);
        step(id, "{\"until_time\":0.8}");
        snprintf(p, sizeof p, "/v1/sessions/%s/series", id);
        test_resp s = call("GET", p, NULL);
        CHECK(s.status == 200);
        snprintf(what, sizeof what, "series of %ld cells", cells[c]);
        check_grid(member(s.json, "times"), member(s.json, "t"), what);
        /* the same grid written out in the body: the same bytes */
        CHECKF(strstr(s.body, "\"times\":[0.0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8]"), "%s", s.body);
        test_resp_free(&s);
        /* CSV: every number in the JSON form, so 0.1 and not 0.10000000000000001 */
        snprintf(p, sizeof p, "/v1/sessions/%s/series?format=csv", id);
        test_resp csv = call("GET", p, NULL);
        CHECK(csv.status == 200 && csv.body);
        const char *row = csv.body ? strchr(csv.body, '\n') : NULL;
        CHECKF(row && strncmp(row + 1, "0,0,", 4) == 0, "CSV row 1: %.40s", row ? row + 1 : "");
        row = row ? strchr(row + 1, '\n') : NULL;
        CHECKF(row && strncmp(row + 1, "0.1,0.1,", 8) == 0, "CSV row 2: %.40s", row ? row + 1 : "");
        CHECKF(csv.body && !strstr(csv.body, "0000000"), "a CSV number is not shortest: %s",
               csv.body);
        test_resp_free(&csv);
    }
    /* an ensemble on the same grid: its mean time column is the grid */
    test_resp e =
        call("POST", "/v1/ensembles",
             "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":1000,"
             "\"replicas\":1,\"seed\":9,\"times\":{\"from\":0,\"to\":0.8,\"every\":0.1}}");
    CHECK(e.status == 202);
    char rp[128];
    snprintf(rp, sizeof rp, "/v1/ensembles/%s/result", jstr(e.json, "id"));
    test_resp_free(&e);
    test_resp r = {0};
    for (int i = 0; i < 2000; i++) {
        r = call("GET", rp, NULL);
        if (r.status == 200) break;
        test_resp_free(&r);
        sleep_ms(10);
    }
    CHECK(r.status == 200);
    check_grid(member(r.json, "times"), member(member(r.json, "mean"), "t"), "ensemble");
    test_resp_free(&r);
    strcat(rp, "?format=csv");
    test_resp rc = call("GET", rp, NULL);
    CHECK(rc.status == 200 && rc.body);
    const char *row = rc.body ? strchr(rc.body, '\n') : NULL;
    row = row ? strchr(row + 1, '\n') : NULL;
    CHECKF(row && strncmp(row + 1, "0.1,0.1,", 8) == 0, "ensemble CSV row 2: %.40s",
           row ? row + 1 : "");
    test_resp_free(&rc);
}

/* POST .../record with the list of times RecordRequest allows (and the create's "record"). */
static void test_record_list(void)
{
    char id[32], p[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,\"seed\":2}", id);
    snprintf(p, sizeof p, "/v1/sessions/%s/record", id);
    test_resp r = call("POST", p, "[0.3,0.4]");
    CHECKF(r.status == 200, "record [0.3,0.4]: %ld %s", r.status, r.body);
    CHECK(json_array_size(member(r.json, "times")) == 2 && jint(r.json, "points") == 0);
    test_resp_free(&r);
    step(id, "{\"until_time\":0.5}");
    snprintf(p, sizeof p, "/v1/sessions/%s/series", id);
    r = call("GET", p, NULL);
    CHECK(r.status == 200 && jint(r.json, "points") == 2);
    CHECK(json_number_value(json_array_get(member(r.json, "t"), 0)) == 0.3);
    CHECK(json_number_value(json_array_get(member(r.json, "t"), 1)) == 0.4);
    test_resp_free(&r);
    /* still refused: a list that is not ascending, a value that is not a list or object */
    snprintf(p, sizeof p, "/v1/sessions/%s/record", id);
    expect_problem("POST", p, "[0.4,0.3]", 422);
    expect_problem("POST", p, "\"often\"", 422);
    expect_problem("POST", p, "[0.3,", 400);
}

/* Cancel bodies: none or {} is a cancel; malformed JSON 400; a field 422 (nothing cancelled). */
static void test_cancel_bodies(void)
{
    char id[32], p[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", id);
    snprintf(p, sizeof p, "/v1/sessions/%s/cancel", id);
    expect_problem("POST", p, "{\"now\":", 400);
    expect_problem("POST", p, "{\"now\":true}", 422);
    expect_problem("POST", p, "[]", 400);
    const char *ok[] = {NULL, "{}", " {} "};
    for (size_t i = 0; i < 3; i++) {
        test_resp r = call("POST", p, ok[i]);
        CHECKF(r.status == 200 && json_is_false(member(r.json, "cancelled")), "cancel %s: %ld",
               ok[i] ? ok[i] : "(no body)", r.status);
        test_resp_free(&r);
    }
    test_resp e = call("POST", "/v1/ensembles",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[1]}");
    CHECK(e.status == 202);
    char ep[128];
    snprintf(ep, sizeof ep, "/v1/ensembles/%s/cancel", jstr(e.json, "id"));
    test_resp_free(&e);
    expect_problem("POST", ep, "{\"now\":", 400);
    expect_problem("POST", ep, "{\"now\":true}", 422);
    test_resp r = call("POST", ep, "{}");
    CHECK(r.status == 202);
    test_resp_free(&r);
}

/* info.version of the description equals the daemon's (CMake's project version). */
static void test_version(void)
{
    FILE *f = fopen(OPENAPI_PATH, "r");
    CHECKF(f != NULL, "cannot open %s", OPENAPI_PATH);
    char line[256], described[64] = "";
    bool in_info = false;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] != ' ') in_info = strncmp(line, "info:", 5) == 0;
        if (in_info && sscanf(line, "  version: %63s", described) == 1) break;
    }
    if (f) fclose(f);
    test_resp h = call("GET", "/v1/health", NULL);
    CHECK(h.status == 200);
    CHECKF(described[0] && strcmp(jstr(h.json, "version"), described) == 0,
           "the daemon is %s, the description's info.version %s", jstr(h.json, "version"),
           described);
    test_resp_free(&h);
}

/* HEAD on a GET route: its status and Content-Type, no body; on a POST-only route, 405. */
static void test_head(void)
{
    char id[32], p[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", id);
    snprintf(p, sizeof p, "/v1/sessions/%s", id);
    const char *paths[] = {"/v1/health", "/v1/models", p, "/v1/sessions/nosuch"};
    const long want[] = {200, 200, 200, 404};
    for (size_t i = 0; i < 4; i++) {
        test_resp g = call("GET", paths[i], NULL), h = call("HEAD", paths[i], NULL);
        CHECKF(h.status == want[i] && g.status == want[i], "HEAD %s: %ld", paths[i], h.status);
        CHECKF(strcmp(h.ctype, g.ctype) == 0, "HEAD %s: %s, GET %s", paths[i], h.ctype, g.ctype);
        CHECK(h.len == 0);
        test_resp_free(&g);
        test_resp_free(&h);
    }
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    test_resp h = call("HEAD", p, NULL);
    CHECK(h.status == 405);
    test_resp_free(&h);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) return 1;
    test_record_list();
    test_grid();
    test_cancel_bodies();
    test_version();
    test_head();
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
