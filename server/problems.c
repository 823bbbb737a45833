/* problems.c -- the table of problem types and their pages; see problems.h. A handler that
 * sends a new slug adds its row here; tests/api/test_problems.c fails while any slug the
 * server's sources send has no row (and so no page). */
#include "problems.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const problem_type types[] = {
    {"malformed-json", 400, "Malformed JSON",
     "The request body is not a JSON object: it does not parse, repeats a key, or holds a "
     "number JSON cannot carry.",
     "Send one JSON object, each key once (the detail names the position)."},
    {"bad-request", 400, "Bad request",
     "The request itself is unusable: a NUL byte or invalid percent-encoding in the path, or a "
     "malformed header.",
     "Fix the URL or header the detail names."},
    {"unauthorized", 401, "Unauthorized",
     "The daemon runs with --tokens and the request had no known bearer token.",
     "Send Authorization: Bearer TOKEN with a token from the daemon's tokens file "
     "(foamctl: --token or FOAMD_TOKEN)."},
    {"unknown-session", 404, "Unknown session",
     "No session with this id belongs to you: it never existed, was deleted, or another user "
     "owns it.",
     "List your sessions with GET /v1/sessions, or create one."},
    {"unknown-ensemble", 404, "Unknown ensemble",
     "No ensemble with this id belongs to you: it never existed, was deleted, or another user "
     "owns it.",
     "List your ensembles with GET /v1/ensembles, or start one with POST /v1/ensembles."},
    {"unknown-asset", 404, "Unknown dashboard asset",
     "No script or style of the dashboard has this name: asset names carry a content hash, so a "
     "name from another build of foamd is unknown here.",
     "Reload the page (GET /): it names this build's assets."},
    {"no-series", 404, "No series",
     "The session records no time series: it was created without \"record\" and none was "
     "asked for since.",
     "Ask for one with POST /v1/sessions/ID/record (or \"record\" at creation), then step."},
    {"invalid-parameter", 400, "Invalid query parameter",
     "A query parameter of the URL has a value the route does not accept (format must be json "
     "or csv).",
     "Fix the parameter the detail names, or send Accept: text/csv instead of ?format=csv."},
    {"invalid-plot", 422, "Invalid plot",
     "The plot or snapshot grid asks for something the recorded numbers do not hold: an "
     "unknown parameter or quantity, a side number outside the recorded 3..K, a time that was "
     "not recorded, or rupture counts the session cannot reach.",
     "Fix what the detail names: GET the series or result (JSON) to see what was recorded."},
    {"not-done", 409, "Not done", "The ensemble has not finished, so it has no result yet.",
     "Poll GET /v1/ensembles/ID until its state is done (or follow its events), then ask again."},
    {"not-found", 404, "Not found", "No route or resource has this path.",
     "See GET /v1/openapi.yaml for the paths foamd serves."},
    {"method-not-allowed", 405, "Method not allowed",
     "The path exists but does not accept this method.",
     "Use one of the methods in the Allow header."},
    {"session-busy", 409, "Session busy",
     "The session is running another step; one step at a time runs per session.",
     "Wait for the step to end (poll GET /v1/sessions/ID) or cancel it "
     "(POST /v1/sessions/ID/cancel), then retry."},
    {"no-geometry", 422, "No geometry",
     "The session keeps no vertex coordinates, so it has no picture.",
     "Create a network session with \"geometry\": true to use snapshot.svg."},
    {"no-cluster", 422, "No cluster",
     "The ensemble asked for \"where\": \"cluster\" but this daemon has no --cluster-launcher, "
     "so it runs ensembles on its own threads only.",
     "Leave out 'where' (or send \"local\"), or ask the operator to set cluster-launcher."},
    {"body-too-large", 413, "Body too large", "The request body exceeds --max-body-bytes.",
     "Send a smaller body, or start the daemon with a larger --max-body-bytes."},
    {"unsupported-media-type", 415, "Unsupported media type",
     "A request body was sent with a Content-Type other than application/json (this also "
     "keeps web pages from posting to a local daemon).",
     "Send Content-Type: application/json with the body."},
    {"misdirected-request", 421, "Misdirected request",
     "The Host header names an address this daemon does not serve; only loopback names are "
     "accepted unless --allow-host names more (this stops DNS rebinding).",
     "Use 127.0.0.1 or localhost, or start the daemon with --allow-host NAME."},
    {"invalid-field", 422, "Invalid field",
     "The JSON is well formed but a field is unknown, missing or of the wrong type.",
     "Fix the field the detail names; GET /v1/models lists each model's options."},
    {"out-of-range", 422, "Out of range", "A field's value is outside its allowed range.",
     "Use a value within the bounds the detail (or GET /v1/models) gives."},
    {"unknown-model", 422, "Unknown model", "The model named is not one this daemon offers.",
     "Choose a model listed by GET /v1/models."},
    {"unknown-preset", 422, "Unknown preset", "The model has no preset of this name.",
     "Choose a preset listed for the model by GET /v1/models."},
    {"limit-exceeded", 503, "Limit exceeded",
     "A limit of the daemon is reached: the session's size (--max-cells-MODEL, 422), your "
     "sessions (--max-sessions-per-user, 429), or all sessions, the memory budget, the steps "
     "running at once or the event streams open at once (503).",
     "Delete sessions you no longer need, ask for less, or wait for running steps to end; the "
     "detail names the limit."},
    {"out-of-memory", 503, "Out of memory",
     "The daemon could not allocate memory for this request; nothing was changed.",
     "Retry later, or ask for a smaller session."},
    {"storage-full", 503, "Storage full",
     "The daemon runs with --data-dir and its store is full (--data-max-bytes or the disk): the "
     "create, step or record could not be recorded, so nothing was changed and everything "
     "stored before is kept (a step the store cannot record is undone, its detail saying so). "
     "A delete is still recorded: the store holds room back for it (data-reserve-bytes).",
     "Delete sessions you no longer need, or ask the operator for room (free space on the disk "
     "or a larger --data-max-bytes); then retry."},
    {"storage-failed", 503, "Storage failed",
     "The daemon runs with --data-dir and could not record the create, step, record or delete "
     "in its store (an I/O error, or its files were removed or replaced under it): nothing was "
     "changed. The detail names the store's error.",
     "Retry later; if it persists, the operator checks the daemon's log and the store "
     "(foamd --check-data DIR)."},
    {"step-failed", 503, "Step failed",
     "The model could not perform the step; the session keeps its last consistent state.",
     "Read the session's diagnostics and operation.error; a smaller step or other solver "
     "options may help."},
    {"internal", 500, "Internal error", "A bug in foamd.",
     "Report it with the detail and the request that caused it."},
    {NULL, 0, NULL, NULL, NULL},
};

