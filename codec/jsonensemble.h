/* jsonensemble.h -- the ensemble spec as JSON, and its result as JSON or CSV text.
 *
 * One file for both programs that run ensembles: the daemon (POST /v1/ensembles) and the MPI
 * batch program foam-ensemble. Both parse a spec with ensj_parse and render the reduced
 * result with ensj_render, so for the same spec and seed their answers are the same bytes.
 *
 * The spec is a session create request (model, preset, cells, model options) plus:
 *   replicas  R >= 1 (1 for a deterministic model)
 *   seed      base seed; replica r's seed is ens_replica_seed(seed, r)
 *   times     ascending list, or {"from": a, "to": b, "every": dt} = a, a + dt, ... <= b
 *   K         largest side number reported (p_3..p_K, u_3..u_K), default ENSJ_K_DEFAULT
 *   paths     true: the result also holds every replica's values (JSON only) */
#ifndef FOAMD_JSONENSEMBLE_H
#define FOAMD_JSONENSEMBLE_H

#include <jansson.h>

#include "ensemble.h"
#include "jsonmodel.h"

#define ENSJ_K_DEFAULT 12

/* The limits a spec is checked against (named settings in the daemon, options of
 * foam-ensemble). */
typedef struct ensj_limits {
    uint64_t max_replicas;
    uint64_t max_times;
    uint64_t max_points; /* replicas x times */
} ensj_limits;

/* A parsed spec. spec.params borrows strings from body (held here). */
typedef struct ensj_spec {
    ens_spec spec;
    bool paths, has_seed; /* has_seed false: the caller sets spec.params.seed */
    jm_params_buf pb;
    double *times;
    json_t *body;
} ensj_spec;

/* Why a spec was refused: an HTTP status (422, or 413 for a size limit), a problem type and a
 * message naming the field. */
typedef struct ensj_error {
    int status;
    const char *type;
    char msg[256];
} ensj_error;

/* Parse and check body (everything but the cell limit, which is the caller's: it depends on
 * the model). Returns 0 and fills out (threads = 1: the caller's to set), or -1 with e set
 * and out empty. Always pair a 0 with ensj_spec_free. */
int ensj_parse(json_t *body, const ensj_limits *lim, ensj_spec *out, ensj_error *e);
void ensj_spec_free(ensj_spec *s);

/* A session's "record": a list of times, {"times": [...], "K": k}, or {"every": dt,
 * "from": 0, "to": (the last of max_times times), "K": ENSJ_K_DEFAULT}; either object may add
 * "statistics": names of scalar statistics of cls to record at each time (into
 * stats[0..REC_STATS_MAX), static names). Returns 0 with *times malloc'd (the caller frees),
 * or -1 with e set. */
int ensj_record(json_t *v, const ensj_limits *lim, const model_class *cls, double **times,
                size_t *n, unsigned *kmax, const char **stats, size_t *nstats, ensj_error *e);

/* The provenance of a spec whose seed is set (provenance.h): the body as received, with its
 * own copy of it, so the object shares nothing with the spec. NULL on allocation failure. */
json_t *ensj_provenance(const ensj_spec *s);

/* The result of a parsed spec as text (malloc'd, NUL-terminated, *len bytes, ending in a
 * newline): JSON with the spec's provenance, or CSV with one header row and one row per time
 * (no paths, no provenance). NULL on allocation failure. */
char *ensj_render(const ensj_spec *s, const ens_result *r, bool csv, size_t *len);

#endif
