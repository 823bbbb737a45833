/* test_every_model.c -- one small session of every model GET /v1/models lists, taken through
 * each resource (create, step waiting and not, poll, histogram, gel, snapshot, cancel, list,
 * delete), so that the contract test (tests/contract) sees every model's answers and a new
 * model is exercised without editing this file. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "daemon.h"
#include "test.h"

/* GET the session until its operation has ended (at most about 10 s). */
static void wait_idle(const char *spath)
{
    for (int i = 0; i < 1000; i++) {
        test_resp r = call("GET", spath, NULL);
        bool busy = json_is_true(json_object_get(r.json, "busy"));
        test_resp_free(&r);
        if (!busy) return;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    CHECKF(0, "%s stayed busy", spath);
}

static void exercise(const char *model, const char *preset)
{
    char body[256], spath[128], path[192];
    snprintf(body, sizeof body, "{\"model\":\"%s\",\"preset\":\"%s\",\"cells\":200,\"seed\":5}",
             model, preset);
    test_resp r = call("POST", "/v1/sessions", body);
    CHECKF(r.status == 201, "create %s: %ld %s", model, r.status, r.body);
    const char *id = json_string_value(json_object_get(r.json, "id"));
    if (r.status != 201 || !id) {
        test_resp_free(&r);
        return;
    }
    snprintf(spath, sizeof spath, "/v1/sessions/%s", id);
    test_resp_free(&r);

    snprintf(path, sizeof path, "%s/step", spath);
    r = call("POST", path, "{\"ruptures\":5}");
    CHECKF(r.status == 200 && json_integer_value(json_object_get(r.json, "performed")) == 5,
           "%s step: %ld %s", model, r.status, r.body);
    test_resp_free(&r);
    r = call("POST", path, "{\"ruptures\":5,\"wait\":false}");
    CHECKF(r.status == 202 || r.status == 200, "%s async step: %ld", model, r.status);
    test_resp_free(&r);
    wait_idle(spath);
    r = call("GET", spath, NULL);
    CHECKF(json_integer_value(json_object_get(r.json, "ruptures")) == 10, "%s: %s", model, r.body);
    test_resp_free(&r);

    snprintf(path, sizeof path, "%s/histogram", spath);
    r = call("GET", path, NULL);
    double sum = 0, cells = json_number_value(json_object_get(r.json, "cells"));
    const char *k;
    json_t *v;
    json_object_foreach(json_object_get(r.json, "counts"), k, v) sum += json_number_value(v);
    CHECKF(r.status == 200 && cells > 0 && fabs(sum - cells) <= 1e-6 * cells,
           "%s histogram sums to %g of %g cells", model, sum, cells);
    test_resp_free(&r);
    snprintf(path, sizeof path, "%s/gel", spath);
    r = call("GET", path, NULL);
    CHECK(r.status == 200);
    test_resp_free(&r);
    snprintf(path, sizeof path, "%s/snapshot.svg", spath);
    r = call("GET", path, NULL);
    CHECKF(r.status == 200 || r.status == 422, "%s snapshot: %ld", model, r.status);
    test_resp_free(&r);
    snprintf(path, sizeof path, "%s/cancel", spath);
    r = call("POST", path, NULL);
    CHECKF(r.status == 200 && json_is_false(json_object_get(r.json, "cancelled")),
           "%s cancel when idle: %ld %s", model, r.status, r.body);
    test_resp_free(&r);
    r = call("GET", "/v1/sessions", NULL);
    CHECK(r.status == 200);
    test_resp_free(&r);
    r = call("DELETE", spath, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
    r = call("GET", spath, NULL);
    CHECK(r.status == 404);
    test_resp_free(&r);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "foamd did not start\n");
        return 1;
    }
    test_resp m = call("GET", "/v1/models", NULL);
    json_t *models = json_object_get(m.json, "models"), *x;
    size_t i;
    CHECK(json_array_size(models) >= 3);
    json_array_foreach(models, i, x)
    {
        const char *name = json_string_value(json_object_get(x, "name"));
        const char *preset = json_string_value(json_array_get(json_object_get(x, "presets"), 0));
        CHECK(name && preset);
        if (name && preset) exercise(name, preset);
    }
    test_resp_free(&m);
    test_resp h = call("GET", "/metrics", NULL);
    CHECK(h.status == 200);
    test_resp_free(&h);
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
