/* test_api.c -- the HTTP API against a real foamd: contract, determinism, every bad input,
 * operations (202, poll, cancel, 409), limits, tokens, CORS, metrics, openapi coverage. */
#include <curl/curl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

static json_t *get_json(const char *fmt, const char *id)
{
    char path[128];
    snprintf(path, sizeof path, fmt, id);
    test_resp r = call("GET", path, NULL);
    CHECKF(r.status == 200, "GET %s: %ld", path, r.status);
    json_t *j = json_incref(r.json);
    test_resp_free(&r);
    return j;
}

static void test_contract(void)
{
    test_resp r = call("GET", "/v1/health", NULL);
    CHECK(r.status == 200 && strcmp(jstr(r.json, "status"), "ok") == 0 &&
          jstr(r.json, "version")[0]);
    CHECK(strcmp(r.ctype, "application/json") == 0);
    test_resp_free(&r);

    r = call("POST", "/v1/sessions",
             "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":7}");
    CHECK(r.status == 201);
    json_t *s = r.json;
    CHECK(strcmp(jstr(s, "model"), "meanfield") == 0 && strcmp(jstr(s, "preset"), "hex") == 0);
    CHECK(jint(s, "seed") == 7 && jint(s, "initial_cells") == 100000 && jint(s, "cells") == 100000);
    CHECK(jint(s, "ruptures") == 0 && jnum(s, "time") == 0 &&
          json_is_false(json_object_get(s, "absorbed")));
    char id[32];
    snprintf(id, sizeof id, "%s", jstr(s, "id"));
    test_resp_free(&r);

    r = post_step(id, "{\"ruptures\":1000}");
    CHECK(r.status == 200 && jint(r.json, "performed") == 1000 && jint(r.json, "ruptures") == 1000);
    CHECK(jint(r.json, "cells") == 99000 && jint(r.json, "total_sides") == 600000 - 6000);
    CHECK(strcmp(jstr(r.json, "stop"), "done") == 0);
    test_resp_free(&r);

    json_t *h = get_json("/v1/sessions/%s/histogram", id);
    CHECK(jint(h, "ruptures") == 1000 && jnum(h, "time") == 0.01 && jint(h, "cells") == 99000);
    json_t *counts = json_object_get(h, "counts"), *fr = json_object_get(h, "fractions");
    long total = 0, sides = 0;
    const char *key;
    json_t *v;
    json_object_foreach(counts, key, v)
    {
        CHECK(json_is_integer(v) && json_integer_value(v) > 0);
        total += (long)json_integer_value(v);
        sides += atol(key) * (long)json_integer_value(v);
        CHECK_NEAR(json_number_value(json_object_get(fr, key)), json_integer_value(v) / 99000.0,
                   1e-15);
    }
    CHECK(total == 99000 && sides == 594000);
    json_decref(h);

    json_t *g = get_json("/v1/sessions/%s/gel", id);
    CHECK(jint(g, "total_sides") == 594000 && jint(g, "ruptures") == 1000);
    CHECK_NEAR(jnum(g, "gel_fraction"), jnum(g, "max_sides") / 594000.0, 1e-15);
    json_decref(g);

    json_t *one = get_json("/v1/sessions/%s", id);
    CHECK(strcmp(jstr(one, "id"), id) == 0 && jint(one, "ruptures") == 1000);
    json_decref(one);
    json_t *list = get_json("/v1/sessions%s", "");
    CHECK(json_array_size(json_object_get(list, "sessions")) >= 1);
    json_decref(list);

    /* until_time and time steps */
    r = post_step(id, "{\"until_time\":0.5}");
    CHECK(r.status == 200 && jint(r.json, "ruptures") == 50000 &&
          strcmp(jstr(r.json, "stop"), "time") == 0);
    test_resp_free(&r);
    r = post_step(id, "{\"time\":0.1}");
    CHECK(r.status == 200 && jint(r.json, "ruptures") == 60000);
    test_resp_free(&r);
    r = post_step(id, "{\"ruptures\":0}");
    CHECK(r.status == 200 && jint(r.json, "performed") == 0);
    test_resp_free(&r);

    char path[128];
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    r = call("DELETE", path, NULL);
    CHECK(r.status == 204 && r.len == 0);
    test_resp_free(&r);
    expect_problem("GET", path, NULL, 404);
    expect_problem("DELETE", path, NULL, 404);

    /* custom preset and the daemon-picked seed */
    r = call("POST", "/v1/sessions",
             "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"5\":10,\"6\":80,"
             "\"7\":10}}");
    CHECK(r.status == 201 && jint(r.json, "initial_cells") == 100 &&
          jint(r.json, "total_sides") == 600);
    CHECK(json_is_integer(json_object_get(r.json, "seed")));
    test_resp_free(&r);

    /* absorption through the API: performed < k */
    char tiny[32];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"seed\":1}", tiny);
    r = post_step(tiny, "{\"ruptures\":100}");
    CHECK(r.status == 200 && jint(r.json, "performed") < 100 &&
          strcmp(jstr(r.json, "stop"), "absorbed") == 0);
    CHECK(json_is_true(json_object_get(r.json, "absorbed")));
    test_resp_free(&r);
}

