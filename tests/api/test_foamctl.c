/* test_foamctl.c -- runs the real foamctl against a real foamd: every command, --json output
 * parsed back, exit statuses, error messages, tokens, server down, progress bar, Ctrl-C. */
#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname */

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* ---- running foamctl ---- */

typedef struct ctl_run {
    int status; /* exit status, or 128 + signal */
    char *out, *err;
} ctl_run;

static char *ctl_slurp(FILE *f)
{
    fflush(f);
    long n = ftell(f);
    rewind(f);
    char *s = malloc(n > 0 ? (size_t)n + 1 : 1);
    if (!s) abort();
    size_t got = n > 0 ? fread(s, 1, (size_t)n, f) : 0;
    s[got] = '\0';
    return s;
}

/* Fork foamctl with args (NULL-terminated) and env changes ("NAME=VALUE" sets; the child
 * always starts without FOAMD_URL/FOAMD_TOKEN). stdout/stderr go to out_fd/err_fd. */
static pid_t ctl_spawn(const char *const *args, const char *const *env, int out_fd, int err_fd)
{
    const char *argv[64];
    int n = 0;
    argv[n++] = FOAMCTL_PATH;
    for (int i = 0; args[i] && n < 63; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    pid_t pid = fork();
    if (pid == 0) {
        unsetenv("FOAMD_URL");
        unsetenv("FOAMD_TOKEN");
        for (int i = 0; env && env[i]; i++)
            putenv((char *)env[i]);
        int null = open("/dev/null", O_RDONLY);
        dup2(null, 0);
        dup2(out_fd, 1);
        dup2(err_fd, 2);
        execv(FOAMCTL_PATH, (char *const *)argv);
        _exit(127);
    }
    return pid;
}

static int ctl_wait(pid_t pid)
{
    int st = 0;
    if (waitpid(pid, &st, 0) < 0) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static void ctl_runv(ctl_run *r, const char *const *env, const char *const *args)
{
    FILE *o = tmpfile(), *e = tmpfile();
    if (!o || !e) abort();
    r->status = ctl_wait(ctl_spawn(args, env, fileno(o), fileno(e)));
    r->out = ctl_slurp(o);
    r->err = ctl_slurp(e);
    fclose(o);
    fclose(e);
}

static void ctl_free(ctl_run *r)
{
    free(r->out);
    free(r->err);
    r->out = r->err = NULL;
}

#define CTL(r, ...) ctl_runv((r), NULL, (const char *const[]){__VA_ARGS__, NULL})
#define CTL_ENV(r, env, ...) ctl_runv((r), (env), (const char *const[]){__VA_ARGS__, NULL})

/* Parse r->out as one JSON document (NULL, and a failed check, if it isn't). */
static json_t *ctl_json(const ctl_run *r)
{
    json_error_t err;
    json_t *j = json_loads(r->out, 0, &err);
    CHECKF(j != NULL, "stdout is not JSON (%s): %.300s", err.text, r->out);
    return j;
}

static bool has(const char *s, const char *needle)
{
    return s && strstr(s, needle) != NULL;
}

/* No libcurl wording may leak into messages. */
static bool curl_jargon(const char *s)
{
    return has(s, "curl") || has(s, "CURLE") || has(s, "Couldn't") || has(s, "errno");
}

/* o's member k as a string, NULL when absent (the checks below tell absent from empty). */
static const char *jstr_or_null(const json_t *o, const char *k)
{
    return json_string_value(json_object_get(o, k));
}

/* Create a mean-field session through foamctl (-q) and return its ID (malloc'd). */
static char *make_session(const char *url, const char *cells, const char *seed)
{
    ctl_run r;
    CTL(&r, "--server", url, "create", "-q", "--cells", cells, "--seed", seed);
    CHECKF(r.status == 0, "create -q: %d %s", r.status, r.err);
    size_t n = strcspn(r.out, "\n");
    CHECKF(n > 0 && r.out[n] == '\n' && r.out[n + 1] == '\0', "create -q printed '%s'", r.out);
    r.out[n] = '\0';
    char *id = strdup(r.out);
    ctl_free(&r);
    return id;
}

/* ---- the tests ---- */

static void test_help(void)
{
    ctl_run r;
    CTL(&r, "help");
    CHECK(r.status == 0);
    const char *cmds[] = {"health", "presets", "create", "list",     "show",   "step",
                          "cancel", "hist",    "gel",    "snapshot", "delete", "run"};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        CHECKF(has(r.out, cmds[i]), "help lacks %s", cmds[i]);
    CHECK(has(r.out, "--server") && has(r.out, "--token") && has(r.out, "--json"));
    ctl_free(&r);

    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        CTL(&r, cmds[i], "--help");
        CHECKF(r.status == 0 && has(r.out, "Usage: foamctl") && has(r.out, cmds[i]),
               "%s --help: %d %s", cmds[i], r.status, r.out);
        ctl_free(&r);
    }
    CTL(&r, "step", "--help");
    CHECK(has(r.out, "--until-time") && has(r.out, "Ctrl-C"));
    ctl_free(&r);
    CTL(&r, "help", "run");
    CHECK(r.status == 0 && has(r.out, "--times") && has(r.out, "--normalized") &&
          has(r.out, "--csv"));
    ctl_free(&r);

    CTL(&r, "--version");
    CHECK(r.status == 0 && has(r.out, "foamctl "));
    ctl_free(&r);

    /* usage errors: exit 2, message on stderr, nothing on stdout */
    const char *const bad[][4] = {
        {"bogus", NULL},
        {"help", "bogus", NULL},
        {"show", NULL},
        {"show", "a", "b", NULL},
        {"show", "--frobnicate", "x", NULL},
        {"step", "x", NULL},
        {"step", "x", "10", "--until-time"},
        {"step", "x", "ten", NULL},
        {"step", "x", "--until-time", "-1"},
        {"snapshot", "x", NULL},
        {"health", "extra", NULL},
        {"--server", NULL},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *args[6] = {0};
        for (int k = 0; k < 4 && bad[i][k]; k++)
            args[k] = bad[i][k];
        ctl_runv(&r, NULL, args);
        CHECKF(r.status == 2 && r.out[0] == '\0' && r.err[0] != '\0', "case %zu (%s): %d '%s' '%s'",
               i, bad[i][0], r.status, r.out, r.err);
        ctl_free(&r);
    }
    CTL(&r, "step", "x", "10", "--until-time", "1");
    CHECK(r.status == 2 && has(r.err, "exactly one"));
    ctl_free(&r);
    ctl_runv(&r, NULL, (const char *const[]){NULL});
    CHECK(r.status == 2 && has(r.err, "Usage"));
    ctl_free(&r);
    CTL(&r, "bogus");
    CHECK(has(r.err, "unknown command 'bogus'"));
    ctl_free(&r);
    CTL(&r, "--frobnicate", "health");
    CHECK(r.status == 2 && has(r.err, "unknown option '--frobnicate'"));
    ctl_free(&r);
    CTL(&r, "--server", "ftp://example.org", "health");
    CHECK(r.status == 2 && has(r.err, "invalid server URL"));
    ctl_free(&r);
}

static void test_health_presets(const char *url)
{
    ctl_run r;
    CTL(&r, "--server", url, "health");
    CHECKF(r.status == 0 && has(r.out, "ok") && has(r.out, url), "%d %s %s", r.status, r.out,
           r.err);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "health");
    json_t *j = ctl_json(&r);
    CHECK(r.status == 0 && jstr_or_null(j, "status") &&
          strcmp(jstr_or_null(j, "status"), "ok") == 0);
    CHECK(jstr_or_null(j, "version") != NULL);
    json_decref(j);
    ctl_free(&r);
    /* global options after the command work too */
    CTL(&r, "health", "--json", "--server", url);
    j = ctl_json(&r);
    CHECK(r.status == 0 && jstr_or_null(j, "status"));
    json_decref(j);
    ctl_free(&r);
    /* a trailing '/' on the URL is fine */
    char slash[80];
    snprintf(slash, sizeof slash, "%s/", url);
    CTL(&r, "--server", slash, "health");
    CHECK(r.status == 0);
    ctl_free(&r);
    /* FOAMD_URL from the environment */
    char env[128];
    snprintf(env, sizeof env, "FOAMD_URL=%s", url);
    CTL_ENV(&r, ((const char *const[]){env, NULL}), "health");
    CHECKF(r.status == 0 && has(r.out, url), "%d %s", r.status, r.err);
    ctl_free(&r);

    CTL(&r, "--server", url, "presets");
    CHECK(r.status == 0 && has(r.out, "meanfield") && has(r.out, "hex") && has(r.out, "custom"));
    CHECK(has(r.out, "--histogram"));
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "presets");
    j = ctl_json(&r);
    const json_t *models = json_object_get(j, "models");
    CHECK(json_array_size(models) >= 1);
    bool mf = false;
    for (size_t i = 0; i < json_array_size(models); i++) {
        const char *n = jstr_or_null(json_array_get(models, i), "name");
        mf |= n && strcmp(n, "meanfield") == 0;
    }
    CHECK(mf);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "presets", "meanfield");
    CHECK(r.status == 0 && has(r.out, "meanfield"));
    ctl_free(&r);
    CTL(&r, "--server", url, "presets", "nosuchmodel");
    CHECK(r.status == 2 && has(r.err, "unknown model"));
    ctl_free(&r);
}

