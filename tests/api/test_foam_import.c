/* test_foam_import.c -- the import preset over HTTP: GET /v1/models lists the "foam" option
 * with its type and bounds; the example foam (tests/data/foam-photo.json) creates a session
 * of its 120 cells that steps and has statistics; a bad foam is a 422 whose detail names
 * the offending cell or vertex, from the JSON layer (shape) and from the model (meaning);
 * and foamctl sends the file with --set foam=@FILE. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "daemon.h"
#include "test.h"

#define FOAM_FILE FOAM_SOURCE_DIR "/tests/data/foam-photo.json"

static void test_listed(void)
{
    test_resp r = call("GET", "/v1/models", NULL);
    json_t *m, *o, *found = NULL;
    size_t i, k;
    json_array_foreach(json_object_get(r.json, "models"), i, m)
    {
        if (strcmp(json_string_value(json_object_get(m, "name")), "network")) continue;
        json_array_foreach(json_object_get(m, "options"), k, o)
        {
            if (strcmp(json_string_value(json_object_get(o, "name")), "foam") == 0) found = o;
        }
    }
    CHECK(found != NULL);
    if (found) {
        CHECK(strcmp(json_string_value(json_object_get(found, "type")), "foam") == 0);
        CHECK(json_number_value(json_object_get(found, "min")) == 1);
        CHECK(json_number_value(json_object_get(found, "max")) == 1000000);
    }
    test_resp_free(&r);
}

/* Create from the example file, step, statistics; then a cell count that disagrees. */
static void test_example(void)
{
    json_error_t e;
    json_t *foam = json_load_file(FOAM_FILE, 0, &e);
    CHECKF(foam != NULL, "%s: %s", FOAM_FILE, e.text);
    if (!foam) return;
    json_t *body = json_pack("{s:s,s:s,s:i,s:b,s:o}", "model", "network", "preset", "import",
                             "seed", 3, "geometry", 1, "foam", foam);
    char *text = json_dumps(body, JSON_COMPACT);
    test_resp r = call("POST", "/v1/sessions", text);
    CHECKF(r.status == 201, "create: %ld %s", r.status, r.body);
    CHECK(json_integer_value(json_object_get(r.json, "initial_cells")) == 120);
    char spath[128] = "", path[192];
    const char *id = json_string_value(json_object_get(r.json, "id"));
    if (id) snprintf(spath, sizeof spath, "/v1/sessions/%s", id);
    test_resp_free(&r);
    if (*spath) {
        snprintf(path, sizeof path, "%s/step", spath);
        r = call("POST", path, "{\"ruptures\":40}");
        CHECKF(r.status == 200 && json_integer_value(json_object_get(r.json, "performed")) == 40,
               "step: %ld %s", r.status, r.body);
        test_resp_free(&r);
        snprintf(path, sizeof path, "%s/statistics", spath);
        r = call("GET", path, NULL);
        CHECKF(r.status == 200, "statistics: %ld %s", r.status, r.body);
        test_resp_free(&r);
        r = call("DELETE", spath, NULL);
        test_resp_free(&r);
    }
    /* cells, when sent, must agree with the foam */
    json_object_set_new(body, "cells", json_integer(121));
    free(text);
    text = json_dumps(body, JSON_COMPACT);
    r = call("POST", "/v1/sessions", text);
    CHECKF(r.status == 422 && strstr(r.body, "the foam has 120 cells"), "cells: %ld %s", r.status,
           r.body);
    test_resp_free(&r);
    free(text);
    json_decref(body);
}

static void expect_422(const char *foam, const char *needle)
{
    char body[1024];
    snprintf(body, sizeof body, "{\"model\":\"network\",\"preset\":\"import\",\"foam\":%s}", foam);
    test_resp r = call("POST", "/v1/sessions", body);
    CHECKF(r.status == 422 && strstr(r.body, needle) && r.ctype[0] &&
               strstr(r.ctype, "problem+json"),
           "%s: %ld %s", foam, r.status, r.body);
    test_resp_free(&r);
}

static void test_bad(void)
{
    const char *sq = "[[0,0],[1,0],[1,1],[0,1]]";
    char f[512];
    expect_422("[1]", "must be an object");
    expect_422("{\"vertices\":[],\"cells\":[],\"edges\":[]}", "unknown field 'edges'");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3]],\"walls\":3}", sq);
    expect_422(f, "'walls' must be a list");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3]],\"walls\":[0,1,2,3,0]}", sq);
    expect_422(f, "'walls' must be a list of at most one index per vertex");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3]],\"walls\":[0,\"a\"]}", sq);
    expect_422(f, "walls entry 1 is not a vertex index");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3]],\"walls\":[0,1,2,7]}", sq);
    expect_422(f, "walls entry 3: vertex index 7 is out of range");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3]],\"walls\":[0,1,2,2]}", sq);
    expect_422(f, "walls entry 3: vertex 2 is listed twice");
    expect_422("{\"vertices\":[[0,0],[20,0],[20,1],[0,1]],\"cells\":[[0,1,2,3]]}",
               "longer than 16 times");
    expect_422("{\"vertices\":[],\"cells\":[]}", "0 cells is outside [1, 1000000]");
    expect_422("{\"vertices\":[[0,0],[1,\"a\"]],\"cells\":[[0]]}", "vertex 1 must be a pair");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,-2]]}", sq);
    expect_422(f, "cell 0: entry 2 is not a vertex index");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2,3,9]]}", sq);
    expect_422(f, "cell 0: vertex index 9 is out of range");
    snprintf(f, sizeof f, "{\"vertices\":%s,\"cells\":[[0,1,2],[0,2,3,1]]}", sq);
    expect_422(f, "cell 1");
}

