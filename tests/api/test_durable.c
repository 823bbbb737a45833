/* test_durable.c -- --data-dir against real daemons: a restart (orderly or SIGKILL) loses no
 * answered create, step or delete and every session equals its replay from scratch; a
 * damaged store (truncated, checksum, format, invalid checkpoint, replay mismatch) stops the
 * daemon from starting and --check-data names it; a full store answers 503 and loses nothing.
 *
 * "Equals its replay" is checked against a session built from scratch in the same daemon
 * (same spec and seed) and stepped the same total ruptures: every model promises that
 * stepping k1 then k2 gives the state k1 + k2 gives, so histograms must agree exactly. */
#define _GNU_SOURCE /* unshare (the full-disk test's own mount namespace) */
#include <curl/curl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "model.h"
#include "seal.h"
#include "test.h"

/* ---- client helpers ---- */

/* The session's histogram counts as canonical text (malloc'd; "" if it has none), and its
 * ruptures in *ruptures. */
static char *counts(const char *base, const char *id, long long *ruptures)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/histogram", id);
    test_resp r;
    long st = call_status(base, "GET", path, NULL, &r);
    char *text = NULL;
    if (st == 200 && r.json) {
        text = json_dumps(json_object_get(r.json, "counts"), JSON_SORT_KEYS | JSON_COMPACT);
        if (ruptures) *ruptures = json_integer_value(json_object_get(r.json, "ruptures"));
    }
    test_resp_free(&r);
    return text ? text : strdup("");
}

/* The session's provenance object as canonical text (malloc'd; "" if none). */
static char *provenance(const char *base, const char *id)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    test_resp r;
    char *text = NULL;
    if (call_status(base, "GET", path, NULL, &r) == 200 && r.json)
        text = json_dumps(json_object_get(r.json, "provenance"), JSON_SORT_KEYS | JSON_COMPACT);
    test_resp_free(&r);
    return text ? text : strdup("");
}

/* The session built from scratch from body, stepped total ruptures, has the counts of id. */
static void check_replay(const char *base, const char *id, const char *body)
{
    long long total = -1, t2 = -1;
    char *have = counts(base, id, &total);
    char ref[32], req[64];
    create_at(base, body, ref);
    snprintf(req, sizeof req, "{\"ruptures\":%lld}", total);
    if (total > 0) CHECK(step_at(base, ref, req) == 200);
    char *want = counts(base, ref, &t2);
    CHECKF(total == t2 && strcmp(have, want) == 0 && have[0], "%s (%lld ruptures) %s vs %s", id,
           total, have, want);
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s", ref);
    CHECK(call_status(base, "DELETE", path, NULL, NULL) == 204);
    free(have);
    free(want);
}

static int start(test_daemon *d, const char *dir, const char *extra)
{
    const char *args[8] = {"--data-dir", dir, NULL};
    int n = 2;
    char buf[256];
    if (extra) {
        snprintf(buf, sizeof buf, "%s", extra);
        for (char *tok = strtok(buf, " "); tok && n < 7; tok = strtok(NULL, " "))
            args[n++] = tok;
        args[n] = NULL;
    }
    int ex = 0;
    int rc = daemon_start(d, args, &ex);
    return rc ? -(ex ? ex : 1000) : 0;
}

static void new_dir(char *dir, size_t len)
{
    snprintf(dir, len, "/tmp/foamd-durable-XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
}

static void remove_dir(const char *dir)
{
    const char *files[] = {"foamd.db", "foamd.db-wal", "foamd.db-shm", "foamd.lock"};
    char p[512];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, files[i]);
        unlink(p);
    }
    rmdir(dir);
}

static void sigkill(test_daemon *d)
{
    kill(d->pid, SIGKILL);
    waitpid(d->pid, NULL, 0);
    d->pid = 0;
}

/* ---- restart ---- */

#define NSPEC 7
#define SPEC_RECORDED 3 /* specs[3] records a series */
static const char *const specs[NSPEC] = {
    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":5000,\"seed\":11}",
    "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"3\":5,\"6\":900,"
    "\"80\":3,\"400\":1},\"seed\":12}",
    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":800,\"seed\":13}",
    /* a recorded series is not a model option: the restore must read the request as create did */
    "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":3000,\"seed\":14,"
    "\"record\":{\"every\":0.05}}",
    /* every network option a checkpoint carries: torus, geometry, length law, relaxation */
    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":900,\"seed\":15,"
    "\"domain\":\"torus\",\"geometry\":true,\"selection\":\"length\",\"relax_every\":40}",
    "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":4000,\"stepper\":\"rk8pd\"}",
    /* relaxed rules: hole lists and atypical counters in the checkpoint */
    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":700,\"seed\":16,"
    "\"rules\":\"relaxed\"}",
};

/* The session's recorded series as text (malloc'd; "" if none). */
static char *series_text(const char *base, const char *id)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/series", id);
    test_resp r;
    char *text = NULL;
    if (call_status(base, "GET", path, NULL, &r) == 200 && r.json)
        text = json_dumps(r.json, JSON_SORT_KEYS | JSON_COMPACT);
    test_resp_free(&r);
    return text ? text : strdup("");
}

/* Sessions listed by base. */
static size_t count_sessions_at(const char *base)
{
    test_resp r;
    size_t n = (size_t)-1;
    if (call_status(base, "GET", "/v1/sessions", NULL, &r) == 200)
        n = json_array_size(json_object_get(r.json, "sessions"));
    test_resp_free(&r);
    return n;
}

/* Rows a query on the store of dir counts. */
static long long count_rows(const char *dir, const char *query);

/* Sessions of every kind, stepped by ruptures and by time; one deleted. Then a restart
 * (orderly, then SIGKILL) keeps each with its counts, and each equals its replay. */
static void test_restart(const char *extra, bool orderly)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, extra) == 0);
    char id[NSPEC][32], gone[32];
    char *before[NSPEC];
    for (int i = 0; i < NSPEC; i++) {
        create_at(d.url, specs[i], id[i]);
        CHECK(step_at(d.url, id[i], "{\"ruptures\":300}") == 200);
        CHECK(step_at(d.url, id[i], "{\"until_time\":0.2}") == 200);
        CHECK(step_at(d.url, id[i], "{\"ruptures\":17}") == 200);
    }
    create_at(d.url, specs[0], gone);
    CHECK(step_at(d.url, gone, "{\"ruptures\":5}") == 200);
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s", gone);
    CHECK(call_status(d.url, "DELETE", path, NULL, NULL) == 204);
    char *prov[NSPEC];
    for (int i = 0; i < NSPEC; i++) {
        before[i] = counts(d.url, id[i], NULL);
        prov[i] = provenance(d.url, id[i]);
    }
    char *series = series_text(d.url, id[SPEC_RECORDED]);
    CHECKF(strstr(series, "\"points\"") != NULL, "no series before the restart: %s", series);
    if (orderly)
        CHECK(daemon_stop(&d) == 0);
    else
        sigkill(&d);
    /* with checkpoints due at every step, every model that saves has one: meanfield, network
     * (all three, relaxed rules included), kinetic with rk8pd; but the session that records
     * a series, which is rebuilt from its request whatever it holds */
    if (extra && strstr(extra, "--checkpoint-seconds 0"))
        CHECKF(count_rows(dir, "SELECT count(*) FROM checkpoints") == NSPEC - 1 &&
                   count_rows(dir, "SELECT count(*) FROM checkpoints c JOIN sessions s ON s.id = "
                                   "c.session WHERE s.spec LIKE '%\"record\"%'") == 0,
               "%lld checkpoints", count_rows(dir, "SELECT count(*) FROM checkpoints"));
    for (int round = 0; round < 2; round++) { /* and once more: restored, then restored again */
        CHECK(start(&d, dir, extra) == 0);
        for (int i = 0; i < NSPEC; i++) {
            char *after = counts(d.url, id[i], NULL);
            CHECKF(strcmp(before[i], after) == 0, "%s: %s vs %s", specs[i], before[i], after);
            free(after);
            char *p = provenance(d.url, id[i]);
            CHECKF(strcmp(p, prov[i]) == 0 && p[0], "provenance %s vs %s", p, prov[i]);
            free(p);
            check_replay(d.url, id[i], specs[i]);
        }
        /* the series is back, every point as it was taken before the restart */
        char *again = series_text(d.url, id[SPEC_RECORDED]);
        CHECKF(strcmp(again, series) == 0, "series after a restart:\n%s\nbefore:\n%s", again,
               series);
        free(again);
        CHECK(call_status(d.url, "GET", path, NULL, NULL) == 404);
        test_resp r;
        CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
        CHECK(json_array_size(json_object_get(r.json, "sessions")) == NSPEC);
        test_resp_free(&r);
        /* restored sessions step on as if never stopped */
        CHECK(step_at(d.url, id[0], "{\"ruptures\":100}") == 200);
        check_replay(d.url, id[0], specs[0]);
        free(before[0]);
        before[0] = counts(d.url, id[0], NULL);
        if (round == 0) sigkill(&d);
    }
    CHECK(daemon_stop(&d) == 0);
    for (int i = 0; i < NSPEC; i++) {
        free(before[i]);
        free(prov[i]);
    }
    free(series);
    remove_dir(dir);
}

