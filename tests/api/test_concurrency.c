/* test_concurrency.c -- many clients at once against a real foamd: create, step (sync and
 * background), query, cancel, delete while running, 409 on busy; each final state must equal
 * the same steps done alone. Ends with shutdown while clients are still calling. */
#include <curl/curl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daemon.h"
#include "test.h"

#define CLIENTS 12
#define STEPS 6

static pthread_mutex_t check_lock = PTHREAD_MUTEX_INITIALIZER;

/* CHECK from threads: the harness counters are not atomic */
#define TCHECK(cond)                                                                               \
    do {                                                                                           \
        pthread_mutex_lock(&check_lock);                                                           \
        CHECK(cond);                                                                               \
        pthread_mutex_unlock(&check_lock);                                                         \
    } while (0)

typedef struct client {
    int k;
    char id[32];
    json_t *final; /* counts at the end */
    uint64_t steps[STEPS];
} client;

static json_t *counts_of(const char *id)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/histogram", id);
    test_resp r;
    http_call(D.url, "GET", p, NULL, NULL, &r);
    json_t *c = r.status == 200 ? json_incref(json_object_get(r.json, "counts")) : NULL;
    test_resp_free(&r);
    return c;
}

static void wait_idle(const char *id)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s", id);
    for (int i = 0; i < 20000; i++) {
        test_resp r;
        http_call(D.url, "GET", p, NULL, NULL, &r);
        bool busy = r.json && json_is_true(json_object_get(r.json, "busy"));
        test_resp_free(&r);
        if (!busy) return;
        sleep_ms(2);
    }
    TCHECK(!"session stayed busy");
}

static void *run_client(void *arg)
{
    client *c = arg;
    char body[256], p[128];
    snprintf(body, sizeof body,
             "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":%d,\"seed\":%d}",
             200000 + 1000 * c->k, c->k);
    test_resp r;
    TCHECK(http_call(D.url, "POST", "/v1/sessions", body, NULL, &r) == 0 && r.status == 201);
    snprintf(c->id, sizeof c->id, "%s", r.json ? jstr(r.json, "id") : "x");
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", c->id);
    for (int i = 0; i < STEPS; i++) {
        c->steps[i] = 1000 + (uint64_t)(7919 * (c->k + 1) * (i + 1)) % 20000;
        bool bg = (c->k + i) % 3 == 0;
        snprintf(body, sizeof body, "{\"ruptures\":%llu%s}", (unsigned long long)c->steps[i],
                 bg ? ",\"wait\":false" : "");
        TCHECK(http_call(D.url, "POST", p, body, NULL, &r) == 0);
        TCHECK(r.status == (bg ? 202 : 200));
        test_resp_free(&r);
        if (bg) {
            /* while it may run: a second step is refused or (if already over) done */
            TCHECK(http_call(D.url, "POST", p, "{\"ruptures\":1,\"wait\":false}", NULL, &r) == 0);
            bool refused = r.status == 409;
            test_resp_free(&r);
            if (!refused) { /* it had finished: that extra rupture is part of the sequence now */
                wait_idle(c->id);
                c->steps[i] += 1;
            }
            wait_idle(c->id);
        }
        json_t *h = counts_of(c->id);
        TCHECK(h != NULL);
        json_decref(h);
        TCHECK(http_call(D.url, "GET", "/v1/health", NULL, NULL, &r) == 0 && r.status == 200);
        test_resp_free(&r);
    }
    c->final = counts_of(c->id);
    /* a throwaway session deleted while its step runs */
    snprintf(body, sizeof body,
             "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":50000000,\"seed\":%d}", c->k);
    TCHECK(http_call(D.url, "POST", "/v1/sessions", body, NULL, &r) == 0 && r.status == 201);
    char tmp[32];
    snprintf(tmp, sizeof tmp, "%s", r.json ? jstr(r.json, "id") : "x");
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", tmp);
    TCHECK(http_call(D.url, "POST", p, "{\"ruptures\":40000000,\"wait\":false}", NULL, &r) == 0 &&
           r.status == 202);
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s", tmp);
    TCHECK(http_call(D.url, "DELETE", p, NULL, NULL, &r) == 0 && r.status == 204);
    test_resp_free(&r);
    TCHECK(http_call(D.url, "GET", p, NULL, NULL, &r) == 0 && r.status == 404);
    test_resp_free(&r);
    return NULL;
}