static void test_determinism(void)
{
    const char *body = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":50000,\"seed\":42}";
    char a[32], b[32];
    create(body, a);
    create(body, b);
    test_resp r = post_step(a, "{\"ruptures\":10}");
    test_resp_free(&r);
    r = post_step(a, "{\"ruptures\":39990}");
    test_resp_free(&r);
    r = post_step(b, "{\"ruptures\":40000}");
    test_resp_free(&r);
    json_t *ha = get_json("/v1/sessions/%s/histogram", a),
           *hb = get_json("/v1/sessions/%s/histogram", b);
    CHECK(json_equal(json_object_get(ha, "counts"), json_object_get(hb, "counts")));
    json_decref(ha);
    json_decref(hb);
}

static void test_bad_input(void)
{
    const char *P = "/v1/sessions";
    expect_problem("POST", P, "{bad json", 400);
    expect_problem("POST", P, "[1,2]", 400);
    expect_problem("POST", P, "", 400);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"cells\":11}", 400);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"colour\":1}", 422);
    expect_problem("POST", P, "{\"model\":7,\"preset\":\"hex\",\"cells\":10}", 422);
    expect_problem("POST", P, "{\"preset\":\"hex\",\"cells\":10}", 422);
    expect_problem("POST", P, "{\"model\":\"nosuch\",\"preset\":\"hex\",\"cells\":10}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"nosuch\",\"cells\":10}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":-5}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":0}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":2.5}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":\"10\"}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1e300}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":99999999999999999999}",
                   422); /* valid JSON, out of range */
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000000000000}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"seed\":-1}", 422);
    expect_problem(
        "POST", P,
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"seed\":1099511627776}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"seed\":true}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"custom\"}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"x\":1}}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"2\":1}}", 422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"6\":1.5}}",
                   422);
    expect_problem("POST", P,
                   "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"6\":-1}}", 422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{}}",
                   422);
    expect_problem("POST", P, "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":[6]}",
                   422);

    char id[32];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,\"seed\":3}", id);
    char sp[128];
    snprintf(sp, sizeof sp, "/v1/sessions/%s/step", id);
    expect_problem("POST", sp, "{\"ruptures\":-1}", 422);
    expect_problem("POST", sp, "{\"ruptures\":1.5}", 422);
    expect_problem("POST", sp, "{\"ruptures\":\"5\"}", 422);
    expect_problem("POST", sp, "{\"ruptures\":5,\"until_time\":0.5}", 422);
    expect_problem("POST", sp, "{}", 422);
    expect_problem("POST", sp, "{\"until_time\":-0.5}", 422);
    expect_problem("POST", sp, "{\"time\":1e308}", 422);
    expect_problem("POST", sp, "{\"ruptures\":5,\"wait\":1}", 422);
    expect_problem("POST", sp, "{\"ruptures\":5,\"speed\":1}", 422);
    expect_problem("POST", sp, "nope", 400);
    expect_problem("POST", "/v1/sessions/nosuch/step", "{\"ruptures\":5}", 404);
    expect_problem("GET", "/v1/sessions/nosuch/histogram", NULL, 404);
    expect_problem("GET", "/v1/sessions/nosuch/gel", NULL, 404);
    expect_problem("GET", "/v1/nothing", NULL, 404);
    expect_problem("PUT", "/v1/sessions", "{}", 405);
    test_resp allow = call("PUT", "/v1/sessions", "{}");
    CHECK(strstr(allow.headers, "Allow: GET, POST") != NULL);
    test_resp_free(&allow);
    expect_problem("DELETE", "/v1/health", NULL, 405);
    expect_problem("GET", sp, NULL, 405);
    char svg[128];
    snprintf(svg, sizeof svg, "/v1/sessions/%s/snapshot.svg", id);
    expect_problem("GET", svg, NULL, 422); /* mean-field sessions have no picture */
    test_resp r = call("GET", "/v1/sessions/x/y/z/../../..", NULL);
    CHECK(r.status == 404);
    test_resp_free(&r);
}

