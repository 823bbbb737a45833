/* test_problems.c -- the server's self-description against a real foamd: every problem slug
 * the server's sources send has its page at /v1/problems/<slug> (and so does every slug the
 * description lists), the table in server/problems.c has each slug once and exactly the
 * description's, unknown slugs are 404, /v1/openapi.yaml is the description the binary was
 * built from, and health names the library versions installed. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "test.h"

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0, k;
    char *s = malloc(cap + 1);
    while (s && (k = fread(s + n, 1, cap - n, f)) > 0) {
        n += k;
        if (n == cap) {
            char *t = realloc(s, 2 * cap + 1);
            if (!t) {
                free(s);
                s = NULL;
                break;
            }
            s = t;
            cap *= 2;
        }
    }
    fclose(f);
    if (s) s[n] = '\0';
    if (len) *len = n;
    return s;
}

/* GET the page of slug and check it is a page about it. */
static void check_page(const char *slug, const char *where)
{
    char path[160];
    snprintf(path, sizeof path, "/v1/problems/%s", slug);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0);
    CHECKF(r.status == 200, "%s: slug '%s' has no page (%ld)", where, slug, r.status);
    CHECKF(strncmp(r.ctype, "text/html", 9) == 0, "%s: page type '%s'", slug, r.ctype);
    CHECKF(r.body && strstr(r.body, path) && strstr(r.body, "What to do"),
           "page of %s does not name it or has no remedy", slug);
    test_resp_free(&r);
}

/* The slugs in the argument that starts at p (up to its comma or closing parenthesis): each
 * string literal there, so that a choice (cond ? "a" : "b") is read whole. */
static int check_literals(const char *file, const char *p)
{
    int found = 0;
    while (*p == ' ' || *p == '\n')
        p++;
    for (; *p && *p != ',' && *p != ')' && *p != ';'; p++) {
        if (*p != '"') continue;
        char slug[64];
        size_t n = strcspn(p + 1, "\"");
        if (n == 0 || n >= sizeof slug) return found;
        memcpy(slug, p + 1, n);
        slug[n] = '\0';
        check_page(slug, file);
        found++;
        p += n + 1;
    }
    return found;
}

/* Every slug the server's source src can send: the argument after a literal status in a call
 * problem(r, STATUS, slug, ...) (http_problem), refuse(pr, STATUS, slug, ...) (jsonmodel.c)
 * or fail(e, STATUS, slug, ...) (jsonensemble.c), and every "type = slug" of an error being
 * built (jsonensemble.c). */
static int scan_source(const char *file, const char *src)
{
    static const char *const calls[] = {"problem(", "refuse(", "fail("};
    int found = 0;
    for (size_t c = 0; c < sizeof calls / sizeof calls[0]; c++) {
        size_t len = strlen(calls[c]);
        for (const char *p = src; (p = strstr(p, calls[c])); p += len) {
            const char *q = p + len;
            while (*q == ' ' || *q == '\n')
                q++;
            while (*q && *q != ',' && *q != ')') /* the request (or error) argument */
                q++;
            if (*q != ',') continue;
            char *end;
            long status = strtol(q + 1, &end, 10);
            if (status < 400 || status > 599) continue; /* a declaration or a variable status */
            if (*end != ',') continue;
            found += check_literals(file, end + 1);
        }
    }
    for (const char *p = src; (p = strstr(p, "->type = ")); p += 9)
        found += check_literals(file, p + 9);
    return found;
}

static void test_source_slugs(void)
{
    DIR *d = opendir(FOAM_SOURCE_DIR "/server");
    CHECK(d != NULL);
    if (!d) return;
    int found = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        if (n < 3 || strcmp(e->d_name + n - 2, ".c") != 0) continue;
        char path[512];
        snprintf(path, sizeof path, "%s/server/%s", FOAM_SOURCE_DIR, e->d_name);
        char *src = slurp(path, NULL);
        CHECKF(src != NULL, "cannot read %s", path);
        if (src) found += scan_source(e->d_name, src);
        free(src);
    }
    closedir(d);
    /* the scan itself works: the server sends at least these many problems */
    CHECKF(found >= 30, "only %d problem calls found in server/*.c", found);
}

/* Every slug of the description's ProblemSlug enum ("        - slug" lines after it). */
static void test_described_slugs(void)
{
    char *y = slurp(OPENAPI_PATH, NULL);
    CHECK(y != NULL);
    const char *p = y ? strstr(y, "\n    ProblemSlug:") : NULL;
    p = p ? strstr(p, "enum:\n") : NULL;
    CHECK(p != NULL);
    int n = 0;
    if (p) p += 6;
    while (p && strncmp(p, "        - ", 10) == 0) {
        char slug[64];
        size_t k = strcspn(p + 10, "\n");
        snprintf(slug, sizeof slug, "%.*s", (int)k, p + 10);
        check_page(slug, "openapi.yaml");
        n++;
        p += 10 + k + 1;
    }
    CHECKF(n >= 15, "only %d slugs in ProblemSlug", n);
    free(y);
}

