/* jsonsession.h -- a session's state as response objects (jsonsession.c). */
#ifndef FOAMD_JSONSESSION_H
#define FOAMD_JSONSESSION_H

#include <jansson.h>

#include "session.h"

/* Response objects built from a consistent copy of a session's state. NULL on ENOMEM. */
json_t *jm_session(session *s);
/* The same with the large inputs themselves in options (GET ?include=foam). */
json_t *jm_session_full(session *s);
json_t *jm_session_view(const sess_view *v);
json_t *jm_gel(session *s);
/* The histogram answer as JSON text (malloc'd, *len bytes, NUL-terminated), rendered once
 * per snapshot and cached in the session; NULL on allocation failure. */
char *jm_histogram_text(session *s, size_t *len);
/* An operation state as reported in "state" ("none", "running", "done", ...). */
const char *jm_op_state_name(op_state s);
/* The stop reason of a finished operation, as reported in "stop". */
const char *jm_stop_name(const sess_op *op);

#endif
