/* wire.c -- the benchmarks' raw HTTP/1.1 client; see wire.h. */
#define _GNU_SOURCE /* strcasestr */
#include "wire.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

double wire_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int wire_connect(const char *host, int port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    if (fd < 0 || inet_pton(AF_INET, host, &a.sin_addr) != 1 ||
        connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        if (fd >= 0) close(fd);
        return -1;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

int wire_request(int fd, const char *method, const char *path, const char *body, char *out,
                 size_t cap)
{
    char req[1024];
    int n = snprintf(req, sizeof req,
                     "%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\n%sContent-Length: %zu\r\n\r\n%s", method,
                     path, body ? "Content-Type: application/json\r\n" : "",
                     body ? strlen(body) : 0, body ? body : "");
    if (n < 0 || (size_t)n >= sizeof req || write(fd, req, (size_t)n) != n) return -1;
    static __thread char buf[1 << 16];
    size_t have = 0;
    char *hdr_end = NULL;
    while (!hdr_end) {
        if (have >= sizeof buf - 1) return -1;
        ssize_t k = read(fd, buf + have, sizeof buf - 1 - have);
        if (k <= 0) return -1;
        have += (size_t)k;
        buf[have] = '\0';
        hdr_end = strstr(buf, "\r\n\r\n");
    }
    int status = atoi(buf + 9);
    const char *cl = strcasestr(buf, "Content-Length:");
    size_t len = cl ? (size_t)atol(cl + 15) : 0;
    size_t hdr = (size_t)(hdr_end + 4 - buf);
    if (hdr + len > sizeof buf - 1) return -1;
    while (have < hdr + len) {
        ssize_t k = read(fd, buf + have, sizeof buf - 1 - have);
        if (k <= 0) return -1;
        have += (size_t)k;
    }
    if (out && cap) {
        size_t m = len < cap - 1 ? len : cap - 1;
        memcpy(out, buf + hdr, m);
        out[m] = '\0';
    }
    return status;
}
