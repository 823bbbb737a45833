/* notify.c -- telling systemd (Type=notify) that foamd is ready, reloading or stopping.
 *
 * The service manager passes a datagram socket in $NOTIFY_SOCKET (a path, or an abstract
 * name written with a leading '@'); a state is one datagram of "NAME=value" lines, e.g.
 * "READY=1\nMAINPID=42". That is the whole of sd_notify(3)'s protocol, which systemd
 * documents as stable, so foamd speaks it here in a few lines instead of linking
 * libsystemd. Without $NOTIFY_SOCKET (foamd run by hand, or by the tests) nothing is sent. */
#include "notify.h"

#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

int notify_send(const char *state)
{
    const char *path = getenv("NOTIFY_SOCKET");
    if (!path || !*path) return 0;
    struct sockaddr_un a;
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    size_t n = strlen(path);
    if ((path[0] != '/' && path[0] != '@') || n >= sizeof a.sun_path) return -1;
    memcpy(a.sun_path, path, n);
    if (path[0] == '@') a.sun_path[0] = '\0'; /* an abstract socket */
    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    char msg[512];
    int len = snprintf(msg, sizeof msg, "%s\nMAINPID=%ld", state, (long)getpid());
    ssize_t sent = len > 0 && (size_t)len < sizeof msg
                       ? sendto(fd, msg, (size_t)len, MSG_NOSIGNAL, (struct sockaddr *)&a,
                                (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n))
                       : -1;
    int saved = errno;
    close(fd);
    errno = saved;
    return sent == len ? 1 : -1;
}
