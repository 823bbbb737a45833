/* test_rules_api.c -- the network option "rules" through the API: listed by /v1/models,
 * a relaxed session runs to absorption with its reaction counts in the diagnostics (the
 * contract test checks them against the YAML), and the combinations it cannot work with
 * are refused with a 422 naming the option. */
#include <stdio.h>
#include <string.h>

#include "daemon.h"
#include "test.h"

static void test_listed(void)
{
    test_resp m = call("GET", "/v1/models", NULL);
    json_t *models = json_object_get(m.json, "models"), *x, *o;
    size_t i, j;
    bool found = false;
    json_array_foreach(models, i, x)
    {
        if (strcmp(json_string_value(json_object_get(x, "name")), "network")) continue;
        json_array_foreach(json_object_get(x, "options"), j, o)
        {
            if (strcmp(json_string_value(json_object_get(o, "name")), "rules")) continue;
            found = true;
            json_t *ch = json_object_get(o, "choices");
            CHECK(json_array_size(ch) == 2);
            CHECK(strcmp(json_string_value(json_array_get(ch, 0)), "typical") == 0);
            CHECK(strcmp(json_string_value(json_array_get(ch, 1)), "relaxed") == 0);
            CHECK(strcmp(json_string_value(json_object_get(o, "default")), "typical") == 0);
        }
    }
    CHECK(found);
    test_resp_free(&m);
}

static int64_t diag_int(json_t *diag, const char *name)
{
    return json_integer_value(json_object_get(diag, name));
}

static void test_relaxed_session(const char *domain)
{
    char body[256], path[192];
    snprintf(body, sizeof body,
             "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":400,\"seed\":9,"
             "\"domain\":\"%s\",\"rules\":\"relaxed\"}",
             domain);
    test_resp r = call("POST", "/v1/sessions", body);
    CHECKF(r.status == 201, "create: %ld %s", r.status, r.body);
    const char *id = json_string_value(json_object_get(r.json, "id"));
    if (r.status != 201 || !id) {
        test_resp_free(&r);
        return;
    }
    char spath[128];
    snprintf(spath, sizeof spath, "/v1/sessions/%s", id);
    test_resp_free(&r);
    snprintf(path, sizeof path, "%s/step", spath);
    r = call("POST", path, "{\"ruptures\":100000}");
    CHECKF(r.status == 200, "step: %ld %s", r.status, r.body);
    test_resp_free(&r);
    r = call("GET", spath, NULL);
    json_t *diag = json_object_get(r.json, "diagnostics");
    CHECK(json_is_true(json_object_get(r.json, "absorbed")));
    CHECK(strcmp(json_string_value(json_object_get(diag, "rules")), "relaxed") == 0);
    static const char *const kinds[] = {
        "reactions_interior",           "reactions_one_wall",
        "reactions_two_wall",           "reactions_halo",
        "reactions_isthmus_neighbour",  "reactions_isthmus_neighbour_wall",
        "reactions_isthmus_neighbours", "reactions_isthmus",
        "reactions_isthmus_wall"};
    int64_t sum = 0;
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
        sum += diag_int(diag, kinds[k]);
    int64_t ruptures = json_integer_value(json_object_get(r.json, "ruptures"));
    CHECKF(sum == ruptures, "reactions by kind sum to %lld of %lld", (long long)sum,
           (long long)ruptures);
    /* a rupture removes a cell, except an isthmus's, which leaves an island */
    int64_t lost = json_integer_value(json_object_get(r.json, "initial_cells")) -
                   json_integer_value(json_object_get(r.json, "cells"));
    CHECK(lost + diag_int(diag, "islands") == ruptures);
    CHECK(diag_int(diag, "islands") ==
          diag_int(diag, "reactions_isthmus") + diag_int(diag, "reactions_isthmus_wall"));
    CHECK(diag_int(diag, "reactions_halo") + diag_int(diag, "reactions_isthmus_neighbour") > 0);
    test_resp_free(&r);
    snprintf(path, sizeof path, "%s/statistics", spath);
    r = call("GET", path, NULL);
    CHECKF(r.status == 200, "statistics: %ld %s", r.status, r.body);
    test_resp_free(&r);
    r = call("DELETE", spath, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
}

/* A refused create: 422, and the detail names the option. */
static void refused(const char *body, const char *needle)
{
    test_resp r = call("POST", "/v1/sessions", body);
    const char *detail = json_string_value(json_object_get(r.json, "detail"));
    CHECKF(r.status == 422 && detail && strstr(detail, needle), "%s: %ld %s", body, r.status,
           r.body);
    test_resp_free(&r);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "foamd did not start\n");
        return 1;
    }
    test_listed();
    test_relaxed_session("square");
    test_relaxed_session("torus");
    refused("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100,\"rules\":\"relaxed\","
            "\"geometry\":true}",
            "rules");
    refused("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100,\"rules\":\"loose\"}",
            "rules");
    refused("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"rules\":\"relaxed\"}",
            "rules");
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