/* Clients that keep calling while the daemon is told to stop. */
static atomic_int stop_hammer;
static void *hammer(void *arg)
{
    (void)arg;
    while (!atomic_load(&stop_hammer)) {
        test_resp r;
        if (http_call(D.url, "GET", "/v1/sessions", NULL, NULL, &r) == 0)
            TCHECK(r.status == 200 || r.status == 503);
        test_resp_free(&r);
    }
    return NULL;
}

static atomic_int create_done;
static void *big_create(void *arg)
{
    test_resp *r = arg;
    http_call(D.url, "POST", "/v1/sessions",
              "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":1000000,\"seed\":1}", NULL,
              r);
    atomic_store(&create_done, 1);
    return NULL;
}

/* A daemon with one HTTP worker keeps answering while a large foam is being built: creation
 * runs off the workers. */
static void test_create_off_workers(void)
{
    test_daemon keep = D;
    const char *args[] = {"--threads", "1", NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    test_resp cr;
    pthread_t th;
    pthread_create(&th, NULL, big_create, &cr);
    int answered_during = 0;
    while (!atomic_load(&create_done)) {
        test_resp r;
        CHECK(http_call(D.url, "GET", "/v1/health", NULL, NULL, &r) == 0 && r.status == 200);
        test_resp_free(&r);
        if (!atomic_load(&create_done)) answered_during++;
        sleep_ms(20);
    }
    pthread_join(th, NULL);
    CHECKF(cr.status == 201, "create: %ld %s", cr.status, cr.body);
    CHECKF(answered_during >= 5, "no health answer while the foam was built");
    printf("health answered %d times while a 1e6-cell foam was built\n", answered_during);
    test_resp_free(&cr);
    CHECK(daemon_stop(&D) == 0);
    D = keep;
}

int main(void)
{
    curl_global_init(CURL_GLOBAL_DEFAULT);
    test_create_off_workers();
    const char *args[] = {"--max-operations", "64", NULL};
    if (daemon_start(&D, args, NULL) != 0) return 1;
    client c[CLIENTS];
    pthread_t th[CLIENTS];
    for (int i = 0; i < CLIENTS; i++) {
        memset(&c[i], 0, sizeof c[i]);
        c[i].k = i;
        pthread_create(&th[i], NULL, run_client, &c[i]);
    }
    for (int i = 0; i < CLIENTS; i++)
        pthread_join(th[i], NULL);

    /* the same steps, one session at a time, give the same states */
    for (int i = 0; i < CLIENTS; i++) {
        char body[256], p[128];
        snprintf(body, sizeof body,
                 "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":%d,\"seed\":%d}",
                 200000 + 1000 * i, i);
        test_resp r;
        http_call(D.url, "POST", "/v1/sessions", body, NULL, &r);
        char id[32];
        snprintf(id, sizeof id, "%s", r.json ? jstr(r.json, "id") : "x");
        test_resp_free(&r);
        uint64_t total = 0;
        for (int k = 0; k < STEPS; k++)
            total += c[i].steps[k];
        snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
        snprintf(body, sizeof body, "{\"ruptures\":%llu}", (unsigned long long)total);
        http_call(D.url, "POST", p, body, NULL, &r);
        CHECK(r.status == 200);
        test_resp_free(&r);
        json_t *alone = counts_of(id);
        CHECKF(c[i].final && alone && json_equal(c[i].final, alone),
               "client %d differs from its solo run", i);
        json_decref(alone);
        json_decref(c[i].final);
    }

    /* shutdown under load: long steps running, clients calling */
    for (int i = 0; i < 3; i++) {
        test_resp r;
        http_call(D.url, "POST", "/v1/sessions",
                  "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000000}", NULL, &r);
        char p[128];
        snprintf(p, sizeof p, "/v1/sessions/%s/step", r.json ? jstr(r.json, "id") : "x");
        test_resp_free(&r);
        http_call(D.url, "POST", p, "{\"ruptures\":90000000,\"wait\":false}", NULL, &r);
        CHECKF(r.status == 202, "%ld %s", r.status, r.body);
        test_resp_free(&r);
    }
    pthread_t h[4];
    for (int i = 0; i < 4; i++)
        pthread_create(&h[i], NULL, hammer, NULL);
    sleep_ms(200);
    TCHECK(daemon_stop(&D) == 0);
    atomic_store(&stop_hammer, 1);
    for (int i = 0; i < 4; i++)
        pthread_join(h[i], NULL);
    curl_global_cleanup();
    return TEST_DONE();
}