static void test_operations(void)
{
    char id[32];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000000,\"seed\":5}", id);
    char sid[32];
    snprintf(sid, sizeof sid, "%s", id);
    test_resp r = post_step(sid, "{\"ruptures\":60000000,\"wait\":false}");
    CHECK(r.status == 202);
    json_t *op = json_object_get(r.json, "operation");
    CHECK(op && strcmp(jstr(op, "state"), "running") == 0 &&
          jint(op, "target_ruptures") == 60000000);
    test_resp_free(&r);
    /* busy: a second step conflicts; reads answer at once with a consistent snapshot */
    r = post_step(sid, "{\"ruptures\":1}");
    CHECK(r.status == 409 && strcmp(r.ctype, "application/problem+json") == 0);
    test_resp_free(&r);
    json_t *h = get_json("/v1/sessions/%s/histogram", sid);
    long total = 0;
    const char *key;
    json_t *v;
    json_object_foreach(json_object_get(h, "counts"), key, v) total += (long)json_integer_value(v);
    CHECK(total == jint(h, "cells") && jint(h, "cells") == 100000000 - jint(h, "ruptures"));
    json_decref(h);
    /* cancel: the session holds the consistent state reached */
    char cp[128];
    snprintf(cp, sizeof cp, "/v1/sessions/%s/cancel", sid);
    r = call("POST", cp, NULL);
    CHECK(r.status == 200);
    long done = jint(r.json, "ruptures");
    op = json_object_get(r.json, "operation");
    CHECKF(done < 60000000, "cancel came after the step finished (%ld)", done);
    CHECK(op &&
          (strcmp(jstr(op, "state"), "cancelled") == 0 || strcmp(jstr(op, "state"), "done") == 0));
    CHECK(jint(op, "ruptures_done") == done && jint(r.json, "cells") == 100000000 - done);
    test_resp_free(&r);

    /* a background step polled to the end equals the same step done synchronously */
    const char *body = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":200000,\"seed\":9}";
    char a[32], b[32];
    create(body, a);
    create(body, b);
    r = post_step(a, "{\"ruptures\":150000,\"wait\":false}");
    CHECK(r.status == 202);
    test_resp_free(&r);
    r = post_step(b, "{\"ruptures\":150000}");
    CHECK(r.status == 200);
    test_resp_free(&r);
    for (int i = 0; i < 2000; i++) {
        json_t *s = get_json("/v1/sessions/%s", a);
        bool running = strcmp(jstr(json_object_get(s, "operation"), "state"), "running") == 0;
        json_decref(s);
        if (!running) break;
        sleep_ms(5);
    }
    json_t *ha = get_json("/v1/sessions/%s/histogram", a),
           *hb = get_json("/v1/sessions/%s/histogram", b);
    CHECK(json_equal(ha, hb));
    json_decref(ha);
    json_decref(hb);
    /* delete while running */
    r = post_step(sid, "{\"ruptures\":30000000,\"wait\":false}");
    CHECK(r.status == 202);
    test_resp_free(&r);
    char dp[128];
    snprintf(dp, sizeof dp, "/v1/sessions/%s", sid);
    r = call("DELETE", dp, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
    expect_problem("GET", dp, NULL, 404);
}