static void test_create_show_list(const char *url)
{
    ctl_run r;
    CTL(&r, "--server", url, "--json", "create", "--cells", "1000", "--seed", "7");
    json_t *j = ctl_json(&r);
    CHECKF(r.status == 0, "%s", r.err);
    CHECK(jstr_or_null(j, "id") && strcmp(jstr_or_null(j, "model"), "meanfield") == 0);
    CHECK(jstr_or_null(j, "preset") &&
          strcmp(jstr_or_null(j, "preset"), "hex") == 0); /* the first preset */
    CHECK(jnum(j, "initial_cells") == 1000 && jnum(j, "cells") == 1000 && jnum(j, "seed") == 7);
    char *id = strdup(jstr_or_null(j, "id"));
    json_decref(j);
    ctl_free(&r);

    /* human create: names the session and prints its state */
    CTL(&r, "--server", url, "create", "meanfield", "hex", "--cells=500", "--seed=1");
    CHECK(r.status == 0 && has(r.out, "created session ") && has(r.out, "initial cells"));
    ctl_free(&r);

    /* custom preset with a histogram, as side:count pairs and as JSON */
    CTL(&r, "--server", url, "--json", "create", "meanfield", "custom", "--histogram",
        "5:10,6:80,7:10");
    j = ctl_json(&r);
    CHECKF(r.status == 0, "%s", r.err);
    CHECK(jnum(j, "initial_cells") == 100);
    const json_t *h = json_object_get(json_object_get(j, "options"), "histogram");
    CHECK(jnum(h, "6") == 80 && jnum(h, "5") == 10);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "create", "--preset", "custom", "--histogram={\"6\":12}");
    j = ctl_json(&r);
    CHECK(r.status == 0 && jnum(j, "initial_cells") == 12);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "create", "--preset", "custom", "--set",
        "histogram={\"6\":3}");
    j = ctl_json(&r);
    CHECK(r.status == 0 && jnum(j, "initial_cells") == 3);
    json_decref(j);
    ctl_free(&r);

    /* client-side usage errors */
    const char *const bad[][6] = {
        {"create", "--cells", "abc", NULL},
        {"create", "--cells", "0", NULL},
        {"create", "--seed", "-3", NULL},
        {"create", "--cells", NULL},
        {"create", "--frobnicate", "1", NULL},
        {"create", "meanfield", "custom", "--histogram", "5:x", NULL},
        {"create", "nosuchmodel", "--cells", "10", NULL},
        {"create", "a", "b", "c", NULL},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *args[9] = {"--server", url};
        for (int k = 0; k < 6 && bad[i][k]; k++)
            args[2 + k] = bad[i][k];
        ctl_runv(&r, NULL, args);
        CHECKF(r.status == 2 && r.err[0] && r.out[0] == '\0', "create case %zu: %d %s", i, r.status,
               r.err);
        ctl_free(&r);
    }
    CTL(&r, "--server", url, "create", "--frobnicate", "1");
    CHECK(has(r.err, "unknown option '--frobnicate'") && has(r.err, "--histogram"));
    ctl_free(&r);
    /* server-side rejections: exit 1 with the problem detail */
    CTL(&r, "--server", url, "create", "meanfield", "custom");
    CHECKF(r.status == 1 && has(r.err, "histogram") && has(r.err, "HTTP 4"), "%d %s", r.status,
           r.err);
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "meanfield", "nosuchpreset");
    CHECKF(r.status == 1 && has(r.err, "preset"), "%d %s", r.status, r.err);
    ctl_free(&r);

    /* show */
    CTL(&r, "--server", url, "--json", "show", id);
    j = ctl_json(&r);
    CHECK(r.status == 0 && jstr_or_null(j, "id") && strcmp(jstr_or_null(j, "id"), id) == 0);
    CHECK(jnum(j, "ruptures") == 0 && json_is_object(json_object_get(j, "diagnostics")));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "show", id);
    CHECK(r.status == 0 && has(r.out, id) && has(r.out, "initial cells") && has(r.out, "1000"));
    CHECK(has(r.out, "operation") && has(r.out, "none"));
    ctl_free(&r);
    CTL(&r, "--server", url, "show", "nosuchsession");
    CHECKF(r.status == 1 && has(r.err, "nosuchsession") && has(r.err, "404") && r.out[0] == '\0',
           "%d %s", r.status, r.err);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "show", "nosuchsession"); /* errors never go to stdout */
    CHECK(r.status == 1 && r.out[0] == '\0' && has(r.err, "404"));
    ctl_free(&r);
    CTL(&r, "--server", url, "show", "../health"); /* IDs are one path segment */
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);

    /* list */
    CTL(&r, "--server", url, "--json", "list");
    j = ctl_json(&r);
    const json_t *arr = json_object_get(j, "sessions");
    bool found = false;
    for (size_t i = 0; i < json_array_size(arr); i++)
        found |= strcmp(jstr_or_null(json_array_get(arr, i), "id"), id) == 0;
    CHECK(r.status == 0 && found && json_array_size(arr) >= 5);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "list");
    CHECK(r.status == 0 && has(r.out, "ID") && has(r.out, "MODEL") && has(r.out, id));
    ctl_free(&r);

    /* delete */
    CTL(&r, "--server", url, "delete", id);
    CHECK(r.status == 0 && has(r.out, "deleted session") && has(r.out, id));
    ctl_free(&r);
    CTL(&r, "--server", url, "show", id);
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);
    CTL(&r, "--server", url, "delete", id);
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);
    free(id);
    id = make_session(url, "10", "1");
    CTL(&r, "--server", url, "--json", "delete", id); /* 204: nothing to print */
    CHECK(r.status == 0 && r.out[0] == '\0' && r.err[0] == '\0');
    ctl_free(&r);
    CTL(&r, "--server", url, "show", id);
    CHECK(r.status == 1);
    ctl_free(&r);
    free(id);
}

