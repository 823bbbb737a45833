/* test_notify.c -- the readiness protocol of a Type=notify service, with the real binary and
 * a datagram socket standing in for systemd's: READY=1 (with foamd's MAINPID) once the stored
 * sessions are restored and the port answers, RELOADING=1 then READY=1 around a SIGHUP,
 * STOPPING=1 at SIGTERM; on a socket path and on an abstract ('@') name. */
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* A datagram socket bound to name (a path, or '@' and an abstract name). */
static int listen_on(const char *name)
{
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    struct sockaddr_un a;
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    size_t n = strlen(name);
    memcpy(a.sun_path, name, n);
    if (name[0] == '@') a.sun_path[0] = '\0';
    if (fd < 0 ||
        bind(fd, (struct sockaddr *)&a, (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n)))
        return -1;
    return fd;
}

/* The next datagram (30 s at most) into buf; "" on a timeout. */
static const char *next_state(int fd, char *buf, size_t cap)
{
    buf[0] = '\0';
    struct pollfd p = {fd, POLLIN, 0};
    if (poll(&p, 1, 30000) != 1) return buf;
    ssize_t n = recv(fd, buf, cap - 1, 0);
    buf[n > 0 ? n : 0] = '\0';
    return buf;
}

static void check_state(int fd, const char *state)
{
    char buf[1024], pid[32];
    next_state(fd, buf, sizeof buf);
    snprintf(pid, sizeof pid, "MAINPID=%ld", (long)D.pid);
    CHECKF(strncmp(buf, state, strlen(state)) == 0 && strstr(buf, pid), "got '%s', expected %s",
           buf, state);
}

static void run(const char *name, const char *data_dir, bool restored)
{
    int fd = listen_on(name);
    CHECK(fd >= 0);
    setenv("NOTIFY_SOCKET", name, 1); /* the daemon inherits it */
    const char *args[] = {"--data-dir", data_dir, NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    unsetenv("NOTIFY_SOCKET");
    check_state(fd, "READY=1\nSTATUS=serving on port");
    /* ready means restored: the session a previous run stored is listed at once */
    if (restored)
        CHECK(count_sessions() == 1);
    else {
        char id[32];
        create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,\"seed\":2}", id);
    }
    CHECK(kill(D.pid, SIGHUP) == 0);
    check_state(fd, "RELOADING=1");
    check_state(fd, "READY=1");
    pid_t pid = D.pid;
    CHECK(kill(pid, SIGTERM) == 0);
    check_state(fd, "STOPPING=1");
    CHECK(daemon_stop(&D) == 0);
    close(fd);
}

int main(void)
{
    char dir[] = "/tmp/foamd-notify-XXXXXX", sock[128], data[128], abstract[64];
    CHECK(mkdtemp(dir) != NULL);
    snprintf(sock, sizeof sock, "%s/notify", dir);
    snprintf(data, sizeof data, "%s/data", dir);
    snprintf(abstract, sizeof abstract, "@foamd-test-notify-%ld", (long)getpid());
    run(sock, data, false);
    run(abstract, data, true);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return TEST_DONE();
}
