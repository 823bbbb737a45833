/* spawn.c -- starting and stopping a foamd for tests and benchmarks; see spawn.h. */
#include "spawn.h"

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

/* The exit status waitpid's st stands for. */
static int exit_code(int st)
{
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

pid_t foamd_spawn(const char *foamd, const char *const *args, int *port, int *exit_status)
{
    enum { ARGS_MAX = 60 };
    if (exit_status) *exit_status = -1;
    const char *argv[ARGS_MAX + 5] = {foamd, "--port", "0", "--quiet"};
    int n = 4;
    for (int i = 0; args && args[i]; i++) {
        if (i == ARGS_MAX) return -1;
        argv[n++] = args[i];
    }
    argv[n] = NULL;
    int fds[2];
    if (pipe(fds)) return -1;
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        return -1;
    }
    if (pid == 0) {
        dup2(fds[1], 1);
        close(fds[0]);
        close(fds[1]);
        execv(foamd, (char *const *)argv);
        _exit(127);
    }
    close(fds[1]);
    FILE *f = fdopen(fds[0], "r");
    char line[256] = "";
    bool got = f && fgets(line, sizeof line, f) != NULL;
    if (f)
        fclose(f);
    else
        close(fds[0]);
    /* http://, or https:// with --tls-cert */
    const char *p = got ? strstr(line, "://127.0.0.1:") : NULL;
    if (!p) {
        int st = 0;
        if (waitpid(pid, &st, 0) == pid && exit_status) *exit_status = exit_code(st);
        return -1;
    }
    *port = atoi(p + strlen("://127.0.0.1:"));
    return pid;
}

int foamd_stop(pid_t pid, int sig)
{
    if (pid <= 0) return -1; /* never kill(-1, ...) */
    kill(pid, sig);
    int st = 0;
    if (waitpid(pid, &st, 0) != pid) return -1;
    return exit_code(st);
}
