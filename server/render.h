/* render.h -- heavy answers (a session's series, its statistics): built off the HTTP workers,
 * once for all the readers that ask for the same thing at the same time, and counted against
 * the memory budget from before they are built until their last reader has been sent them.
 *
 * A handler names what it wants by a key and a version (the state it is rendered from), an
 * upper bound of the bytes the rendering needs at its peak, and the function that renders it.
 * If a reader of the same key and version is being answered, the text being sent (or being
 * built) is shared; else a thread of its own builds it (one of max-renders slots, 503 when
 * none is free) while the request waits with its connection suspended. The bound is reserved
 * from the memory budget before anything is built (503 over the budget) and shrunk to the
 * text's size once it is built; the text and its reservation go when the last response
 * holding it is freed (sent, or its client gone). */
#ifndef FOAMD_RENDER_H
#define FOAMD_RENDER_H

#include "http.h"

typedef struct render_hub render_hub;

render_hub *render_hub_new(void);
/* Called once no request and no render thread can use the hub (after the HTTP daemon and the
 * session table's jobs have stopped). */
void render_hub_free(render_hub *h);

/* Why a rendering failed: the answer's status, problem type and detail. */
typedef struct render_error {
    unsigned status;
    const char *type;
    char msg[256];
} render_error;

/* What a handler asks for. fn runs in the render thread with ctx: 0 with a malloc'd text of
 * *len bytes in *text, or -1 with err filled. ctx is freed with ctx_free (may be NULL) in
 * every case, once fn has run or it is known not to run. */
typedef struct render_req {
    char key[96];     /* what is rendered: readers of one key and version share one text */
    uint64_t version; /* the state it is rendered from */
    size_t bound;     /* bytes the rendering holds at most at its peak */
    const char *ctype;
    int (*fn)(void *ctx, char **text, size_t *len, render_error *err);
    void *ctx;
    void (*ctx_free)(void *ctx);
} render_req;

/* Answer r with q's text: shared with another reader, or rendered for it (the connection
 * suspended meanwhile). Queues a 503 (max-renders, memory-budget) when it cannot start. */
enum MHD_Result render_answer(http_req *r, render_req *q);

/* Renderings being built now and texts held by responses (for tests and metrics). */
void render_hub_counts(render_hub *h, size_t *building, size_t *held_bytes);

#endif
