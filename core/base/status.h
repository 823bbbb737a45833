/* status.h -- the status codes and error record every layer of the core returns.
 *
 * The foam geometry (core/foam), the models (core/) and the network model (core/network) all
 * report failure the same way: an int that is MODEL_OK or one of the MODEL_E* codes below,
 * and, where the caller passes one, a model_error holding the code and a message that names
 * what was wrong. It lives below every other core folder so that each of them can use it
 * without reaching up into the model interface. */
#ifndef FOAM_STATUS_H
#define FOAM_STATUS_H

enum {
    MODEL_OK = 0,
    MODEL_EINVAL = 1,     /* an option or request value is invalid (client error) */
    MODEL_ENOMEM = 2,     /* allocation failed; the instance (if any) is unchanged */
    MODEL_ELIMIT = 3,     /* over a model limit (e.g. cells for this preset) */
    MODEL_ENOTSUP = 4,    /* the model or instance lacks this feature (e.g. SVG) */
    MODEL_ENUMERIC = 5,   /* numerical failure; the instance keeps its last good state */
    MODEL_ECANCELLED = 6, /* a build saw its cancel flag set (model_params.cancel): none made */
};

typedef struct model_error {
    int code;
    char msg[256];
} model_error;

/* Set err (which may be NULL) to code and a printf-style message; returns code. */
int model_error_set(model_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
