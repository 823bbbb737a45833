/* headwatch.h -- the deadline on a connection's request heads (--header-deadline): a
 * connection whose next request's headers are not complete that many seconds after it was
 * accepted, or after its previous request was answered, is shut down. See headwatch.c for
 * how and why. */
#ifndef FOAMD_HEADWATCH_H
#define FOAMD_HEADWATCH_H

typedef struct headwatch headwatch;

/* Start the sweeper thread. Returns NULL when out of memory or threads. */
headwatch *hw_start(double deadline);
/* Stop the sweeper and free everything; call after MHD has stopped (no more callbacks). */
void hw_stop(headwatch *w);

/* From MHD's callbacks (any of its threads). hw_opened, at NOTIFY_STARTED, watches socket fd
 * and returns the connection's token (NULL when out of memory: the connection is then not
 * watched, and the other calls accept NULL). hw_head_done, at the access handler's first
 * call, ends the watch. hw_closed, at NOTIFY_CLOSED (before MHD closes fd), frees the token. */
void *hw_opened(headwatch *w, int fd);
void hw_head_done(headwatch *w, void *token);
/* hw_head_again, at the completion of an answered request, watches the connection's next
 * head from now (no-op unless its head was done). */
void hw_head_again(headwatch *w, void *token);
void hw_closed(headwatch *w, void *token);

#endif