/* A rectangular box with its walls marked: created, with geometry. */
static void test_rectangle_walls(void)
{
    test_resp r = call("POST", "/v1/sessions",
                       "{\"model\":\"network\",\"preset\":\"import\",\"geometry\":true,"
                       "\"foam\":{\"vertices\":[[0,0],[2,0],[2,1],[0,1],[1,0.004],[1,1]],"
                       "\"cells\":[[0,4,5,3],[4,1,2,5]],\"walls\":[0,1,2,3,4,5]}}");
    CHECKF(r.status == 201 && json_integer_value(json_object_get(r.json, "initial_cells")) == 2,
           "%ld %s", r.status, r.body);
    test_resp_free(&r);
}

/* foamctl create network import --set foam=@FILE */
static void test_foamctl(void)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "%s --server %s --json create network import --set foam=@%s > /dev/null", FOAMCTL_PATH,
             D.url, FOAM_FILE);
    CHECKF(system(cmd) == 0, "%s", cmd);
    snprintf(cmd, sizeof cmd,
             "%s --server %s create network import --set foam=@/nonexistent.json 2> /dev/null",
             FOAMCTL_PATH, D.url);
    int st = system(cmd);
    CHECKF(st != -1 && WEXITSTATUS(st) == 2, "missing file: exit %d", st);
}

/* True if ref is a foam reference {"sha256": 64 hex digits, "bytes": > 0} (hash in hex). */
static bool foam_ref(const json_t *ref, char *hex)
{
    const char *h = json_string_value(json_object_get(ref, "sha256"));
    bool ok = json_object_size(ref) == 2 && h && strlen(h) == 64 &&
              strspn(h, "0123456789abcdef") == 64 &&
              json_integer_value(json_object_get(ref, "bytes")) > 0;
    if (ok) snprintf(hex, 65, "%s", h);
    return ok;
}

/* An imported foam appears once, and only when asked for: sessions, lists and provenance
 * refer to it by its hash; GET ?include=foam gives it back as sent. */
static void test_foam_once(void)
{
    json_error_t e;
    json_t *foam = json_load_file(FOAM_FILE, 0, &e);
    CHECKF(foam != NULL, "%s: %s", FOAM_FILE, e.text);
    if (!foam) return;
    json_t *body = json_pack("{s:s,s:s,s:i,s:O}", "model", "network", "preset", "import", "seed", 5,
                             "foam", foam);
    char *text = json_dumps(body, JSON_COMPACT);
    size_t sent = strlen(text);
    test_resp r = call("POST", "/v1/sessions", text);
    CHECKF(r.status == 201, "create: %ld", r.status);
    char hex[65] = "", hex2[65] = "", path[160];
    CHECK(r.json && foam_ref(json_object_get(json_object_get(r.json, "options"), "foam"), hex));
    CHECK(r.len < sent / 4); /* neither options nor provenance carries it */
    snprintf(path, sizeof path, "/v1/sessions/%s", r.json ? jstr(r.json, "id") : "");
    test_resp_free(&r);
    r = call("GET", path, NULL);
    json_t *prov_spec = json_object_get(json_object_get(r.json, "provenance"), "spec");
    CHECK(foam_ref(json_object_get(json_object_get(r.json, "options"), "foam"), hex2) &&
          strcmp(hex, hex2) == 0);
    CHECK(foam_ref(json_object_get(prov_spec, "foam"), hex2) && strcmp(hex, hex2) == 0);
    CHECK(r.len < sent / 4);
    test_resp_free(&r);
    r = call("GET", "/v1/sessions", NULL);
    CHECK(r.status == 200 && r.len < sent / 2);
    test_resp_free(&r);
    char full[192];
    snprintf(full, sizeof full, "%s?include=foam", path);
    r = call("GET", full, NULL);
    CHECK(r.status == 200 &&
          json_equal(json_object_get(json_object_get(r.json, "options"), "foam"), foam));
    prov_spec = json_object_get(json_object_get(r.json, "provenance"), "spec");
    CHECK(foam_ref(json_object_get(prov_spec, "foam"), hex2) && strcmp(hex, hex2) == 0);
    CHECKF(r.len > sent / 2 && r.len < sent + sent / 2, "%zu bytes, %zu sent", r.len,
           sent); /* once */
    test_resp_free(&r);
    snprintf(full, sizeof full, "%s?include=everything", path);
    expect_problem("GET", full, NULL, 400);
    /* another foam (the same one moved) has another hash */
    json_t *v0 = json_array_get(json_array_get(json_object_get(foam, "vertices"), 0), 0);
    json_real_set(v0, json_number_value(v0) + 1e-9);
    json_object_set(body, "foam", foam);
    free(text);
    text = json_dumps(body, JSON_COMPACT);
    r = call("POST", "/v1/sessions", text);
    CHECK(r.status == 201 &&
          foam_ref(json_object_get(json_object_get(r.json, "options"), "foam"), hex2) &&
          strcmp(hex, hex2) != 0);
    test_resp_free(&r);
    free(text);
    json_decref(body);
    json_decref(foam);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) {
        fprintf(stderr, "daemon did not start\n");
        return 1;
    }
    test_listed();
    test_example();
    test_foam_once();
    test_bad();
    test_rectangle_walls();
    test_foamctl();
    daemon_stop(&D);
    return TEST_DONE();
}
