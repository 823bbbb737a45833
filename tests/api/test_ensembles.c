/* test_ensembles.c -- /v1/ensembles against a real foamd: results equal to the same replicas
 * run one by one as sessions; CSV parses back to the JSON numbers; foam-ensemble under MPI
 * gives the daemon's bytes; kinetic as one replica; cancel and delete of a running ensemble
 * (its memory returned); limits 413/422/429/503; privacy between users; bad input. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* POST an ensemble; its id in id (64 bytes) or "" when refused. Returns the status. */
static long ensemble_create(const char *body, char *id)
{
    test_resp r = call("POST", "/v1/ensembles", body);
    snprintf(id, 64, "%s", r.status == 202 && r.json ? jstr(r.json, "id") : "");
    long st = r.status;
    if (st == 202)
        CHECK(strcmp(jstr(r.json, "state"), "queued") == 0 ||
              strcmp(jstr(r.json, "state"), "running") == 0 ||
              strcmp(jstr(r.json, "state"), "done") == 0);
    test_resp_free(&r);
    return st;
}

static json_t *state(const char *id)
{
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    test_resp r = call("GET", path, NULL);
    json_t *j = r.status == 200 ? json_incref(r.json) : NULL;
    test_resp_free(&r);
    return j;
}

/* Poll until the state is not queued/running (at most ~20 s); returns the final state. */
static char *wait_end(const char *id)
{
    static char st[32];
    snprintf(st, sizeof st, "gone");
    for (int i = 0; i < 2000; i++) {
        json_t *j = state(id);
        if (!j) break;
        snprintf(st, sizeof st, "%s", jstr(j, "state"));
        json_decref(j);
        if (strcmp(st, "queued") && strcmp(st, "running")) break;
        sleep_ms(10);
    }
    return st;
}

/* Poll until the state is no longer queued (the runner has taken it; at most ~20 s); returns
 * the state then. Under load the runner thread may start a moment after the 202. */
static char *wait_started(const char *id)
{
    static char st[32];
    snprintf(st, sizeof st, "gone");
    for (int i = 0; i < 2000; i++) {
        json_t *j = state(id);
        if (!j) break;
        snprintf(st, sizeof st, "%s", jstr(j, "state"));
        json_decref(j);
        if (strcmp(st, "queued")) break;
        sleep_ms(10);
    }
    return st;
}

static test_resp result(const char *id, const char *query, const char *const *headers)
{
    char path[160];
    snprintf(path, sizeof path, "/v1/ensembles/%s/result%s", id, query);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, headers, &r) == 0);
    return r;
}

static double at(json_t *o, const char *group, const char *q, size_t i)
{
    json_t *g = group ? json_object_get(o, group) : o; /* NULL: o holds the columns */
    json_t *v = json_array_get(json_object_get(g, q), i);
    return json_is_null(v) ? NAN : json_number_value(v);
}

#define NT 4
static const double times4[NT] = {0, 0.3, 0.6, 0.9};
static const char *const spec_mf = "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":2000,"
                                   "\"replicas\":4,\"seed\":77,\"times\":[0,0.3,0.6,0.9],"
                                   "\"K\":8,\"paths\":true}";

/* Replica r of spec_mf as a session with the replica's seed, stepped to each time. */
static void check_replica(json_t *res, size_t r)
{
    json_t *path = json_array_get(json_object_get(res, "paths"), r);
    char body[160], p[128];
    snprintf(body, sizeof body,
             "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":2000,\"seed\":%lld}",
             (long long)json_integer_value(json_object_get(path, "seed")));
    test_resp c = call("POST", "/v1/sessions", body);
    CHECK(c.status == 201);
    char id[64];
    snprintf(id, sizeof id, "%s", c.json ? jstr(c.json, "id") : "");
    test_resp_free(&c);
    int bad = 0;
    for (size_t i = 0; i < NT; i++) {
        snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
        snprintf(body, sizeof body, "{\"until_time\":%.17g}", times4[i]);
        test_resp s = call("POST", p, body);
        CHECK(s.status == 200);
        test_resp_free(&s);
        snprintf(p, sizeof p, "/v1/sessions/%s/histogram", id);
        test_resp h = call("GET", p, NULL);
        json_t *counts = json_object_get(h.json, "counts");
        double cells = json_number_value(json_object_get(h.json, "cells"));
        bad += at(path, NULL, "cells", i) != cells;
        bad += at(path, NULL, "t", i) != json_number_value(json_object_get(h.json, "time"));
        for (int n = 3; n <= 8; n++) {
            char k[8], q[8];
            snprintf(k, sizeof k, "%d", n);
            snprintf(q, sizeof q, "p%d", n);
            double L = json_number_value(json_object_get(counts, k)); /* 0 when absent */
            bad += at(path, NULL, q, i) != L / cells;
            snprintf(q, sizeof q, "u%d", n);
            bad += at(path, NULL, q, i) != L / 2000.0;
        }
        test_resp_free(&h);
        snprintf(p, sizeof p, "/v1/sessions/%s/gel", id);
        test_resp g = call("GET", p, NULL);
        bad += at(path, NULL, "gel_fraction", i) !=
               json_number_value(json_object_get(g.json, "gel_fraction"));
        test_resp_free(&g);
    }
    CHECKF(bad == 0, "replica %zu: %d values differ from its session", r, bad);
    snprintf(p, sizeof p, "/v1/sessions/%s", id);
    test_resp d = call("DELETE", p, NULL);
    test_resp_free(&d);
}