static void test_step_hist_gel(const char *url)
{
    char *id = make_session(url, "1000", "11");
    ctl_run r;
    CTL(&r, "--server", url, "--json", "step", id, "100");
    json_t *j = ctl_json(&r);
    CHECKF(r.status == 0, "%s", r.err);
    CHECK(jnum(j, "performed") == 100 && jnum(j, "ruptures") == 100 && jnum(j, "cells") == 900);
    CHECK(jstr_or_null(j, "stop") && strcmp(jstr_or_null(j, "stop"), "done") == 0);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "step", id, "--until-time", "0.25");
    CHECKF(r.status == 0 && has(r.out, "150 ruptures") && has(r.out, "t=0.25"), "%s %s", r.out,
           r.err);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "step", id, "--time", "0.1");
    j = ctl_json(&r);
    CHECK(r.status == 0 && fabs(jnum(j, "time") - 0.35) < 1e-9 && jnum(j, "ruptures") == 350);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "step", "nosuchsession", "10");
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);

    /* hist: counts add up to cells; fractions = count / cells */
    CTL(&r, "--server", url, "--json", "hist", id);
    j = ctl_json(&r);
    const json_t *counts = json_object_get(j, "counts"), *fr = json_object_get(j, "fractions");
    double sum = 0;
    const char *k;
    const json_t *v;
    json_object_foreach((json_t *)counts, k, v) sum += json_number_value(v);
    CHECK(r.status == 0 && sum == 650 && jnum(j, "cells") == 650);
    CHECK_NEAR(jnum(fr, "6"), jnum(counts, "6") / 650, 1e-12);
    char line[64];
    snprintf(line, sizeof line, "%.0f", jnum(counts, "6"));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "hist", id);
    CHECK(r.status == 0 && has(r.out, "SIDES") && has(r.out, "FRACTION") && has(r.out, line));
    CHECK(has(r.out, "650 cells of 1000"));
    ctl_free(&r);
    CTL(&r, "--server", url, "hist", "nosuchsession");
    CHECK(r.status == 1);
    ctl_free(&r);

    /* gel */
    CTL(&r, "--server", url, "--json", "gel", id);
    j = ctl_json(&r);
    double g = jnum(j, "gel_fraction");
    CHECK(r.status == 0 && g > 0 && g <= 1 && jnum(j, "ruptures") == 350 &&
          jnum(j, "max_sides") >= 6);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "gel", id);
    CHECK(r.status == 0 && has(r.out, "gel fraction") && has(r.out, "max sides"));
    ctl_free(&r);
    CTL(&r, "--server", url, "gel", "nosuchsession");
    CHECK(r.status == 1);
    ctl_free(&r);

    /* cancel with nothing running */
    CTL(&r, "--server", url, "--json", "cancel", id);
    j = ctl_json(&r);
    CHECK(r.status == 0 && json_is_false(json_object_get(j, "cancelled")));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "cancel", id);
    CHECK(r.status == 0 && has(r.out, "no step was running"));
    ctl_free(&r);
    CTL(&r, "--server", url, "cancel", "nosuchsession");
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);

    /* snapshot: mean-field sessions have no picture (a server error), file not created */
    char svg[] = "/tmp/foamctl_test_XXXXXX";
    int fd = mkstemp(svg);
    close(fd);
    unlink(svg);
    CTL(&r, "--server", url, "snapshot", id, "-o", svg);
    CHECK(r.status == 1 && r.err[0] && access(svg, F_OK) != 0);
    ctl_free(&r);
    CTL(&r, "--server", url, "snapshot", "nosuchsession", "-o", svg);
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);

    /* a model with geometry, when this server has one: the SVG lands in the file */
    CTL(&r, "--server", url, "--json", "presets");
    j = ctl_json(&r);
    const json_t *models = json_object_get(j, "models");
    for (size_t i = 0; i < json_array_size(models); i++) {
        const json_t *m = json_array_get(models, i);
        const json_t *opts = json_object_get(m, "options");
        bool geo = false;
        for (size_t o = 0; o < json_array_size(opts); o++)
            geo |= strcmp(jstr_or_null(json_array_get(opts, o), "name"), "geometry") == 0;
        if (!geo) continue;
        ctl_run c;
        CTL(&c, "--server", url, "create", "-q", jstr_or_null(m, "name"), "--cells", "64", "--seed",
            "2", "--geometry");
        CHECKF(c.status == 0, "create %s --geometry: %s", jstr_or_null(m, "name"), c.err);
        c.out[strcspn(c.out, "\n")] = '\0';
        ctl_run s;
        CTL(&s, "--server", url, "snapshot", c.out, "-o", svg);
        CHECKF(s.status == 0 && has(s.out, "wrote"), "%s", s.err);
        FILE *f = fopen(svg, "r");
        char head[256] = "";
        if (f) {
            size_t n = fread(head, 1, sizeof head - 1, f);
            head[n] = '\0';
            fclose(f);
        }
        CHECKF(has(head, "<svg"), "snapshot file starts '%.60s'", head);
        printf("snapshot checked with model %s\n", jstr_or_null(m, "name"));
        ctl_free(&s);
        CTL(&s, "--server", url, "snapshot", c.out, "-o", "-"); /* to stdout */
        CHECK(s.status == 0 && strncmp(s.out, head, strlen(head)) == 0);
        ctl_free(&s);
        unlink(svg);
        ctl_free(&s);
        ctl_free(&c);
    }
    json_decref(j);
    ctl_free(&r);
    free(id);
}

