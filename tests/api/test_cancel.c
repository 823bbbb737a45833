/* test_cancel.c -- cancellation and liveness against a real foamd: a running step of every
 * model stops within a bound whatever its size (cancel, DELETE, SIGTERM), and the step
 * contract (a step waits by default; "wait": false or Prefer: respond-async gives 202 with
 * Location and Retry-After).
 *
 * The daemon runs with --chunk-ruptures 10^12, so each step is one chunk to the server: only
 * the model's own polling of the cancel flag can stop it early. The bound (CANCEL_BOUND_S) is
 * generous against MODEL_CANCEL_POLL_MS = 50 ms because the machine is shared; each step asked
 * for runs for many seconds if not stopped, so landing within the bound is the model's doing.
 * The daemons run their steps at --step-nice 0: at the default nice 10 a step on a machine
 * loaded by other jobs gets a small share of a core, and the time to its next poll measures
 * the scheduler rather than the model (a sanitizer run beside two others once took 1.9 s). */
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

#define CANCEL_BOUND_S 1.0 /* a cancel must land within this (the models poll every 50 ms) */

/* Start a step as an operation: expect 202 with Location (the session) and Retry-After. */
static void start_async(const char *base, const char *id, const char *body,
                        const char *const *headers)
{
    char path[96], loc[128];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    snprintf(loc, sizeof loc, "Location: /v1/sessions/%s\r\n", id);
    test_resp r;
    CHECK(http_call(base, "POST", path, body, headers, &r) == 0);
    CHECKF(r.status == 202, "step %s: %ld %s", body, r.status, r.body);
    CHECKF(strstr(r.headers, loc) && strstr(r.headers, "Retry-After: "), "headers: %s", r.headers);
    CHECK(r.json && json_is_true(json_object_get(r.json, "busy")));
    test_resp_free(&r);
}

/* GET the session; a new reference to its JSON (NULL on failure). */
static json_t *get(const char *base, const char *id)
{
    char path[96];
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    test_resp r;
    CHECK(http_call(base, "GET", path, NULL, NULL, &r) == 0);
    json_t *j = r.status == 200 ? json_incref(r.json) : NULL;
    test_resp_free(&r);
    return j;
}

/* Cancel the running step of id; check it lands within the bound at a consistent state that
 * shows a step stopped early (fewer ruptures than asked). Returns the latency. */
static double cancel_running(const char *base, const char *id, double target)
{
    json_t *before = get(base, id);
    CHECKF(before && json_is_true(json_object_get(before, "busy")), "%s not running", id);
    json_decref(before);
    char path[96];
    snprintf(path, sizeof path, "/v1/sessions/%s/cancel", id);
    test_resp r;
    double t0 = now_s();
    CHECK(http_call(base, "POST", path, "{}", NULL, &r) == 0);
    double dt = now_s() - t0;
    CHECKF(r.status == 200, "cancel: %ld %s", r.status, r.body);
    CHECKF(dt < CANCEL_BOUND_S, "cancel of %s took %.3f s", id, dt);
    json_t *j = r.json, *op = json_object_get(j, "operation");
    CHECK(json_is_true(json_object_get(j, "cancelled")) &&
          json_is_false(json_object_get(j, "busy")));
    CHECKF(strcmp(jstr(op, "state"), "cancelled") == 0 &&
               strcmp(jstr(op, "stop"), "cancelled") == 0,
           "%s", r.body);
    /* stopped short of its target; on a loaded machine the cancel may even land before the
     * step's first rupture (its thread runs at a lower priority), which is as consistent */
    double done = jnum(op, "ruptures_done");
    CHECKF(done >= 0 && done < target && jnum(j, "ruptures") == done, "done %g of %g", done,
           target);
    test_resp_free(&r);
    /* the state is consistent: another step continues from it */
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    CHECK(http_call(base, "POST", path, "{\"ruptures\":10}", NULL, &r) == 0);
    CHECKF(r.status == 200 && jnum(r.json, "ruptures") == done + 10, "%ld %s", r.status, r.body);
    test_resp_free(&r);
    return dt;
}

typedef struct waiting_step {
    const char *base;
    char id[32];
    const char *body;
    test_resp r;
} waiting_step;

static void *run_waiting_step(void *arg)
{
    waiting_step *w = arg;
    char path[96];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", w->id);
    http_call(w->base, "POST", path, w->body, NULL, &w->r);
    return NULL;
}

/* A step waits by default whatever its size; its waiting request is answered with the state
 * the cancel stopped it at. */
