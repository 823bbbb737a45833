/* test_config.c -- foamd's configuration file (--config) and --print-config, run as the real
 * binary: a file's settings take effect, flags override them, --print-config reports each
 * value's origin and its output reads back as a file, and every bad file is refused with its
 * name and line. */
#include <fcntl.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

typedef struct run {
    int status; /* exit status, or 128 + signal */
    char *out, *err;
} run;

static char *slurp(FILE *f)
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

/* Run foamd with args (NULL-terminated) to its exit, its output kept. */
static void foamd_runv(run *r, const char *const *args)
{
    const char *argv[64];
    int n = 0;
    argv[n++] = FOAMD_PATH;
    for (int i = 0; args[i] && n < 63; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    FILE *o = tmpfile(), *e = tmpfile();
    if (!o || !e) abort();
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fileno(o), 1);
        dup2(fileno(e), 2);
        execv(FOAMD_PATH, (char *const *)argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    r->out = slurp(o);
    r->err = slurp(e);
    fclose(o);
    fclose(e);
}
#define FOAMD(r, ...) foamd_runv((r), (const char *const[]){__VA_ARGS__, NULL})

static void run_free(run *r)
{
    free(r->out);
    free(r->err);
}

/* Write text to a new temporary file; its path in path (at least 32 bytes). */
static void write_file(char *path, const char *text)
{
    strcpy(path, "/tmp/foamd-conf-XXXXXX");
    int fd = mkstemp(path);
    if (fd < 0) abort();
    size_t n = strlen(text);
    if (write(fd, text, n) != (ssize_t)n) abort();
    close(fd);
}

/* The line of --print-config's output that sets name, or NULL (a static copy). */
static const char *setting_line(const char *out, const char *name)
{
    static char line[512];
    size_t n = strlen(name);
    for (const char *p = out; p && *p;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len > n + 2 && strncmp(p, name, n) == 0 && p[n] == ' ' && p[n + 1] == '=') {
            snprintf(line, sizeof line, "%.*s", (int)len, p);
            return line;
        }
        p = e ? e + 1 : NULL;
    }
    return NULL;
}

/* The value and origin of name in --print-config's output into val and from. */
static bool setting_of(const char *out, const char *name, char *val, char *from)
{
    const char *l = setting_line(out, name);
    if (!l) return false;
    const char *v = l + strlen(name) + 3, *hash = strstr(l, " # ");
    if (!hash) return false;
    size_t vlen = (size_t)(hash - v);
    while (vlen && v[vlen - 1] == ' ')
        vlen--;
    snprintf(val, 256, "%.*s", (int)vlen, v);
    snprintf(from, 256, "%s", hash + 3);
    return true;
}

static void check_setting(const char *out, const char *name, const char *val, const char *from)
{
    char v[256] = "", f[256] = "";
    CHECKF(setting_of(out, name, v, f), "%s missing from:\n%s", name, out);
    CHECKF(strcmp(v, val) == 0 && strcmp(f, from) == 0, "%s = '%s' # '%s', expected '%s' # '%s'",
           name, v, f, val, from);
}

static const char conf_text[] = "# a lab's settings\n"
                                "threads = 2\n"
                                "\n"
                                "max-sessions = 3   # overridden on the command line\n"
                                "  max-cells-meanfield=1000\n"
                                "cors-origin = https://lab.example # a comment after a value\n"
                                "quiet = on\n"
                                "allow-host =\n";

/* The settings of a file and of the flags, as --print-config reports them. */
static void test_print_config(void)
{
    char conf[32], from[64];
    write_file(conf, conf_text);
    run r;
    FOAMD(&r, "--max-sessions", "2", "--config", conf, "--print-config", "--event-ring=9");
    CHECKF(r.status == 0 && r.err[0] == '\0', "exit %d: %s", r.status, r.err);
    snprintf(from, sizeof from, "%s:2", conf);
    check_setting(r.out, "threads", "2", from);
    check_setting(r.out, "max-sessions", "2", "command line"); /* the flag wins over line 4 */
    snprintf(from, sizeof from, "%s:5", conf);
    check_setting(r.out, "max-cells-meanfield", "1000", from);
    snprintf(from, sizeof from, "%s:6", conf);
    check_setting(r.out, "cors-origin", "https://lab.example", from);
    snprintf(from, sizeof from, "%s:7", conf);
    check_setting(r.out, "quiet", "on", from);
    snprintf(from, sizeof from, "%s:8", conf);
    check_setting(r.out, "allow-host", "", from);
    check_setting(r.out, "event-ring", "9", "command line");
    check_setting(r.out, "bind", "127.0.0.1", "default");
    check_setting(r.out, "insecure-bind", "off", "default");
    check_setting(r.out, "max-connections", "512", "default");
    /* flags only: not reported as settings */
    CHECK(!setting_line(r.out, "config") && !setting_line(r.out, "print-config") &&
          !setting_line(r.out, "check-data"));

    /* the report reads back as a file, with the same values */
    char again[32];
    write_file(again, r.out);
    run r2;
    FOAMD(&r2, "--config", again, "--print-config");
    CHECKF(r2.status == 0, "exit %d: %s", r2.status, r2.err);
    const char *names[] = {"threads", "max-sessions", "cors-origin", "quiet", "event-ring",
                           "bind",    "allow-host",   "port",        NULL};
    for (int i = 0; names[i]; i++) {
        char v1[256], v2[256], f1[256], f2[256];
        CHECK(setting_of(r.out, names[i], v1, f1) && setting_of(r2.out, names[i], v2, f2));
        CHECKF(strcmp(v1, v2) == 0, "%s: %s then %s", names[i], v1, v2);
        CHECKF(strncmp(f2, again, strlen(again)) == 0, "%s from %s", names[i], f2);
    }
    run_free(&r);
    run_free(&r2);
    unlink(again);
    unlink(conf);
}