/* ---- a series attached later (POST .../record) ---- */

static long record_at(const char *base, const char *id, const char *body)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/record", id);
    return call_status(base, "POST", path, body, NULL);
}

/* Series attached to running sessions survive restarts with every point: one attached
 * between steps, one replacing its create request's series, one attached after its last
 * step; each twice restarted (SIGKILL, then orderly), with and without checkpoints, and the
 * restored sessions keep recording as their twins that never stopped. */
static void test_record_later(const char *extra)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, extra) == 0);
    static const char *const spec[3] = {
        "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":5000,\"seed\":21}",
        "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":4000,\"seed\":22,"
        "\"record\":{\"every\":0.1}}",
        "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":600,\"seed\":23}",
    };
    char id[3][32], twin[3][32];
    for (int i = 0; i < 3; i++) {
        create_at(d.url, spec[i], id[i]);
        create_at(d.url, spec[i], twin[i]);
    }
    for (int k = 0; k < 2; k++) { /* the session, then its twin, by the same requests */
        char(*v)[32] = k ? twin : id;
        CHECK(step_at(d.url, v[0], "{\"ruptures\":300}") == 200);
        CHECK(record_at(d.url, v[0], "{\"every\":0.05}") == 200);
        CHECK(step_at(d.url, v[0], "{\"until_time\":0.3}") == 200);
        CHECK(step_at(d.url, v[0], "{\"ruptures\":50}") == 200);
        CHECK(step_at(d.url, v[1], "{\"until_time\":0.25}") == 200);
        CHECK(record_at(d.url, v[1], "{\"times\":[0.3,0.35,0.5],\"statistics\":[\"mu2\"]}") == 200);
        CHECK(step_at(d.url, v[1], "{\"until_time\":0.4}") == 200);
        CHECK(step_at(d.url, v[2], "{\"until_time\":0.2}") == 200);
        CHECK(record_at(d.url, v[2], "{\"every\":0.1}") == 200);
    }
    char *before[3];
    for (int i = 0; i < 3; i++) {
        before[i] = series_text(d.url, id[i]);
        CHECKF(strstr(before[i], "\"points\"") != NULL, "no series: %s", before[i]);
    }
    CHECKF(count_rows(dir, "SELECT count(*) FROM records") == 6, "%lld records",
           count_rows(dir, "SELECT count(*) FROM records"));
    /* a recording session is never checkpointed once it records: with checkpoints due at
     * every step, the sessions of spec[0] and spec[2] (and their twins) keep the one from
     * their first step, before the attachment; spec[1]'s record from creation, none */
    if (extra && strstr(extra, "--checkpoint-seconds 0")) {
        CHECKF(count_rows(dir, "SELECT count(*) FROM checkpoints") == 4, "%lld checkpoints",
               count_rows(dir, "SELECT count(*) FROM checkpoints"));
        CHECK(count_rows(dir, "SELECT count(*) FROM checkpoints c JOIN records r ON r.session = "
                              "c.session WHERE c.seq > r.after_seq") == 0);
    }
    sigkill(&d);
    for (int round = 0; round < 2; round++) {
        CHECK(start(&d, dir, extra) == 0);
        for (int i = 0; i < 3; i++) {
            char *after = series_text(d.url, id[i]);
            CHECKF(strcmp(after, before[i]) == 0, "series %d after a restart:\n%s\nbefore:\n%s", i,
                   after, before[i]);
            free(after);
        }
        if (round == 0) CHECK(daemon_stop(&d) == 0);
    }
    /* they record on as the twins that were never restarted */
    for (int i = 0; i < 3; i++) {
        CHECK(step_at(d.url, id[i], "{\"until_time\":0.6}") == 200);
        CHECK(step_at(d.url, twin[i], "{\"until_time\":0.6}") == 200);
        char *a = series_text(d.url, id[i]), *b = series_text(d.url, twin[i]);
        /* the same points; the provenance names each its own session */
        char *pa = strstr(a, "\"points\""), *pb = strstr(b, "\"points\"");
        CHECKF(pa && pb && strcmp(pa, pb) == 0, "series %d: %s vs its twin %s", i, a, b);
        free(a);
        free(b);
        free(before[i]);
    }
    /* a deleted session takes its record along */
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s", id[0]);
    CHECK(call_status(d.url, "DELETE", path, NULL, NULL) == 204);
    CHECK(daemon_stop(&d) == 0);
    CHECKF(count_rows(dir, "SELECT count(*) FROM records") == 5, "%lld records",
           count_rows(dir, "SELECT count(*) FROM records"));
    remove_dir(dir);
}

static void sql(const char *dir, const char *text);
static void make_store(const char *dir);
static int check_data(const char *dir, char *out, size_t len);

/* A format 1 store (before records) and a format 2 store (before seals) are upgraded in
 * place: every row sealed, the sessions restored, the store sound. */
static void test_upgrade(void)
{
    for (int from = 1; from <= 2; from++) {
        char dir[64];
        new_dir(dir, sizeof dir);
        make_store(dir);
        sql(dir, "ALTER TABLE sessions DROP COLUMN seal; ALTER TABLE steps DROP COLUMN digest;"
                 "ALTER TABLE steps DROP COLUMN seal; ALTER TABLE checkpoints DROP COLUMN seal;"
                 "ALTER TABLE records DROP COLUMN seal; UPDATE meta SET value = 2");
        if (from == 1) sql(dir, "DROP TABLE records; UPDATE meta SET value = 1");
        test_daemon d;
        CHECK(start(&d, dir, NULL) == 0);
        test_resp r;
        CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
        CHECK(json_array_size(json_object_get(r.json, "sessions")) == 2);
        test_resp_free(&r);
        CHECK(daemon_stop(&d) == 0);
        CHECK(count_rows(dir, "SELECT value FROM meta WHERE key = 'format'") == 3);
        CHECK(count_rows(dir, "SELECT count(*) FROM records") == 0);
        CHECK(count_rows(dir, "SELECT count(*) FROM steps WHERE seal IS NULL OR digest IS NOT "
                              "NULL") == 0); /* sealed, no digest: those steps had none */
        CHECK(count_rows(dir, "SELECT count(*) FROM sessions WHERE seal IS NULL") == 0);
        char out[1024];
        CHECKF(check_data(dir, out, sizeof out) == 0, "from format %d: %s", from, out);
        remove_dir(dir);
    }
}

/* ---- a create not yet stored is nobody's to see ---- */

static sqlite3 *db_of(const char *dir);

typedef struct pending_create {
    const char *url;
    long status;
    char id[32];
} pending_create;

static void *run_create(void *arg)
{
    pending_create *c = arg;
    test_resp r;
    c->status = call_status(c->url, "POST", "/v1/sessions",
                            "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", &r);
    if (c->status == 201) snprintf(c->id, sizeof c->id, "%s", jstr(r.json, "id"));
    test_resp_free(&r);
    return NULL;
}

