/* notify.h -- the service manager's readiness protocol (sd_notify), without libsystemd. */
#ifndef FOAMD_NOTIFY_H
#define FOAMD_NOTIFY_H

/* Send state ("READY=1", "RELOADING=1", "STOPPING=1", optionally with "\nSTATUS=...") and
 * this process's MAINPID to $NOTIFY_SOCKET. Returns 1 when sent, 0 when there is no
 * $NOTIFY_SOCKET, -1 on failure (errno set). */
int notify_send(const char *state);

#endif