static void test_waiting_step_cancelled(void)
{
    waiting_step w = {.base = D.url, .body = "{\"ruptures\":4000000000}"};
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000,\"seed\":3}", w.id);
    pthread_t th;
    pthread_create(&th, NULL, run_waiting_step, &w);
    sleep_ms(300);
    double dt = cancel_running(D.url, w.id, 4e9);
    pthread_join(th, NULL);
    CHECKF(w.r.status == 200 && strcmp(jstr(w.r.json, "stop"), "cancelled") == 0, "%ld %s",
           w.r.status, w.r.body);
    CHECK(jnum(w.r.json, "performed") > 0 && jnum(w.r.json, "performed") < 4e9);
    test_resp_free(&w.r);
    printf("meanfield 1e10 cells, waiting step: cancel landed in %.1f ms\n", dt * 1e3);
}

/* Operations (202) of each chain model, small and large, cancelled within the bound. */
static void test_operations_cancelled(void)
{
    static const struct {
        const char *create, *step, *prefer;
        double target;
        long settle_ms; /* before the cancel (0: 20 ms) */
    } cases[] = {
        {"{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000,\"seed\":1}",
         "{\"ruptures\":9000000,\"wait\":false}", NULL, 9e6, 0},
        {"{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000,\"seed\":1}",
         "{\"until_time\":0.5}", "Prefer: respond-async", 5e9, 0},
        {"{\"model\":\"network\",\"preset\":\"hex\",\"cells\":300000,\"seed\":1}",
         "{\"until_time\":0.9,\"wait\":false}", NULL, 0.9 * 299586, 0},
        {"{\"model\":\"network\",\"preset\":\"hex\",\"cells\":1000000,\"seed\":1}",
         "{\"ruptures\":900000}", "Prefer: wait=5, respond-async", 9e5, 0},
        /* relaxed after every rupture: the network polls after each relaxation too (it ran
         * 1024 of them between two polls: two minutes at 300000 cells) */
        {"{\"model\":\"network\",\"preset\":\"hex\",\"cells\":100000,\"seed\":1,"
         "\"geometry\":true,\"relax_every\":1}",
         "{\"until_time\":0.9,\"wait\":false}", NULL, 0.9 * 100300, 300},
        /* the kinetic model polls at every solver step (issue 15's cases: one chunk each) */
        {"{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"n_max_cap\":8192}",
         "{\"until_time\":0.99,\"wait\":false}", NULL, 990, 0},
        {"{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000000000000,"
         "\"n_max_cap\":8192}",
         "{\"until_time\":0.99,\"wait\":false}", NULL, 0.99e12, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char id[32];
        create(cases[i].create, id);
        const char *const hdr[] = {cases[i].prefer, NULL};
        start_async(D.url, id, cases[i].step, hdr);
        /* a moment for the step to get going, well short of the quickest case's whole step
         * (the 300000-cell network reaches t = 0.9 in 0.2 s on a fast machine, whose
         * progress is not reported until it ends: ruptures_done cannot be waited for) */
        sleep_ms(cases[i].settle_ms ? cases[i].settle_ms : 20);
        double dt = cancel_running(D.url, id, cases[i].target);
        printf("%s: cancel landed in %.1f ms\n", cases[i].create, dt * 1e3);
        char path[96];
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        test_resp r;
        http_call(D.url, "DELETE", path, NULL, NULL, &r);
        test_resp_free(&r);
    }
}

/* The number of steps running, from /metrics (-1 if not found). */
static long operations_running(void)
{
    test_resp r;
    long n = -1;
    if (http_call(D.url, "GET", "/metrics", NULL, NULL, &r) == 0 && r.status == 200) {
        const char *p = strstr(r.body, "\nfoamd_operations_running ");
        if (p) n = strtol(p + strlen("\nfoamd_operations_running "), NULL, 10);
    }
    test_resp_free(&r);
    return n;
}

/* DELETE of a session whose step runs: 204, and the step stops (no operation runs), on each
 * model: a chain polled every few thousand ruptures, the kinetic model at every right-hand
 * side (issue 15: a deleted kinetic session's step ran on for 50 s). */
static void test_delete_stops_step(void)
{
    static const struct {
        const char *create, *step;
    } cases[] = {
        {"{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000,\"seed\":2}",
         "{\"ruptures\":4000000000,\"wait\":false}"},
        {"{\"model\":\"network\",\"preset\":\"hex\",\"cells\":1000000,\"seed\":2}",
         "{\"ruptures\":900000,\"wait\":false}"},
        {"{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"n_max\":65536}",
         "{\"until_time\":0.99,\"wait\":false}"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char id[32], path[96];
        create(cases[i].create, id);
        start_async(D.url, id, cases[i].step, NULL);
        /* this step alone runs once an earlier one (a test's cancelled steps) has wound down */
        long running = -1;
        for (double w0 = now_s(); (running = operations_running()) != 1 && now_s() - w0 < 10;)
            sleep_ms(5);
        CHECKF(running == 1, "%ld operations running, 1 expected", running);
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        json_t *j = get(D.url, id);
        CHECKF(j && json_is_true(json_object_get(j, "busy")), "%s: not running", cases[i].create);
        json_decref(j);
        test_resp r;
        double t0 = now_s();
        CHECK(http_call(D.url, "DELETE", path, NULL, NULL, &r) == 0 && r.status == 204);
        test_resp_free(&r);
        long n = 1;
        while (n != 0 && now_s() - t0 < CANCEL_BOUND_S) {
            n = operations_running();
            if (n) sleep_ms(5);
        }
        double dt = now_s() - t0;
        CHECKF(n == 0, "%s: the deleted session's step still runs after %.3f s", cases[i].create,
               dt);
        CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 404);
        test_resp_free(&r);
        printf("%s: delete stopped the step in %.1f ms\n", cases[i].create, dt * 1e3);
    }
}

/* SIGTERM with long steps running (an operation of each model and a waiting request): the
 * daemon answers the waiting request and exits 0 within the bound. */
static void test_shutdown_latency(void)
{
    test_daemon d;
    const char *const args[] = {"--chunk-ruptures", "1000000000000", "--step-nice", "0", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    if (!d.pid) return;
    char a[32];
    waiting_step w = {.base = d.url, .body = "{\"until_time\":0.9}"};
    create_at(d.url, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000}", a);
    /* the waiting step must still be running at the signal whatever the machine's speed: a
     * 300000-cell network reached t = 0.9 in 0.2 s once; 10^10 mean-field cells never do */
    create_at(d.url, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000}", w.id);
    /* every session is built before any step starts (a 10^6-cell network takes seconds
     * under the sanitizers: long enough for a kinetic step to reach its singular end) */
    char k[32], n[32];
    create_at(d.url, "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"n_max\":65536}",
              k);
    create_at(d.url, "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":1000000}", n);
    start_async(d.url, a, "{\"ruptures\":4000000000,\"wait\":false}", NULL);
    start_async(d.url, k, "{\"until_time\":0.99,\"wait\":false}", NULL);
    start_async(d.url, n, "{\"ruptures\":900000,\"wait\":false}", NULL);
    pthread_t th;
    pthread_create(&th, NULL, run_waiting_step, &w);
    sleep_ms(300);
    const char *ops[] = {a, k, n};
    for (int i = 0; i < 3; i++) { /* every operation still runs at the signal */
        json_t *j = get(d.url, ops[i]);
        char *text = j ? json_dumps(json_object_get(j, "operation"), JSON_COMPACT) : NULL;
        CHECKF(j && json_is_true(json_object_get(j, "busy")), "%s ended before the signal: %s",
               ops[i], text ? text : "");
        free(text);
        json_decref(j);
    }
    double t0 = now_s();
    kill(d.pid, SIGTERM);
    int st = 0;
    bool exited = false;
    while (!exited && now_s() - t0 < 10 * CANCEL_BOUND_S) {
        exited = waitpid(d.pid, &st, WNOHANG) == d.pid;
        if (!exited) sleep_ms(5);
    }
    double dt = now_s() - t0;
    CHECKF(exited && dt < 2 * CANCEL_BOUND_S, "shutdown took %.3f s", dt);
    if (!exited) {
        kill(d.pid, SIGKILL);
        waitpid(d.pid, &st, 0);
    }
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    pthread_join(th, NULL);
    CHECKF(w.r.status == 200 && strcmp(jstr(w.r.json, "stop"), "cancelled") == 0, "%ld %s",
           w.r.status, w.r.body);
    test_resp_free(&w.r);
    printf("shutdown with four running steps took %.1f ms\n", dt * 1e3);
}

int main(void)
{
    const char *const args[] = {"--chunk-ruptures", "1000000000000", "--step-nice", "0", NULL};
    if (daemon_start(&D, args, NULL)) {
        fprintf(stderr, "could not start foamd\n");
        return 1;
    }
    test_waiting_step_cancelled();
    test_operations_cancelled();
    test_delete_stops_step();
    int rc = daemon_stop(&D);
    CHECK(rc == 0);
    test_shutdown_latency();
    return TEST_DONE();
}