/* Model options typed from the server's schema (string choices, booleans). */
static void test_model_options(const char *url)
{
    ctl_run r;
    CTL(&r, "--server", url, "presets", "network");
    bool have = r.status == 0;
    ctl_free(&r);
    if (!have) {
        printf("no network model on this server: typed options not checked\n");
        return;
    }
    CTL(&r, "--server", url, "--json", "create", "network", "--cells", "50", "--seed", "1",
        "--domain", "torus", "--geometry");
    json_t *j = ctl_json(&r);
    const json_t *o = json_object_get(j, "options");
    CHECKF(r.status == 0, "%s", r.err);
    CHECK(jstr_or_null(o, "domain") && strcmp(jstr_or_null(o, "domain"), "torus") == 0);
    CHECK(json_is_true(json_object_get(o, "geometry")));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "create", "network", "--cells", "50", "--domain=square",
        "--no-geometry");
    j = ctl_json(&r);
    o = json_object_get(j, "options");
    CHECK(r.status == 0 && json_is_false(json_object_get(o, "geometry")));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "create", "network", "--cells", "50", "--geometry=false");
    j = ctl_json(&r);
    CHECK(r.status == 0 &&
          json_is_false(json_object_get(json_object_get(j, "options"), "geometry")));
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "network", "--domain", "hexagon");
    CHECK(r.status == 2 && has(r.err, "square") && has(r.err, "torus"));
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "network", "--geometry", "maybe");
    CHECK(r.status == 2 && has(r.err, "true or false"));
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "network", "--domain");
    CHECK(r.status == 2 && has(r.err, "needs a value"));
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "network", "--no-domain");
    CHECK(r.status == 2);
    ctl_free(&r);
    CTL(&r, "--server", url, "create", "network", "--histogram", "6:5"); /* meanfield's, not its */
    CHECK(r.status == 2 && has(r.err, "unknown option '--histogram'") && has(r.err, "--domain"));
    ctl_free(&r);
}