static void test_models_and_metrics(void)
{
    test_resp r = call("GET", "/v1/models", NULL);
    CHECK(r.status == 200);
    json_t *ms = json_object_get(r.json, "models");
    bool mf = false;
    for (size_t i = 0; i < json_array_size(ms); i++)
        if (strcmp(jstr(json_array_get(ms, i), "name"), "meanfield") == 0) mf = true;
    CHECK(mf);
    test_resp_free(&r);
    r = call("GET", "/metrics", NULL);
    CHECK(r.status == 200 && strncmp(r.ctype, "text/plain", 10) == 0);
    CHECK(strstr(r.body, "foamd_requests_total{route=\"/v1/sessions\",status=\"201\"}") != NULL);
    CHECK(strstr(r.body, "foamd_ruptures_total{model=\"meanfield\"}") != NULL);
    CHECK(strstr(r.body, "foamd_step_duration_seconds_count{model=\"meanfield\"}") != NULL);
    CHECK(strstr(r.body, "foamd_sessions{model=\"meanfield\"}") != NULL);
    test_resp_free(&r);
}

/* Every path of api/openapi.yaml is served: no 404 from the router (session paths get a
 * real session id; 404 "unknown-session" would mean the route exists, so we use one). */
/* The first dashboard asset the page names ("" if none), for the /ui/{asset} route. */
static void first_asset(char *name, size_t cap)
{
    name[0] = '\0';
    test_resp r = call("GET", "/", NULL);
    const char *p = r.body ? strstr(r.body, "\"ui/") : NULL; /* relative: "ui/NAME" */
    if (p) {
        p += 4;
        size_t n = strcspn(p, "\"' >");
        snprintf(name, cap, "%.*s", (int)n, p);
    }
    test_resp_free(&r);
}

/* The operations api/openapi.yaml describes: method (upper case) and path template. */
typedef struct described_op {
    char method[16];
    char path[256];
} described_op;

static int read_described_ops(described_op *ops, int cap)
{
    FILE *f = fopen(OPENAPI_PATH, "r");
    CHECKF(f != NULL, "cannot open %s", OPENAPI_PATH);
    if (!f) return 0;
    char line[256], tpl[256] = "";
    int n = 0;
    bool in_paths = false;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "paths:", 6) == 0) {
            in_paths = true;
            continue;
        }
        if (in_paths && line[0] != ' ' && line[0] != '\n') in_paths = false;
        if (!in_paths) continue;
        if (strncmp(line, "  /", 3) == 0) {
            char *colon = strrchr(line, ':');
            if (colon) *colon = '\0';
            snprintf(tpl, sizeof tpl, "%s", line + 2);
        } else if (tpl[0] && strncmp(line, "    ", 4) == 0 && line[4] != ' ') {
            char method[16];
            if (sscanf(line + 4, "%15[a-z]:", method) != 1) continue;
            if (strcmp(method, "parameters") == 0 || n == cap) continue;
            for (char *c = method; *c; c++)
                *c = (char)(*c - 'a' + 'A');
            snprintf(ops[n].method, sizeof ops[n].method, "%s", method);
            snprintf(ops[n].path, sizeof ops[n].path, "%s", tpl);
            n++;
        }
    }
    fclose(f);
    return n;
}