/* A daemon started from the file serves with its settings, the flags overriding them. */
static void test_daemon_from_file(void)
{
    char conf[32];
    write_file(conf, conf_text);
    const char *args[] = {"--config", conf, "--max-sessions", "2", NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    char id[32];
    /* max-cells-meanfield = 1000 from the file */
    test_resp r =
        call("POST", "/v1/sessions", "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1001}");
    check_problem(&r, 422, "cells over the file's limit");
    test_resp_free(&r);
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", id);
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", id);
    /* max-sessions = 2 from the command line, not the file's 3 */
    r = call("POST", "/v1/sessions", "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}");
    CHECKF(r.status == 503, "third session: %ld", r.status);
    test_resp_free(&r);
    /* cors-origin from the file */
    r = call("GET", "/v1/health", NULL);
    CHECK(strstr(r.headers, "Access-Control-Allow-Origin: https://lab.example") != NULL);
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
    unlink(conf);
}

/* Each bad file: exit 2, and the message names the file, the line and the problem. */
static void expect_refused(const char *text, int line, const char *problem)
{
    char conf[32], where[64];
    write_file(conf, text);
    run r;
    FOAMD(&r, "--port", "0", "--config", conf);
    snprintf(where, sizeof where, "%s:%d: ", conf, line);
    CHECKF(r.status == 2 && strstr(r.err, where) && strstr(r.err, problem),
           "file %s: exit %d, stderr '%s' (expected '%s%s')", text, r.status, r.err, where,
           problem);
    run_free(&r);
    unlink(conf);
}

static void test_bad_files(void)
{
    expect_refused("threads = 2\nnope = 1\n", 2, "unknown setting 'nope'");
    expect_refused("port = 70000\n", 1, "port: '70000' is not an integer in [0, 65535]");
    expect_refused("# x\nthreads 2\n", 2, "expected 'name = value'");
    expect_refused("threads = 2\nthreads = 3\n", 2, "threads is set twice (first on line 1)");
    expect_refused("quiet = maybe\n", 1, "quiet: 'maybe' is not on or off");
    expect_refused("config = /etc/other.conf\n", 1, "command-line only setting 'config'");
    expect_refused("max-cells-meanfield = 0\n", 1, "max-cells-meanfield: '0' is not an integer");
    expect_refused("max-cells-nosuch = 5\n", 1, "unknown setting 'max-cells-nosuch'");
    expect_refused("= 5\n", 1, "unknown setting ''");
    expect_refused("threads = 2 3\n", 1, "threads: '2 3' is not an integer");

    run r;
    FOAMD(&r, "--config", "/nonexistent/foamd.conf");
    CHECKF(r.status == 2 && strstr(r.err, "--config: cannot read '/nonexistent/foamd.conf'"),
           "exit %d: %s", r.status, r.err);
    run_free(&r);
    char conf[32];
    write_file(conf, "threads = 2\n");
    FOAMD(&r, "--config", conf, "--config", conf);
    CHECKF(r.status == 2 && strstr(r.err, "--config is given twice"), "exit %d: %s", r.status,
           r.err);
    run_free(&r);
    /* a bad flag is still the flag's error, with the file fine */
    FOAMD(&r, "--config", conf, "--threads", "0");
    CHECKF(r.status == 2 && strstr(r.err, "--threads: '0' is not an integer in [1, 256]"),
           "exit %d: %s", r.status, r.err);
    run_free(&r);
    unlink(conf);
}

int main(void)
{
    test_print_config();
    test_daemon_from_file();
    test_bad_files();
    return TEST_DONE();
}