/* While another connection holds the store's write lock, a create waits for its commit:
 * until then the session is neither listed nor steppable (a step then would be answered
 * and never stored, lost at the next restart). Once the lock goes, it is created, stored. */
static void test_pending_create(void)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, NULL) == 0);
    sqlite3 *db = db_of(dir);
    sqlite3_busy_timeout(db, 5000);
    CHECK(sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL) == SQLITE_OK);
    pending_create c = {.url = d.url};
    pthread_t th;
    pthread_create(&th, NULL, run_create, &c);
    sleep_ms(500); /* the create is built and waits on the lock (the store waits 5 s) */
    test_resp r;
    CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
    CHECKF(json_array_size(json_object_get(r.json, "sessions")) == 0,
           "a session not yet stored is listed: %s", r.body);
    test_resp_free(&r);
    CHECK(sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    pthread_join(th, NULL);
    CHECKF(c.status == 201, "create after the lock: %ld", c.status);
    CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
    CHECK(json_array_size(json_object_get(r.json, "sessions")) == 1);
    test_resp_free(&r);
    CHECK(step_at(d.url, c.id, "{\"ruptures\":10}") == 200);
    sigkill(&d);
    CHECK(start(&d, dir, NULL) == 0);
    long long have = -1;
    free(counts(d.url, c.id, &have));
    CHECKF(have == 10, "after a restart: %lld ruptures", have);
    CHECK(daemon_stop(&d) == 0);
    remove_dir(dir);
}

/* ---- damaged stores ---- */

static sqlite3 *db_of(const char *dir)
{
    char p[256];
    snprintf(p, sizeof p, "%s/foamd.db", dir);
    sqlite3 *db = NULL;
    CHECK(sqlite3_open(p, &db) == SQLITE_OK);
    return db;
}

static long long count_rows(const char *dir, const char *query)
{
    sqlite3 *db = db_of(dir);
    sqlite3_stmt *q;
    long long n = -1;
    if (sqlite3_prepare_v2(db, query, -1, &q, NULL) == SQLITE_OK) {
        if (sqlite3_step(q) == SQLITE_ROW) n = sqlite3_column_int64(q, 0);
        sqlite3_finalize(q);
    }
    sqlite3_close(db);
    return n;
}

static void sql(const char *dir, const char *text)
{
    sqlite3 *db = db_of(dir);
    char *msg = NULL;
    CHECKF(sqlite3_exec(db, text, NULL, NULL, &msg) == SQLITE_OK, "%s: %s", text, msg);
    sqlite3_free(msg);
    sqlite3_close(db);
}

/* sql, then every row sealed again as it now stands: what the checks behind the seals find
 * (a replay that diverges, a checkpoint that does not validate) is reached. */
static void sql_sealed(const char *dir, const char *text)
{
    sql(dir, text);
    sqlite3 *db = db_of(dir);
    char *msg = NULL;
    CHECK(seal_sql_functions(db) == SQLITE_OK);
    CHECKF(sqlite3_exec(db,
                        "UPDATE sessions SET seal = seal_session(id, owner, spec, seed);"
                        "UPDATE steps SET seal = seal_step(session, seq, ruptures, until_time,"
                        " performed, total, seconds, digest);"
                        "UPDATE checkpoints SET seal = seal_checkpoint(session, seq, blob);"
                        "UPDATE records SET seal = seal_record(session, after_seq, body);",
                        NULL, NULL, &msg) == SQLITE_OK,
           "%s", msg);
    sqlite3_free(msg);
    sqlite3_close(db);
}

/* A store with one stepped, checkpointed meanfield session and one network session. */
static void make_store(const char *dir)
{
    test_daemon d;
    CHECK(start(&d, dir, "--checkpoint-seconds 0") == 0);
    char a[32], b[32];
    create_at(d.url, specs[0], a);
    CHECK(step_at(d.url, a, "{\"ruptures\":500}") == 200);
    CHECK(step_at(d.url, a, "{\"ruptures\":100}") == 200);
    create_at(d.url, specs[2], b);
    CHECK(step_at(d.url, b, "{\"ruptures\":50}") == 200);
    CHECK(daemon_stop(&d) == 0);
}

/* --check-data's exit status and first line. */
static int check_data(const char *dir, char *out, size_t len)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s --check-data %s 2>&1", FOAMD_PATH, dir);
    FILE *p = popen(cmd, "r");
    out[0] = '\0';
    size_t n = p ? fread(out, 1, len - 1, p) : 0;
    out[n] = '\0';
    int st = p ? pclose(p) : -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Damage a fresh store with how(dir); the daemon must refuse to start and --check-data must
 * report what (a substring of its message). */
static void expect_refused(const char *label, void (*how)(const char *dir), const char *what)
{
    char dir[64], out[2048];
    new_dir(dir, sizeof dir);
    make_store(dir);
    CHECKF(check_data(dir, out, sizeof out) == 0 && strstr(out, "is sound"), "%s: before: %s",
           label, out);
    how(dir);
    int rc = check_data(dir, out, sizeof out);
    CHECKF(rc == 1 && strstr(out, what), "%s: --check-data %d: %s (want '%s')", label, rc, out,
           what);
    test_daemon d;
    rc = start(&d, dir, NULL);
    CHECKF(rc == -1, "%s: the daemon started on a damaged store (%d)", label, rc);
    if (rc == 0) daemon_stop(&d);
    remove_dir(dir);
}

static void truncate_file(const char *dir)
{
    char p[256];
    snprintf(p, sizeof p, "%s/foamd.db", dir);
    struct stat sb;
    CHECK(stat(p, &sb) == 0 && sb.st_size > 8192);
    CHECK(truncate(p, sb.st_size - 4096 - 100) == 0);
}

static void flip_checkpoint(const char *dir)
{
    sql(dir, "UPDATE checkpoints SET blob = CAST(substr(blob, 1, 60) || 'x' || "
             "substr(blob, 62) AS BLOB)");
}

static void bad_format(const char *dir)
{
    sql(dir, "UPDATE meta SET value = 99 WHERE key = 'format'");
}

/* The checkpoint's ruptures field changed and the checksum recomputed: it passes the frame
 * check and fails the model's own validation. */
static void invalid_checkpoint(const char *dir)
{
    sqlite3 *db = db_of(dir);
    sqlite3_stmt *q;
    /* the mean-field session's (the network's checkpoint is there too, in id order) */
    CHECK(sqlite3_prepare_v2(db,
                             "SELECT c.session, c.seq, c.blob FROM checkpoints c JOIN sessions s "
                             "ON s.id = c.session WHERE s.spec LIKE '%\"meanfield\"%'",
                             -1, &q, NULL) == SQLITE_OK);
    CHECK(sqlite3_step(q) == SQLITE_ROW);
    char sess[32];
    snprintf(sess, sizeof sess, "%s", (const char *)sqlite3_column_text(q, 0));
    int64_t seq = sqlite3_column_int64(q, 1);
    size_t n = (size_t)sqlite3_column_bytes(q, 2);
    unsigned char *b = malloc(n);
    memcpy(b, sqlite3_column_blob(q, 2), n);
    sqlite3_finalize(q);
    const size_t payload = 8 + 4 + 4 + 9 + 8; /* the frame of a meanfield checkpoint */
    b[payload + 16] ^= 1;                     /* ruptures */
    uint64_t h = model_checksum(b, n - 8);
    for (int i = 0; i < 8; i++)
        b[n - 8 + i] = (unsigned char)(h >> (8 * i));
    CHECK(sqlite3_prepare_v2(db, "UPDATE checkpoints SET blob = ?1 WHERE session = ?2 AND seq = ?3",
                             -1, &q, NULL) == SQLITE_OK);
    sqlite3_bind_blob(q, 1, b, (int)n, SQLITE_STATIC);
    sqlite3_bind_text(q, 2, sess, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 3, seq);
    CHECK(sqlite3_step(q) == SQLITE_DONE);
    sqlite3_finalize(q);
    sqlite3_close(db);
    free(b);
    sql_sealed(dir, "SELECT 1"); /* its seal too */
}