/* A step waits by default; --no-wait starts an operation (202) that 'show' polls. */
static void test_async_step(void)
{
    test_daemon d;
    const char *const args[] = {"--chunk-ruptures", "500", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    if (!d.pid) return;
    char *a = make_session(d.url, "100000", "5"), *b = make_session(d.url, "100000", "5");
    ctl_run r;
    CTL(&r, "--server", d.url, "--json", "step", a, "20000");
    json_t *j = ctl_json(&r);
    const json_t *op = json_object_get(j, "operation");
    CHECKF(r.status == 0 && jnum(j, "ruptures") == 20000, "%d %s", r.status, r.err);
    CHECK(jstr_or_null(op, "state") && strcmp(jstr_or_null(op, "state"), "done") == 0);
    CHECK(r.err[0] == '\0'); /* stderr is not a terminal: no progress output */
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", d.url, "step", a, "--until-time", "0.5");
    CHECKF(r.status == 0 && has(r.out, "30000 ruptures") && has(r.out, "t=0.5"), "%s %s", r.out,
           r.err);
    ctl_free(&r);
    /* same seed, same ruptures through the synchronous path of another server: same foam */
    CTL(&r, "--server", d.url, "--json", "step", b, "--no-wait", "50000");
    j = ctl_json(&r);
    CHECK(r.status == 0 && json_is_object(json_object_get(j, "operation")));
    json_decref(j);
    ctl_free(&r);
    for (int i = 0; i < 200; i++) { /* poll with show until done */
        CTL(&r, "--server", d.url, "--json", "show", b);
        j = ctl_json(&r);
        const char *st = jstr_or_null(json_object_get(j, "operation"), "state");
        bool running = st && strcmp(st, "running") == 0;
        json_decref(j);
        ctl_free(&r);
        if (!running) break;
        struct timespec ts = {0, 20000000};
        nanosleep(&ts, NULL);
    }
    ctl_run ha, hb;
    CTL(&ha, "--server", d.url, "--json", "hist", a);
    CTL(&hb, "--server", d.url, "--json", "hist", b);
    json_t *ja = ctl_json(&ha), *jb = ctl_json(&hb);
    CHECK(jnum(ja, "ruptures") == 50000 && jnum(jb, "ruptures") == 50000);
    CHECK(json_equal(json_object_get(ja, "counts"), json_object_get(jb, "counts")));
    json_decref(ja);
    json_decref(jb);
    ctl_free(&ha);
    ctl_free(&hb);
    free(a);
    free(b);
    CHECK(daemon_stop(&d) == 0);
}

/* Parse run --csv output into rows of 9 numbers; returns the row count (header checked). */
static size_t parse_csv(const char *s, const char *prefix, double rows[][9], size_t cap)
{
    char head[128];
    snprintf(head, sizeof head, "t,cells,gel,%s3,%s4,%s5,%s6,%s7,%s8\n", prefix, prefix, prefix,
             prefix, prefix, prefix);
    CHECKF(strncmp(s, head, strlen(head)) == 0, "csv header: %.80s", s);
    if (strncmp(s, head, strlen(head)) != 0) return 0;
    const char *p = s + strlen(head);
    size_t n = 0;
    while (*p && n < cap) {
        for (int k = 0; k < 9; k++) {
            char *end;
            rows[n][k] = strtod(p, &end);
            CHECK(end != p && *end == (k < 8 ? ',' : '\n'));
            p = *end ? end + 1 : end;
        }
        n++;
    }
    return n;
}

static void test_run(const char *url)
{
    ctl_run r;
    CTL(&r, "--server", url, "--json", "list");
    json_t *j = ctl_json(&r);
    size_t before = json_array_size(json_object_get(j, "sessions"));
    json_decref(j);
    ctl_free(&r);

    CTL(&r, "--server", url, "run", "--cells", "2000", "--seed", "3", "--times", "0,0.1,...,0.4",
        "--csv");
    CHECKF(r.status == 0, "%s", r.err);
    double u[8][9];
    size_t n = parse_csv(r.out, "u", u, 8);
    CHECK(n == 5);
    for (size_t i = 0; i < n; i++) {
        CHECK_NEAR(u[i][0], 0.1 * (double)i, 1e-4);
        CHECK_NEAR(u[i][1], 2000 - 200 * (double)i, 1);
        CHECK(u[i][2] > 0 && u[i][2] <= 1);
        double sum = 0;
        for (int k = 3; k < 9; k++)
            sum += u[i][k];
        CHECK(sum <= u[i][1] / 2000 + 1e-6); /* sub-probabilities: at most cells/N in all */
    }
    CHECK(u[0][6] == 1.0 && u[0][3] == 0); /* hex start: all hexagons */
    ctl_free(&r);

    /* --normalized: p_n = u_n * N / cells */
    CTL(&r, "--server", url, "run", "--cells", "2000", "--seed", "3", "--times=0,0.1,...,0.4",
        "--csv", "--normalized");
    double p[8][9];
    CHECK(r.status == 0 && parse_csv(r.out, "p", p, 8) == 5);
    for (size_t i = 0; i < 5; i++)
        for (int k = 3; k < 9; k++)
            CHECK_NEAR(p[i][k], u[i][k] * 2000 / u[i][1], 2e-6);
    ctl_free(&r);

    /* the table agrees with the same session driven by hand */
    char *id = make_session(url, "2000", "3");
    CTL(&r, "--server", url, "step", id, "--until-time", "0.4");
    CHECK(r.status == 0);
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "hist", id);
    j = ctl_json(&r);
    const json_t *counts = json_object_get(j, "counts");
    for (int k = 3; k <= 8; k++) {
        char key[16];
        snprintf(key, sizeof key, "%d", k);
        CHECK_NEAR(u[4][k], jnum(counts, key) / 2000, 1e-6);
    }
    json_decref(j);
    ctl_free(&r);

    /* human table: header and one aligned row per time */
    CTL(&r, "--server", url, "run", "--cells", "1000", "--times", "0,0.5");
    CHECK(r.status == 0 && has(r.out, "u3") && has(r.out, "u8") && has(r.out, "gel"));
    int lines = 0;
    for (const char *q = r.out; *q; q++)
        lines += *q == '\n';
    CHECK(lines == 3);
    ctl_free(&r);

    /* --json: the server's histogram and gel answers per row */
    CTL(&r, "--server", url, "--json", "run", "--cells", "1000", "--times", "0.1,0.2");
    j = ctl_json(&r);
    const json_t *rows = json_object_get(j, "rows");
    CHECK(r.status == 0 && json_array_size(rows) == 2 && jstr_or_null(j, "session"));
    CHECK(jnum(json_object_get(json_array_get(rows, 1), "histogram"), "ruptures") == 200);
    CHECK(json_is_number(
        json_object_get(json_object_get(json_array_get(rows, 0), "gel"), "gel_fraction")));
    json_decref(j);
    ctl_free(&r);

    /* runs delete their session, unless --keep */
    CTL(&r, "--server", url, "--json", "list");
    j = ctl_json(&r);
    CHECK(json_array_size(json_object_get(j, "sessions")) == before + 1); /* + id above */
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "run", "--cells", "100", "--times", "0.1", "--keep");
    CHECK(r.status == 0 && has(r.err, "kept session"));
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "list");
    j = ctl_json(&r);
    CHECK(json_array_size(json_object_get(j, "sessions")) == before + 2);
    json_decref(j);
    ctl_free(&r);

    /* --session: tabulate an existing session from where it is */
    CTL(&r, "--server", url, "run", "--session", id, "--times", "0.4,0.45", "--csv");
    double e[4][9];
    CHECK(r.status == 0 && parse_csv(r.out, "u", e, 4) == 2);
    CHECK_NEAR(e[0][3], u[4][3], 1e-9);
    CHECK_NEAR(e[1][0], 0.45, 1e-4);
    ctl_free(&r);
    CTL(&r, "--server", url, "show", id); /* not deleted */
    CHECK(r.status == 0);
    ctl_free(&r);

    /* bad arguments */
    const char *const bad[] = {"0.5,0.1", "abc", "0,...,1", "0,0.1,...", "", "1,,2", "-1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CTL(&r, "--server", url, "run", "--times", bad[i]);
        CHECKF(r.status == 2 && has(r.err, "--times"), "times '%s': %d", bad[i], r.status);
        ctl_free(&r);
    }
    CTL(&r, "--server", url, "run", "--times");
    CHECK(r.status == 2);
    ctl_free(&r);
    CTL(&r, "--server", url, "run", "--csv=yes");
    CHECK(r.status == 2);
    ctl_free(&r);
    CTL(&r, "--server", url, "run", "--session", "nosuchsession");
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);
    CTL(&r, "--server", url, "run", "meanfield", "custom");
    CHECK(r.status == 1 && has(r.err, "histogram"));
    ctl_free(&r);
    free(id);
}

