/* test_tokens.c -- tokens at rest and their reload, with the real binary: `foamd token add`
 * prints a token once and stores only its SHA-256 (checked with sha256sum), list and revoke,
 * a file of plain tokens read with a warning and converted, and SIGHUP re-reading the file
 * while a session and an event stream carry on (a bad file keeps the old tokens). */
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

typedef struct run {
    int status; /* exit status, or 128 + signal */
    char out[4096], err[4096];
} run;

static void slurp(FILE *f, char *buf, size_t cap)
{
    fflush(f);
    rewind(f);
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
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
    slurp(o, r->out, sizeof r->out);
    slurp(e, r->err, sizeof r->err);
    fclose(o);
    fclose(e);
}
#define FOAMD(r, ...) foamd_runv((r), (const char *const[]){__VA_ARGS__, NULL})

static char tokfile[] = "/tmp/foamd-tokens-XXXXXX";

/* `foamd token add user`: the token printed (65 bytes: 64 hex digits and a NUL). */
static void token_add(const char *user, char token[65])
{
    run r;
    FOAMD(&r, "--tokens", tokfile, "token", "add", user);
    size_t n = strspn(r.out, "0123456789abcdef");
    CHECKF(r.status == 0 && n == 64 && strcmp(r.out + 64, "\n") == 0, "exit %d, out '%s' err '%s'",
           r.status, r.out, r.err);
    snprintf(token, 65, "%.64s", r.out);
}

/* SHA-256 of s, by coreutils' sha256sum (not the server's code). */
static void sha256_of(const char *s, char hex[65])
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "printf %%s '%s' | sha256sum", s);
    FILE *p = popen(cmd, "r");
    hex[0] = '\0';
    if (!p || fscanf(p, "%64s", hex) != 1) hex[0] = '\0';
    if (p) pclose(p);
}

static char *read_all(const char *path)
{
    static char buf[8192];
    FILE *f = fopen(path, "r");
    size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    buf[n] = '\0';
    if (f) fclose(f);
    return buf;
}

static long status_with(const char *token, const char *method, const char *path)
{
    char h[128];
    snprintf(h, sizeof h, "Authorization: Bearer %s", token);
    const char *hdr[] = {h, NULL};
    test_resp r;
    long st = http_call(D.url, method, path, NULL, hdr, &r) == 0 ? r.status : -1;
    test_resp_free(&r);
    return st;
}

static void write_file(const char *path, const char *text, mode_t mode)
{
    FILE *f = fopen(path, "w");
    CHECK(f && fputs(text, f) >= 0);
    if (f) fclose(f);
    chmod(path, mode);
}

/* The commands on the file: what is stored is the digest of what was printed. */
static void test_commands(char alice[65], char bob[65])
{
    int fd = mkstemp(tokfile);
    CHECK(fd >= 0);
    close(fd);
    unlink(tokfile); /* add creates it */
    token_add("alice", alice);
    token_add("bob", bob);
    CHECK(strcmp(alice, bob) != 0);
    struct stat st;
    CHECK(stat(tokfile, &st) == 0 && (st.st_mode & 0777) == 0600);
    char da[65], db[65], want[256];
    sha256_of(alice, da);
    sha256_of(bob, db);
    snprintf(want, sizeof want, "sha256:%s alice\nsha256:%s bob\n", da, db);
    const char *text = read_all(tokfile);
    CHECKF(strcmp(text, want) == 0, "file:\n%s\nexpected:\n%s", text, want);
    CHECK(!strstr(text, alice) && !strstr(text, bob)); /* the tokens themselves are not kept */

    run r;
    FOAMD(&r, "--tokens", tokfile, "token", "list");
    CHECKF(r.status == 0 && strstr(r.out, "alice") && strstr(r.out, "bob") && !strstr(r.out, alice),
           "list: %d %s", r.status, r.out);
    FOAMD(&r, "--tokens", tokfile, "token", "revoke", "nobody");
    CHECK(r.status == 1 && strstr(r.err, "nobody has no token"));
    FOAMD(&r, "--tokens", tokfile, "token", "add", "no such");
    CHECK(r.status == 2 && strstr(r.err, "is not a user name"));
    FOAMD(&r, "--tokens", tokfile, "token", "frobnicate");
    CHECK(r.status == 2 && strstr(r.err, "usage: foamd"));
    FOAMD(&r, "token", "list");
    CHECK(r.status == 2 && strstr(r.err, "no token file"));
    CHECK(strcmp(read_all(tokfile), want) == 0); /* none of these changed the file */

    /* the token file named in a --config file */
    char conf[] = "/tmp/foamd-conf-XXXXXX";
    fd = mkstemp(conf);
    char line[128];
    int n = snprintf(line, sizeof line, "tokens = %s\n", tokfile);
    CHECK(fd >= 0 && write(fd, line, (size_t)n) == n);
    close(fd);
    FOAMD(&r, "--config", conf, "token", "list");
    CHECK(r.status == 0 && strstr(r.out, "alice"));
    unlink(conf);
}

