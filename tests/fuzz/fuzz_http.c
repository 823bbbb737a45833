/* fuzz_http.c -- libFuzzer harness for the HTTP layer: each input is sent as raw bytes (one
 * or more requests: request line, headers, body) to a foamd running in this process on a
 * loopback port, and its answer read until the server closes the connection. Routing, methods,
 * the head checks (Host, Content-Type, Content-Length, NUL bytes), Authorization against a
 * token file, CORS (Origin, OPTIONS), Prefer, query strings and path parameters all go
 * through server/http.c's own dispatch and the handlers behind it. Every input must be
 * answered or refused and the connection closed: a crash, a hang (libFuzzer's -timeout), a
 * leak or undefined behaviour is a finding.
 *
 * The server keeps its state across inputs; its limits are small so that no input builds a
 * large model or holds much. Ids are random, so the harness holds fixtures the inputs name
 * by placeholder: "$S1" (alice's mean-field session), "$S2" (alice's network session with
 * geometry) and "$E1" (alice's ensemble) are replaced by their ids before an input is sent,
 * and a fixture an input deleted is made again.
 * Build as fuzz_request.c says; run: build-fuzz/fuzz_http tests/fuzz/corpus/http */
#define _GNU_SOURCE /* memmem */
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "auth.h"
#include "lifecycle.h"

#define READ_IDLE_MS 2000  /* an answer's next bytes come within this, or it is over */
#define READ_TOTAL_MS 4000 /* and an input's answers within this (an event stream never ends) */

static srv S;

/* The token file the server reads: two users, so ownership checks are reached. */
static void write_tokens(char *path, size_t cap)
{
    snprintf(path, cap, "/tmp/fuzz-http-tokens-%d", (int)getpid());
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600); /* the server checks the mode */
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) abort();
    fputs("tok-alice alice\ntok-bob bob\n", f);
    fclose(f);
}

/* Send len bytes to the server on a new connection; the answer (up to cap - 1 bytes and a NUL)
 * in out, read until the server closes, stays silent or the input's time is up. */
static void exchange(const char *req, size_t len, char *out, size_t cap)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)S.cfg.port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) != 0) abort(); /* server gone */
    size_t sent = 0, got = 0;
    while (sent < len) {
        ssize_t k = send(fd, req + sent, len - sent, MSG_NOSIGNAL);
        if (k <= 0) break; /* the server may close early (a refused head) */
        sent += (size_t)k;
    }
    shutdown(fd, SHUT_WR); /* the input is all there is: the server sees its end */
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) { /* the answer, until the server closes or stays silent (an event stream) */
        struct pollfd p = {fd, POLLIN, 0};
        char sink[1 << 14];
        char *dst = got + 1 < cap ? out + got : sink;
        size_t room = got + 1 < cap ? cap - 1 - got : sizeof sink;
        ssize_t k = poll(&p, 1, READ_IDLE_MS) == 1 ? read(fd, dst, room) : 0;
        if (k <= 0) break;
        if (dst != sink) got += (size_t)k;
        clock_gettime(CLOCK_MONOTONIC, &t);
        if ((t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000 > READ_TOTAL_MS)
            break;
    }
    if (cap) out[got] = '\0';
    close(fd);
}

/* A fixture: its placeholder, how it is made, where it lives, and its id. */
typedef struct fixture {
    const char *name, *path, *body;
    char id[64];
} fixture;

static fixture fixtures[] = {
    {"$S1", "/v1/sessions",
     "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":5000,\"seed\":1,"
     "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}}",
     ""},
    {"$S2", "/v1/sessions",
     "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":500,\"seed\":2,\"geometry\":true}",
     ""},
    {"$E1", "/v1/ensembles",
     "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"replicas\":2,"
     "\"times\":[0,0.5],\"K\":4}",
     ""},
};
#define NFIXTURES (sizeof fixtures / sizeof fixtures[0])

/* Make f again if it is gone (an input deleted it, or it was never made). */
static void ensure(fixture *f)
{
    char req[1024], out[4096];
    if (f->id[0]) {
        int n = snprintf(req, sizeof req,
                         "GET %s/%s HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer "
                         "tok-alice\r\nConnection: close\r\n\r\n",
                         f->path, f->id);
        exchange(req, (size_t)n, out, sizeof out);
        if (strncmp(out, "HTTP/1.1 200", 12) == 0) return;
    }
    int n = snprintf(req, sizeof req,
                     "POST %s HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer tok-alice\r\n"
                     "Content-Type: application/json\r\nContent-Length: %zu\r\n"
                     "Connection: close\r\n\r\n%s",
                     f->path, strlen(f->body), f->body);
    exchange(req, (size_t)n, out, sizeof out);
    const char *p = strstr(out, "\"id\":\"");
    const char *e = p ? strchr(p + 6, '"') : NULL;
    snprintf(f->id, sizeof f->id, "%.*s", e ? (int)(e - p - 6) : 0, e ? p + 6 : "");
}

/* The input with every placeholder replaced by its fixture's id (malloc'd, *len bytes). */
static char *substitute(const uint8_t *data, size_t size, size_t *len)
{
    char *out = malloc(size * 21 + 1); /* a 3-byte placeholder becomes at most 63 bytes */
    size_t n = 0;
    if (!out) abort();
    for (size_t i = 0; i < size;) {
        size_t k = 0;
        while (k < NFIXTURES && !(i + 3 <= size && memcmp(data + i, fixtures[k].name, 3) == 0))
            k++;
        if (k < NFIXTURES) {
            size_t m = strlen(fixtures[k].id);
            memcpy(out + n, fixtures[k].id, m);
            n += m;
            i += 3;
        } else {
            out[n++] = (char)data[i++];
        }
    }
    *len = n;
    return out;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    signal(SIGPIPE, SIG_IGN);
    char tokens[96], err[512];
    write_tokens(tokens, sizeof tokens);
    char *args[] = {"foamd",
                    "--port",
                    "0",
                    "--quiet",
                    "--threads",
                    "2",
                    "--tokens",
                    tokens,
                    "--cors-origin",
                    "https://lab.example",
                    "--max-sessions",
                    "16",
                    "--max-cells-meanfield",
                    "100000",
                    "--max-cells-network",
                    "2000",
                    "--max-cells-kinetic",
                    "100000",
                    "--max-ensemble-replicas",
                    "4",
                    "--max-ensemble-times",
                    "16",
                    "--memory-budget",
                    "268435456",
                    NULL};
    cfg_defaults(&S.cfg);
    if (cfg_parse(&S.cfg, (int)(sizeof args / sizeof args[0]) - 1, args, err, sizeof err) != 0 ||
        !(S.tokens = auth_load(tokens, err, sizeof err)) || srv_open(&S, stderr, err, sizeof err)) {
        fprintf(stderr, "fuzz_http: cannot start the server: %s\n", err);
        abort();
    }
    unlink(tokens);
    for (size_t k = 0; k < NFIXTURES; k++)
        ensure(&fixtures[k]);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t len;
    char *req = substitute(data, size, &len);
    char answer[256];
    exchange(req, len, answer, sizeof answer);
    free(req);
    if (memmem(data, size, "DELETE", 6) || memmem(data, size, "delete", 6))
        for (size_t k = 0; k < NFIXTURES; k++)
            ensure(&fixtures[k]);
    return 0;
}
