/* test_provenance.c -- every session, series and ensemble answer carries its provenance (foamd
 * and model versions, seed, the create request as received, its SHA-256), and the provenance
 * reproduces the result: a session created from it and stepped the same way has the same
 * histogram, an ensemble created from it has the same result, and (the control) another seed
 * gives the stochastic models other histograms. Run on every model GET /v1/models lists. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* SHA-256 of text by coreutils' sha256sum, independent of the server's implementation. */
static void sha256sum(const char *text, char hex[65])
{
    char tmp[] = "/tmp/foamd-prov-XXXXXX";
    int fd = mkstemp(tmp);
    hex[0] = '\0';
    if (fd < 0) return;
    ssize_t w = write(fd, text, strlen(text));
    close(fd);
    char cmd[96];
    snprintf(cmd, sizeof cmd, "sha256sum %s", tmp);
    FILE *p = w >= 0 ? popen(cmd, "r") : NULL;
    if (p) {
        if (fscanf(p, "%64s", hex) != 1) hex[0] = '\0';
        pclose(p);
    }
    unlink(tmp);
}

/* Create from body, step it by {"ruptures":120}, return the session (caller decrefs) and its
 * histogram counts (caller decrefs), then delete it. */
static json_t *run(const char *body, json_t **counts)
{
    *counts = NULL;
    test_resp r = call("POST", "/v1/sessions", body);
    CHECKF(r.status == 201, "create %s: %ld %s", body, r.status, r.body);
    json_t *s = json_incref(r.json);
    test_resp_free(&r);
    const char *id = json_string_value(json_object_get(s, "id"));
    if (!id) return s;
    char path[128];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    r = call("POST", path, "{\"ruptures\":120}");
    CHECKF(r.status == 200, "step: %ld %s", r.status, r.body);
    json_t *prov = json_object_get(r.json, "provenance");
    CHECKF(json_equal(prov, json_object_get(s, "provenance")), "provenance changed on a step");
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s/histogram", id);
    r = call("GET", path, NULL);
    *counts = json_incref(json_object_get(r.json, "counts"));
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    r = call("DELETE", path, NULL);
    test_resp_free(&r);
    return s;
}

