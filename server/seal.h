/* seal.h -- the store's row seals and state digests (store.c).
 *
 * A seal is a checksum over every column of a stored row, kept in the row: a row changed
 * after it was written (by hand, a bad disk that SQLite's own checks let through, a bug)
 * no longer matches it. A digest names the state a step reached (its histogram and
 * counters), kept with the step: a replay that lands elsewhere than what was acknowledged
 * is found, not served. Both are 32 hex digits of SHA-256 (the first 128 bits); neither is
 * a signature: whoever can write the file can write seals too. */
#ifndef FOAMD_SEAL_H
#define FOAMD_SEAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "model.h"

#define SEAL_HEX 33 /* 32 hex digits and a NUL */

/* A seal being computed: the row's table, then each column in order. */
typedef struct seal {
    model_buf b;
    bool nomem;
} seal;

void seal_begin(seal *s, const char *table);
void seal_text(seal *s, const char *text); /* NULL: an SQL NULL */
void seal_int(seal *s, int64_t v);
void seal_real(seal *s, double v);
void seal_null(seal *s);
void seal_bytes(seal *s, const void *p, size_t n);
/* The seal's hex into hex and the state freed: 0, or -1 out of memory (hex then ""). */
int seal_end(seal *s, char hex[SEAL_HEX]);
/* True if the seal just computed equals stored (NULL: none stored, never equal). */
bool seal_matches(const char hex[SEAL_HEX], const char *stored);

/* The digest of m's state: its ruptures, cells and histogram. 0, or -1 (out of memory). */
int state_digest(const model *m, char hex[SEAL_HEX]);

/* The seal of a row of each table of the store (store.c has the layout), into out ("" out
 * of memory, which matches nothing). */
void seal_session(const char *id, const char *owner, const char *spec, int64_t seed,
                  char out[SEAL_HEX]);
/* A step row; has_* false for a NULL column. */
typedef struct step_row {
    const char *session;
    int64_t seq, ruptures, performed, total;
    bool has_ruptures, has_until;
    double until_time, seconds;
    const char *digest; /* NULL: none */
} step_row;
void seal_step(const step_row *r, char out[SEAL_HEX]);
/* A checkpoint row: its blob by its length and its last 8 bytes (the blob's own checksum,
 * which model_load verifies). */
void seal_checkpoint(const char *id, int64_t seq, const void *blob, size_t len, char out[SEAL_HEX]);
void seal_record(const char *id, int64_t after, const char *body, char out[SEAL_HEX]);
/* The same as SQL functions on db, seal_session(id, owner, spec, seed), seal_step(session,
 * seq, ruptures, until_time, performed, total, seconds, digest), seal_checkpoint(session,
 * seq, blob), seal_record(session, after_seq, body): for the store's upgrade (and tests that
 * seal rows they change). SQLite's result code. */
struct sqlite3;
int seal_sql_functions(struct sqlite3 *db);

#endif