static void replay_mismatch(const char *dir)
{
    sql_sealed(dir, "DELETE FROM checkpoints; UPDATE steps SET performed = performed + 1, "
                    "digest = NULL WHERE seq = 1");
}

/* a step's digest no longer the state its replay reaches (the rupture counts still agree) */
static void digest_mismatch(const char *dir)
{
    sql_sealed(dir, "DELETE FROM checkpoints; UPDATE steps SET digest = "
                    "'00000000000000000000000000000000' WHERE seq = 1");
}

/* a row changed by hand, its seal not: the seal alone finds it */
static void unsealed_change(const char *dir)
{
    sql(dir, "UPDATE sessions SET seed = seed + 1 WHERE rowid = 1");
}

static void missing_step(const char *dir)
{
    sql(dir, "DELETE FROM checkpoints; DELETE FROM steps WHERE seq = 1");
}

/* a series attached after a step the store does not have */
static void record_beyond(const char *dir)
{
    sql_sealed(dir, "INSERT INTO records SELECT id, 99, '{\"every\":0.1}', NULL FROM sessions "
                    "LIMIT 1");
}

static void bad_spec(const char *dir)
{
    sql_sealed(dir, "UPDATE sessions SET spec = '{\"model\":\"meanfield\"' WHERE rowid = 1");
}

static void empty_file(const char *dir)
{
    char p[256];
    snprintf(p, sizeof p, "%s/foamd.db", dir);
    CHECK(truncate(p, 0) == 0);
}

/* the network session's checkpoint put in the mean-field session's place */
static void foreign_checkpoint(const char *dir)
{
    sql_sealed(dir,
               "UPDATE checkpoints SET blob = (SELECT c.blob FROM checkpoints c JOIN sessions s ON "
               "s.id = c.session WHERE s.spec LIKE '%\"network\"%') WHERE session = (SELECT id "
               "FROM sessions WHERE spec LIKE '%\"meanfield\"%')");
}

static void test_damage(void)
{
    expect_refused("empty", empty_file, "empty (0 bytes): the store is lost, not new");
    expect_refused("foreign checkpoint", foreign_checkpoint,
                   "(model network, 50 ruptures; the step records 600)");
    expect_refused("truncated", truncate_file, "truncated");
    expect_refused("checksum", flip_checkpoint, "checksum mismatch");
    expect_refused("format", bad_format, "store format 99 is unknown");
    expect_refused("invalid checkpoint", invalid_checkpoint, "cells after 601 ruptures");
    expect_refused("replay", replay_mismatch, "the store records 501 (total 500)");
    expect_refused("missing step", missing_step, "step 1 missing");
    expect_refused("digest", digest_mismatch,
                   "step 1: the replay reached another state than the one acknowledged");
    expect_refused("seal", unsealed_change,
                   "its row does not match its seal (changed after it was written)");
    expect_refused("spec", bad_spec, "not a JSON object");
    expect_refused("record", record_beyond, "recorded from after step 99; the last stored is");
    char out[1024];
    CHECK(check_data("/nonexistent/foamd-store", out, sizeof out) == 1 &&
          strstr(out, "/nonexistent/foamd-store/foamd.db"));
}

/* ---- the store's files and modes ---- */

static int mode_of(const char *dir, const char *name)
{
    char p[256];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    struct stat sb;
    return stat(p, &sb) ? -1 : (int)(sb.st_mode & 0777);
}

/* GET /v1/health until its store is failed (at most 5 s: the writer looks every second); its
 * detail, malloc'd ("" if it never failed). */
static char *health_failed(const char *base)
{
    for (int i = 0; i < 100; i++) {
        test_resp r;
        CHECK(call_status(base, "GET", "/v1/health", NULL, &r) == 200);
        json_t *st = json_object_get(r.json, "store");
        CHECK(st != NULL);
        if (strcmp(jstr(st, "state"), "failed") == 0) {
            CHECK(strcmp(jstr(r.json, "status"), "degraded") == 0);
            char *d = strdup(jstr(st, "detail"));
            test_resp_free(&r);
            return d;
        }
        CHECK(strcmp(jstr(st, "state"), "ok") == 0 && strcmp(jstr(r.json, "status"), "ok") == 0);
        test_resp_free(&r);
        sleep_ms(50);
    }
    return strdup("");
}

/* A write after a file was removed or replaced is refused 503 storage-failed. */
static void expect_storage_failed(const char *base, const char *id)
{
    test_resp r;
    CHECK(call_status(base, "POST", "/v1/sessions", specs[0], &r) == 503);
    CHECKF(strstr(jstr(r.json, "type"), "storage-failed") &&
               strstr(jstr(r.json, "detail"), "under foamd"),
           "%s", r.body);
    test_resp_free(&r);
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    CHECK(call_status(base, "POST", path, "{\"ruptures\":5}", &r) == 503);
    CHECKF(strstr(jstr(r.json, "type"), "storage-failed"), "%s", r.body);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    CHECK(call_status(base, "DELETE", path, NULL, &r) == 503);
    test_resp_free(&r);
}

/* The WAL removed under a running daemon: noticed (health, the next write), nothing more is
 * acknowledged, and what was acknowledged before survives a SIGKILL. The main file replaced
 * by a copy: noticed by the idle writer's heartbeat. A new store is owner-only; a directory
 * others can read is warned about; an empty main file is damage. */
static void test_files(void)
{
    char dir[64], p[256];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, NULL) == 0);
    CHECKF(mode_of(dir, "foamd.db") == 0600 && mode_of(dir, "foamd.db-wal") == 0600 &&
               mode_of(dir, "foamd.db-shm") == 0600,
           "modes %o %o %o", mode_of(dir, "foamd.db"), mode_of(dir, "foamd.db-wal"),
           mode_of(dir, "foamd.db-shm"));
    char a[32], b[32];
    create_at(d.url, specs[0], a);
    CHECK(step_at(d.url, a, "{\"ruptures\":40}") == 200);
    create_at(d.url, specs[2], b);
    long long ra = -1;
    char *ca = counts(d.url, a, &ra);
    snprintf(p, sizeof p, "%s/foamd.db-wal", dir);
    CHECK(unlink(p) == 0);
    char *why = health_failed(d.url);
    CHECKF(strstr(why, "foamd.db-wal was removed under foamd") &&
               strstr(why, "every write acknowledged before was copied"),
           "health: '%s'", why);
    free(why);
    expect_storage_failed(d.url, a);
    long long ra2 = -1;
    free(counts(d.url, a, &ra2));
    CHECK(ra2 == ra); /* the refused step is undone */
    sigkill(&d);
    CHECK(start(&d, dir, NULL) == 0);
    char *ca2 = counts(d.url, a, &ra2);
    CHECKF(ra2 == ra && strcmp(ca, ca2) == 0, "after the restart: %lld vs %lld ruptures", ra2, ra);
    free(ca2);
    free(ca);
    CHECK(count_sessions_at(d.url) == 2);
    /* the main file replaced by a copy of itself */
    char copy[256];
    snprintf(p, sizeof p, "%s/foamd.db", dir);
    snprintf(copy, sizeof copy, "%s/copy", dir);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "cp -p %s %s && mv %s %s", p, copy, copy, p);
    CHECK(system(cmd) == 0);
    why = health_failed(d.url);
    CHECKF(strstr(why, "foamd.db was replaced under foamd"), "health: '%s'", why);
    free(why);
    expect_storage_failed(d.url, b);
    CHECK(daemon_stop(&d) == 0);
    /* others may read the directory: said loudly */
    CHECK(chmod(dir, 0755) == 0);
    char out[2048];
    CHECKF(check_data(dir, out, sizeof out) == 0 && strstr(out, "WARNING: --data-dir") &&
               strstr(out, "open to others (mode 755)"),
           "%s", out);
    CHECK(chmod(dir, 0700) == 0);
    /* a read-only main file is refused at start (root writes it anyway: not checked then) */
    if (geteuid() != 0) {
        CHECK(chmod(p, 0400) == 0);
        int rc = start(&d, dir, NULL);
        CHECKF(rc == -1, "started on a read-only store (%d)", rc);
        if (rc == 0) daemon_stop(&d);
        CHECK(chmod(p, 0600) == 0);
    } else {
        printf("files: running as root, the read-only store is not checked\n");
    }
    remove_dir(dir);
}

