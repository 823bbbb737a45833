/* test_tls.c -- HTTPS with the real binary, a CA and certificates made here by openssl:
 * libcurl, the curl program and foamctl (--cacert, FOAMD_CACERT, its configuration file)
 * create and step a session over TLS; plain HTTP is not answered; a key others may read, a
 * key that is not the certificate's and half a pair are refused; a non-loopback bind needs
 * tokens and TLS; SIGHUP puts a renewed certificate in force for new connections while an
 * open event stream carries on, and a renewal that cannot be read keeps the old one.
 * Exits 77 (skip) without openssl (scripts/install-test-deps installs it). */
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

static char dir[] = "/tmp/foamd-tls-XXXXXX";
static char logpath[600];

static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

/* The output of a shell command (first 8 KB), or "" (a static buffer). */
static const char *sh_out(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static const char *sh_out(const char *fmt, ...)
{
    static char out[8192];
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    out[0] = '\0';
    FILE *p = popen(cmd, "r");
    if (!p) return out;
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = '\0';
    pclose(p);
    return out;
}

static const char *path(const char *name)
{
    static char buf[4][600];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* A CA, two certificates of it for 127.0.0.1 (subjects O=first and O=second), a key of
 * neither, and another CA's certificate. */
static int make_pki(void)
{
    const char *ec = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
    int rc = sh("cd %s && printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\\n' > ext &&"
                "openssl req -x509 %s -keyout ca.key -out ca.pem -days 2 -subj /CN=foamd-test-ca"
                " 2>/dev/null &&"
                "openssl req -x509 %s -keyout other-ca.key -out other-ca.pem -days 2 "
                "-subj /CN=other-ca 2>/dev/null &&"
                "openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out stray.key"
                " 2>/dev/null",
                dir, ec, ec);
    for (int i = 0; i < 2 && rc == 0; i++) {
        const char *n = i ? "second" : "first";
        rc = sh("cd %s && openssl req %s -keyout %s.key -out %s.csr -subj /O=%s/CN=127.0.0.1 "
                "2>/dev/null && openssl x509 -req -in %s.csr -CA ca.pem -CAkey ca.key "
                "-CAcreateserial -out %s.pem -days 2 -extfile ext 2>/dev/null && chmod 600 %s.key",
                dir, ec, n, n, n, n, n, n);
    }
    return rc;
}

static void start_logged(const char *const *args)
{
    snprintf(logpath, sizeof logpath, "%s/daemon.log", dir);
    FILE *f = fopen(logpath, "w");
    int saved = dup(2);
    CHECK(f && saved >= 0);
    dup2(fileno(f), 2); /* the daemon inherits it */
    CHECK(daemon_start(&D, args, NULL) == 0);
    dup2(saved, 2);
    close(saved);
    fclose(f);
}

static const char *read_all(const char *p)
{
    static char buf[65536];
    FILE *f = fopen(p, "r");
    size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    buf[n] = '\0';
    if (f) fclose(f);
    return buf;
}

/* Wait (30 s at most) until file p holds needle n times. */
static bool file_has(const char *p, const char *needle, int n)
{
    for (int t = 0; t < 3000; t++, sleep_ms(10)) {
        int k = 0;
        for (const char *q = read_all(p); (q = strstr(q, needle)); q++)
            k++;
        if (k >= n) return true;
    }
    return false;
}

/* The subject of the certificate a new connection to the daemon gets. */
static const char *served_subject(void)
{
    return sh_out("openssl s_client -connect 127.0.0.1:%d </dev/null 2>/dev/null | "
                  "openssl x509 -noout -subject 2>/dev/null",
                  D.port);
}

/* foamd ARGS to its exit: its status, stderr in err (static). */
static int foamd_fails(const char *args, const char **err)
{
    char e[600];
    snprintf(e, sizeof e, "%s/err", dir);
    int st = sh("%s %s >/dev/null 2>%s", FOAMD_PATH, args, e);
    *err = read_all(e);
    return st;
}

static void test_refusals(void)
{
    const char *err;
    chmod(path("first.key"), 0644);
    CHECK(foamd_fails(sh_out("printf -- '--port 0 --tls-cert %s --tls-key %s'", path("first.pem"),
                             path("first.key")),
                      &err) == 2 &&
          strstr(err, "readable or writable by others"));
    chmod(path("first.key"), 0640); /* a group (ssl-cert) may read it */
    char args[2048];
    snprintf(args, sizeof args, "--port 0 --tls-cert %s --tls-key %s", path("first.pem"),
             path("stray.key"));
    chmod(path("stray.key"), 0600);
    CHECKF(foamd_fails(args, &err) == 2 && strstr(err, "--tls-cert"), "stray key: %s", err);
    snprintf(args, sizeof args, "--port 0 --tls-cert %s", path("first.pem"));
    CHECK(foamd_fails(args, &err) == 2 && strstr(err, "go together"));
    snprintf(args, sizeof args, "--port 0 --tls-cert %s --tls-key %s/none.key", path("first.pem"),
             dir);
    CHECK(foamd_fails(args, &err) == 2 && strstr(err, "cannot read"));
    /* a non-loopback bind: tokens and TLS, or --insecure-bind */
    CHECK(foamd_fails("--port 0 --bind 0.0.0.0", &err) == 2 &&
          strstr(err, "without --tokens and TLS"));
    snprintf(args, sizeof args, "--port 0 --bind 0.0.0.0 --tokens %s", path("tokens"));
    CHECK(foamd_fails(args, &err) == 2 && strstr(err, "without TLS (--tls-cert"));
    snprintf(args, sizeof args, "--port 0 --bind 0.0.0.0 --tls-cert %s --tls-key %s",
             path("first.pem"), path("first.key"));
    CHECK(foamd_fails(args, &err) == 2 && strstr(err, "without --tokens ("));
}

static char token[65];

/* foamctl ENV... ARGS: its exit status; stdout and stderr together in *out (static). */
static int ctl(const char *env, const char *args, const char **out)
{
    char o[600];
    snprintf(o, sizeof o, "%s/ctl.out", dir);
    int st = sh("env -u FOAMD_URL -u FOAMD_TOKEN -u FOAMD_CACERT HOME=%s %s %s %s >%s 2>&1", dir,
                env, FOAMCTL_PATH, args, o);
    *out = read_all(o);
    return st;
}

static void test_serve_and_reload(void)
{
    /* the files the daemon reads: copies, replaced by the renewal */
    CHECK(sh("cd %s && cp first.pem cert.pem && cp first.key key.pem && chmod 600 key.pem", dir) ==
          0);
    const char *args[] = {"--tls-cert", path("cert.pem"), "--tls-key", path("key.pem"),
                          "--tokens",   path("tokens"),   NULL};
    start_logged(args);
    CHECK(strncmp(D.url, "https://", 8) == 0);
    D_CACERT = path("ca.pem");
    char h[128];
    snprintf(h, sizeof h, "Authorization: Bearer %s", token);
    const char *auth[] = {h, NULL};
    D_AUTH = auth;

    /* libcurl (daemon.c) */
    test_resp r = call("POST", "/v1/sessions",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000,\"seed\":4}");
    CHECK(r.status == 201);
    char id[32], p[96];
    snprintf(id, sizeof id, "%s", jstr(r.json, "id"));
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    r = call("POST", p, "{\"ruptures\":100}");
    CHECK(r.status == 200 && jint(r.json, "ruptures") == 100);
    test_resp_free(&r);
    CHECK(strstr(served_subject(), "O = first") != NULL);

    /* plain HTTP on the TLS port gets no answer */
    char plain[64];
    snprintf(plain, sizeof plain, "http://127.0.0.1:%d", D.port);
    test_resp pr;
    CHECK(http_call(plain, "GET", "/v1/health", NULL, NULL, &pr) != 0 || pr.status == 0);
    test_resp_free(&pr);

    /* the curl program */
    const char *o = sh_out("curl -sS --cacert %s -H 'Authorization: Bearer %s' "
                           "https://127.0.0.1:%d/v1/sessions/%s",
                           path("ca.pem"), token, D.port, id);
    CHECKF(strstr(o, "\"ruptures\":100") != NULL, "curl: %s", o);
    CHECK(sh("curl -s -o /dev/null https://127.0.0.1:%d/v1/health", D.port) != 0); /* no CA */
    CHECK(sh("curl -s -o /dev/null --cacert %s https://127.0.0.1:%d/v1/health",
             path("other-ca.pem"), D.port) != 0);

    /* foamctl: --cacert, FOAMD_CACERT, and its configuration file */
    char a[1024], env[1024];
    snprintf(a, sizeof a, "--server %s --token %s --cacert %s show %s --json", D.url, token,
             path("ca.pem"), id);
    CHECKF(ctl("", a, &o) == 0 && strstr(o, "\"ruptures\":100"), "foamctl --cacert: %s", o);
    snprintf(a, sizeof a, "--server %s health", D.url);
    CHECKF(ctl("", a, &o) == 3 && strstr(o, "certificate is not trusted"), "no CA: %s", o);
    snprintf(env, sizeof env, "FOAMD_CACERT=%s", path("ca.pem"));
    CHECKF(ctl(env, a, &o) == 0 && strstr(o, "ok: foamd"), "FOAMD_CACERT: %s", o);
    CHECK(sh("mkdir -p %s/.config/foamctl && printf 'server = %s\\ntoken = %s\\ncacert = %s\\n' > "
             "%s/.config/foamctl/config && chmod 644 %s/.config/foamctl/config",
             dir, D.url, token, path("ca.pem"), dir, dir) == 0);
    snprintf(a, sizeof a, "step %s 100 --json", id);
    CHECKF(ctl("", a, &o) == 2 && strstr(o, "others may read it"), "open config: %s", o);
    CHECK(sh("chmod 600 %s/.config/foamctl/config", dir) == 0);
    CHECKF(ctl("", a, &o) == 0 && strstr(o, "\"ruptures\":200"), "config file: %s", o);

    /* an open stream over TLS (the curl program), then the renewal */
    char events[600];
    snprintf(events, sizeof events, "%s/events", dir);
    pid_t stream = fork();
    if (stream == 0) {
        char url[256], hdr[128];
        snprintf(url, sizeof url, "%s/v1/sessions/%s/events", D.url, id);
        snprintf(hdr, sizeof hdr, "Authorization: Bearer %s", token);
        execlp("curl", "curl", "-sSN", "--cacert", path("ca.pem"), "-H", hdr, "-o", events, url,
               (char *)NULL);
        _exit(127);
    }
    sleep_ms(300); /* the stream opens (its content is checked below) */
    CHECK(sh("cd %s && cp second.pem cert.pem.new && cp second.key key.pem.new && chmod 600 "
             "key.pem.new && mv key.pem.new key.pem && mv cert.pem.new cert.pem",
             dir) == 0);
    CHECK(kill(D.pid, SIGHUP) == 0);
    CHECK(file_has(logpath, "SIGHUP: certificate read from", 1));
    CHECK(strstr(served_subject(), "O = second") != NULL);
    r = call("POST", p, "{\"ruptures\":100}"); /* a new connection: the new certificate */
    CHECK(r.status == 200 && jint(r.json, "ruptures") == 300);
    test_resp_free(&r);
    CHECK(file_has(events, "event: end", 1)); /* the stream opened before still delivers */

    /* a renewal others may read: refused, the certificate in force stays */
    chmod(path("key.pem"), 0644);
    CHECK(kill(D.pid, SIGHUP) == 0);
    CHECK(file_has(logpath, "the certificate read before stays in force", 1));
    CHECK(strstr(served_subject(), "O = second") != NULL);
    kill(stream, SIGTERM);
    waitpid(stream, NULL, 0);
    D_AUTH = NULL;
    D_CACERT = NULL;
    CHECK(daemon_stop(&D) == 0);
}

int main(void)
{
    if (sh("command -v openssl >/dev/null && command -v curl >/dev/null") != 0) {
        printf("SKIPPED: openssl or curl is not installed (scripts/install-test-deps)\n");
        return 77;
    }
    if (!mkdtemp(dir) || make_pki() != 0) {
        fprintf(stderr, "test_tls: cannot make the test certificates in %s\n", dir);
        return 1;
    }
    /* one token, made by foamd itself */
    snprintf(token, sizeof token, "%s",
             sh_out("%s --tokens %s token add lab 2>/dev/null", FOAMD_PATH, path("tokens")));
    token[strcspn(token, "\n")] = '\0';
    CHECK(strlen(token) == 64);
    test_refusals();
    test_serve_and_reload();
    sh("rm -rf %s", dir);
    return TEST_DONE();
}