/* The mean and SE of every quantity from the paths, in replica order. */
static void check_reduction(json_t *res)
{
    json_t *paths = json_object_get(res, "paths"), *mean = json_object_get(res, "mean");
    size_t R = json_array_size(paths);
    CHECK(R == 4);
    const char *key;
    json_t *col;
    int bad = 0, cols = 0;
    json_object_foreach(mean, key, col)
    {
        cols++;
        for (size_t i = 0; i < NT; i++) {
            double s = 0, ss = 0;
            for (size_t r = 0; r < R; r++)
                s += at(json_array_get(paths, r), NULL, key, i);
            double m = s / (double)R;
            for (size_t r = 0; r < R; r++) {
                double d = at(json_array_get(paths, r), NULL, key, i) - m;
                ss += d * d;
            }
            bad += at(res, "mean", key, i) != m;
            bad += at(res, "se", key, i) != sqrt(ss / (double)(R - 1) / (double)R);
        }
    }
    CHECKF(bad == 0, "%d means/SEs differ from the paths", bad);
    CHECK(cols == 3 + 2 * 6); /* t, cells, gel, p3..p8, u3..u8 (no error estimate) */
}

/* Every CSV field equals the JSON number (empty for null); one row per time. */
static void check_csv(json_t *res, const char *csv)
{
    char *text = strdup(csv), *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    char *names[64];
    int nc = 0;
    char *hs = NULL;
    for (char *f = strtok_r(line, ",", &hs); f && nc < 64; f = strtok_r(NULL, ",", &hs))
        names[nc++] = f;
    CHECK(nc == 1 + 2 * 15 && strcmp(names[0], "time") == 0);
    int rows = 0, bad = 0;
    while ((line = strtok_r(NULL, "\n", &save))) {
        char *p = line;
        for (int c = 0; c < nc; c++) {
            char *end = strchr(p, ',');
            if (end) *end = '\0';
            double v = *p ? strtod(p, NULL) : NAN;
            double want;
            if (c == 0) {
                want = json_number_value(json_array_get(json_object_get(res, "times"), rows));
            } else {
                char q[32];
                snprintf(q, sizeof q, "%s", names[c]);
                char *us = strrchr(q, '_');
                CHECKF(us, "CSV column '%s' names no _mean or _se", q);
                bool is_se = us && strcmp(us, "_se") == 0;
                if (us) *us = '\0';
                want = us ? at(res, is_se ? "se" : "mean", q, (size_t)rows) : NAN;
            }
            bad += !(v == want || (isnan(v) && isnan(want)));
            p = end ? end + 1 : p + strlen(p);
        }
        rows++;
    }
    CHECK(rows == NT);
    CHECKF(bad == 0, "%d CSV fields differ from the JSON", bad);
    free(text);
}