/* ---- tampering: every column of every table ---- */

/* A store with a checkpointed session stepped after its checkpoint (a step by time too), one
 * that records a series attached after a step, and a network session. */
static void make_tamper_store(const char *dir)
{
    test_daemon d;
    CHECK(start(&d, dir, "--checkpoint-seconds 0") == 0);
    char a[32], b[32], c[32];
    create_at(d.url, specs[0], a);
    CHECK(step_at(d.url, a, "{\"ruptures\":500}") == 200);
    CHECK(step_at(d.url, a, "{\"until_time\":0.2}") == 200);
    create_at(d.url, specs[2], b);
    CHECK(step_at(d.url, b, "{\"ruptures\":50}") == 200);
    create_at(d.url, specs[1], c);
    CHECK(step_at(d.url, c, "{\"ruptures\":20}") == 200);
    CHECK(record_at(d.url, c, "{\"every\":0.01}") == 200);
    CHECK(step_at(d.url, c, "{\"ruptures\":30}") == 200);
    CHECK(daemon_stop(&d) == 0);
    /* then SIGKILL after a step: that step is replayed, not checkpointed */
    CHECK(start(&d, dir, NULL) == 0);
    CHECK(step_at(d.url, a, "{\"ruptures\":7}") == 200);
    sigkill(&d);
}

/* Each column of each table changed in one row in turn (a text gets a character more, a
 * number 1 more, a NULL becomes 1, a blob a byte flipped): the daemon refuses to start and
 * --check-data exits 1, whatever was changed. */
static void test_tamper(void)
{
    static const struct {
        const char *table, *where;
        const char *cols[10];
    } t[] = {
        {"sessions", "rowid = 1", {"id", "owner", "spec", "seed", "seal", NULL}},
        {"steps",
         "session = (SELECT id FROM sessions WHERE rowid = 1) AND seq = 2",
         {"session", "ruptures", "until_time", "performed", "total", "seconds", "digest", "seal",
          NULL}},
        {"steps",
         "session = (SELECT id FROM sessions WHERE rowid = 1) AND seq = 3",
         {"seq", "ruptures", "until_time", "seconds", "digest", NULL}},
        {"checkpoints",
         "session = (SELECT id FROM sessions WHERE rowid = 2)",
         {"session", "seq", "blob", "seal", NULL}},
        {"records", "1", {"session", "after_seq", "body", "seal", NULL}},
        {"meta", "1", {"key", "value", NULL}},
    };
    char base[64];
    new_dir(base, sizeof base);
    make_tamper_store(base);
    char out[2048];
    CHECKF(check_data(base, out, sizeof out) == 0 && strstr(out, "is sound"), "%s", out);
    int cases = 0;
    for (size_t i = 0; i < sizeof t / sizeof *t; i++) {
        for (int c = 0; t[i].cols[c]; c++) {
            char dir[64], cmd[512];
            new_dir(dir, sizeof dir);
            snprintf(cmd, sizeof cmd, "cp %s/foamd.db %s/", base, dir);
            CHECK(system(cmd) == 0);
            const char *col = t[i].cols[c];
            char q[1024];
            snprintf(q, sizeof q,
                     "UPDATE %s SET %s = CASE typeof(%s) WHEN 'text' THEN %s || 'x' "
                     "WHEN 'integer' THEN %s + 1 WHEN 'real' THEN %s + 1 WHEN 'null' THEN 1 "
                     "ELSE CAST(substr(%s, 1, 40) || 'x' || substr(%s, 42) AS BLOB) END "
                     "WHERE %s",
                     t[i].table, col, col, col, col, col, col, col, t[i].where);
            sqlite3 *db = db_of(dir);
            char *msg = NULL;
            CHECKF(sqlite3_exec(db, q, NULL, NULL, &msg) == SQLITE_OK && sqlite3_changes(db) == 1,
                   "%s: %s (%d rows)", q, msg ? msg : "", sqlite3_changes(db));
            sqlite3_free(msg);
            sqlite3_close(db);
            int rc = check_data(dir, out, sizeof out);
            CHECKF(rc == 1 && strstr(out, "damaged store"), "%s.%s changed: --check-data %d: %s",
                   t[i].table, col, rc, out);
            test_daemon d;
            rc = start(&d, dir, NULL);
            CHECKF(rc == -1, "%s.%s changed: the daemon started (%d)", t[i].table, col, rc);
            if (rc == 0) daemon_stop(&d);
            remove_dir(dir);
            cases++;
        }
    }
    printf("tamper: %d columns changed in turn, each refused\n", cases);
    remove_dir(base);
}

/* ---- restore threads ---- */

/* Everything a client sees of session id, as text (malloc'd): its resource without the
 * operation (elapsed times), histogram, statistics and series. */
static char *fingerprint(const char *base, const char *id)
{
    static const char *const parts[] = {"", "/histogram", "/statistics", "/series"};
    json_t *all = json_object();
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++) {
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s%s", id, parts[i]);
        test_resp r;
        long st = call_status(base, "GET", path, NULL, &r);
        json_t *v = st == 200 && r.json ? json_deep_copy(r.json) : json_integer(st);
        if (i == 0) {
            json_object_del(v, "operation");
            CHECKF(json_object_get(v, "diagnostics") != NULL, "%s: no diagnostics", id);
        }
        json_object_set_new(all, parts[i][0] ? parts[i] : "session", v);
        test_resp_free(&r);
    }
    char *text = json_dumps(all, JSON_SORT_KEYS | JSON_COMPACT);
    json_decref(all);
    return text ? text : strdup("");
}

/* The session list and every session's fingerprint after a start with extra (malloc'd). */
static char *restored_state(const char *dir, const char *extra)
{
    test_daemon d;
    CHECK(start(&d, dir, extra) == 0);
    test_resp r;
    CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
    json_t *list = json_object_get(r.json, "sessions");
    size_t len = 0, cap = 1;
    char *out = calloc(1, 1);
    for (size_t i = 0; i < json_array_size(list); i++) {
        const char *id = json_string_value(json_object_get(json_array_get(list, i), "id"));
        char *f = fingerprint(d.url, id ? id : "?");
        size_t add = strlen(id ? id : "?") + strlen(f) + 3;
        if (len + add + 1 > cap) {
            cap = 2 * (len + add + 1);
            out = realloc(out, cap);
        }
        len += (size_t)snprintf(out + len, cap - len, "%s: %s\n", id ? id : "?", f);
        free(f);
    }
    test_resp_free(&r);
    sigkill(&d); /* leaves the store as it was (an orderly stop may checkpoint) */
    return out;
}

/* --check-data DIR with extra arguments: its exit status, output in out. */
static int check_data_with(const char *dir, const char *extra, char *out, size_t len)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s --check-data %s %s 2>&1", FOAMD_PATH, dir, extra);
    FILE *p = popen(cmd, "r");
    out[0] = '\0';
    size_t n = p ? fread(out, 1, len - 1, p) : 0;
    out[n] = '\0';
    int st = p ? pclose(p) : -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

#define NTHREADED 14
/* Sessions of every kind (some from checkpoints with steps after them, some replayed in full,
 * a recorded series) restored with one thread and with several: the same sessions, ids and
 * states. A store damaged in two sessions reports the first by rowid with any thread count. */
