/* progress.c -- foamctl's SIGINT flag and terminal progress bar. */
#include "progress.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t prog_sigint;
static bool prog_drawn;

static void prog_on_sigint(int sig)
{
    (void)sig;
    prog_sigint = 1;
}

int prog_catch_sigint(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = prog_on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    return sigaction(SIGINT, &sa, NULL);
}

bool prog_interrupted(void)
{
    return prog_sigint != 0;
}

bool prog_enabled(void)
{
    const char *term = getenv("TERM");
    return isatty(STDERR_FILENO) && !(term && strcmp(term, "dumb") == 0);
}

void prog_draw(double fraction, const char *text)
{
    if (!prog_enabled()) return;
    enum { WIDTH = 30 };
    char bar[WIDTH + 1];
    if (fraction >= 0) {
        if (fraction > 1) fraction = 1;
        int fill = (int)(fraction * WIDTH + 0.5);
        for (int i = 0; i < WIDTH; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[WIDTH] = '\0';
        fprintf(stderr, "\r[%s] %3d%%  %s\033[K", bar, (int)(fraction * 100), text);
    } else {
        fprintf(stderr, "\r%s\033[K", text);
    }
    fflush(stderr);
    prog_drawn = true;
}

void prog_clear(void)
{
    if (!prog_drawn) return;
    fputs("\r\033[K", stderr);
    fflush(stderr);
    prog_drawn = false;
}

double prog_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}