#ifdef FOAM_ENSEMBLE_PATH
/* foam-ensemble with 2 ranks prints the daemon's result bytes for the same spec. */
static void check_mpi(const char *json_body)
{
    char spec[] = "/tmp/foam-ens-spec-XXXXXX";
    int fd = mkstemp(spec);
    CHECK(fd >= 0 && write(fd, spec_mf, strlen(spec_mf)) == (ssize_t)strlen(spec_mf));
    close(fd);
    char cmd[1024];
    /* Open MPI's own allocations are never freed: no leak check of the MPI processes */
    snprintf(cmd, sizeof cmd,
             "ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=0\" %s --allow-run-as-root --oversubscribe "
             "-np 2 %s --threads 2 %s",
             MPIEXEC_PATH, FOAM_ENSEMBLE_PATH, spec);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    size_t cap = strlen(json_body) + 4096, n = 0;
    char *out = malloc(cap);
    size_t k;
    while (p && (k = fread(out + n, 1, cap - n, p)) > 0)
        n += k;
    CHECK(p && pclose(p) == 0);
    CHECKF(n == strlen(json_body) && memcmp(out, json_body, n) == 0,
           "foam-ensemble's output differs from the daemon's result (%zu vs %zu bytes)", n,
           strlen(json_body));
    free(out);
    unlink(spec);
}
#endif

static void test_results(void)
{
    char id[64];
    CHECK(ensemble_create(spec_mf, id) == 202);
    CHECK(strcmp(wait_end(id), "done") == 0);
    json_t *st = state(id);
    CHECK(st && json_integer_value(json_object_get(st, "replicas_done")) == 4 &&
          json_integer_value(json_object_get(st, "points_done")) == 4 * NT);
    json_decref(st);
    test_resp r = result(id, "", NULL);
    CHECK(r.status == 200 && strcmp(r.ctype, "application/json") == 0 && r.json);
    for (size_t k = 0; k < 4; k++)
        check_replica(r.json, k);
    check_reduction(r.json);
    const char *accept[] = {"Accept: text/csv", NULL};
    test_resp c1 = result(id, "?format=csv", NULL), c2 = result(id, "", accept);
    CHECK(c1.status == 200 && strncmp(c1.ctype, "text/csv", 8) == 0);
    CHECK(c2.status == 200 && strcmp(c1.body, c2.body) == 0);
    check_csv(r.json, c1.body);
    expect_problem("GET", "/v1/ensembles/x/result?format=xml", NULL, 400);
    /* the same spec again: the same bytes */
    char id2[64];
    CHECK(ensemble_create(spec_mf, id2) == 202 && strcmp(wait_end(id2), "done") == 0);
    test_resp r2 = result(id2, "", NULL);
    CHECK(r2.status == 200 && strcmp(r.body, r2.body) == 0);
    test_resp_free(&r2);
    test_resp_free(&c1);
    test_resp_free(&c2);
    test_resp_free(&r);

    /* kinetic: one replica, the solver's error estimate, no error bars */
    CHECK(ensemble_create(
              "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000000,\"replicas\":1,"
              "\"times\":{\"from\":0,\"to\":0.4,\"every\":0.1}}",
              id) == 202);
    CHECK(strcmp(wait_end(id), "done") == 0);
    r = result(id, "", NULL);
    CHECK(r.status == 200 && json_array_size(json_object_get(r.json, "times")) == 5);
    CHECK(json_number_value(json_array_get(json_object_get(r.json, "times"), 4)) == 0.4);
    double e = at(r.json, "mean", "error_estimate", 4);
    CHECKF(e >= 0 && e < 1e-6, "error estimate %g", e);
    CHECK(isnan(at(r.json, "se", "p3", 4)));
    /* no "K" in the spec: K = 12, so p3..p12 and u3..u12 */
    json_t *mean = json_object_get(r.json, "mean");
    CHECK(json_object_get(mean, "p12") && json_object_get(mean, "u12") &&
          !json_object_get(mean, "p13") && !json_object_get(mean, "u13"));
    test_resp_free(&r);
    expect_problem("POST", "/v1/ensembles",
                   "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"replicas\":2,"
                   "\"times\":[0.1]}",
                   422);
}

/* Runs for minutes unless cancelled (splits of 10^4 ruptures: cancelled promptly). */
static const char *const endless =
    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000000,\"replicas\":5000,"
    "\"seed\":1,\"times\":{\"from\":0,\"to\":0.9,\"every\":0.01}}";