static void test_restore_threads(void)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, "--checkpoint-seconds 0") == 0);
    char id[NTHREADED][32];
    for (int i = 0; i < NTHREADED; i++) {
        char spec[256];
        if (i < NSPEC)
            snprintf(spec, sizeof spec, "%s", specs[i]);
        else
            snprintf(spec, sizeof spec,
                     "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":%d,\"seed\":%d}",
                     400 + 100 * i, 100 + i);
        create_at(d.url, spec, id[i]);
        CHECK(step_at(d.url, id[i], "{\"ruptures\":200}") == 200);
    }
    CHECK(daemon_stop(&d) == 0);
    CHECK(start(&d, dir, NULL) == 0); /* no checkpoint due: these steps are replayed */
    for (int i = 0; i < NTHREADED; i += 2)
        CHECK(step_at(d.url, id[i], "{\"ruptures\":60}") == 200);
    sigkill(&d);
    char *one = restored_state(dir, "--restore-threads 1");
    CHECKF(strstr(one, id[NTHREADED - 1]) != NULL, "not restored: %s", one);
    const char *const many[] = {"--restore-threads 2", "--restore-threads 5",
                                "--restore-threads 64", NULL};
    for (int k = 0; many[k]; k++) {
        char *other = restored_state(dir, many[k]);
        CHECKF(strcmp(one, other) == 0, "%s:\n%s\nvs one thread:\n%s", many[k], other, one);
        free(other);
    }
    free(one);
    char out[2048];
    CHECKF(check_data_with(dir, "--restore-threads 4", out, sizeof out) == 0 &&
               strstr(out, "is sound") && strstr(out, "checked 14 sessions"),
           "%s", out);
    /* row 2 found late (its replay), row 9 at once (its request): row 2 is reported */
    sql_sealed(dir,
               "DELETE FROM checkpoints WHERE session = (SELECT id FROM sessions WHERE rowid = 2);"
               "UPDATE steps SET performed = performed + 1 WHERE seq = 1 AND session = "
               "(SELECT id FROM sessions WHERE rowid = 2);"
               "UPDATE sessions SET spec = '[]' WHERE rowid = 9");
    for (int k = 1; k <= 4; k *= 2) {
        char extra[32], want[96];
        snprintf(extra, sizeof extra, "--restore-threads %d", k);
        snprintf(want, sizeof want, "session %s: step 1: replay performed", id[1]);
        int rc = check_data_with(dir, extra, out, sizeof out);
        CHECKF(rc == 1 && strstr(out, want), "%s: %d: %s (want '%s')", extra, rc, out, want);
        CHECKF(start(&d, dir, extra) == -1, "%s: the daemon started on a damaged store", extra);
    }
    remove_dir(dir);
}

/* ---- a full store ---- */

static void poll_until_ended(const char *base, const char *id, test_resp *out);

/* Creates and steps until the store is full: each refused with 503 storage-full and a
 * detail; what was answered before survives a restart with room, nothing refused is there. */
static void test_full(void)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    test_daemon d;
    CHECK(start(&d, dir, "--data-max-bytes 65536") == 0);
    /* a large create request body: the custom histogram's entries */
    char body[8192];
    int n = snprintf(body, sizeof body,
                     "{\"model\":\"meanfield\",\"preset\":\"custom\","
                     "\"seed\":1,\"histogram\":{\"6\":1000");
    for (int s = 100; s < 400; s++)
        n += snprintf(body + n, sizeof body - (size_t)n, ",\"%d\":1", s);
    /* each records a point at every step of 3 ruptures (1000 + 300 cells: dt = 0.0023) */
    snprintf(body + n, sizeof body - (size_t)n, "},\"record\":{\"every\":0.002}}");
    char ids[64][32];
    int kept = 0, full = 0;
    for (int i = 0; i < 64 && !full; i++) {
        test_resp r;
        long st = call_status(d.url, "POST", "/v1/sessions", body, &r);
        if (st == 201) {
            snprintf(ids[kept++], 32, "%s", jstr(r.json, "id"));
        } else {
            CHECKF(st == 503 &&
                       strcmp(jstr(r.json, "type") + strlen(jstr(r.json, "type")) -
                                  strlen("storage-full"),
                              "storage-full") == 0 &&
                       strstr(jstr(r.json, "detail"), "the store is full"),
                   "%ld %s", st, r.body);
            full = 1;
        }
        test_resp_free(&r);
    }
    CHECKF(full && kept >= 2, "full %d after %d creates", full, kept);
    /* a recording session's refused step takes its points back with it */
    for (int i = 0; i < 400; i++) {
        char *ser0 = series_text(d.url, ids[1]);
        long long r0 = -1;
        free(counts(d.url, ids[1], &r0));
        test_resp r;
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s/step", ids[1]);
        long st = call_status(d.url, "POST", path, "{\"ruptures\":3}", &r);
        test_resp_free(&r);
        char *ser1 = series_text(d.url, ids[1]);
        long long r1 = -1;
        free(counts(d.url, ids[1], &r1));
        bool done = st != 200;
        if (done)
            CHECKF(st == 503 && r1 == r0 && strcmp(ser0, ser1) == 0,
                   "%ld: %lld -> %lld ruptures, series\n%s\n->\n%s", st, r0, r1, ser0, ser1);
        else
            CHECKF(r1 == r0 + 3 && strcmp(ser0, ser1) != 0, "stored step: %lld -> %lld", r0, r1);
        free(ser0);
        free(ser1);
        if (done) break;
        CHECKF(i < 399, "400 steps on a full store were all stored");
    }
    /* steps on a full store: each either stored (200) or refused and undone (503) */
    long long stored = 0;
    int refused = 0;
    for (int i = 0; i < 400 && !refused; i++) {
        test_resp r;
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s/step", ids[0]);
        long st = call_status(d.url, "POST", path, "{\"ruptures\":3}", &r);
        if (st == 200) {
            stored += 3;
        } else {
            CHECKF(st == 503 && strstr(jstr(r.json, "detail"), "the store is full") &&
                       strstr(jstr(r.json, "detail"), "undone"),
                   "%ld %s", st, r.body);
            refused = 1;
        }
        test_resp_free(&r);
    }
    CHECKF(refused, "400 steps on a full store were all stored");
    /* a background step on the full store is never shown done: its operation fails with
     * storage-full and the session stays where the store has it */
    refused = 0;
    for (int i = 0; i < 50 && !refused; i++) {
        test_resp r;
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s/step", ids[0]);
        CHECK(call_status(d.url, "POST", path, "{\"ruptures\":3,\"wait\":false}", NULL) == 202);
        poll_until_ended(d.url, ids[0], &r);
        json_t *op = json_object_get(r.json, "operation");
        long long at = json_integer_value(json_object_get(r.json, "ruptures"));
        if (strcmp(jstr(op, "state"), "done") == 0) {
            stored += 3;
            CHECKF(at == stored, "%lld vs %lld", at, stored);
        } else {
            CHECKF(strcmp(jstr(op, "state"), "failed") == 0 &&
                       strcmp(jstr(op, "problem"), "storage-full") == 0 && at == stored,
                   "%s", r.body);
            refused = 1;
        }
        test_resp_free(&r);
    }
    CHECKF(refused, "50 background steps on a full store were all stored");
    long long have = -1;
    char *c0 = counts(d.url, ids[0], &have);
    CHECKF(have == stored, "after a refused step: %lld ruptures, %lld stored", have, stored);
    sigkill(&d);
    CHECK(start(&d, dir, NULL) == 0); /* room again */
    test_resp r;
    CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
    CHECKF(json_array_size(json_object_get(r.json, "sessions")) == (size_t)kept, "%zu vs %d",
           json_array_size(json_object_get(r.json, "sessions")), kept);
    test_resp_free(&r);
    long long after = -1;
    char *c1 = counts(d.url, ids[0], &after);
    CHECK(after == stored && strcmp(c0, c1) == 0);
    free(c0);
    free(c1);
    CHECK(daemon_stop(&d) == 0);
    remove_dir(dir);
}

/* ---- a full disk ---- */

/* The body of a create whose request is large (a custom histogram of 300 side numbers). */
static void bulky_body(char *body, size_t len)
{
    int n = snprintf(body, len,
                     "{\"model\":\"meanfield\",\"preset\":\"custom\",\"seed\":1,"
                     "\"histogram\":{\"6\":1000");
    for (int s = 100; s < 400; s++)
        n += snprintf(body + n, len - (size_t)n, ",\"%d\":1", s);
    snprintf(body + n, len - (size_t)n, "}}");
}