/* An event stream's socket, its head read. */
static int stream_open(const char *id, const char *token)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)D.port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a)) return -1;
    char req[512];
    int n = snprintf(req, sizeof req,
                     "GET /v1/sessions/%s/events HTTP/1.0\r\nHost: 127.0.0.1\r\n"
                     "Authorization: Bearer %s\r\n\r\n",
                     id, token);
    if (write(fd, req, (size_t)n) != n) return -1;
    char buf[4096];
    size_t got = 0;
    while (got < sizeof buf - 1) {
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, 30000) != 1) break;
        ssize_t k = read(fd, buf + got, sizeof buf - 1 - got);
        if (k <= 0) break;
        got += (size_t)k;
        buf[got] = '\0';
        if (strstr(buf, "\r\n\r\n")) return strncmp(buf, "HTTP/1.1 200", 12) == 0 ? fd : -1;
    }
    close(fd);
    return -1;
}

/* Read the stream until an event of type arrives: true, or false if it ends or stalls (30 s). */
static bool stream_sees(int fd, const char *type)
{
    char want[64], buf[65536];
    snprintf(want, sizeof want, "event: %s\n", type);
    size_t got = 0;
    while (got < sizeof buf - 1) {
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, 30000) != 1) return false;
        ssize_t k = read(fd, buf + got, sizeof buf - 1 - got);
        if (k <= 0) return false;
        got += (size_t)k;
        buf[got] = '\0';
        if (strstr(buf, want)) return true;
    }
    return false;
}

/* The daemon's stderr (a file), to see each reload's outcome. */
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

/* Wait (30 s at most) until the daemon's stderr holds needle n times. */
static bool log_has(const char *needle, int n)
{
    for (int t = 0; t < 3000; t++, sleep_ms(10)) {
        int k = 0;
        for (const char *p = read_all(logpath); (p = strstr(p, needle)); p++)
            k++;
        if (k >= n) return true;
    }
    return false;
}

/* SIGHUP re-reads the file: a new user gets in, a revoked one is out, a session and an open
 * event stream carry on; a file that cannot be read keeps the tokens in force. */