static void test_cancel_delete(void)
{
    char id[64], path[128];
    CHECK(ensemble_create(endless, id) == 202);
    sleep_ms(100);
    snprintf(path, sizeof path, "/v1/ensembles/%s/cancel", id);
    test_resp r = call("POST", path, "{}");
    CHECK(r.status == 202);
    test_resp_free(&r);
    CHECK(strcmp(wait_end(id), "cancelled") == 0);
    snprintf(path, sizeof path, "/v1/ensembles/%s/result", id);
    expect_problem("GET", path, NULL, 409);

    /* delete a running one: gone at once, and the next one runs */
    CHECK(ensemble_create(endless, id) == 202);
    sleep_ms(100);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    test_resp d = call("DELETE", path, NULL);
    CHECK(d.status == 204);
    test_resp_free(&d);
    expect_problem("GET", path, NULL, 404);
    expect_problem("DELETE", path, NULL, 404);
    char small[64];
    CHECK(
        ensemble_create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"replicas\":2,"
                        "\"times\":[0.5]}",
                        small) == 202);
    CHECK(strcmp(wait_end(small), "done") == 0);
}

static void test_bad_input(void)
{
    const char *bad[] = {
        "[]",
        "{\"preset\":\"hex\",\"times\":[0.1]}",
        "{\"model\":\"nope\",\"preset\":\"hex\",\"times\":[0.1]}",
        "{\"model\":\"meanfield\",\"preset\":\"square\",\"times\":[0.1]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.2,0.1]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[-1]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[\"a\"]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":{\"from\":0}}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
        "\"times\":{\"from\":0,\"to\":1,\"every\":0}}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
        "\"times\":{\"from\":0,\"to\":1,\"every\":0.5,\"x\":1}}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],\"K\":2}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],\"K\":1.5}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],"
        "\"replicas\":0}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],"
        "\"replicas\":-3}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],"
        "\"seed\":99999999999}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],"
        "\"paths\":1}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.1],"
        "\"colour\":\"red\"}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":0,\"times\":[0.1]}",
        /* recording times are bounded as step times are (the last one wrapped a count) */
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.5,1e300]}",
        "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100,\"times\":[0.5,2e9]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
        "\"times\":{\"from\":0,\"to\":1e300,\"every\":1e299}}",
        /* checked as a create is, before anything runs */
        "{\"model\":\"network\",\"preset\":\"import\",\"times\":[0.1]}",
        "{\"model\":\"meanfield\",\"preset\":\"custom\",\"cells\":50,"
        "\"histogram\":{\"6\":100},\"times\":[0.1]}",
        "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":100,\"lloyd\":2,\"times\":[0.1]}",
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        test_resp r = call("POST", "/v1/ensembles", bad[i]);
        CHECKF((r.status == 422 || r.status == 400) &&
                   strcmp(r.ctype, "application/problem+json") == 0,
               "%s: %ld %s", bad[i], r.status, r.body);
        test_resp_free(&r);
    }
    expect_problem("POST", "/v1/ensembles", "{not json", 400);
    expect_problem("GET", "/v1/ensembles/e0000/result", NULL, 404);
    expect_problem("POST", "/v1/ensembles/e0000/cancel", "{}", 404);
}

/* Nothing was created by the refused requests of a fresh daemon. */
static size_t count_ensembles(void)
{
    test_resp r = call("GET", "/v1/ensembles", NULL);
    size_t n = json_array_size(json_object_get(r.json, "ensembles"));
    test_resp_free(&r);
    return n;
}

