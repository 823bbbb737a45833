/* test_foamctl_ensemble.c -- foamctl ensemble and series against a real foamd: --csv and
 * --json print the server's own result bytes, the table holds mean +- SE, --paths adds every
 * replica's values (the server's paths), no progress line when stderr is not a terminal,
 * the table's cells are v +- se at the error's two significant digits, the ensemble is deleted
 * afterwards (kept with --keep), bad usage exits 2. */
#include <fcntl.h>
#include <pty.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* The text of the temporary file f (malloc'd), which is closed. */
static char *slurp(FILE *f)
{
    long len = ftell(f);
    rewind(f);
    char *s = calloc((size_t)(len > 0 ? len : 0) + 1, 1);
    if (len > 0 && fread(s, 1, (size_t)len, f) != (size_t)len) *s = '\0';
    fclose(f);
    return s;
}

/* Run foamctl with args; its stdout in *out and, if err is not NULL, its stderr in *err
 * (malloc'd). Returns the exit status. */
static int ctl_err(char **out, char **err, const char *const *args)
{
    const char *argv[32];
    int n = 0;
    argv[n++] = FOAMCTL_PATH;
    argv[n++] = "--server";
    argv[n++] = D.url;
    for (int i = 0; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    FILE *o = tmpfile(), *e = err ? tmpfile() : NULL;
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(fileno(o), 1);
        dup2(e ? fileno(e) : null, 2);
        execv(FOAMCTL_PATH, (char *const *)argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    *out = slurp(o);
    if (err) *err = slurp(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static int ctl(char **out, const char *const *args)
{
    return ctl_err(out, NULL, args);
}

/* The server's result text of spec (format "" or "?format=csv"). */
static char *server_result(const char *spec, const char *format)
{
    test_resp r = call("POST", "/v1/ensembles", spec);
    CHECK(r.status == 202);
    char path[200];
    snprintf(path, sizeof path, "/v1/ensembles/%s/result%s",
             json_string_value(json_object_get(r.json, "id")), format);
    test_resp_free(&r);
    for (int i = 0; i < 1000; i++) {
        r = call("GET", path, NULL);
        if (r.status == 200) break;
        test_resp_free(&r);
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    CHECK(r.status == 200);
    char *text = strdup(r.body ? r.body : "");
    test_resp_free(&r);
    return text;
}

/* True if the JSON texts a and b are the same result apart from their provenance (whose spec is
 * the request as each client wrote it: foamctl's "times" object is not the test's text). */
static bool same_result(const char *a, const char *b)
{
    json_t *ja = json_loads(a, 0, NULL), *jb = json_loads(b, 0, NULL);
    bool had = json_object_get(ja, "provenance") && json_object_get(jb, "provenance");
    json_object_del(ja, "provenance");
    json_object_del(jb, "provenance");
    bool same = had && ja && json_equal(ja, jb);
    json_decref(ja);
    json_decref(jb);
    return same;
}

static size_t count(void)
{
    test_resp r = call("GET", "/v1/ensembles", NULL);
    size_t n = json_array_size(json_object_get(r.json, "ensembles"));
    test_resp_free(&r);
    return n;
}

/* Run foamctl with args, its stderr (and stdin) a terminal, its stdout a file: what it wrote
 * on the terminal (malloc'd). */
static char *on_terminal(const char *const *args)
{
    const char *argv[32];
    int n = 0;
    argv[n++] = FOAMCTL_PATH;
    argv[n++] = "--server";
    argv[n++] = D.url;
    for (int i = 0; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    FILE *o = tmpfile();
    int master;
    pid_t pid = forkpty(&master, NULL, NULL, NULL);
    if (pid == 0) {
        dup2(fileno(o), 1);
        setenv("TERM", "xterm", 1);
        execv(FOAMCTL_PATH, (char *const *)argv);
        _exit(127);
    }
    size_t len = 0, cap = 65536;
    char *buf = calloc(cap, 1);
    for (ssize_t k; pid > 0 && len + 1 < cap && (k = read(master, buf + len, cap - 1 - len)) > 0;)
        len += (size_t)k; /* EIO once the child has closed the terminal */
    if (pid > 0) waitpid(pid, NULL, 0);
    if (pid > 0) close(master);
    fclose(o);
    return buf;
}

/* The default table: a header t cells gel p3..p8, one row per time, each cell of the means
 * "v +- se" with se rounded to two significant digits and v to the same place, at most 120
 * columns wide (fractions in percent, then "+-" without spaces, when needed to fit). */
static void check_table(const char *out, const char *result)
{
    json_t *res = json_loads(result, 0, NULL);
    json_t *mean = json_object_get(res, "mean"), *se = json_object_get(res, "se");
    char *text = strdup(out), *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    char h[9][16];
    CHECKF(line &&
               sscanf(line, "%15s %15s %15s %15s %15s %15s %15s %15s %15s", h[0], h[1], h[2], h[3],
                      h[4], h[5], h[6], h[7], h[8]) == 9 &&
               strcmp(h[0], "t") == 0 && strcmp(h[1], "cells") == 0 &&
               strncmp(h[2], "gel", 3) == 0 && strncmp(h[3], "p3", 2) == 0 &&
               strncmp(h[8], "p8", 2) == 0,
           "header: %s", line ? line : "(none)");
    CHECK(strlen(line) <= 120);
    bool percent = strcmp(h[3], "p3%") == 0; /* fractions in percent, to fit 120 columns */
    int rows = 0, bad = 0;
    static const char *const q[] = {"cells", "gel_fraction", "p3", "p4", "p5", "p6", "p7", "p8"};
    while ((line = strtok_r(NULL, "\n", &save)) && rows < 4) {
        bad += strlen(line) > 120;
        char *p = line, *end;
        strtod(p, &end); /* t */
        p = end;
        for (int c = 0; c < 8; c++) {
            double v = strtod(p, &end);
            while (*end == ' ')
                end++;
            if (strncmp(end, "+-", 2) != 0) {
                bad++;
                break;
            }
            char *es = end + 2;
            double e = strtod(es, &end);
            double k = percent && c >= 1 ? 100 : 1; /* gel and p_n scaled alike */
            double m =
                k * json_number_value(json_array_get(json_object_get(mean, q[c]), (size_t)rows));
            double s =
                k * json_number_value(json_array_get(json_object_get(se, q[c]), (size_t)rows));
            if (s == 0) {
                bad += e != 0 || fabs(v - m) > 1e-6 * fabs(m);
            } else {
                /* se to two significant digits, the mean to the same place */
                double unit = pow(10, floor(log10(s)) - 1);
                if (round(s / unit) >= 100) unit *= 10;
                bad += fabs(e - round(s / unit) * unit) > 1e-6 * unit ||
                       fabs(v - round(m / unit) * unit) > 1e-6 * unit;
            }
            p = end;
        }
        rows++;
    }
    CHECKF(rows == 4 && bad == 0, "%d rows, %d bad cells:\n%s", rows, bad, out);
    free(text);
    json_decref(res);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) return 1;
    const char *spec = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":5000,"
                       "\"replicas\":4,\"seed\":9,\"times\":{\"from\":0,\"to\":0.9,\"every\":0.3}}";
    char *want_csv = server_result(spec, "?format=csv"), *want_json = server_result(spec, "");
    size_t before = count();
    char *out;
    const char *base[] = {"ensemble",   "meanfield", "hex",    "--cells", "5000",
                          "--replicas", "4",         "--seed", "9",       "--times",
                          "0:0.9:0.3",  "--csv",     NULL};
    char *err;
    CHECK(ctl_err(&out, &err, base) == 0);
    CHECKF(strcmp(out, want_csv) == 0, "foamctl --csv:\n%s\nserver:\n%s", out, want_csv);
    /* stderr is a file, not a terminal: no progress line in it */
    CHECKF(err[0] == '\0', "stderr:\n%s", err);
    free(err);
    free(out);
    CHECK(count() == before); /* deleted after printing */
    /* stderr a terminal: the progress line is drawn there (stdout still only the CSV) */
    char *tty_err = on_terminal(base);
    CHECKF(strstr(tty_err, "done: 4/4 replicas") != NULL, "terminal:\n%s", tty_err);
    free(tty_err);
    const char *js[] = {"--json",  "ensemble",   "meanfield", "hex",    "--cells",
                        "5000",    "--replicas", "4",         "--seed", "9",
                        "--times", "0:0.9:0.3",  NULL};
    CHECK(ctl(&out, js) == 0 && same_result(out, want_json));
    free(out);
    const char *table[] = {"ensemble",   "meanfield", "hex",    "--cells", "5000",
                           "--replicas", "4",         "--seed", "9",       "--times",
                           "0:0.9:0.3",  "--keep",    NULL};
    CHECK(ctl(&out, table) == 0);
    check_table(out, want_json);
    free(out);
    CHECK(count() == before + 1); /* --keep */
    /* --paths: after the table, one row per replica and time with the replica's own values */
    const char *spec_paths = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":5000,"
                             "\"replicas\":4,\"seed\":9,\"paths\":true,"
                             "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.3}}";
    char *want_paths = server_result(spec_paths, "");
    json_t *wp = json_loads(want_paths, 0, NULL);
    json_t *paths = json_object_get(wp, "paths");
    CHECK(json_array_size(paths) == 4);
    const char *withp[] = {"ensemble",   "meanfield", "hex",    "--cells", "5000",
                           "--replicas", "4",         "--seed", "9",       "--times",
                           "0:0.9:0.3",  "--paths",   NULL};
    CHECK(ctl(&out, withp) == 0);
    char *blank = strstr(out, "\n\n");
    CHECKF(blank && strncmp(blank + 2, "replica", 7) == 0, "no paths table:\n%s", out);
    int rows = 0, bad = 0;
    for (char *save = NULL, *l = blank ? strtok_r(blank + 2, "\n", &save) : NULL; l;
         l = strtok_r(NULL, "\n", &save)) {
        if (strncmp(l, "replica", 7) == 0) continue; /* the header */
        long long rep, seed;
        double t, cells, gel, p3;
        /* replica seed time cells gel_fraction p3 ... (the mean table's column order) */
        if (sscanf(l, "%lld %lld %lf %lf %lf %lf", &rep, &seed, &t, &cells, &gel, &p3) != 6) {
            bad++;
            continue;
        }
        json_t *pr = json_array_get(paths, (size_t)rows / 4);
        size_t i = (size_t)rows % 4;
        char want[96], got[96];
        snprintf(want, sizeof want, "%lld %lld %.6g %.6g",
                 (long long)json_integer_value(json_object_get(pr, "replica")),
                 (long long)json_integer_value(json_object_get(pr, "seed")),
                 json_number_value(json_array_get(json_object_get(pr, "cells"), i)),
                 json_number_value(json_array_get(json_object_get(pr, "p3"), i)));
        snprintf(got, sizeof got, "%lld %lld %.6g %.6g", rep, seed, cells, p3);
        bad += strcmp(want, got) != 0;
        rows++;
    }
    CHECKF(rows == 4 * 4 && bad == 0, "%d path rows, %d differ from the server's paths:\n%s", rows,
           bad, out);
    /* the replicas differ at t = 0.9 (else the rows would not show single paths) */
    CHECK(json_number_value(json_array_get(json_object_get(json_array_get(paths, 0), "p3"), 3)) !=
          json_number_value(json_array_get(json_object_get(json_array_get(paths, 1), "p3"), 3)));
    json_decref(wp);
    free(want_paths);
    free(out);
    const char *csvp[] = {"ensemble", "meanfield", "hex",     "--times",
                          "0.1",      "--csv",     "--paths", NULL}; /* the CSV has no paths */
    CHECK(ctl(&out, csvp) == 2);
    free(out);
    const char *bad1[] = {"ensemble", "meanfield", "hex", NULL}; /* no --times */
    CHECK(ctl(&out, bad1) == 2);
    free(out);
    const char *bad2[] = {"ensemble", "meanfield", "hex", "--times", "x", NULL};
    CHECK(ctl(&out, bad2) == 2);
    free(out);
    const char *bad3[] = {"ensemble", "meanfield",  "hex", "--times",
                          "0.1",      "--replicas", "0",   NULL}; /* the server refuses: 422 */
    CHECK(ctl(&out, bad3) == 1);
    free(out);

    /* series */
    test_resp c = call("POST", "/v1/sessions",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":3000,\"seed\":2,"
                       "\"record\":{\"every\":0.2,\"to\":0.8}}");
    CHECK(c.status == 201);
    char id[64], p[128];
    snprintf(id, sizeof id, "%s", json_string_value(json_object_get(c.json, "id")));
    test_resp_free(&c);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    test_resp s = call("POST", p, "{\"until_time\":0.8}");
    test_resp_free(&s);
    snprintf(p, sizeof p, "/v1/sessions/%s/series?format=csv", id);
    test_resp sc = call("GET", p, NULL);
    const char *ser[] = {"series", id, "--csv", NULL};
    CHECK(ctl(&out, ser) == 0 && strcmp(out, sc.body) == 0);
    free(out);
    test_resp_free(&sc);
    const char *ser2[] = {"series", id, NULL};
    CHECK(ctl(&out, ser2) == 0 && strncmp(out, "time", 4) == 0);
    int lines = 0;
    for (char *q = out; *q; q++)
        lines += *q == '\n';
    CHECK(lines == 1 + 5);
    free(out);
    const char *ser3[] = {"series", "nosuch", NULL};
    CHECK(ctl(&out, ser3) == 1);
    free(out);
    free(want_csv);
    free(want_json);
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