/* In a mount namespace of its own (gone with the process), a tmpfs of 6 MB for the store:
 * creates until the disk is full (503 storage-full), then every delete is still recorded
 * (the reserve is given up), and a SIGKILL loses none of them. Exits 0 (passed), 1, or 77
 * (no mount namespace here). */
static int disk_full_child(const char *dir)
{
    test_checks_ = test_failures_ = 0; /* the child's own */
    if (unshare(CLONE_NEWNS) || mount("none", "/", NULL, MS_REC | MS_PRIVATE, NULL)) return 77;
    if (mount("tmpfs", dir, "tmpfs", 0, "size=6m,mode=0700")) return 77;
    char data[96];
    snprintf(data, sizeof data, "%s/store", dir);
    test_daemon d;
    CHECK(start(&d, data, "--data-reserve-bytes 1048576") == 0);
    char body[8192];
    bulky_body(body, sizeof body);
    int made = 0, full = 0;
    for (int i = 0; i < 2000 && !full; i++) {
        test_resp r;
        long st = call_status(d.url, "POST", "/v1/sessions", body, &r);
        if (st == 201)
            made++;
        else
            CHECKF(st == 503 && strstr(jstr(r.json, "type"), "storage-full"), "%ld %s", st, r.body);
        full = st != 201;
        test_resp_free(&r);
    }
    CHECKF(full && made > 10, "%d creates, full %d", made, full);
    test_resp r;
    CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
    json_t *list = json_object_get(r.json, "sessions");
    int deleted = 0;
    for (size_t k = 0; k < json_array_size(list); k++) {
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s", jstr(json_array_get(list, k), "id"));
        test_resp a;
        long st = call_status(d.url, "DELETE", path, NULL, &a);
        CHECKF(st == 204, "delete %zu of %d on a full disk: %ld %s", k, made, st, a.body);
        deleted += st == 204;
        test_resp_free(&a);
    }
    test_resp_free(&r);
    char id[32];
    create_at(d.url, body, id); /* and there is room again */
    sigkill(&d);
    CHECK(start(&d, data, "--data-reserve-bytes 1048576") == 0);
    CHECKF(count_sessions_at(d.url) == 1, "%zu sessions after %d creates, %d deletes",
           count_sessions_at(d.url), made + 1, deleted);
    CHECK(daemon_stop(&d) == 0);
    printf("full disk: %d creates until full, %d deletes recorded\n", made, deleted);
    int rc = TEST_DONE();
    fflush(stdout);
    return rc;
}

static void test_disk_full(void)
{
    if (geteuid() != 0) {
        printf("full disk: not root, no tmpfs of our own: not checked\n");
        return;
    }
    char dir[64];
    new_dir(dir, sizeof dir); /* the child mounts its tmpfs here, seen by it alone */
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) _exit(disk_full_child(dir));
    int st = 0;
    CHECK(pid > 0 && waitpid(pid, &st, 0) == pid && WIFEXITED(st));
    if (WEXITSTATUS(st) == 77)
        printf("full disk: no mount namespace here: not checked\n");
    else
        CHECKF(WEXITSTATUS(st) == 0, "the full-disk child failed (%d)", WEXITSTATUS(st));
    rmdir(dir);
}

/* ---- crash rounds ----
 * Client threads run a seeded mixed workload (create, step, query, delete) against a daemon
 * with --data-dir; the main thread SIGKILLs it at a seeded moment, restarts it and checks
 * each client's acknowledged state: every answered create is there and every answered
 * delete is gone, each session holds exactly its answered ruptures (or those plus the one
 * step whose answer the kill cut off), and every session present equals its replay from
 * scratch. A session whose create answer was lost is found by its seed, which names its
 * spec (each client draws distinct seeds), and must equal its replay too. */

#define CRASH_ROUNDS 14
#define CRASH_CLIENTS 3
#define CRASH_SESSIONS 4 /* a client deletes when it holds more */
#define CRASH_SEED 20261215ULL

static const char *const crash_specs[] = {
    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":4000,\"seed\":%llu}",
    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":1500,\"seed\":%llu}",
};

typedef struct tracked {
    char id[32];
    uint64_t seed;
    long long ruptures, pending; /* answered; and a step in doubt (0: none) */
    bool deleted, delete_pending;
} tracked;

typedef struct client {
    int no;
    const char *url;
    uint64_t rng;
    tracked s[512];
    int n;
    uint64_t next_seed;
    atomic_bool *stop;
    int errors; /* unexpected answers (checked by the main thread after the join) */
    char error[256];
} client;

static int crash_doubts[2]; /* steps in doubt at a kill: [0] not stored, [1] stored */

static uint64_t xorshift(uint64_t *x)
{
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    return *x;
}

static void spec_of(uint64_t seed, char *out, size_t len)
{
    snprintf(out, len, crash_specs[seed % 2], (unsigned long long)seed);
}

/* Note an unexpected answer (the harness's counters are the main thread's). */
static void crash_fail(client *c, const char *what, long st)
{
    if (!c->errors++) snprintf(c->error, sizeof c->error, "%s: %ld", what, st);
}

/* One operation of the workload; false once the daemon is gone (the answer was lost). */
static bool crash_op(client *c)
{
    int live[512], nl = 0;
    for (int i = 0; i < c->n; i++)
        if (!c->s[i].deleted && !c->s[i].delete_pending && !c->s[i].pending) live[nl++] = i;
    uint64_t r = xorshift(&c->rng) % 10;
    test_resp resp;
    char path[192], body[192];
    if (nl == 0 || (r < 2 && nl < CRASH_SESSIONS && c->n < 512)) {
        uint64_t seed = c->next_seed++;
        spec_of(seed, body, sizeof body);
        long st = call_status(c->url, "POST", "/v1/sessions", body, &resp);
        if (st == 201) {
            tracked *t = &c->s[c->n++];
            memset(t, 0, sizeof *t);
            snprintf(t->id, sizeof t->id, "%s", jstr(resp.json, "id"));
            t->seed = seed;
        }
        test_resp_free(&resp);
        if (st != 201 && st >= 0) crash_fail(c, "create", st);
        return st == 201;
    }
    tracked *t = &c->s[live[xorshift(&c->rng) % (uint64_t)nl]];
    if (r < 3 && nl > 1) {
        snprintf(path, sizeof path, "/v1/sessions/%s", t->id);
        long st = call_status(c->url, "DELETE", path, NULL, NULL);
        if (st == 204) t->deleted = true;
        if (st < 0) t->delete_pending = true;
        if (st >= 0 && st != 204) crash_fail(c, "delete", st);
        return st == 204;
    }
    if (r < 5) {
        snprintf(path, sizeof path, "/v1/sessions/%s/histogram", t->id);
        long st = call_status(c->url, "GET", path, NULL, NULL);
        if (st >= 0 && st != 200) crash_fail(c, "histogram", st);
        return st == 200;
    }
    long long k = 1 + (long long)(xorshift(&c->rng) % 200);
    snprintf(path, sizeof path, "/v1/sessions/%s/step", t->id);
    snprintf(body, sizeof body, "{\"ruptures\":%lld}", k);
    long st = call_status(c->url, "POST", path, body, &resp);
    if (st == 200)
        t->ruptures += json_integer_value(json_object_get(resp.json, "performed"));
    else if (st < 0)
        t->pending = k;
    else
        crash_fail(c, "step", st);
    test_resp_free(&resp);
    return st == 200;
}

static void *crash_client(void *arg)
{
    client *c = arg;
    while (!atomic_load(c->stop) && crash_op(c))
        ;
    return NULL;
}

/* After a restart: c's sessions as it was answered, each equal to its replay. Resolves the
 * operations in doubt to what the store kept. */