/* tpl with "{name}" replaced by value. */
static void fill(char *tpl, size_t cap, const char *name, const char *value)
{
    char *at = strstr(tpl, name);
    if (!at) return;
    char rest[256];
    snprintf(rest, sizeof rest, "%s", at + strlen(name));
    snprintf(at, cap - (size_t)(at - tpl), "%s%s", value, rest);
}

static void test_openapi_paths(void)
{
    described_op ops[64];
    int n = read_described_ops(ops, 64);
    char id[32];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,\"seed\":3}", id);
    for (int i = 0; i < n; i++) {
        if (strcmp(ops[i].method, "DELETE") == 0) continue; /* exercised in test_contract */
        char path[600];
        snprintf(path, sizeof path, "%s", ops[i].path);
        fill(path, sizeof path, "{slug}", "not-found"); /* a problem page */
        if (strstr(path, "{asset}")) {                  /* a dashboard asset */
            char name[128];
            first_asset(name, sizeof name);
            CHECKF(name[0], "%s", "the dashboard page names no asset");
            fill(path, sizeof path, "{asset}", name);
        }
        fill(path, sizeof path, "{id}", id);
        const char *body = strcmp(ops[i].method, "POST") == 0 ? "{}" : NULL;
        test_resp r = call(ops[i].method, path, body);
        bool routed =
            r.status != 405 && !(r.status == 404 && r.json &&
                                 strcmp(jstr(r.json, "type"), "/v1/problems/not-found") == 0);
        CHECKF(routed, "openapi %s %s is not served (%ld)", ops[i].method, path, r.status);
        test_resp_free(&r);
    }
    CHECKF(n >= 20, "only %d operations in openapi.yaml", n);
}

/* What any request can get before its operation runs, on every described operation (each
 * answer goes to the contract log, so the contract test fails where one is not listed): a
 * body that is not application/json is 415, one over --max-body-bytes is 413, and under
 * --tokens a request without a token is 401 exactly on the operations that need one. */
static void test_every_operation_refusals(void)
{
    char tokens[] = "/tmp/foamd-tokens-XXXXXX";
    int fd = mkstemp(tokens);
    CHECK(fd >= 0 && write(fd, "tok-a a\n", 8) == 8);
    if (fd >= 0) close(fd);
    const char *args[] = {"--tokens", tokens, "--max-body-bytes", "64", NULL};
    test_daemon d;
    CHECK(daemon_start(&d, args, NULL) == 0);
    described_op ops[64];
    int n = read_described_ops(ops, 64), open_ops = 0;
    const char *text[] = {"Content-Type: text/plain", NULL};
    char big[128];
    snprintf(big, sizeof big, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"pad\":\"%040d\"}", 0);
    for (int i = 0; i < n; i++) {
        char path[600];
        snprintf(path, sizeof path, "%s", ops[i].path);
        fill(path, sizeof path, "{slug}", "not-found");
        fill(path, sizeof path, "{asset}", "none.000000000000.js");
        fill(path, sizeof path, "{id}", "nosuchid");
        const char *m = ops[i].method;
        if (strcmp(m, "HEAD") == 0) continue; /* GET's twin: the same refusals, no body */
        test_resp r;
        CHECK(http_call(d.url, m, path, "x", text, &r) == 0);
        CHECKF(r.status == 415, "%s %s with a text/plain body: %ld", m, path, r.status);
        if (r.status == 415) check_problem(&r, 415, path);
        test_resp_free(&r);
        CHECK(http_call(d.url, m, path, big, NULL, &r) == 0);
        CHECKF(r.status == 413, "%s %s with a %zu-byte body: %ld", m, path, strlen(big), r.status);
        test_resp_free(&r);
        /* without a token: 401 where one is needed (the server's routes table decides; the
         * contract test checks the description says the same) */
        CHECK(http_call(d.url, m, path, NULL, NULL, &r) == 0);
        CHECKF(r.status != 0 && r.status != 405, "%s %s: %ld", m, path, r.status);
        if (r.status != 401) open_ops++;
        test_resp_free(&r);
    }
    /* health, the description, problem pages, the dashboard page and its assets */
    CHECKF(open_ops == 5, "%d operations answered without a token", open_ops);
    CHECKF(n >= 20, "only %d operations in openapi.yaml", n);
    CHECK(daemon_stop(&d) == 0);
    unlink(tokens);
}