static void test_server_down(void)
{
    test_daemon d;
    CHECK(daemon_start(&d, NULL, NULL) == 0);
    char url[64];
    snprintf(url, sizeof url, "%s", d.url);
    CHECK(daemon_stop(&d) == 0);
    const char *const cmds[][3] = {
        {"health"}, {"list"}, {"show", "x"}, {"step", "x", "5"}, {"run", "--cells", "10"},
        {"create"}};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        const char *args[6] = {"--server", url};
        for (int k = 0; k < 3 && cmds[i][k]; k++)
            args[2 + k] = cmds[i][k];
        ctl_run r;
        ctl_runv(&r, NULL, args);
        CHECKF(r.status == 3 && has(r.err, "cannot reach the foamd server") && has(r.err, url),
               "%s: %d %s", cmds[i][0], r.status, r.err);
        CHECK(has(r.err, "connection refused") && !curl_jargon(r.err) && r.out[0] == '\0');
        ctl_free(&r);
    }
    ctl_run r;
    CTL(&r, "--server", "http://nosuchhost.invalid:8080", "health");
    CHECK(r.status == 3 && has(r.err, "unknown host") && !curl_jargon(r.err));
    ctl_free(&r);
    /* the default server when nothing is set (port 8080 is assumed free on a test box; the
     * message must name it whatever the outcome) */
    CTL(&r, "list");
    CHECK(r.status != 2);
    if (r.status == 3) CHECK(has(r.err, "http://127.0.0.1:8080"));
    ctl_free(&r);
}

