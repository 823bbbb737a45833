/* spawn.h -- start a real foamd on a free loopback port and stop it: the one way the API
 * tests (tests/api/daemon.c) and the benchmarks that talk to a daemon (soak, SSE,
 * durability) start theirs. */
#ifndef FOAM_TEST_SPAWN_H
#define FOAM_TEST_SPAWN_H

#include <sys/types.h>

/* Run foamd --port 0 --quiet ARGS (args NULL-terminated, may be NULL; at most 60) and wait
 * for its "listening on http://127.0.0.1:PORT" line (or https://). Returns its pid with *port set,
 * or -1 if it did not start (then, when exit_status is not NULL, *exit_status is its exit status,
 * 128 + the signal that ended it, or -1 if it could not be run at all). */
pid_t foamd_spawn(const char *foamd, const char *const *args, int *port, int *exit_status);
/* Send sig and wait for the daemon; its exit status (128 + signal if a signal ended it), or
 * -1 if pid is not a daemon started here (pid <= 0 is never signalled). */
int foamd_stop(pid_t pid, int sig);

#endif