/* The one table (server/problems.c, a {"slug", STATUS, ... row per type) names each slug once,
 * and exactly the slugs the description's ProblemSlug lists. */
static void test_table(void)
{
    char *src = slurp(FOAM_SOURCE_DIR "/server/problems.c", NULL);
    char *y = slurp(OPENAPI_PATH, NULL);
    CHECK(src != NULL && y != NULL);
    const char *enum_at = y ? strstr(y, "\n    ProblemSlug:") : NULL;
    const char *enum_end = enum_at ? strstr(enum_at, "\n    Problem:") : NULL;
    CHECK(enum_at && enum_end);
    char seen[64][64];
    int n = 0;
    for (const char *p = src; p && (p = strstr(p, "\n    {\"")); p += 6) {
        size_t k = strcspn(p + 7, "\"");
        if (k == 0 || k >= sizeof seen[0] || n == 64) break;
        char slug[64];
        snprintf(slug, sizeof slug, "%.*s", (int)k, p + 7);
        for (int i = 0; i < n; i++)
            CHECKF(strcmp(seen[i], slug) != 0, "problems.c has two rows for '%s'", slug);
        snprintf(seen[n++], sizeof seen[0], "%s", slug);
        char item[80];
        snprintf(item, sizeof item, "\n        - %s\n", slug);
        const char *hit = enum_at ? strstr(enum_at, item) : NULL;
        CHECKF(hit && hit < enum_end, "problems.c's '%s' is not in the description's ProblemSlug",
               slug);
    }
    CHECKF(n >= 20, "only %d rows read from problems.c", n);
    free(src);
    free(y);
}

static void test_unknown_slug(void)
{
    const char *bad[] = {"/v1/problems/no-such-problem", "/v1/problems/%3Cscript%3E",
                         "/v1/problems/"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        test_resp r;
        CHECK(http_call(D.url, "GET", bad[i], NULL, NULL, &r) == 0);
        CHECKF(r.status == 404, "%s: %ld", bad[i], r.status);
        CHECKF(strcmp(r.ctype, "application/problem+json") == 0, "%s: %s", bad[i], r.ctype);
        CHECK(r.body && !strstr(r.body, "<script>"));
        test_resp_free(&r);
    }
}

static void test_openapi_served(void)
{
    size_t n = 0;
    char *file = slurp(OPENAPI_PATH, &n);
    test_resp r;
    CHECK(http_call(D.url, "GET", "/v1/openapi.yaml", NULL, NULL, &r) == 0);
    CHECK(r.status == 200 && strcmp(r.ctype, "application/yaml") == 0);
    CHECKF(file && r.len == n && memcmp(r.body, file, n) == 0,
           "served description (%zu bytes) differs from api/openapi.yaml (%zu bytes)", r.len, n);
    test_resp_free(&r);
    free(file);
}

/* The version pkg-config gives for the installed library pc ("" if it cannot say). */
static void installed_version(const char *pc, char *out, size_t cap)
{
    char cmd[96];
    snprintf(cmd, sizeof cmd, "pkg-config --modversion %s 2>/dev/null", pc);
    out[0] = '\0';
    FILE *p = popen(cmd, "r");
    if (!p) return;
    if (!fgets(out, (int)cap, p)) out[0] = '\0';
    out[strcspn(out, "\n")] = '\0';
    pclose(p);
}

/* Health names each library's version, and where pkg-config knows the installed one (the one
 * the daemon loads on this machine), it is that. */
static void test_health_versions(void)
{
    test_resp r;
    CHECK(http_call(D.url, "GET", "/v1/health", NULL, NULL, &r) == 0);
    json_t *v = json_object_get(r.json, "versions");
    const char *libs[] = {"gsl", "libmicrohttpd", "jansson"};
    for (size_t i = 0; i < 3; i++) {
        const char *s = json_string_value(json_object_get(v, libs[i]));
        CHECKF(s && s[0] >= '0' && s[0] <= '9' && strchr(s, '.'), "%s version '%s'", libs[i],
               s ? s : "(none)");
        char have[64];
        installed_version(libs[i], have, sizeof have);
        if (s && have[0])
            CHECKF(strcmp(s, have) == 0, "health says %s %s, pkg-config says %s", libs[i], s, have);
    }
    test_resp_free(&r);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "foamd did not start\n");
        return 1;
    }
    test_source_slugs();
    test_described_slugs();
    test_table();
    test_unknown_slug();
    test_openapi_served();
    test_health_versions();
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