static void test_tokens(void)
{
    char path[] = "/tmp/foamctl_tokens_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0) return;
    const char text[] = "# test tokens\nsecret-a alice\nsecret-b bob\n";
    CHECK(write(fd, text, sizeof text - 1) == (ssize_t)(sizeof text - 1));
    close(fd);
    chmod(path, 0600);
    test_daemon d;
    const char *const args[] = {"--tokens", path, NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    if (!d.pid) {
        unlink(path);
        return;
    }
    ctl_run r;
    CTL(&r, "--server", d.url, "list");
    CHECKF(r.status == 1 && has(r.err, "401") && has(r.err, "--token") && has(r.err, "FOAMD_TOKEN"),
           "%d %s", r.status, r.err);
    ctl_free(&r);
    CTL(&r, "--server", d.url, "--token", "wrong", "list");
    CHECK(r.status == 1 && has(r.err, "401"));
    ctl_free(&r);
    CTL(&r, "--server", d.url, "--token", "secret-a", "--json", "create", "--cells", "10");
    json_t *j = ctl_json(&r);
    CHECK(r.status == 0 && jstr_or_null(j, "id"));
    char *id = strdup(jstr_or_null(j, "id") ? jstr_or_null(j, "id") : "");
    json_decref(j);
    ctl_free(&r);
    /* FOAMD_TOKEN from the environment; alice sees her session, bob doesn't */
    CTL_ENV(&r, ((const char *const[]){"FOAMD_TOKEN=secret-a", NULL}), "--server", d.url, "show",
            id);
    CHECKF(r.status == 0 && has(r.out, id), "%d %s", r.status, r.err);
    ctl_free(&r);
    CTL_ENV(&r, ((const char *const[]){"FOAMD_TOKEN=secret-b", NULL}), "--server", d.url, "show",
            id);
    CHECK(r.status == 1 && has(r.err, "404"));
    ctl_free(&r);
    /* --token beats the environment */
    CTL_ENV(&r, ((const char *const[]){"FOAMD_TOKEN=secret-b", NULL}), "--server", d.url, "--token",
            "secret-a", "show", id);
    CHECK(r.status == 0);
    ctl_free(&r);
    CTL(&r, "--server", d.url, "--token", "bad\ntoken", "list");
    CHECK(r.status == 2);
    ctl_free(&r);
    free(id);
    CHECK(daemon_stop(&d) == 0);
    unlink(path);
}

/* Wait (up to 60 s) until a session of the server is running a step: the one at path, or
 * any session if path is NULL. Signals sent after this always meet a running step. */
static bool wait_running(const char *url, const char *path)
{
    for (int i = 0; i < 6000; i++) {
        test_resp resp;
        bool running = false;
        if (http_call(url, "GET", path ? path : "/v1/sessions", NULL, NULL, &resp) == 0 &&
            resp.json) {
            json_t *v = path ? NULL : json_object_get(resp.json, "sessions");
            size_t n = path ? 1 : json_array_size(v);
            for (size_t k = 0; k < n; k++) {
                json_t *s = path ? resp.json : json_array_get(v, k);
                const char *st = jstr_or_null(json_object_get(s, "operation"), "state");
                running = running || (st && strcmp(st, "running") == 0);
            }
        }
        test_resp_free(&resp);
        if (running) return true;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    return false;
}

/* Ctrl-C during a long step: exit 130 and the server's step is cancelled. */
static void test_interrupt(const char *url)
{
    char *id = make_session(url, "200000000", "9"); /* mean-field memory does not grow with N */
    const char *const args[] = {"--server", url, "step", id, "--until-time", "0.9", NULL};
    FILE *o = tmpfile(), *e = tmpfile();
    pid_t pid = ctl_spawn(args, NULL, fileno(o), fileno(e));
    test_resp resp;
    char path[128];
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    CHECK(wait_running(url, path)); /* it is running on the server now */
    CHECK(http_call(url, "GET", path, NULL, NULL, &resp) == 0);
    const char *st = jstr_or_null(json_object_get(resp.json, "operation"), "state");
    CHECKF(st && strcmp(st, "running") == 0, "state %s", st ? st : "null");
    test_resp_free(&resp);
    ctl_run r;
    CTL(&r, "--server", url, "step", id, "10"); /* a second step meanwhile: busy */
    CHECKF(r.status == 1 && has(r.err, "409"), "%d %s", r.status, r.err);
    ctl_free(&r);
    kill(pid, SIGINT);
    int status = ctl_wait(pid);
    char *err = ctl_slurp(e), *out = ctl_slurp(o);
    CHECKF(status == 130, "exit %d", status);
    CHECKF(has(err, "interrupted") && has(err, "cancelled"), "%s", err);
    CHECK(http_call(url, "GET", path, NULL, NULL, &resp) == 0);
    st = jstr_or_null(json_object_get(resp.json, "operation"), "state");
    CHECKF(st && strcmp(st, "cancelled") == 0, "state after ^C: %s", st ? st : "null");
    CHECK(jnum(resp.json, "time") < 0.9 && json_is_false(json_object_get(resp.json, "busy")));
    test_resp_free(&resp);
    free(err);
    free(out);
    fclose(o);
    fclose(e);

    /* a step started with --no-wait, stopped with cancel */
    CTL(&r, "--server", url, "--json", "step", id, "--no-wait", "--until-time", "0.9");
    json_t *j = ctl_json(&r);
    st = jstr_or_null(json_object_get(j, "operation"), "state");
    CHECKF(r.status == 0 && st && strcmp(st, "running") == 0, "%d %s", r.status, r.err);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "step", id, "--no-wait", "5");
    CHECK(r.status == 1 && has(r.err, "409"));
    ctl_free(&r);
    CTL(&r, "--server", url, "--json", "cancel", id);
    j = ctl_json(&r);
    st = jstr_or_null(json_object_get(j, "operation"), "state");
    CHECK(r.status == 0 && json_is_true(json_object_get(j, "cancelled")));
    CHECKF(st && strcmp(st, "cancelled") == 0, "state %s", st ? st : "null");
    CHECK(jnum(j, "time") < 0.9);
    json_decref(j);
    ctl_free(&r);
    CTL(&r, "--server", url, "show", id);
    CHECK(r.status == 0 && has(r.out, "cancelled"));
    ctl_free(&r);
    CTL(&r, "--server", url, "step", id, "--no-wait", "1000");
    CHECK(r.status == 0 && has(r.out, "operation"));
    ctl_free(&r);
    CTL(&r, "--server", url, "cancel", id); /* racing the short step: either message */
    CHECK(r.status == 0 && (has(r.out, "step cancelled at") || has(r.out, "no step was running")));
    ctl_free(&r);

    CTL(&r, "--server", url, "delete", id);
    CHECK(r.status == 0);
    ctl_free(&r);
    free(id);
}

/* Ctrl-C during run: exit 130, the rows so far printed, the server's step cancelled and the
 * session deleted. */
static void test_run_interrupt(const char *url)
{
    ctl_run r;
    CTL(&r, "--server", url, "--json", "list");
    json_t *j = ctl_json(&r);
    size_t before = json_array_size(json_object_get(j, "sessions"));
    json_decref(j);
    ctl_free(&r);
    const char *const args[] = {"--server", url,     "run",   "--cells", "200000000",
                                "--times",  "0,0.9", "--csv", NULL};
    FILE *o = tmpfile(), *e = tmpfile();
    pid_t pid = ctl_spawn(args, NULL, fileno(o), fileno(e));
    CHECK(wait_running(url, NULL)); /* the run's first step has started */
    kill(pid, SIGINT);
    int status = ctl_wait(pid);
    char *out = ctl_slurp(o), *err = ctl_slurp(e);
    CHECKF(status == 130, "exit %d: %s", status, err);
    double rows[2][9];
    CHECK(parse_csv(out, "u", rows, 2) == 1 && rows[0][0] == 0 && rows[0][6] == 1);
    CHECK(has(err, "interrupted"));
    free(out);
    free(err);
    fclose(o);
    fclose(e);
    CTL(&r, "--server", url, "--json", "list");
    j = ctl_json(&r);
    CHECK(json_array_size(json_object_get(j, "sessions")) == before);
    json_decref(j);
    ctl_free(&r);
}

/* With stderr on a terminal a long step draws a progress bar there; stdout stays clean. */
static void test_progress(const char *url)
{
    char *id = make_session(url, "100000000", "4");
    int master = posix_openpt(O_RDWR | O_NOCTTY);
    CHECK(master >= 0);
    if (master < 0 || grantpt(master) || unlockpt(master)) {
        free(id);
        return;
    }
    int slave = open(ptsname(master), O_RDWR | O_NOCTTY);
    CHECK(slave >= 0);
    FILE *o = tmpfile();
    /* 3x10^7 ruptures: long enough (over a second) that several 100 ms ticks poll the session
     * while its operation runs, however fast the chain is (0.06 finished inside one tick) */
    const char *const args[] = {"--server", url, "step", id, "--until-time", "0.3", NULL};
    /* no delay before the bar: the test must not depend on how fast the step runs */
    const char *const env[] = {"TERM=xterm", "FOAMCTL_PROGRESS_DELAY=0", NULL};
    pid_t pid = ctl_spawn(args, env, fileno(o), slave);
    close(slave);
    /* drain the terminal while foamctl runs */
    char buf[65536];
    size_t len = 0;
    for (;;) {
        ssize_t k = read(master, buf + len, sizeof buf - 1 - len);
        if (k <= 0) break; /* EIO once the child closed its end */
        len += (size_t)k;
        if (len >= sizeof buf - 1) break;
    }
    buf[len] = '\0';
    int status = ctl_wait(pid);
    close(master);
    char *out = ctl_slurp(o);
    fclose(o);
    CHECKF(status == 0, "exit %d", status);
    CHECKF(has(buf, "%") && has(buf, "ruptures") && has(buf, "\r") && has(buf, "["),
           "terminal got: %.200s", buf);
    CHECK(has(out, "30000000 ruptures") && !has(out, "%") && !has(out, "\r"));
    free(out);
    ctl_run r;
    CTL(&r, "--server", url, "delete", id);
    ctl_free(&r);
    free(id);
}

/* Run one test function and report its time. */
#define RUN(call)                                                                                  \
    do {                                                                                           \
        double t0_ = now_s();                                                                      \
        call;                                                                                      \
        printf("%-36s %.2f s\n", #call, now_s() - t0_);                                            \
    } while (0)

int main(void)
{
    signal(SIGPIPE, SIG_IGN);
    RUN(test_help());
    RUN(test_server_down());
    RUN(test_tokens());
    RUN(test_async_step());
    test_daemon d;
    int st = 0;
    if (daemon_start(&d, NULL, &st) != 0) {
        fprintf(stderr, "foamd did not start (status %d)\n", st);
        return 1;
    }
    RUN(test_health_presets(d.url));
    RUN(test_create_show_list(d.url));
    RUN(test_step_hist_gel(d.url));
    RUN(test_model_options(d.url));
    RUN(test_run(d.url));
    RUN(test_interrupt(d.url));
    RUN(test_run_interrupt(d.url));
    RUN(test_progress(d.url));
    CHECK(daemon_stop(&d) == 0);
    return TEST_DONE();
}
