/* seal.c -- the store's row seals and state digests (seal.h).
 *
 * A column goes into the hashed text as a tag byte (t text, i integer, r real, n null, b
 * bytes), its length as 8 little-endian bytes, then its bytes (integers and reals as their 8
 * little-endian bytes): no two different rows give the same text. */
#include "seal.h"

#include <string.h>

#include <sqlite3.h>

#include "sha256.h"

static void put(seal *s, char tag, const void *p, size_t n)
{
    unsigned char head[9];
    head[0] = (unsigned char)tag;
    for (int i = 0; i < 8; i++)
        head[1 + i] = (unsigned char)((uint64_t)n >> (8 * i));
    if (model_buf_append(&s->b, (const char *)head, sizeof head) ||
        (n && model_buf_append(&s->b, p, n)))
        s->nomem = true;
}

static void put_u64(seal *s, char tag, uint64_t v)
{
    unsigned char b[8];
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    put(s, tag, b, sizeof b);
}

void seal_begin(seal *s, const char *table)
{
    memset(s, 0, sizeof *s);
    put(s, 't', table, strlen(table));
}

void seal_text(seal *s, const char *text)
{
    if (text)
        put(s, 't', text, strlen(text));
    else
        seal_null(s);
}

void seal_int(seal *s, int64_t v)
{
    put_u64(s, 'i', (uint64_t)v);
}

void seal_real(seal *s, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u64(s, 'r', bits);
}

void seal_null(seal *s)
{
    put(s, 'n', NULL, 0);
}

void seal_bytes(seal *s, const void *p, size_t n)
{
    put(s, 'b', p, n);
}

int seal_end(seal *s, char hex[SEAL_HEX])
{
    hex[0] = '\0';
    bool ok = !s->nomem;
    if (ok) {
        char full[65];
        sha256_hex(s->b.data, s->b.len, full);
        memcpy(hex, full, SEAL_HEX - 1);
        hex[SEAL_HEX - 1] = '\0';
    }
    model_buf_free(&s->b);
    return ok ? 0 : -1;
}

bool seal_matches(const char hex[SEAL_HEX], const char *stored)
{
    return stored && hex[0] && strcmp(hex, stored) == 0;
}

int state_digest(const model *m, char hex[SEAL_HEX])
{
    model_summary sum;
    model_get_summary(m, &sum);
    model_hist h = {0};
    int rc = model_get_histogram(m, &h, NULL);
    seal s;
    seal_begin(&s, "state");
    seal_int(&s, (int64_t)sum.ruptures);
    seal_real(&s, sum.cells);
    for (size_t i = 0; !rc && i < h.n; i++) {
        seal_int(&s, h.v[i].sides);
        seal_real(&s, h.v[i].count);
    }
    model_hist_free(&h);
    if (rc) {
        model_buf_free(&s.b);
        hex[0] = '\0';
        return -1;
    }
    return seal_end(&s, hex);
}

/* ---- the rows of each table ---- */

void seal_session(const char *id, const char *owner, const char *spec, int64_t seed,
                  char out[SEAL_HEX])
{
    seal s;
    seal_begin(&s, "sessions");
    seal_text(&s, id);
    seal_text(&s, owner);
    seal_text(&s, spec);
    seal_int(&s, seed);
    seal_end(&s, out);
}

void seal_step(const step_row *r, char out[SEAL_HEX])
{
    seal s;
    seal_begin(&s, "steps");
    seal_text(&s, r->session);
    seal_int(&s, r->seq);
    if (r->has_ruptures)
        seal_int(&s, r->ruptures);
    else
        seal_null(&s);
    if (r->has_until)
        seal_real(&s, r->until_time);
    else
        seal_null(&s);
    seal_int(&s, r->performed);
    seal_int(&s, r->total);
    seal_real(&s, r->seconds);
    seal_text(&s, r->digest);
    seal_end(&s, out);
}