static void test_reload(const char *alice, const char *bob)
{
    const char *args[] = {"--tokens", tokfile, NULL};
    start_logged(args);
    CHECK(status_with(alice, "GET", "/v1/sessions") == 200);
    CHECK(status_with(bob, "GET", "/v1/sessions") == 200);
    char da[65];
    sha256_of(alice, da);
    CHECK(status_with(da, "GET", "/v1/sessions") == 401); /* the digest is not a token */
    CHECK(status_with("nope", "GET", "/v1/sessions") == 401);

    char h[128], id[32] = "", path[96];
    snprintf(h, sizeof h, "Authorization: Bearer %s", alice);
    const char *auth[] = {h, NULL};
    D_AUTH = auth;
    test_resp c = call("POST", "/v1/sessions",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000,\"seed\":1}");
    CHECK(c.status == 201);
    snprintf(id, sizeof id, "%s", jstr(c.json, "id"));
    test_resp_free(&c);
    int fd = stream_open(id, alice);
    CHECK(fd >= 0);

    char carol[65];
    token_add("carol", carol);
    CHECK(status_with(carol, "GET", "/v1/sessions") == 401); /* not until SIGHUP */
    run r;
    FOAMD(&r, "--tokens", tokfile, "token", "revoke", "bob");
    CHECK(r.status == 0);
    CHECK(kill(D.pid, SIGHUP) == 0);
    CHECK(log_has("SIGHUP: 2 token(s) read", 1)); /* alice and carol */
    CHECK(status_with(carol, "GET", "/v1/sessions") == 200);
    CHECK(status_with(bob, "GET", "/v1/sessions") == 401);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    CHECK(status_with(alice, "GET", path) == 200); /* her session is still there */
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    c = call("POST", path, "{\"ruptures\":1000}");
    CHECK(c.status == 200);
    test_resp_free(&c);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    CHECK(fd >= 0 && stream_sees(fd, "end")); /* and her stream still delivers */

    /* an unreadable file, then a malformed one: the tokens in force stay */
    chmod(tokfile, 0644);
    CHECK(kill(D.pid, SIGHUP) == 0);
    CHECK(log_has("the tokens read before stay in force", 1));
    CHECK(status_with(carol, "GET", "/v1/sessions") == 200);
    chmod(tokfile, 0600);
    char keep[8192];
    snprintf(keep, sizeof keep, "%s", read_all(tokfile));
    write_file(tokfile, "sha256:123 short-digest\n", 0600);
    CHECK(kill(D.pid, SIGHUP) == 0);
    CHECK(log_has("the tokens read before stay in force", 2));
    CHECK(status_with(carol, "GET", "/v1/sessions") == 200);
    CHECK(status_with(alice, "GET", path) == 200);
    write_file(tokfile, keep, 0600);
    D_AUTH = NULL;
    if (fd >= 0) close(fd);
    CHECK(daemon_stop(&D) == 0);
    unlink(logpath);
}

/* A file of plain tokens: read with a warning naming the command that converts it; after
 * convert it holds digests and the same tokens still work. */
static void test_plain_file(void)
{
    write_file(tokfile, "# old style\ntok-plain dave\n", 0600);
    run r;
    /* the tokens are read before the port opens: an address that cannot be bound stops
     * foamd after the warning */
    FOAMD(&r, "--tokens", tokfile, "--bind", "not-an-address", "--insecure-bind");
    CHECKF(strstr(r.err, "holds 1 token(s) in clear") && strstr(r.err, "token convert"),
           "stderr: %s", r.err);
    FOAMD(&r, "--tokens", tokfile, "token", "list");
    CHECK(r.status == 0 && strstr(r.out, "dave") && strstr(r.out, "plain token"));
    FOAMD(&r, "--tokens", tokfile, "token", "convert");
    CHECK(r.status == 0);
    char d[65], want[128];
    sha256_of("tok-plain", d);
    snprintf(want, sizeof want, "# old style\nsha256:%s dave\n", d);
    CHECKF(strcmp(read_all(tokfile), want) == 0, "after convert:\n%s", read_all(tokfile));
    const char *args[] = {"--tokens", tokfile, NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    CHECK(status_with("tok-plain", "GET", "/v1/sessions") == 200);
    CHECK(daemon_stop(&D) == 0);
}

int main(void)
{
    char alice[65], bob[65];
    test_commands(alice, bob);
    test_reload(alice, bob);
    test_plain_file();
    unlink(tokfile);
    return TEST_DONE();
}