static void crash_check(client *c, const char *url, bool *seen, size_t nseen, json_t *list)
{
    for (int i = 0; i < c->n; i++) {
        tracked *t = &c->s[i];
        if (t->deleted) continue;
        long long have = -1;
        char *h = counts(url, t->id, &have);
        bool there = h[0] != '\0';
        free(h);
        if (!there) {
            CHECKF(t->delete_pending, "session %s (answered) is gone", t->id);
            t->deleted = true;
            t->delete_pending = false;
            continue;
        }
        /* a step in doubt performed at most what it asked (fewer if the foam absorbs) */
        CHECKF(have == t->ruptures ||
                   (t->pending && have > t->ruptures && have <= t->ruptures + t->pending),
               "session %s: %lld ruptures, answered %lld (+%lld in doubt)", t->id, have,
               t->ruptures, t->pending);
        if (t->pending) crash_doubts[have > t->ruptures]++;
        t->ruptures = have;
        t->pending = 0;
        t->delete_pending = false;
        char spec[192];
        spec_of(t->seed, spec, sizeof spec);
        check_replay(url, t->id, spec);
        for (size_t k = 0; k < nseen; k++)
            if (strcmp(jstr(json_array_get(list, k), "id"), t->id) == 0) seen[k] = true;
    }
}

static void test_crash(void)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    uint64_t master = CRASH_SEED;
    client *cl = calloc(CRASH_CLIENTS, sizeof *cl);
    atomic_bool stop = false;
    for (int i = 0; i < CRASH_CLIENTS; i++) {
        cl[i].no = i;
        cl[i].rng = CRASH_SEED * 31 + (uint64_t)i + 1;
        cl[i].next_seed = 1000000ULL * (uint64_t)(i + 1);
        cl[i].stop = &stop;
    }
    int killed_mid = 0;
    for (int round = 0; round < CRASH_ROUNDS; round++) {
        test_daemon d;
        CHECK(start(&d, dir, round % 2 ? "--checkpoint-seconds 0" : NULL) == 0);
        if (!d.pid) break;
        /* the state the last round left, checked on this start */
        test_resp r;
        CHECK(call_status(d.url, "GET", "/v1/sessions", NULL, &r) == 200);
        json_t *list = json_object_get(r.json, "sessions");
        size_t n = json_array_size(list);
        bool *seen = calloc(n + 1, sizeof *seen);
        for (int i = 0; i < CRASH_CLIENTS; i++)
            crash_check(&cl[i], d.url, seen, n, list);
        for (size_t k = 0; k < n; k++) { /* created, but the answer was lost */
            if (seen[k]) continue;
            json_t *o = json_array_get(list, k);
            char spec[192], path[192];
            spec_of((uint64_t)json_integer_value(json_object_get(o, "seed")), spec, sizeof spec);
            check_replay(d.url, jstr(o, "id"), spec);
            snprintf(path, sizeof path, "/v1/sessions/%s", jstr(o, "id"));
            CHECK(call_status(d.url, "DELETE", path, NULL, NULL) == 204);
        }
        free(seen);
        test_resp_free(&r);
        /* the workload, and a kill at a seeded moment in it */
        atomic_store(&stop, false);
        pthread_t th[CRASH_CLIENTS];
        for (int i = 0; i < CRASH_CLIENTS; i++) {
            cl[i].url = d.url;
            pthread_create(&th[i], NULL, crash_client, &cl[i]);
        }
        long ms = 20 + (long)(xorshift(&master) % 300);
        struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
        sigkill(&d);
        atomic_store(&stop, true);
        for (int i = 0; i < CRASH_CLIENTS; i++) {
            pthread_join(th[i], NULL);
            CHECKF(cl[i].errors == 0, "client %d: %d unexpected answers, first %s", i, cl[i].errors,
                   cl[i].error);
            cl[i].errors = 0;
        }
        for (int i = 0; i < CRASH_CLIENTS; i++)
            for (int k = 0; k < cl[i].n; k++)
                killed_mid += cl[i].s[k].pending > 0 || cl[i].s[k].delete_pending;
    }
    printf("crash: %d rounds, %d operations cut off by the kill; of the steps, %d were "
           "stored and %d not\n",
           CRASH_ROUNDS, killed_mid, crash_doubts[1], crash_doubts[0]);
    free(cl);
    remove_dir(dir);
}

/* ---- a background step is seen done only once stored ---- */

#define ASYNC_ROUNDS 20
static const char *const async_specs[] = {
    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":200000,\"seed\":21}",
    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":20000,\"seed\":22}",
    "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":50000,\"seed\":23,"
    "\"record\":{\"every\":0.002}}",
};
static const char *const async_steps[] = {
    "{\"ruptures\":60000,\"wait\":false}",
    "{\"ruptures\":4000,\"wait\":false}",
    "{\"ruptures\":20000,\"wait\":false}",
};

/* GET session id until its operation is no longer running; the last answer's body in *out
 * (the caller frees it). */
static void poll_until_ended(const char *base, const char *id, test_resp *out)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    for (int i = 0; i < 200000; i++) {
        long st = call_status(base, "GET", path, NULL, out);
        const char *state = st == 200 ? jstr(json_object_get(out->json, "operation"), "state") : "";
        if (st != 200 || strcmp(state, "running") != 0) return;
        test_resp_free(out);
    }
    CHECKF(0, "session %s: the step never ended", id);
    memset(out, 0, sizeof *out);
}

/* A step run in the background (wait: false) and polled until its operation is done, then a
 * SIGKILL at once: the restart has the session at the ruptures that were shown done (and its
 * series with the points shown), every round. */
static void test_async_crash(void)
{
    char dir[64];
    new_dir(dir, sizeof dir);
    char id[32] = "";
    long long seen = -1;
    char *series = NULL;
    for (int round = 0; round <= ASYNC_ROUNDS; round++) {
        test_daemon d;
        CHECK(start(&d, dir, round % 2 ? "--checkpoint-seconds 0" : NULL) == 0);
        if (!d.pid) break;
        if (id[0]) { /* the last round's session, as it was shown done */
            long long have = -1;
            free(counts(d.url, id, &have));
            CHECKF(have == seen,
                   "round %d: session %s restored at %lld ruptures, shown done at %lld", round, id,
                   have, seen);
            if (series) {
                char *now = series_text(d.url, id);
                CHECKF(strcmp(now, series) == 0, "round %d: series differs after the restart",
                       round);
                free(now);
            }
            char path[192];
            snprintf(path, sizeof path, "/v1/sessions/%s", id);
            CHECK(call_status(d.url, "DELETE", path, NULL, NULL) == 204);
        }
        free(series);
        series = NULL;
        if (round == ASYNC_ROUNDS) {
            CHECK(daemon_stop(&d) == 0);
            break;
        }
        int k = round % 3;
        create_at(d.url, async_specs[k], id);
        CHECK(step_at(d.url, id, "{\"ruptures\":10}") == 200); /* a step stored before */
        test_resp r;
        char path[192];
        snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
        CHECK(call_status(d.url, "POST", path, async_steps[k], NULL) == 202);
        poll_until_ended(d.url, id, &r);
        json_t *op = json_object_get(r.json, "operation");
        CHECKF(strcmp(jstr(op, "state"), "done") == 0, "round %d: %s", round, r.body);
        seen = json_integer_value(json_object_get(r.json, "ruptures"));
        CHECKF(seen > 10 && json_is_false(json_object_get(r.json, "busy")), "round %d: %s", round,
               r.body);
        test_resp_free(&r);
        if (k == 2) series = series_text(d.url, id); /* the points shown with it */
        sigkill(&d); /* at once: the done state was shown, so it is stored */
    }
    remove_dir(dir);
}

int main(void)
{
    curl_global_init(CURL_GLOBAL_ALL);
    test_async_crash();
    test_crash();
    test_restart(NULL, true);                      /* replay only (no checkpoint is due) */
    test_restart("--checkpoint-seconds 0", false); /* from checkpoints */
    test_record_later(NULL);
    test_record_later("--checkpoint-seconds 0");
    test_upgrade();
    test_pending_create();
    test_damage();
    test_tamper();
    test_files();
    test_restore_threads();
    test_full();
    test_disk_full();
    return TEST_DONE();
}
