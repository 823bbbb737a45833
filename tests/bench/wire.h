/* wire.h -- the benchmarks' raw HTTP/1.1 client on loopback: one connect, one request and its
 * whole answer, read on the caller's thread. The benchmarks time foamd itself, so they speak
 * the protocol on plain sockets; requests name Host 127.0.0.1, as foamd accepts loopback names (no
 * client library between the clock and the daemon). */
#ifndef FOAM_BENCH_WIRE_H
#define FOAM_BENCH_WIRE_H

#include <stddef.h>

/* Monotonic clock in seconds. Can't fail. */
double wire_now(void);
/* A TCP connection to host (an IPv4 address, e.g. 127.0.0.1) and port with Nagle off; the
 * descriptor, or -1. */
int wire_connect(const char *host, int port);
/* Send one request on fd (a body is sent as application/json) and read the whole answer;
 * returns the status, or -1 on a transport error. The body goes to out (if not NULL, up to
 * cap - 1 bytes and a NUL). Answers of up to 64 KiB; each thread has its own buffer. */
int wire_request(int fd, const char *method, const char *path, const char *body, char *out,
                 size_t cap);

#endif
