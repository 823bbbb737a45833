/* test_logs.c -- the request log with the real binary: one line per request on stderr, its
 * text and JSON forms field by field (address, user, method, escaped path, status, time),
 * the client address from X-Forwarded-For only when the peer is --trusted-proxy, the event
 * stream's X-Accel-Buffering header, and bad values of the new settings refused. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

static char logpath[] = "/tmp/foamd-log-XXXXXX";

static void start_logged(const char *const *args)
{
    int fd = mkstemp(logpath), saved = dup(2);
    CHECK(fd >= 0 && saved >= 0);
    dup2(fd, 2); /* the daemon inherits it */
    CHECK(daemon_start(&D, args, NULL) == 0);
    dup2(saved, 2);
    close(saved);
    close(fd);
}

/* The log's lines after the daemon stopped (every line written). */
static int log_lines(char lines[][1024], int cap)
{
    FILE *f = fopen(logpath, "r");
    int n = 0;
    while (f && n < cap && fgets(lines[n], 1024, f)) {
        lines[n][strcspn(lines[n], "\n")] = '\0';
        if (strncmp(lines[n], "foamd:", 6) != 0) n++; /* the daemon's own messages */
    }
    if (f) fclose(f);
    unlink(logpath);
    strcpy(logpath, "/tmp/foamd-log-XXXXXX");
    return n;
}

static long get(const char *path, const char *const *hdr)
{
    test_resp r;
    long st = http_call(D.url, "GET", path, NULL, hdr, &r) == 0 ? r.status : -1;
    test_resp_free(&r);
    return st;
}

/* The JSON line has these fields (and a time and a duration of the right form). */
static bool json_line_is(const char *line, const char *addr, const char *user, const char *method,
                         const char *path, long status)
{
    json_t *j = json_loads(line, 0, NULL);
    if (!j) return false;
    const char *t = jstr(j, "time");
    bool ok = strcmp(jstr(j, "addr"), addr) == 0 && strcmp(jstr(j, "user"), user) == 0 &&
              strcmp(jstr(j, "method"), method) == 0 && strcmp(jstr(j, "path"), path) == 0 &&
              jint(j, "status") == status && strlen(t) == 24 && t[4] == '-' && t[10] == 'T' &&
              t[19] == '.' && t[23] == 'Z' && json_is_real(json_object_get(j, "ms")) &&
              jnum(j, "ms") >= 0;
    json_decref(j);
    return ok;
}

/* Lines are written as requests end, which need not be the order they were sent in: each
 * expected line is looked for among those not matched yet. */
static bool used[16];

static void expect_json(char lines[][1024], int n, const char *addr, const char *user,
                        const char *method, const char *path, long status)
{
    for (int i = 0; i < n; i++)
        if (!used[i] && json_line_is(lines[i], addr, user, method, path, status)) {
            used[i] = true;
            return;
        }
    CHECKF(false, "no log line %s '%s' %s %s %ld", addr, user, method, path, status);
}

static void test_json(void)
{
    char tokens[] = "/tmp/foamd-tokens-XXXXXX", cmd[256];
    int fd = mkstemp(tokens);
    close(fd);
    unlink(tokens);
    snprintf(cmd, sizeof cmd, "%s --tokens %s token add lab 2>/dev/null", FOAMD_PATH, tokens);
    FILE *p = popen(cmd, "r");
    char token[80] = "";
    CHECK(p && fgets(token, sizeof token, p));
    if (p) pclose(p);
    token[strcspn(token, "\n")] = '\0';
    char h[128];
    snprintf(h, sizeof h, "Authorization: Bearer %s", token);
    const char *auth[] = {h, NULL};
    const char *xff[] = {"X-Forwarded-For: 203.0.113.9", NULL};

    const char *args[] = {"--quiet=off", "--log-format", "json", "--tokens", tokens, NULL};
    start_logged(args);
    CHECK(get("/v1/health", NULL) == 200);
    CHECK(get("/v1/sessions", auth) == 200);
    CHECK(get("/v1/sessions", NULL) == 401);
    CHECK(get("/v1/no%22such", auth) == 404);
    CHECK(get("/v1/health", xff) == 200); /* no --trusted-proxy: the header is ignored */
    CHECK(daemon_stop(&D) == 0);
    char lines[16][1024];
    int n = log_lines(lines, 16);
    CHECKF(n == 5, "%d lines", n);
    memset(used, 0, sizeof used);
    expect_json(lines, n, "127.0.0.1", "", "GET", "/v1/health", 200);
    expect_json(lines, n, "127.0.0.1", "lab", "GET", "/v1/sessions", 200);
    expect_json(lines, n, "127.0.0.1", "", "GET", "/v1/sessions", 401);
    expect_json(lines, n, "127.0.0.1", "", "GET", "/v1/no\\x22such", 404); /* before auth */
    expect_json(lines, n, "127.0.0.1", "", "GET", "/v1/health", 200);
    unlink(tokens);
}