/* Check prov against what was sent: versions, model, seed, the spec as sent, its hash. */
static void check_prov(const char *what, json_t *prov, const char *model, const char *version,
                       json_int_t seed, json_t *sent)
{
    CHECKF(json_is_object(prov), "%s: no provenance", what);
    const char *pv = json_string_value(json_object_get(prov, "foamd_version"));
    CHECKF(pv && strcmp(pv, version) == 0, "%s: foamd_version", what);
    const char *pm = json_string_value(json_object_get(prov, "model"));
    CHECKF(pm && strcmp(pm, model) == 0, "%s: model", what);
    CHECK(json_string_value(json_object_get(prov, "model_version")));
    CHECKF(json_integer_value(json_object_get(prov, "seed")) == seed, "%s: seed", what);
    json_t *spec = json_object_get(prov, "spec");
    CHECKF(json_equal(spec, sent), "%s: the spec is not the request as sent", what);
    char *canon = json_dumps(spec, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    char hex[65];
    sha256sum(canon ? canon : "", hex);
    const char *ph = json_string_value(json_object_get(prov, "spec_sha256"));
    CHECKF(ph && strcmp(ph, hex) == 0, "%s: spec_sha256 %s, sha256sum says %s", what,
           ph ? ph : "(none)", hex);
    free(canon);
}

/* Create an ensemble from body, wait until it ends (no time limit: ctest's), return its final
 * state (caller decrefs) and its JSON result (caller decrefs, NULL unless done), then delete it.
 * The 202's provenance is checked to equal the final state's. */
static json_t *run_ensemble(const char *body, json_t **result)
{
    *result = NULL;
    test_resp r = call("POST", "/v1/ensembles", body);
    CHECKF(r.status == 202, "ensemble %s: %ld %s", body, r.status, r.body);
    json_t *first = json_incref(r.json);
    test_resp_free(&r);
    const char *id = json_string_value(json_object_get(first, "id"));
    if (!id) return first;
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    json_t *st = NULL;
    for (;;) {
        r = call("GET", path, NULL);
        json_decref(st);
        st = json_incref(r.json);
        test_resp_free(&r);
        const char *s = json_string_value(json_object_get(st, "state"));
        if (!s || (strcmp(s, "queued") && strcmp(s, "running"))) break;
        nanosleep(&(struct timespec){0, 20000000}, NULL);
    }
    CHECKF(json_equal(json_object_get(first, "provenance"), json_object_get(st, "provenance")),
           "%s", "an ensemble's provenance changed while it ran");
    snprintf(path, sizeof path, "/v1/ensembles/%s/result", id);
    r = call("GET", path, NULL);
    CHECKF(r.status == 200, "result: %ld %s", r.status, r.body);
    *result = json_incref(r.json);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    r = call("DELETE", path, NULL);
    test_resp_free(&r);
    json_decref(first);
    return st;
}

/* An ensemble without a seed: its state and result carry the same provenance, and an ensemble
 * created from the provenance (spec with the seed set) gives the same result. */
static void check_ensemble(const char *model, const char *preset, const char *version)
{
    char body[256];
    snprintf(body, sizeof body,
             "{\"model\":\"%s\",\"preset\":\"%s\",\"cells\":300,\"times\":[0,0.2,0.4],\"K\":8}",
             model, preset);
    json_t *res1, *res2, *sent = json_loads(body, 0, NULL);
    json_t *st = run_ensemble(body, &res1);
    json_t *prov = json_object_get(st, "provenance");
    json_int_t seed = json_integer_value(json_object_get(st, "seed"));
    char what[64];
    snprintf(what, sizeof what, "%s ensemble", model);
    check_prov(what, prov, model, version, seed, sent);
    CHECKF(res1 && json_equal(json_object_get(res1, "provenance"), prov),
           "%s: the result's provenance is not the ensemble's", what);
    CHECK(res1 && json_integer_value(json_object_get(res1, "seed")) == seed);

    json_t *again = json_deep_copy(json_object_get(prov, "spec"));
    json_object_set(again, "seed", json_object_get(prov, "seed"));
    char *text = json_dumps(again, JSON_COMPACT);
    json_t *st2 = run_ensemble(text ? text : "{}", &res2);
    CHECKF(res1 && res2 &&
               json_equal(json_object_get(res1, "mean"), json_object_get(res2, "mean")) &&
               json_equal(json_object_get(res1, "se"), json_object_get(res2, "se")),
           "%s: the provenance did not reproduce the result", what);
    free(text);
    json_decref(again);
    json_decref(st);
    json_decref(st2);
    json_decref(res1);
    json_decref(res2);
    json_decref(sent);
}

/* A recorded session's series carries the session's provenance (create with "record", and
 * POST .../record). */
static void check_series(const char *model, const char *preset)
{
    char body[256];
    snprintf(body, sizeof body,
             "{\"model\":\"%s\",\"preset\":\"%s\",\"cells\":300,\"record\":[0,0.1]}", model,
             preset);
    test_resp r = call("POST", "/v1/sessions", body);
    CHECKF(r.status == 201, "create %s: %ld %s", body, r.status, r.body);
    json_t *prov = json_incref(json_object_get(r.json, "provenance"));
    char id[64], path[128];
    snprintf(id, sizeof id, "%s", r.json ? json_string_value(json_object_get(r.json, "id")) : "");
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s/series", id);
    r = call("GET", path, NULL);
    CHECKF(r.status == 200 && json_is_object(prov) &&
               json_equal(json_object_get(r.json, "provenance"), prov),
           "%s: the series does not carry the session's provenance (%ld)", model, r.status);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s/record", id);
    r = call("POST", path, "{\"times\":[0,0.2],\"K\":5}");
    CHECKF(r.status == 200 && json_equal(json_object_get(r.json, "provenance"), prov),
           "%s: POST .../record answers without the session's provenance (%ld)", model, r.status);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    r = call("DELETE", path, NULL);
    test_resp_free(&r);
    json_decref(prov);
}

/* Models whose histogram another seed changed (the check below can see a seed ignored). */
static int seed_sensitive;

static void check_model(const char *model, const char *preset, const char *version)
{
    /* no seed: the daemon picks one, and the provenance must carry it */
    char body[192];
    snprintf(body, sizeof body, "{\"model\":\"%s\",\"preset\":\"%s\",\"cells\":300}", model,
             preset);
    json_t *h1, *h2, *sent = json_loads(body, 0, NULL);
    json_t *s1 = run(body, &h1);
    json_t *prov = json_object_get(s1, "provenance");
    CHECKF(json_is_object(prov), "%s: no provenance", model);
    const char *pv = json_string_value(json_object_get(prov, "foamd_version"));
    CHECK(pv && strcmp(pv, version) == 0);
    const char *pm = json_string_value(json_object_get(prov, "model"));
    CHECK(pm && strcmp(pm, model) == 0);
    CHECK(json_string_value(json_object_get(prov, "model_version")));
    CHECK(json_integer_value(json_object_get(prov, "seed")) ==
          json_integer_value(json_object_get(s1, "seed")));
    json_t *spec = json_object_get(prov, "spec");
    CHECKF(json_equal(spec, sent), "%s: the spec is not the request as sent", model);
    char *canon = json_dumps(spec, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    char hex[65];
    sha256sum(canon ? canon : "", hex);
    const char *ph = json_string_value(json_object_get(prov, "spec_sha256"));
    CHECKF(ph && strcmp(ph, hex) == 0, "%s: spec_sha256 %s, sha256sum says %s", model,
           ph ? ph : "(none)", hex);
    free(canon);

    /* reproduce: the spec with the reported seed, stepped the same way */
    json_t *again = json_deep_copy(spec);
    json_object_set(again, "seed", json_object_get(prov, "seed"));
    char *text = json_dumps(again, JSON_COMPACT);
    json_t *s2 = run(text, &h2);
    CHECKF(h1 && json_equal(h1, h2), "%s: the provenance did not reproduce the histogram", model);
    CHECKF(json_equal(json_object_get(s1, "diagnostics"), json_object_get(s2, "diagnostics")),
           "%s: the reproduced session reports other diagnostics", model);
    /* a different spec hashes differently */
    const char *h_again =
        json_string_value(json_object_get(json_object_get(s2, "provenance"), "spec_sha256"));
    CHECK(h_again && ph && strcmp(h_again, ph) != 0);
    free(text);
    /* the control: another seed, the same steps (a stochastic model's histogram differs, so an
     * equal histogram above says the seed was used) */
    json_t *h3 = NULL;
    json_object_set_new(again, "seed",
                        json_integer((json_integer_value(json_object_get(prov, "seed")) + 1) %
                                     4294967295)); /* seeds are 0..4294967294 */
    text = json_dumps(again, JSON_COMPACT);
    json_decref(run(text, &h3));
    if (h1 && h3 && !json_equal(h1, h3)) seed_sensitive++;
    json_decref(h3);
    free(text);
    json_decref(again);
    json_decref(s1);
    json_decref(s2);
    json_decref(h1);
    json_decref(h2);
    json_decref(sent);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "foamd did not start\n");
        return 1;
    }
    test_resp h = call("GET", "/v1/health", NULL);
    const char *version = json_string_value(json_object_get(h.json, "version"));
    test_resp m = call("GET", "/v1/models", NULL);
    json_t *models = json_object_get(m.json, "models"), *x;
    size_t i;
    CHECK(version && json_array_size(models) >= 3);
    json_array_foreach(models, i, x)
    {
        const char *name = json_string_value(json_object_get(x, "name"));
        const char *preset = json_string_value(json_array_get(json_object_get(x, "presets"), 0));
        if (name && preset && version) {
            check_model(name, preset, version);
            check_ensemble(name, preset, version);
            check_series(name, preset);
        }
    }
    /* meanfield and network are stochastic: another seed changed their histograms */
    CHECKF(seed_sensitive >= 2, "another seed changed the histogram of %d models", seed_sensitive);
    test_resp_free(&m);
    test_resp_free(&h);
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