/* A checkpoint row: the blob by its length and its last 8 bytes (its own checksum). */
void seal_checkpoint(const char *id, int64_t seq, const void *blob, size_t len, char out[SEAL_HEX])
{
    seal s;
    seal_begin(&s, "checkpoints");
    seal_text(&s, id);
    seal_int(&s, seq);
    seal_int(&s, (int64_t)len);
    size_t tail = blob ? (len > 8 ? 8 : len) : 0;
    seal_bytes(&s, tail ? (const char *)blob + len - tail : "", tail);
    seal_end(&s, out);
}

void seal_record(const char *id, int64_t after, const char *body, char out[SEAL_HEX])
{
    seal s;
    seal_begin(&s, "records");
    seal_text(&s, id);
    seal_int(&s, after);
    seal_text(&s, body);
    seal_end(&s, out);
}

/* ---- as SQL functions ---- */
static void sql_seal_session(sqlite3_context *c, int n, sqlite3_value **v)
{
    (void)n;
    char out[SEAL_HEX];
    seal_session((const char *)sqlite3_value_text(v[0]), (const char *)sqlite3_value_text(v[1]),
                 (const char *)sqlite3_value_text(v[2]), sqlite3_value_int64(v[3]), out);
    sqlite3_result_text(c, out, -1, SQLITE_TRANSIENT);
}

static void sql_seal_step(sqlite3_context *c, int n, sqlite3_value **v)
{
    (void)n;
    step_row r = {.session = (const char *)sqlite3_value_text(v[0]),
                  .seq = sqlite3_value_int64(v[1]),
                  .has_ruptures = sqlite3_value_type(v[2]) != SQLITE_NULL,
                  .ruptures = sqlite3_value_int64(v[2]),
                  .has_until = sqlite3_value_type(v[3]) != SQLITE_NULL,
                  .until_time = sqlite3_value_double(v[3]),
                  .performed = sqlite3_value_int64(v[4]),
                  .total = sqlite3_value_int64(v[5]),
                  .seconds = sqlite3_value_double(v[6]),
                  .digest = (const char *)sqlite3_value_text(v[7])};
    char out[SEAL_HEX];
    seal_step(&r, out);
    sqlite3_result_text(c, out, -1, SQLITE_TRANSIENT);
}

static void sql_seal_checkpoint(sqlite3_context *c, int n, sqlite3_value **v)
{
    (void)n;
    char out[SEAL_HEX];
    seal_checkpoint((const char *)sqlite3_value_text(v[0]), sqlite3_value_int64(v[1]),
                    sqlite3_value_blob(v[2]), (size_t)sqlite3_value_bytes(v[2]), out);
    sqlite3_result_text(c, out, -1, SQLITE_TRANSIENT);
}

static void sql_seal_record(sqlite3_context *c, int n, sqlite3_value **v)
{
    (void)n;
    char out[SEAL_HEX];
    seal_record((const char *)sqlite3_value_text(v[0]), sqlite3_value_int64(v[1]),
                (const char *)sqlite3_value_text(v[2]), out);
    sqlite3_result_text(c, out, -1, SQLITE_TRANSIENT);
}

int seal_sql_functions(sqlite3 *db)
{
    int rc = sqlite3_create_function(db, "seal_session", 4, SQLITE_UTF8, NULL, sql_seal_session,
                                     NULL, NULL);
    if (!rc)
        rc = sqlite3_create_function(db, "seal_step", 8, SQLITE_UTF8, NULL, sql_seal_step, NULL,
                                     NULL);
    if (!rc)
        rc = sqlite3_create_function(db, "seal_checkpoint", 3, SQLITE_UTF8, NULL,
                                     sql_seal_checkpoint, NULL, NULL);
    if (!rc)
        rc = sqlite3_create_function(db, "seal_record", 3, SQLITE_UTF8, NULL, sql_seal_record, NULL,
                                     NULL);
    return rc;
}