const problem_type *problem_find(const char *slug)
{
    for (const problem_type *t = types; t->slug; t++)
        if (strcmp(t->slug, slug) == 0) return t;
    return NULL;
}

enum MHD_Result h_problem_page(http_req *r)
{
    const problem_type *t = problem_find(r->args[0]);
    if (!t) return http_problem(r, 404, "not-found", "no problem type has this name");
    /* the table's texts hold no markup characters, so they go in unescaped */
    static const char fmt[] = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                              "<title>%s</title></head>\n<body><h1>%s</h1>\n"
                              "<p>Type <code>/v1/problems/%s</code>, usually HTTP %u.</p>\n"
                              "<h2>What it means</h2><p>%s</p>\n"
                              "<h2>What to do</h2><p>%s</p>\n</body></html>\n";
    int n = snprintf(NULL, 0, fmt, t->title, t->title, t->slug, t->status, t->meaning, t->remedy);
    char *page = n > 0 ? malloc((size_t)n + 1) : NULL;
    if (!page) return http_problem(r, 503, "out-of-memory", "could not render the page");
    snprintf(page, (size_t)n + 1, fmt, t->title, t->title, t->slug, t->status, t->meaning,
             t->remedy);
    return http_raw(r, 200, "text/html; charset=utf-8", page, (size_t)n);
}
