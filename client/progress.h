/* progress.h -- foamctl's Ctrl-C flag and the progress bar it draws on a terminal's stderr. */
#ifndef FOAMCTL_PROGRESS_H
#define FOAMCTL_PROGRESS_H

#include <stdbool.h>

/* Catch SIGINT from now on: it only sets the flag prog_interrupted() reads (no restart of
 * interrupted system calls, so waits end promptly). Returns 0 or -1. */
int prog_catch_sigint(void);
/* True once SIGINT arrived. This function can't fail. */
bool prog_interrupted(void);
/* True if a progress bar should be drawn: stderr is a terminal and TERM is not "dumb". */
bool prog_enabled(void);
/* Redraw the bar in place: fraction in [0, 1], or < 0 when unknown; text follows the bar.
 * Does nothing unless prog_enabled(). */
void prog_draw(double fraction, const char *text);
/* Erase a drawn bar (no-op if none is drawn). */
void prog_clear(void);
/* Monotonic clock in seconds. */
double prog_now(void);

#endif