/* "ADDR USER "METHOD PATH" STATUS MSms": the fields, the time a number with 3 decimals. */
static bool text_line_is(const char *line, const char *head, long status)
{
    size_t n = strlen(head);
    char tail[64];
    snprintf(tail, sizeof tail, " %ld ", status);
    const char *ms = strncmp(line, head, n) == 0 ? line + n : NULL;
    if (!ms || strncmp(ms, tail, strlen(tail)) != 0) return false;
    ms += strlen(tail);
    size_t d = strspn(ms, "0123456789");
    return d > 0 && ms[d] == '.' && strspn(ms + d + 1, "0123456789") == 3 &&
           strcmp(ms + d + 4, "ms") == 0;
}

static void expect_text(char lines[][1024], int n, const char *head, long status)
{
    for (int i = 0; i < n; i++)
        if (!used[i] && text_line_is(lines[i], head, status)) {
            used[i] = true;
            return;
        }
    CHECKF(false, "no log line '%s %ld N.NNNms'", head, status);
}

static void test_text_and_proxy(void)
{
    const char *args[] = {"--quiet=off", "--trusted-proxy", "127.0.0.1", NULL};
    start_logged(args);
    const char *two[] = {"X-Forwarded-For: 203.0.113.9, 198.51.100.7", NULL};
    const char *v6[] = {"X-Forwarded-For: 2001:db8::1", NULL};
    const char *junk[] = {"X-Forwarded-For: not-an-address", NULL};
    CHECK(get("/v1/health", two) == 200);
    CHECK(get("/v1/health", v6) == 200);
    CHECK(get("/v1/health", junk) == 200);
    CHECK(get("/v1/health", NULL) == 200);
    /* event streams tell nginx not to buffer them */
    char id[32], path[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"seed\":1}", id);
    snprintf(path, sizeof path, "/v1/sessions/%s/events", id);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200 && r.stream);
    CHECKF(strstr(r.headers, "X-Accel-Buffering: no") != NULL, "headers: %s", r.headers);
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
    char lines[16][1024];
    int n = log_lines(lines, 16);
    CHECKF(n == 6, "%d lines", n); /* and the stream's, when it ended */
    memset(used, 0, sizeof used);
    expect_text(lines, n, "198.51.100.7 - \"GET /v1/health\"", 200); /* the last hop */
    expect_text(lines, n, "2001:db8::1 - \"GET /v1/health\"", 200);
    expect_text(lines, n, "127.0.0.1 - \"GET /v1/health\"", 200); /* not an address */
    expect_text(lines, n, "127.0.0.1 - \"GET /v1/health\"", 200);
    expect_text(lines, n, "127.0.0.1 - \"POST /v1/sessions\"", 201);
}

static void test_refusals(void)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s --log-format xml 2>&1 | grep -q \"is not one of text|json\"",
             FOAMD_PATH);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s --trusted-proxy proxy.lab 2>&1 | grep -q \"not an IPv4\"",
             FOAMD_PATH);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s --quiet=maybe 2>&1 | grep -q \"is not on or off\"", FOAMD_PATH);
    CHECK(system(cmd) == 0);
}

int main(void)
{
    test_json();
    test_text_and_proxy();
    test_refusals();
    return TEST_DONE();
}