static void test_limits(void)
{
    test_daemon keep = D;
    const char *args[] = {"--max-sessions-per-user",
                          "2",
                          "--max-body-bytes",
                          "200",
                          "--max-cells-meanfield",
                          "1000",
                          NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    char id[32];
    /* without --tokens every client is the one anonymous user: held to max-sessions only */
    for (int i = 0; i < 3; i++)
        create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", id);
    char big[400];
    memset(big, ' ', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    big[0] = '{';
    big[sizeof big - 2] = '}';
    expect_problem("POST", "/v1/sessions", big, 413);
    expect_problem("POST", "/v1/sessions",
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1001}", 422);
    CHECK(daemon_stop(&D) == 0);

    const char *a2[] = {"--max-sessions", "1", NULL};
    CHECK(daemon_start(&D, a2, NULL) == 0);
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", id);
    expect_problem("POST", "/v1/sessions",
                   "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", 503);
    CHECK(daemon_stop(&D) == 0);

    const char *a3[] = {"--memory-budget", "1048576", "--max-sessions-per-user", "100000", NULL};
    CHECK(daemon_start(&D, a3, NULL) == 0);
    int made = 0;
    for (int i = 0; i < 1000; i++) {
        test_resp r = call("POST", "/v1/sessions",
                           "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}");
        long st = r.status;
        test_resp_free(&r);
        if (st != 201) {
            CHECK(st == 503);
            break;
        }
        made++;
    }
    CHECKF(made > 10 && made < 1000, "memory budget admitted %d sessions", made);
    CHECK(daemon_stop(&D) == 0);

    /* bad flags and a non-loopback bind without tokens refuse to start */
    int st = 0;
    const char *bad1[] = {"--port", "70000", NULL};
    CHECK(daemon_start(&D, bad1, &st) != 0 && st == 2);
    const char *bad2[] = {"--bind", "0.0.0.0", NULL};
    CHECK(daemon_start(&D, bad2, &st) != 0 && st == 2);
    const char *bad3[] = {"--frobnicate", NULL};
    CHECK(daemon_start(&D, bad3, &st) != 0 && st == 2);
    D = keep;
}

static void test_auth_and_cors(void)
{
    test_daemon keep = D;
    char path[] = "/tmp/foamd-tokens-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    const char *text = "# lab tokens\ntok-alice alice\ntok-bob bob\n";
    CHECK(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    chmod(path, 0644);
    int st = 0;
    const char *args[] = {
        "--tokens", path, "--cors-origin", "https://dash.example", "--max-sessions-per-user",
        "2",        NULL};
    CHECK(daemon_start(&D, args, &st) != 0 && st == 2); /* world-readable token file refused */
    chmod(path, 0640);
    CHECK(daemon_start(&D, args, &st) != 0 && st == 2); /* group-readable too */
    chmod(path, 0600);
    CHECK(daemon_start(&D, args, NULL) == 0);
    test_resp r;
    const char *alice[] = {"Authorization: Bearer tok-alice", NULL};
    const char *bob[] = {"Authorization: Bearer tok-bob", NULL};
    const char *wrong[] = {"Authorization: Bearer nope", NULL};
    http_call(D.url, "GET", "/v1/sessions", NULL, NULL, &r);
    CHECK(r.status == 401 && strstr(r.headers, "WWW-Authenticate: Bearer") != NULL);
    test_resp_free(&r);
    http_call(D.url, "GET", "/v1/sessions", NULL, wrong, &r);
    CHECK(r.status == 401);
    test_resp_free(&r);
    http_call(D.url, "GET", "/v1/health", NULL, NULL, &r);
    CHECK(r.status == 200 &&
          strstr(r.headers, "Access-Control-Allow-Origin: https://dash.example") != NULL);
    test_resp_free(&r);
    http_call(D.url, "POST", "/v1/sessions",
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", alice, &r);
    CHECK(r.status == 201);
    char id[32], p[128];
    snprintf(id, sizeof id, "%s", jstr(r.json, "id"));
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s", id);
    http_call(D.url, "GET", p, NULL, alice, &r);
    CHECK(r.status == 200);
    test_resp_free(&r);
    http_call(D.url, "GET", p, NULL, bob, &r); /* another user's session does not exist for bob */
    CHECK(r.status == 404);
    test_resp_free(&r);
    http_call(D.url, "DELETE", p, NULL, bob, &r);
    CHECK(r.status == 404);
    test_resp_free(&r);
    http_call(D.url, "GET", "/v1/sessions", NULL, bob, &r);
    CHECK(r.status == 200 && json_array_size(json_object_get(r.json, "sessions")) == 0);
    test_resp_free(&r);
    /* the scheme is case-insensitive and white space around the token is not part of it */
    const char *loose[] = {"Authorization: bearer   tok-bob  ", NULL};
    http_call(D.url, "POST", "/v1/sessions",
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", loose, &r);
    CHECKF(r.status == 201, "%ld %s", r.status, r.body);
    test_resp_free(&r);
    /* the per-user limit holds named users: alice's third session is refused */
    http_call(D.url, "POST", "/v1/sessions",
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", alice, &r);
    CHECK(r.status == 201);
    test_resp_free(&r);
    http_call(D.url, "POST", "/v1/sessions",
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100}", alice, &r);
    CHECKF(r.status == 429 && strcmp(r.ctype, "application/problem+json") == 0, "%ld", r.status);
    test_resp_free(&r);
    /* CORS preflight */
    const char *pre[] = {"Origin: https://dash.example", "Access-Control-Request-Method: POST",
                         NULL};
    http_call(D.url, "OPTIONS", "/v1/sessions", NULL, pre, &r);
    CHECK(r.status == 204 && strstr(r.headers, "Access-Control-Allow-Methods: GET, POST") != NULL);
    CHECK(strstr(r.headers, "Access-Control-Allow-Headers: Authorization, Content-Type") != NULL);
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
    unlink(path);
    D = keep;
}

static void test_shutdown_under_load(void)
{
    test_daemon d2;
    CHECK(daemon_start(&d2, NULL, NULL) == 0);
    test_daemon keep = D;
    D = d2;
    char id[32];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000000,\"seed\":1}", id);
    test_resp r = post_step(id, "{\"ruptures\":90000000,\"wait\":false}");
    CHECK(r.status == 202);
    test_resp_free(&r);
    sleep_ms(100);
    CHECK(daemon_stop(&D) == 0); /* the long step is cancelled at a consistent state */
    D = keep;
}

int main(void)
{
    curl_global_init(CURL_GLOBAL_DEFAULT);
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "could not start %s\n", FOAMD_PATH);
        return 1;
    }
    test_contract();
    test_determinism();
    test_bad_input();
    test_operations();
    test_models_and_metrics();
    test_openapi_paths();
    test_every_operation_refusals();
    CHECK(daemon_stop(&D) == 0);
    test_limits();
    test_auth_and_cors();
    test_shutdown_under_load();
    curl_global_cleanup();
    return TEST_DONE();
}