static void test_limits(void)
{
    test_daemon keep = D;
    char id[64];
    /* a named user (the anonymous one is held to --max-sessions only) */
    char tokens[] = "/tmp/foamd-ens-limits-XXXXXX";
    int fd = mkstemp(tokens);
    const char *text = "tok-carol carol\n";
    CHECK(fd >= 0 && write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    chmod(tokens, 0600);
    const char *carol[] = {"Authorization: Bearer tok-carol", NULL};
    D_AUTH = carol;
    const char *a1[] = {"--tokens",
                        tokens,
                        "--max-ensemble-replicas",
                        "10",
                        "--max-ensemble-times",
                        "20",
                        "--max-ensemble-points",
                        "50",
                        "--max-cells-meanfield",
                        "1000",
                        "--max-sessions-per-user",
                        "2",
                        NULL};
    CHECK(daemon_start(&D, a1, NULL) == 0);
    test_bad_input();
    CHECK(count_ensembles() == 0);
    const char *over[] = {
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"replicas\":11,"
        "\"times\":[0.1]}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,"
        "\"times\":{\"from\":0,\"to\":1,\"every\":0.01}}",
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"replicas\":10,"
        "\"times\":[0,0.1,0.2,0.3,0.4,0.5]}",
    };
    for (size_t i = 0; i < 3; i++)
        expect_problem("POST", "/v1/ensembles", over[i], 413);
    expect_problem("POST", "/v1/ensembles",
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1001,\"times\":[0.1]}",
                   422);
    CHECK(count_ensembles() == 0);
    /* ensembles and sessions share the per-user limit */
    test_resp s = call("POST", "/v1/sessions",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\","
                       "\"cells\":10}");
    CHECK(s.status == 201);
    test_resp_free(&s);
    const char *ok = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"times\":[0.1]}";
    CHECK(ensemble_create(ok, id) == 202);
    expect_problem("POST", "/v1/ensembles", ok, 429);
    expect_problem("POST", "/v1/sessions",
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", 429);
    CHECK(daemon_stop(&D) == 0);
    D_AUTH = NULL;
    unlink(tokens);

    const char *a2[] = {"--max-sessions", "1", NULL};
    CHECK(daemon_start(&D, a2, NULL) == 0);
    CHECK(ensemble_create(ok, id) == 202);
    expect_problem("POST", "/v1/ensembles", ok, 503);
    CHECK(daemon_stop(&D) == 0);

    /* the memory budget: behind a running ensemble, one wide ensemble fits in the queue and
     * a second does not; deleting the first gives its room back */
    const char *wide = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
                       "\"replicas\":200,\"times\":{\"from\":0,\"to\":0.49,\"every\":0.01}}";
    CHECK(daemon_start(&D, NULL, NULL) == 0);
    long long wbytes = 0, bbytes = 0;
    CHECK(ensemble_create(wide, id) == 202);
    json_t *st = state(id);
    wbytes = st ? (long long)json_integer_value(json_object_get(st, "memory_bytes")) : 0;
    json_decref(st);
    CHECK(ensemble_create(endless, id) == 202);
    st = state(id);
    bbytes = st ? (long long)json_integer_value(json_object_get(st, "memory_bytes")) : 0;
    json_decref(st);
    /* the rows alone: 200 replicas x (1 + 50 points x 14 doubles) */
    CHECKF(wbytes > 200LL * 701 * 8, "memory_bytes = %lld", wbytes);
    CHECK(daemon_stop(&D) == 0);
    long long total = bbytes + wbytes + wbytes / 2;
    CHECK(total >= 1048576);
    char budget[32];
    snprintf(budget, sizeof budget, "%lld", total);
    const char *a3[] = {"--memory-budget", budget, NULL};
    CHECK(daemon_start(&D, a3, NULL) == 0);
    char id2[64], path[128];
    CHECK(ensemble_create(endless, id2) == 202);
    CHECK(ensemble_create(wide, id) == 202); /* queued behind endless */
    expect_problem("POST", "/v1/ensembles", wide, 503);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    test_resp d = call("DELETE", path, NULL);
    CHECK(d.status == 204);
    test_resp_free(&d);
    CHECK(ensemble_create(wide, id) == 202);
    /* the order the test relies on: endless was taken first and still runs */
    CHECK(strcmp(wait_started(id2), "running") == 0);
    CHECK(daemon_stop(&D) == 0); /* stops promptly with an ensemble running */
    D = keep;
}

static void test_privacy(void)
{
    test_daemon keep = D;
    char path[] = "/tmp/foamd-ens-tokens-XXXXXX";
    int fd = mkstemp(path);
    const char *text = "tok-alice alice\ntok-bob bob\n";
    CHECK(fd >= 0 && write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    chmod(path, 0600);
    const char *args[] = {"--tokens", path, NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    const char *alice[] = {"Authorization: Bearer tok-alice", NULL};
    const char *bob[] = {"Authorization: Bearer tok-bob", NULL};
    char id[64], p[128];
    D_AUTH = alice;
    CHECK(ensemble_create(
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.5]}", id) ==
          202);
    CHECK(strcmp(wait_end(id), "done") == 0);
    D_AUTH = bob;
    snprintf(p, sizeof p, "/v1/ensembles/%s", id);
    expect_problem("GET", p, NULL, 404);
    expect_problem("DELETE", p, NULL, 404);
    snprintf(p, sizeof p, "/v1/ensembles/%s/result", id);
    expect_problem("GET", p, NULL, 404);
    CHECK(count_ensembles() == 0);
    D_AUTH = alice;
    CHECK(count_ensembles() == 1);
    test_resp r = call("GET", p, NULL);
    CHECK(r.status == 200);
    test_resp_free(&r);
    D_AUTH = NULL;
    CHECK(daemon_stop(&D) == 0);
    unlink(path);
    D = keep;
}

/* The replica threads are shared between users: bob's one small replica starts and ends
 * while alice's huge ensemble runs (first come first run would keep it queued for the whole
 * run); alice's result is the same bytes whether another user's ran between its slices or
 * not. */
static void test_fair_queue(void)
{
    test_daemon keep = D;
    char path[] = "/tmp/foamd-ens-fair-XXXXXX";
    int fd = mkstemp(path);
    const char *text = "tok-alice alice\ntok-bob bob\n";
    CHECK(fd >= 0 && write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    chmod(path, 0600);
    const char *args[] = {"--tokens", path, "--ensemble-threads", "1", NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    const char *alice[] = {"Authorization: Bearer tok-alice", NULL};
    const char *bob[] = {"Authorization: Bearer tok-bob", NULL};
    char huge[64], small[64], p[128];
    D_AUTH = alice;
    CHECK(ensemble_create(endless, huge) == 202);
    CHECK(strcmp(wait_started(huge), "running") == 0);
    D_AUTH = bob;
    CHECK(ensemble_create(
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"times\":[0.5]}",
              small) == 202);
    CHECK(strcmp(wait_end(small), "done") == 0);
    D_AUTH = alice;
    json_t *j = state(huge);
    CHECKF(j && strcmp(jstr(j, "state"), "running") == 0, "alice's ensemble is %s",
           j ? jstr(j, "state") : "gone");
    json_decref(j);
    snprintf(p, sizeof p, "/v1/ensembles/%s", huge);
    test_resp r = call("DELETE", p, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);

    /* the same spec alone, then with bob's ensembles between its slices */
    const char *spec = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":20000,"
                       "\"replicas\":40,\"seed\":4,\"K\":8,\"paths\":true,"
                       "\"times\":{\"from\":0,\"to\":0.8,\"every\":0.1}}";
    char a1[64], a2[64], b[3][64];
    CHECK(ensemble_create(spec, a1) == 202);
    CHECK(strcmp(wait_end(a1), "done") == 0);
    test_resp alone = result(a1, "", alice);
    CHECK(ensemble_create(spec, a2) == 202);
    D_AUTH = bob;
    for (int i = 0; i < 3; i++)
        CHECK(ensemble_create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":5000,"
                              "\"replicas\":4,\"times\":[0.5]}",
                              b[i]) == 202);
    for (int i = 0; i < 3; i++)
        CHECK(strcmp(wait_end(b[i]), "done") == 0);
    D_AUTH = alice;
    CHECK(strcmp(wait_end(a2), "done") == 0);
    test_resp shared = result(a2, "", alice);
    CHECK(alone.status == 200 && shared.status == 200);
    CHECKF(alone.len == shared.len && memcmp(alone.body, shared.body, alone.len) == 0,
           "results of one spec differ: %zu and %zu bytes", alone.len, shared.len);
    test_resp_free(&alone);
    test_resp_free(&shared);
    D_AUTH = NULL;
    CHECK(daemon_stop(&D) == 0);
    unlink(path);
    D = keep;
}

/* test_ensembles mpi: the daemon's result of spec_mf against foam-ensemble's under mpirun
 * (ctest api/test_ensembles_mpi), a skip (77) when foam-ensemble is not built. */
static int test_mpi(void)
{
#ifndef FOAM_ENSEMBLE_PATH
    printf("SKIPPED: foam-ensemble is not built (CMake found no MPI): no daemon/MPI comparison\n");
    return 77;
#else
    char id[64];
    CHECK(ensemble_create(spec_mf, id) == 202);
    CHECK(strcmp(wait_end(id), "done") == 0);
    test_resp r = result(id, "", NULL);
    CHECK(r.status == 200);
    if (r.body) check_mpi(r.body);
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
#endif
}

int main(int argc, char **argv)
{
    const char *args[] = {"--ensemble-threads", "2", NULL};
    if (daemon_start(&D, args, NULL)) {
        fprintf(stderr, "could not start foamd\n");
        return 1;
    }
    if (argc > 1 && strcmp(argv[1], "mpi") == 0) return test_mpi();
    test_results();
    test_cancel_delete();
    CHECK(daemon_stop(&D) == 0);
    test_limits();
    test_privacy();
    test_fair_queue();
    return TEST_DONE();
}
