/* store.c -- the durable store behind --data-dir: SQLite in WAL mode with full synchronous
 * commits, one writer thread that groups the commits of concurrent requests, and the
 * restore that rebuilds every session, on several threads, before the port opens.
 *
 * What is stored (STORE_FORMAT 3; older stores are upgraded in place, see upgrade()):
 *   meta(key, value)               'format' = STORE_FORMAT
 *   sessions(id, owner, spec, seed, seal) the create request as received, and the seed it got
 *   steps(session, seq, ruptures, until_time, performed, total, seconds, digest, seal)
 *                                  every acknowledged step: its request (NULL = not given),
 *                                  the ruptures it performed, the session's total after it and
 *                                  the digest of the state it reached (seal.h; NULL in rows
 *                                  from a format 2 store)
 *   checkpoints(session, seq, blob, seal) model_save after step seq (the latest only)
 *   records(session, after_seq, body, seal) the latest POST .../record (it replaces the
 *                                  series of the create request), taken after step after_seq
 * Every row carries its seal (seal.h: a checksum over its other columns; a checkpoint's
 * blob by its length and its own trailing checksum, which model_load verifies), checked
 * wherever the row is read; rows naming a session the store does not have are damage.
 * A session is rebuilt from its latest checkpoint, or from its spec, then by replaying the
 * steps after it: every model steps k1 then k2 ruptures exactly as k1 + k2, so a replayed
 * step with ruptures = performed (and its time target) lands on the same state, and each
 * replay must perform exactly the ruptures recorded or the store is reported damaged.
 *
 * Durability: a request is answered only after its record is committed. Callers queue an
 * operation and wait; the writer takes everything queued, commits it in one transaction
 * (one WAL fsync for the lot) and wakes them. If a batch fails, each operation is retried
 * alone so one failure (a full disk) is reported to the requests it concerns. A step that
 * is running at a crash has no record: it is not there at all. A step whose record cannot
 * be committed is undone (the session is rebuilt from the store) and answered 503.
 *
 * Locking: lock guards the queue, stop and the per-session marks; rlock guards the read
 * connection (restore, rebuild). Neither is held while a model steps. A restore's other
 * workers read through connections of their own, opened and closed by the restore. */
#include "store.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "jsonensemble.h"
#include "jsonmodel.h"
#include "provenance.h"
#include "rng.h"
#include "seal.h"
#include "series.h"

#define STORE_BUSY_MS 5000  /* wait for a lock held by a reader this long */
#define STORE_HEARTBEAT_S 1 /* an idle writer checks the store's files this often (seconds) */
#define STORE_PROGRESS_RUPTURES 10000000ULL /* a restore line for sessions replaying more */
/* Reads map the file (SQLite clamps this to its build's limit, 2 GB by default): a network
 * checkpoint of 10^5 cells spans 3500 pages, copied from the map instead of one pread each
 * (a quarter of a restore's time when read). Writes still go through the journal. */
#define STORE_MMAP_BYTES "1099511627776"

/* ---- the per-session marks: where the next step goes, what a replay would cost ---- */

typedef struct mark {
    char id[24];
    uint64_t next_seq; /* seq of the session's next step */
    uint64_t ckpt_seq; /* step of its latest checkpoint (0: none) */
    double replay_s;   /* seconds of stepping since that checkpoint */
    bool diverged;     /* a step could not be stored nor undone: refuse further steps */
    bool unsaved;      /* its model refused a checkpoint: replayed in full, outside the bound */
    bool records;      /* it records a series: rebuilt from its attachment, so never checkpointed
                        * (a later checkpoint would be of no use and replace an earlier one),
                        * replayed outside the bound like unsaved */
} mark;

/* One write waiting for the writer. Lives on the caller's stack until done. */
typedef enum { W_CREATE, W_STEP, W_CHECKPOINT, W_DELETE, W_RECORD } wkind;
typedef struct wop {
    wkind kind;
    const char *id, *owner, *spec;
    uint64_t seed, seq, performed, total;
    int64_t ruptures; /* < 0: not given */
    double until_time, seconds;
    const void *blob; /* a checkpoint after this step (W_STEP, W_CHECKPOINT); NULL: none */
    size_t blen;
    char digest[SEAL_HEX]; /* W_STEP: the state reached */
    char seal[SEAL_HEX];   /* the row's (W_CREATE, W_STEP, W_RECORD) */
    char cseal[SEAL_HEX];  /* the checkpoint row's */
    int rc;                /* SQLite result */
    char err[400];
    bool done;
    struct wop *next;
} wop;

struct store {
    const srv_config *cfg;
    char dir[4096];
    char file[4200];
    int lockfd;
    sqlite3 *w; /* the writer thread's connection */
    sqlite3 *r; /* reads, under rlock */
    pthread_mutex_t rlock;
    pthread_mutex_t lock;
    pthread_cond_t work, done;
    wop *head, *tail;
    bool stop, started;
    pthread_t writer;
    mark *marks;
    size_t nmarks, capmarks;
    /* the files opened, to notice them removed or replaced under the daemon (files_moved) */
    struct stat main_id, wal_id;
    char broken[400]; /* under lock: why no write is acknowledged any more ("" while sound) */
    char warn[600];   /* said once the store is restored or checked (to its log) */
    FILE *log;        /* store_restore's (under lock) */
};

static mark *mark_get(store *st, const char *id)
{
    for (size_t i = 0; i < st->nmarks; i++)
        if (strcmp(st->marks[i].id, id) == 0) return &st->marks[i];
    return NULL;
}

/* Add a mark for id (called with lock held or before the writer starts); NULL on ENOMEM. */
static mark *mark_add(store *st, const char *id)
{
    if (st->nmarks == st->capmarks) {
        size_t cap = st->capmarks ? 2 * st->capmarks : 64;
        mark *v = realloc(st->marks, cap * sizeof *v);
        if (!v) return NULL;
        st->marks = v;
        st->capmarks = cap;
    }
    mark *k = &st->marks[st->nmarks++];
    memset(k, 0, sizeof *k);
    snprintf(k->id, sizeof k->id, "%s", id);
    k->next_seq = 1;
    return k;
}

static void mark_del(store *st, const char *id)
{
    mark *k = mark_get(st, id);
    if (k) *k = st->marks[--st->nmarks];
}

/* ---- SQL ---- */

#define RECORDS_TABLE                                                                              \
    "CREATE TABLE records(session TEXT PRIMARY KEY, after_seq INTEGER NOT NULL,"                   \
    " body TEXT NOT NULL);"
static const char schema[] =
    "CREATE TABLE meta(key TEXT PRIMARY KEY, value INTEGER NOT NULL);"
    "CREATE TABLE sessions(id TEXT PRIMARY KEY, owner TEXT NOT NULL, spec TEXT NOT NULL,"
    " seed INTEGER NOT NULL, seal TEXT);"
    "CREATE TABLE steps(session TEXT NOT NULL, seq INTEGER NOT NULL, ruptures INTEGER,"
    " until_time REAL, performed INTEGER NOT NULL, total INTEGER NOT NULL,"
    " seconds REAL NOT NULL, digest TEXT, seal TEXT, PRIMARY KEY(session, seq)) WITHOUT ROWID;"
    "CREATE TABLE checkpoints(session TEXT NOT NULL, seq INTEGER NOT NULL, blob BLOB NOT NULL,"
    " seal TEXT, PRIMARY KEY(session, seq)) WITHOUT ROWID;"
    "CREATE TABLE records(session TEXT PRIMARY KEY, after_seq INTEGER NOT NULL,"
    " body TEXT NOT NULL, seal TEXT);";

/* Run sql with up to 4 text/integer parameters: a NULL-terminated list of "t:" texts or
 * "i:" integers is overkill here, so each statement binds its own (see the callers). */
static int exec(sqlite3 *db, const char *sql)
{
    return sqlite3_exec(db, sql, NULL, NULL, NULL);
}

static int finish(sqlite3_stmt *q)
{
    int rc = sqlite3_step(q);
    int fin = sqlite3_finalize(q);
    return rc == SQLITE_DONE || rc == SQLITE_ROW ? fin : rc;
}

static int put_checkpoint(sqlite3 *db, const wop *o)
{
    sqlite3_stmt *q;
    int rc = sqlite3_prepare_v2(db,
                                "INSERT OR REPLACE INTO checkpoints SELECT ?1, ?2, ?3, ?4 WHERE "
                                "EXISTS (SELECT 1 FROM sessions WHERE id = ?1)",
                                -1, &q, NULL);
    if (rc) return rc;
    sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, (sqlite3_int64)o->seq);
    sqlite3_bind_blob(q, 3, o->blob, (int)o->blen, SQLITE_STATIC);
    sqlite3_bind_text(q, 4, o->cseal, -1, SQLITE_STATIC);
    if ((rc = finish(q))) return rc;
    rc = sqlite3_prepare_v2(db, "DELETE FROM checkpoints WHERE session = ?1 AND seq < ?2", -1, &q,
                            NULL);
    if (rc) return rc;
    sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, (sqlite3_int64)o->seq);
    return finish(q);
}

/* The statements of one write, inside the writer's transaction. */
static int apply(sqlite3 *db, const wop *o)
{
    sqlite3_stmt *q;
    int rc;
    switch (o->kind) {
    case W_CREATE:
        rc =
            sqlite3_prepare_v2(db, "INSERT INTO sessions VALUES(?1, ?2, ?3, ?4, ?5)", -1, &q, NULL);
        if (rc) return rc;
        sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 2, o->owner, -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 3, o->spec, -1, SQLITE_STATIC);
        sqlite3_bind_int64(q, 4, (sqlite3_int64)o->seed);
        sqlite3_bind_text(q, 5, o->seal, -1, SQLITE_STATIC);
        return finish(q);
    case W_STEP: /* a step of a session deleted meanwhile is dropped */
        rc = sqlite3_prepare_v2(db,
                                "INSERT INTO steps SELECT ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9 "
                                "WHERE EXISTS (SELECT 1 FROM sessions WHERE id = ?1)",
                                -1, &q, NULL);
        if (rc) return rc;
        sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
        sqlite3_bind_int64(q, 2, (sqlite3_int64)o->seq);
        if (o->ruptures >= 0)
            sqlite3_bind_int64(q, 3, o->ruptures);
        else
            sqlite3_bind_null(q, 3);
        if (o->until_time >= 0)
            sqlite3_bind_double(q, 4, o->until_time);
        else
            sqlite3_bind_null(q, 4);
        sqlite3_bind_int64(q, 5, (sqlite3_int64)o->performed);
        sqlite3_bind_int64(q, 6, (sqlite3_int64)o->total);
        sqlite3_bind_double(q, 7, o->seconds);
        if (o->digest[0])
            sqlite3_bind_text(q, 8, o->digest, -1, SQLITE_STATIC);
        else
            sqlite3_bind_null(q, 8); /* out of memory for the histogram: checked by counts */
        sqlite3_bind_text(q, 9, o->seal, -1, SQLITE_STATIC);
        if ((rc = finish(q))) return rc;
        return o->blob ? put_checkpoint(db, o) : SQLITE_OK;
    case W_CHECKPOINT:
        return put_checkpoint(db, o);
    case W_RECORD: /* replaces the last; dropped if the session was deleted meanwhile */
        rc = sqlite3_prepare_v2(db,
                                "INSERT OR REPLACE INTO records SELECT ?1, ?2, ?3, ?4 WHERE "
                                "EXISTS (SELECT 1 FROM sessions WHERE id = ?1)",
                                -1, &q, NULL);
        if (rc) return rc;
        sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
        sqlite3_bind_int64(q, 2, (sqlite3_int64)o->seq);
        sqlite3_bind_text(q, 3, o->spec, -1, SQLITE_STATIC);
        sqlite3_bind_text(q, 4, o->seal, -1, SQLITE_STATIC);
        return finish(q);
    case W_DELETE:
        for (int i = 0; i < 4; i++) {
            static const char *const del[] = {"DELETE FROM sessions WHERE id = ?1",
                                              "DELETE FROM steps WHERE session = ?1",
                                              "DELETE FROM checkpoints WHERE session = ?1",
                                              "DELETE FROM records WHERE session = ?1"};
            if ((rc = sqlite3_prepare_v2(db, del[i], -1, &q, NULL))) return rc;
            sqlite3_bind_text(q, 1, o->id, -1, SQLITE_STATIC);
            if ((rc = finish(q))) return rc;
        }
        return SQLITE_OK;
    }
    return SQLITE_MISUSE;
}

/* ---- the writer: one transaction per batch of queued writes ---- */

/* o alone in its own transaction; its result and message in o. */
static void commit_one(sqlite3 *db, wop *o)
{
    o->rc = exec(db, "BEGIN IMMEDIATE");
    if (!o->rc) o->rc = apply(db, o);
    if (!o->rc) o->rc = exec(db, "COMMIT");
    if (o->rc) {
        snprintf(o->err, sizeof o->err, "%s", sqlite3_errmsg(db));
        exec(db, "ROLLBACK");
    }
}

static void commit_batch(sqlite3 *db, wop *batch)
{
    if (!batch->next) {
        commit_one(db, batch);
        return;
    }
    int rc = exec(db, "BEGIN IMMEDIATE");
    for (wop *o = batch; o && !rc; o = o->next)
        rc = apply(db, o);
    if (!rc) rc = exec(db, "COMMIT");
    if (!rc) {
        for (wop *o = batch; o; o = o->next)
            o->rc = SQLITE_OK;
        return;
    }
    exec(db, "ROLLBACK"); /* then each alone: a failure reaches only the writes it concerns */
    for (wop *o = batch; o; o = o->next)
        commit_one(db, o);
}

/* The store's files are those opened: the main file and its WAL still have the device and
 * inode they had (a removed one is gone from its path, a replaced one has another). A commit
 * into a file no longer in the directory is lost at the next start. 0, or 1 (the WAL) or 2
 * (the main file) with why. */
static int files_moved(const store *st, char *why, size_t len)
{
    char wal[4300];
    snprintf(wal, sizeof wal, "%s-wal", st->file);
    const char *paths[2] = {st->file, wal};
    const struct stat *ids[2] = {&st->main_id, &st->wal_id};
    for (int i = 0; i < 2; i++) {
        struct stat sb;
        bool there = stat(paths[i], &sb) == 0 && sb.st_nlink > 0;
        if (there && sb.st_dev == ids[i]->st_dev && sb.st_ino == ids[i]->st_ino) continue;
        snprintf(why, len, "%s was %s under foamd", paths[i], there ? "replaced" : "removed");
        return 2 - i;
    }
    return 0;
}

/* Mark the store broken (once; said to its log) unless its files are still those opened.
 * With the main file in place, what the WAL held is copied into it first (the writer's
 * connection still has the removed WAL open): every write acknowledged so far is kept.
 * Called by the writer thread (it uses st->w). */
static bool check_files(store *st)
{
    char what[4400], why[sizeof st->broken];
    pthread_mutex_lock(&st->lock);
    bool broken = st->broken[0] != 0;
    pthread_mutex_unlock(&st->lock);
    if (broken) return true;
    int moved = files_moved(st, what, sizeof what);
    if (!moved) return false;
    bool kept = moved == 1 && exec(st->w, "PRAGMA wal_checkpoint(TRUNCATE)") == SQLITE_OK;
    snprintf(why, sizeof why, "%.200s: nothing is stored from now on (restart foamd; %s)", what,
             kept ? "every write acknowledged before was copied into foamd.db"
                  : "writes acknowledged since the last checkpoint may be lost");
    pthread_mutex_lock(&st->lock);
    snprintf(st->broken, sizeof st->broken, "%s", why);
    FILE *log = st->log ? st->log : stderr;
    pthread_mutex_unlock(&st->lock);
    fprintf(log, "foamd: the store failed: %s\n", why);
    fflush(log);
    return true;
}

/* DIR/foamd.reserve: data-reserve-bytes held back on the disk (0: none wanted). A failure
 * to make it is said in st->warn; the store works without it. */
static void make_reserve(store *st)
{
    if (!st->cfg->data_reserve_bytes) return;
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", st->dir, STORE_RESERVE);
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    int rc = fd < 0 ? errno : posix_fallocate(fd, 0, (off_t)st->cfg->data_reserve_bytes);
    if (fd >= 0) close(fd);
    if (rc) unlink(path); /* none rather than less than asked */
    size_t n = strlen(st->warn);
    if (rc)
        snprintf(st->warn + n, sizeof st->warn - n,
                 "foamd: WARNING: %.300s: %s: no room is held back for deletes on a full disk\n",
                 path, strerror(rc));
}

/* A delete refused because the disk is full is retried with room made: the WAL moved into
 * the main file and cut (it holds every page written since the last checkpoint), then the
 * reserve given up (said to the log; a restart with room makes it again). A delete must
 * always be possible: it is how room is made through the API. Writer thread only. */
static void retry_delete(store *st, wop *o)
{
    exec(st->w, "PRAGMA wal_checkpoint(TRUNCATE)");
    commit_one(st->w, o);
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", st->dir, STORE_RESERVE);
    if (o->rc != SQLITE_FULL || unlink(path)) return;
    pthread_mutex_lock(&st->lock);
    FILE *log = st->log ? st->log : stderr;
    pthread_mutex_unlock(&st->lock);
    fprintf(log,
            "foamd: the disk of %s is full: its reserve (%s, %llu bytes) is given up so that "
            "deletes are recorded; free space and restart foamd to hold it back again\n",
            st->file, path, (unsigned long long)st->cfg->data_reserve_bytes);
    fflush(log);
    exec(st->w, "PRAGMA wal_checkpoint(TRUNCATE)"); /* the room lets the main file grow */
    commit_one(st->w, o);
}

/* Every write of batch failed with why. */
static void fail_batch(store *st, wop *batch)
{
    pthread_mutex_lock(&st->lock);
    for (wop *o = batch; o; o = o->next) {
        o->rc = SQLITE_IOERR;
        snprintf(o->err, sizeof o->err, "%s", st->broken);
    }
    pthread_mutex_unlock(&st->lock);
}

static void *writer_thread(void *arg)
{
    store *st = arg;
    pthread_mutex_lock(&st->lock);
    for (;;) {
        while (!st->head && !st->stop) {
            /* the heartbeat: files removed while nothing is written are noticed too */
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_sec += STORE_HEARTBEAT_S;
            if (pthread_cond_timedwait(&st->work, &st->lock, &ts) == ETIMEDOUT && !st->broken[0]) {
                pthread_mutex_unlock(&st->lock);
                check_files(st);
                pthread_mutex_lock(&st->lock);
            }
        }
        if (!st->head) break;
        wop *batch = st->head;
        st->head = st->tail = NULL;
        pthread_mutex_unlock(&st->lock);
        /* before the commit, and after it: one that went into a removed file is not stored */
        if (check_files(st)) {
            fail_batch(st, batch);
        } else {
            commit_batch(st->w, batch);
            for (wop *o = batch; o; o = o->next)
                if (o->kind == W_DELETE && o->rc == SQLITE_FULL) retry_delete(st, o);
            if (check_files(st)) fail_batch(st, batch);
        }
        pthread_mutex_lock(&st->lock);
        for (wop *o = batch, *next; o; o = next) {
            next = o->next; /* o may be gone once done is seen */
            o->done = true;
        }
        pthread_cond_broadcast(&st->done);
    }
    pthread_mutex_unlock(&st->lock);
    return NULL;
}

/* Queue o and wait until it is committed (or failed). */
static store_status submit(store *st, wop *o, char *err, size_t errlen)
{
    o->done = false;
    o->next = NULL;
    pthread_mutex_lock(&st->lock);
    if (st->stop || !st->started || st->broken[0]) {
        snprintf(err, errlen, "%s", st->broken[0] ? st->broken : "the store is closed");
        pthread_mutex_unlock(&st->lock);
        return STORE_EFAIL;
    }
    if (st->tail)
        st->tail->next = o;
    else
        st->head = o;
    st->tail = o;
    pthread_cond_signal(&st->work);
    while (!o->done)
        pthread_cond_wait(&st->done, &st->lock);
    pthread_mutex_unlock(&st->lock);
    if (o->rc == SQLITE_OK) return STORE_OK;
    if (o->rc == SQLITE_FULL) {
        snprintf(err, errlen, "the store is full (%s; data-max-bytes = %llu, 0: the disk)", o->err,
                 (unsigned long long)st->cfg->data_max_bytes);
        return STORE_EFULL;
    }
    snprintf(err, errlen, "the store failed: %s", o->err);
    return STORE_EFAIL;
}

/* ---- opening and checking ---- */

static unsigned be(const unsigned char *p, int n)
{
    unsigned v = 0;
    for (int i = 0; i < n; i++)
        v = v << 8 | p[i];
    return v;
}

/* The main file is as long as its header says: before any connection to it is open (this
 * opens and closes the file; see check_length_open). An empty file is damage: foamd makes a
 * new store whole under another name before it is ever foamd.db (create_store). */
static int check_length(const char *file, char *err, size_t errlen)
{
    int fd = open(file, O_RDONLY | O_CLOEXEC);
    struct stat sb;
    unsigned char h[100];
    if (fd < 0 || fstat(fd, &sb)) {
        snprintf(err, errlen, "%s: %s", file, strerror(errno));
        if (fd >= 0) close(fd);
        return -1;
    }
    ssize_t n = sb.st_size ? read(fd, h, sizeof h) : 0;
    close(fd);
    if (sb.st_size == 0) {
        snprintf(err, errlen,
                 "%s: empty (0 bytes): the store is lost, not new (foamd never leaves an empty "
                 "one). To start afresh, move foamd.db, foamd.db-wal and foamd.db-shm out of "
                 "the directory (or give another --data-dir)",
                 file);
        return -1;
    }
    if (n != (ssize_t)sizeof h) {
        snprintf(err, errlen, "%s: truncated: %lld bytes, less than its 100-byte header", file,
                 (long long)sb.st_size);
        return -1;
    }
    if (memcmp(h, "SQLite format 3", 16) != 0) {
        snprintf(err, errlen, "%s: not an SQLite database (bytes 0-15)", file);
        return -1;
    }
    unsigned psz = be(h + 16, 2), pages = be(h + 28, 4);
    if (psz == 1) psz = 65536;
    if (psz < 512 || (unsigned long long)sb.st_size < (unsigned long long)pages * psz ||
        sb.st_size % psz) {
        snprintf(err, errlen,
                 "%s: truncated: %lld bytes, its header says %u pages of %u bytes (%llu bytes)",
                 file, (long long)sb.st_size, pages, psz, (unsigned long long)pages * psz);
        return -1;
    }
    return 0;
}

static int db_open(store *st, const char *file, sqlite3 **db, char *err, size_t errlen)
{
    int rc = sqlite3_open_v2(file, db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL);
    if (!rc) sqlite3_busy_timeout(*db, STORE_BUSY_MS);
    if (!rc) rc = exec(*db, "PRAGMA journal_mode=WAL");
    if (!rc) rc = exec(*db, "PRAGMA synchronous=FULL");
    if (!rc) rc = exec(*db, "PRAGMA mmap_size=" STORE_MMAP_BYTES);
    if (rc) {
        snprintf(err, errlen, "%s: %s", file, *db ? sqlite3_errmsg(*db) : sqlite3_errstr(rc));
        return -1;
    }
    (void)st;
    return 0;
}

static int int_query(sqlite3 *db, const char *sql, sqlite3_int64 *out)
{
    sqlite3_stmt *q;
    int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
    if (rc) return rc;
    rc = sqlite3_step(q);
    if (rc == SQLITE_ROW) *out = sqlite3_column_int64(q, 0);
    int fin = sqlite3_finalize(q);
    return rc == SQLITE_ROW ? fin : rc == SQLITE_DONE ? SQLITE_NOTFOUND : rc;
}

/* check_length once the store is open, without opening the file: closing any descriptor of
 * it would drop the POSIX locks SQLite holds through its own (they are per process), and
 * another process closing its connection would then take the WAL for unused and delete it
 * under us, with every commit after that lost at a crash. The size from stat, the pages
 * from SQLite (the header's count). */
static int check_length_open(store *st, char *err, size_t errlen)
{
    struct stat sb;
    sqlite3_int64 psz = 0, pages = 0;
    if (stat(st->file, &sb) || int_query(st->w, "PRAGMA page_size", &psz) ||
        int_query(st->w, "PRAGMA page_count", &pages) || psz < 512) {
        snprintf(err, errlen, "%s: cannot read its size: %s", st->file, sqlite3_errmsg(st->w));
        return -1;
    }
    if ((long long)sb.st_size < (long long)(pages * psz) || sb.st_size % psz) {
        snprintf(err, errlen, "%s: truncated: %lld bytes, its header says %lld pages of %lld bytes",
                 st->file, (long long)sb.st_size, (long long)pages, (long long)psz);
        return -1;
    }
    return 0;
}

/* ---- upgrading an older store ---- */

/* A format 1 store (before records) or 2 (before seals) brought to STORE_FORMAT in one
 * transaction: the records table added (format 1), then the seal columns and steps.digest,
 * every row sealed as it stands. Its steps keep a NULL digest: their replay is checked by
 * its rupture counts, as format 2 did; steps stored from now on are checked by digest too.
 * SQLite's error on failure (the caller rolls back). */
static int upgrade(sqlite3 *db, int from)
{
    int rc = seal_sql_functions(db);
    if (rc) return rc;
    rc = exec(db, "BEGIN IMMEDIATE");
    if (!rc && from == 1) rc = exec(db, RECORDS_TABLE);
    if (!rc)
        rc = exec(db, "ALTER TABLE sessions ADD COLUMN seal TEXT;"
                      "ALTER TABLE steps ADD COLUMN digest TEXT;"
                      "ALTER TABLE steps ADD COLUMN seal TEXT;"
                      "ALTER TABLE checkpoints ADD COLUMN seal TEXT;"
                      "ALTER TABLE records ADD COLUMN seal TEXT;"
                      "UPDATE sessions SET seal = seal_session(id, owner, spec, seed);"
                      "UPDATE steps SET seal = seal_step(session, seq, ruptures, until_time,"
                      " performed, total, seconds, digest);"
                      "UPDATE checkpoints SET seal = seal_checkpoint(session, seq, blob);"
                      "UPDATE records SET seal = seal_record(session, after_seq, body);");
    char sql[96];
    snprintf(sql, sizeof sql, "UPDATE meta SET value = %d WHERE key = 'format'; COMMIT",
             STORE_FORMAT);
    if (!rc) rc = exec(db, sql);
    return rc;
}

/* SQLite's own check and the format (an older store is upgraded). */
static int check_db(store *st, char *err, size_t errlen)
{
    sqlite3 *db = st->w;
    sqlite3_stmt *q;
    int rc = sqlite3_prepare_v2(db, "PRAGMA quick_check(1)", -1, &q, NULL);
    if (!rc && sqlite3_step(q) == SQLITE_ROW) {
        const char *res = (const char *)sqlite3_column_text(q, 0);
        if (!res || strcmp(res, "ok") != 0) {
            snprintf(err, errlen, "%s: damaged: %s", st->file, res ? res : "?");
            sqlite3_finalize(q);
            return -1;
        }
    }
    if (rc || sqlite3_finalize(q)) {
        snprintf(err, errlen, "%s: damaged: %s", st->file, sqlite3_errmsg(db));
        return -1;
    }
    sqlite3_int64 format = 0;
    rc = int_query(db, "SELECT value FROM meta WHERE key = 'format'", &format);
    if (rc) {
        snprintf(err, errlen, "%s: not a foamd store (no format in table meta: %s)", st->file,
                 rc == SQLITE_NOTFOUND ? "missing" : sqlite3_errmsg(db));
        return -1;
    }
    if ((format == 1 || format == 2) && upgrade(db, (int)format)) {
        snprintf(err, errlen, "%s: cannot upgrade the store from format %lld: %s", st->file,
                 (long long)format, sqlite3_errmsg(db));
        exec(db, "ROLLBACK");
        return -1;
    }
    if (format == 1 || format == 2) format = STORE_FORMAT;
    if (format != STORE_FORMAT) {
        snprintf(err, errlen, "%s: store format %lld is unknown (this foamd reads %d)", st->file,
                 (long long)format, STORE_FORMAT);
        return -1;
    }
    return 0;
}

/* A new store: made under a temporary name, owner-only (SQLite gives its -wal and -shm the
 * main file's mode), with its tables, synced, then renamed into place: a foamd.db that
 * exists was whole once. */
static int create_store(store *st, char *err, size_t errlen)
{
    char tmp[4300];
    snprintf(tmp, sizeof tmp, "%s-new", st->file);
    unlink(tmp);
    char journal[4320];
    snprintf(journal, sizeof journal, "%s-journal", tmp);
    unlink(journal);
    int fd = open(tmp, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    close(fd);
    sqlite3 *db = NULL;
    char sql[sizeof schema + 160];
    snprintf(sql, sizeof sql,
             "PRAGMA synchronous=FULL; BEGIN; %s INSERT INTO meta VALUES('format', %d); COMMIT;",
             schema, STORE_FORMAT);
    int rc = sqlite3_open_v2(tmp, &db, SQLITE_OPEN_READWRITE, NULL);
    if (!rc) rc = exec(db, sql);
    if (rc) snprintf(err, errlen, "%s: cannot create the store: %s", tmp, sqlite3_errmsg(db));
    sqlite3_close(db);
    if (!rc && (fd = open(tmp, O_RDONLY | O_CLOEXEC)) >= 0) { /* whole on disk, then named */
        rc = fsync(fd);
        close(fd);
    }
    if (!rc && rename(tmp, st->file)) rc = -1;
    if (!rc && (fd = open(st->dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) >= 0) {
        fsync(fd); /* the name too */
        close(fd);
    }
    if (rc && !err[0])
        snprintf(err, errlen, "%s: cannot create the store: %s", tmp, strerror(errno));
    if (rc) unlink(tmp);
    return rc ? -1 : 0;
}

/* Who else may read the store: a loud line in st->warn (said at restore) for a directory or
 * main file others can read or write. */
static void check_modes(store *st)
{
    struct stat d, f;
    size_t n = 0;
    if (stat(st->dir, &d) == 0 && (d.st_mode & 077))
        n += (size_t)snprintf(st->warn + n, sizeof st->warn - n,
                              "foamd: WARNING: --data-dir %.200s is open to others (mode %03o): "
                              "chmod 700 it, sessions and tokens' owners are in it\n",
                              st->dir, (unsigned)(d.st_mode & 0777));
    if (n < sizeof st->warn && stat(st->file, &f) == 0 && (f.st_mode & 077))
        snprintf(st->warn + n, sizeof st->warn - n,
                 "foamd: WARNING: %.300s is open to others (mode %03o): chmod 600 it and its "
                 "-wal and -shm\n",
                 st->file, (unsigned)(f.st_mode & 0777));
}

/* The files just opened, to tell them later from others put in their place. */
static int note_files(store *st, char *err, size_t errlen)
{
    char wal[4300];
    snprintf(wal, sizeof wal, "%s-wal", st->file);
    if (stat(st->file, &st->main_id) || stat(wal, &st->wal_id)) {
        snprintf(err, errlen, "%s: %s", errno == ENOENT ? wal : st->file, strerror(errno));
        return -1;
    }
    return 0;
}

/* Open and check; with fresh a missing store is created. No writer thread yet. */
static store *open_checked(const char *dir, const srv_config *cfg, bool fresh, char *err,
                           size_t errlen)
{
    store *st = calloc(1, sizeof *st);
    if (!st) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    err[0] = '\0';
    st->cfg = cfg;
    st->lockfd = -1;
    pthread_mutex_init(&st->lock, NULL);
    pthread_mutex_init(&st->rlock, NULL);
    pthread_cond_init(&st->work, NULL);
    pthread_cond_init(&st->done, NULL);
    snprintf(st->dir, sizeof st->dir, "%s", dir);
    snprintf(st->file, sizeof st->file, "%s/%s", dir, STORE_FILE);
    char lock[4300];
    snprintf(lock, sizeof lock, "%s/%s", dir, STORE_LOCK);
    struct stat sb;
    if (fresh && stat(dir, &sb) && errno == ENOENT) mkdir(dir, 0700);
    if (!fresh && stat(st->file, &sb)) {
        snprintf(err, errlen, "%s: %s", st->file, strerror(errno));
        goto fail;
    }
    st->lockfd = open(lock, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (st->lockfd < 0) {
        snprintf(err, errlen, "--data-dir %s: %s", dir, strerror(errno));
        goto fail;
    }
    if (flock(st->lockfd, LOCK_EX | LOCK_NB)) {
        snprintf(err, errlen, "--data-dir %s: in use by another foamd (%s is locked)", dir, lock);
        goto fail;
    }
    bool exists = stat(st->file, &sb) == 0;
    if (!exists && errno == ENOENT && fresh && create_store(st, err, errlen)) goto fail;
    if (exists && fresh && access(st->file, R_OK | W_OK)) {
        snprintf(err, errlen, "%s: %s: foamd writes every acknowledged request into it", st->file,
                 strerror(errno));
        goto fail;
    }
    check_modes(st);
    /* the main file alone holds the store unless a crash left a WAL: check its length now,
     * or once SQLite has moved the WAL's committed pages into it */
    char wal[4300];
    snprintf(wal, sizeof wal, "%s-wal", st->file);
    bool walled = stat(wal, &sb) == 0 && sb.st_size > 0;
    if (stat(st->file, &sb) == 0 && !walled && check_length(st->file, err, errlen)) goto fail;
    if (db_open(st, st->file, &st->w, err, errlen)) goto fail;
    if (fresh && sqlite3_db_readonly(st->w, "main")) {
        snprintf(err, errlen,
                 "%s: opened read-only: foamd writes every acknowledged request into it", st->file);
        goto fail;
    }
    if (exec(st->w, "PRAGMA wal_checkpoint(TRUNCATE)")) {
        snprintf(err, errlen, "%s: %s", st->file, sqlite3_errmsg(st->w));
        goto fail;
    }
    if (check_length_open(st, err, errlen) || check_db(st, err, errlen)) goto fail;
    if (fresh && note_files(st, err, errlen)) goto fail;
    if (fresh) make_reserve(st);
    if (cfg->data_max_bytes) {
        sqlite3_int64 psz = 4096;
        int_query(st->w, "PRAGMA page_size", &psz);
        char sql[96];
        snprintf(sql, sizeof sql, "PRAGMA max_page_count = %llu",
                 (unsigned long long)(cfg->data_max_bytes / (uint64_t)psz + 1));
        exec(st->w, sql);
    }
    if (db_open(st, st->file, &st->r, err, errlen)) goto fail;
    return st;
fail:
    store_close(st);
    return NULL;
}

store *store_open(const char *dir, const srv_config *cfg, char *err, size_t errlen)
{
    store *st = open_checked(dir, cfg, true, err, errlen);
    if (!st) return NULL;
    if (pthread_create(&st->writer, NULL, writer_thread, st)) {
        snprintf(err, errlen, "cannot start the store's writer thread");
        store_close(st);
        return NULL;
    }
    st->started = true;
    return st;
}

void store_close(store *st)
{
    if (!st) return;
    pthread_mutex_lock(&st->lock);
    st->stop = true;
    pthread_cond_signal(&st->work);
    pthread_mutex_unlock(&st->lock);
    if (st->started) pthread_join(st->writer, NULL);
    if (st->w) exec(st->w, "PRAGMA wal_checkpoint(TRUNCATE)");
    sqlite3_close(st->r);
    sqlite3_close(st->w);
    if (st->lockfd >= 0) close(st->lockfd);
    pthread_mutex_destroy(&st->lock);
    pthread_mutex_destroy(&st->rlock);
    pthread_cond_destroy(&st->work);
    pthread_cond_destroy(&st->done);
    free(st->marks);
    free(st);
}

/* ---- rebuilding a session ---- */

/* A model from a stored create request and its seed, read as the create handler read it
 * (jm_create_parse) without the cell limit: what was accepted stays. */
static int spec_build(json_t *spec, uint64_t seed, model **out, char *err, size_t errlen)
{
    jm_create c;
    jm_problem pr;
    int rc = jm_create_parse(spec, NULL, NULL, &c, &pr);
    if (rc) {
        snprintf(err, errlen, "its create request: %.200s", pr.detail);
    } else if (seed > RNG_SEED_MAX || (c.seeded && c.pb.p.seed != seed)) {
        snprintf(err, errlen, "its seed %llu is out of range or not the request's",
                 (unsigned long long)seed);
        rc = -1;
    } else {
        model_error me = {0};
        c.pb.p.seed = seed;
        if (model_create(c.cls, &c.pb.p, out, &me)) {
            snprintf(err, errlen, "its create request fails: %s", me.msg);
            rc = -1;
        }
    }
    jm_create_free(&c);
    return rc;
}

typedef struct rebuilt {
    uint64_t steps, ruptures; /* replayed */
    uint64_t ckpt_seq, next_seq;
    double replay_s; /* recorded seconds of the steps after the checkpoint */
} rebuilt;

/* The latest checkpoint of id, loaded, checked against the step it follows. 0 with *m NULL
 * if there is none. */
static int load_checkpoint(sqlite3 *db, const char *id, const model_class *cls, model **m,
                           uint64_t *seq, char *err, size_t errlen)
{
    sqlite3_stmt *q;
    *m = NULL;
    *seq = 0;
    if (sqlite3_prepare_v2(db,
                           "SELECT c.seq, c.blob, s.total, c.seal, s.digest FROM checkpoints c "
                           "LEFT JOIN steps s ON s.session = c.session AND s.seq = c.seq WHERE "
                           "c.session = ?1 ORDER BY c.seq DESC LIMIT 1",
                           -1, &q, NULL)) {
        snprintf(err, errlen, "%s", sqlite3_errmsg(db));
        return -1;
    }
    sqlite3_bind_text(q, 1, id, -1, SQLITE_STATIC);
    int rc = 0;
    if (sqlite3_step(q) == SQLITE_ROW) {
        *seq = (uint64_t)sqlite3_column_int64(q, 0);
        const void *blob = sqlite3_column_blob(q, 1);
        size_t len = (size_t)sqlite3_column_bytes(q, 1);
        bool has_total = sqlite3_column_type(q, 2) != SQLITE_NULL;
        uint64_t total = (uint64_t)sqlite3_column_int64(q, 2);
        model_error me = {0};
        model_summary sum = {0};
        char want[SEAL_HEX], have[SEAL_HEX] = "";
        seal_checkpoint(id, (int64_t)*seq, blob, len, want);
        const char *digest = (const char *)sqlite3_column_text(q, 4);
        if (!seal_matches(want, (const char *)sqlite3_column_text(q, 3))) {
            snprintf(err, errlen,
                     "checkpoint after step %llu: its row does not match its seal (changed "
                     "after it was written)",
                     (unsigned long long)*seq);
            rc = -1;
        } else if (model_load(blob, len, m, &me)) {
            snprintf(err, errlen, "checkpoint after step %llu: %s", (unsigned long long)*seq,
                     me.msg);
            rc = -1;
        } else if (model_get_summary(*m, &sum),
                   (*m)->cls != cls || !has_total || sum.ruptures != total) {
            snprintf(err, errlen,
                     "checkpoint after step %llu does not match the session (model %s, "
                     "%llu ruptures; the step records %s%llu)",
                     (unsigned long long)*seq, (*m)->cls->name, (unsigned long long)sum.ruptures,
                     has_total ? "" : "no step, ", (unsigned long long)total);
            rc = -1;
        } else if (digest && (state_digest(*m, have) || strcmp(have, digest) != 0)) {
            snprintf(err, errlen,
                     "checkpoint after step %llu holds another state than the one that step "
                     "reached (digest %s, the step records %s)",
                     (unsigned long long)*seq, have[0] ? have : "?", digest);
            rc = -1;
        }
    }
    sqlite3_finalize(q);
    if (rc) {
        model_free(*m);
        *m = NULL;
    }
    return rc;
}

/* The series ser starts recording m where it stands. */
static int attach(sess_series *ser, model *m, char *err, size_t errlen)
{
    model_error me = {0};
    if (!series_catch_up(ser, m, &me)) return 0;
    snprintf(err, errlen, "its series: %s", me.msg);
    return -1;
}

/* Replay the steps of id after seq on m, each performing what it recorded; through the
 * session's series recorder ser when it has one, from step attach_seq on (the points are
 * taken again, at the same exact rupture counts: record.h). */
static int replay(sqlite3 *db, const char *id, model *m, sess_series *ser, uint64_t attach_seq,
                  rebuilt *rb, char *err, size_t errlen)
{
    sqlite3_stmt *q;
    if (sqlite3_prepare_v2(db,
                           "SELECT seq, ruptures, until_time, performed, total, seconds, digest, "
                           "seal FROM steps WHERE session = ?1 AND seq > ?2 ORDER BY seq",
                           -1, &q, NULL)) {
        snprintf(err, errlen, "%s", sqlite3_errmsg(db));
        return -1;
    }
    sqlite3_bind_text(q, 1, id, -1, SQLITE_STATIC);
    sqlite3_bind_int64(q, 2, 0); /* every step: those before the checkpoint are checked too */
    int rc = 0;
    rb->next_seq = 1;
    bool attached = !ser;
    model_error me = {0};
    while (!rc && sqlite3_step(q) == SQLITE_ROW) {
        uint64_t seq = (uint64_t)sqlite3_column_int64(q, 0);
        step_row row = {.session = id,
                        .seq = sqlite3_column_int64(q, 0),
                        .has_ruptures = sqlite3_column_type(q, 1) != SQLITE_NULL,
                        .ruptures = sqlite3_column_int64(q, 1),
                        .has_until = sqlite3_column_type(q, 2) != SQLITE_NULL,
                        .until_time = sqlite3_column_double(q, 2),
                        .performed = sqlite3_column_int64(q, 3),
                        .total = sqlite3_column_int64(q, 4),
                        .seconds = sqlite3_column_double(q, 5),
                        .digest = (const char *)sqlite3_column_text(q, 6)};
        char want[SEAL_HEX], have[SEAL_HEX] = "";
        seal_step(&row, want);
        double until = row.has_until ? row.until_time : -1;
        uint64_t performed = (uint64_t)row.performed;
        uint64_t total = (uint64_t)row.total;
        if (!seal_matches(want, (const char *)sqlite3_column_text(q, 7))) {
            snprintf(err, errlen,
                     "step %llu: its row does not match its seal (changed after it was written)",
                     (unsigned long long)seq);
            rc = -1;
            break;
        }
        if (seq != rb->next_seq) {
            snprintf(err, errlen, "step %llu missing (the next stored is step %llu)",
                     (unsigned long long)rb->next_seq, (unsigned long long)seq);
            rc = -1;
            break;
        }
        if (seq <= rb->ckpt_seq) { /* in the checkpoint: sealed and in order, not replayed */
            rb->next_seq = seq + 1;
            continue;
        }
        if (!attached && seq > attach_seq && (rc = attach(ser, m, err, errlen))) break;
        attached = attached || seq > attach_seq;
        model_step_req req = {.ruptures = performed, .until_time = until, .cancel = NULL};
        model_step_result res = {0};
        model_summary sum;
        if (attached && ser ? series_step(ser, m, &req, &res, &me)
                            : model_step(m, &req, &res, &me)) {
            snprintf(err, errlen, "step %llu: replay failed: %s", (unsigned long long)seq, me.msg);
            rc = -1;
        } else if (model_get_summary(m, &sum),
                   res.performed != performed || sum.ruptures != total) {
            snprintf(err, errlen,
                     "step %llu: replay performed %llu ruptures (total %llu), the store "
                     "records %llu (total %llu)",
                     (unsigned long long)seq, (unsigned long long)res.performed,
                     (unsigned long long)sum.ruptures, (unsigned long long)performed,
                     (unsigned long long)total);
            rc = -1;
        } else if (row.digest && (state_digest(m, have) || strcmp(have, row.digest) != 0)) {
            snprintf(err, errlen,
                     "step %llu: the replay reached another state than the one acknowledged "
                     "(digest %s, the store records %s)",
                     (unsigned long long)seq, have[0] ? have : "?", row.digest);
            rc = -1;
        }
        rb->steps++;
        rb->ruptures += performed;
        rb->replay_s += row.seconds;
        rb->next_seq = seq + 1;
    }
    sqlite3_finalize(q);
    if (!rc && !attached && attach_seq >= rb->next_seq) {
        snprintf(err, errlen,
                 "its series is recorded from after step %llu; the last stored is %llu",
                 (unsigned long long)attach_seq, (unsigned long long)(rb->next_seq - 1));
        rc = -1;
    }
    if (!rc && !attached) rc = attach(ser, m, err, errlen); /* after the last step */
    return rc;
}

/* Session id at its stored state: checkpoint (or spec), then the steps after it. With a
 * series ser attached after step attach_seq (0: its create request's "record"), from a
 * checkpoint no later than that or from the spec: a checkpoint holds the model, not the
 * points taken before it, so every step from the attachment on is replayed through the
 * recorder. */
static int rebuild(sqlite3 *db, const char *id, json_t *spec, uint64_t seed, sess_series *ser,
                   uint64_t attach_seq, model **out, rebuilt *rb, FILE *log, char *err,
                   size_t errlen)
{
    memset(rb, 0, sizeof *rb);
    *out = NULL;
    const model_class *cls = model_find(json_string_value(json_object_get(spec, "model")));
    model *m = NULL;
    if (!cls) {
        snprintf(err, errlen, "its create request names no known model");
        return -1;
    }
    if ((!ser || attach_seq) && load_checkpoint(db, id, cls, &m, &rb->ckpt_seq, err, errlen))
        return -1;
    if (m && ser && rb->ckpt_seq > attach_seq) { /* after the attachment: of no use */
        model_free(m);
        m = NULL;
        rb->ckpt_seq = 0;
    }
    double t0 = sess_now();
    if (!m && spec_build(spec, seed, &m, err, errlen)) return -1;
    if (!rb->ckpt_seq) rb->replay_s += sess_now() - t0; /* a replay builds it again */
    if (log) {
        sqlite3_stmt *q;
        sqlite3_int64 todo = 0;
        if (!sqlite3_prepare_v2(db,
                                "SELECT coalesce(sum(performed), 0) FROM steps WHERE session = ?1 "
                                "AND seq > ?2",
                                -1, &q, NULL)) {
            sqlite3_bind_text(q, 1, id, -1, SQLITE_STATIC);
            sqlite3_bind_int64(q, 2, (sqlite3_int64)rb->ckpt_seq);
            if (sqlite3_step(q) == SQLITE_ROW) todo = sqlite3_column_int64(q, 0);
            sqlite3_finalize(q);
        }
        if ((uint64_t)todo >= STORE_PROGRESS_RUPTURES) {
            fprintf(log, "foamd: restoring session %s (%s): replaying %lld ruptures after %s\n", id,
                    cls->name, (long long)todo, rb->ckpt_seq ? "its checkpoint" : "creation");
            fflush(log);
        }
    }
    if (replay(db, id, m, ser, attach_seq, rb, err, errlen)) {
        model_free(m);
        return -1;
    }
    *out = m;
    return 0;
}

/* The series session id records, as the handlers read it: the latest POST .../record stored
 * for it (after step *after), which replaces its create request's "record" (*after 0). 0
 * with *out NULL when it records none, -1 with a message. */
static int session_series(const store *st, sqlite3 *db, const char *id, json_t *spec,
                          sess_series **out, size_t *bytes, uint64_t *after, char *err,
                          size_t errlen)
{
    sqlite3_stmt *q;
    *out = NULL;
    *bytes = 0;
    *after = 0;
    if (sqlite3_prepare_v2(db, "SELECT after_seq, body, seal FROM records WHERE session = ?1", -1,
                           &q, NULL)) {
        snprintf(err, errlen, "%s", sqlite3_errmsg(db));
        return -1;
    }
    sqlite3_bind_text(q, 1, id, -1, SQLITE_STATIC);
    json_t *stored = NULL;
    bool row = sqlite3_step(q) == SQLITE_ROW, sealed = true;
    if (row) {
        *after = (uint64_t)sqlite3_column_int64(q, 0);
        const char *text = (const char *)sqlite3_column_text(q, 1);
        char want[SEAL_HEX];
        seal_record(id, (int64_t)*after, text, want);
        sealed = seal_matches(want, (const char *)sqlite3_column_text(q, 2));
        stored = text && sealed ? json_loads(text, 0, NULL) : NULL;
    }
    sqlite3_finalize(q);
    json_t *jr = row ? stored : json_object_get(spec, "record");
    const model_class *cls = model_find(json_string_value(json_object_get(spec, "model")));
    ensj_error e;
    int rc = -1;
    if (!sealed)
        snprintf(err, errlen,
                 "its stored record: its row does not match its seal (changed after it was "
                 "written)");
    else if (row && !stored)
        snprintf(err, errlen, "its stored record after step %llu is not JSON",
                 (unsigned long long)*after);
    else if (jr && !cls)
        snprintf(err, errlen, "its \"model\" is not a model of this foamd");
    else if (!jr || !series_from_record(jr, cls, st->cfg->max_ensemble_times, out, bytes, &e))
        rc = 0;
    else if (row)
        snprintf(err, errlen, "its stored record after step %llu: %s", (unsigned long long)*after,
                 e.msg);
    else
        snprintf(err, errlen, "its \"record\": %s", e.msg);
    json_decref(stored);
    return rc;
}

/* rebuild() of a session read back from the store by id (undoing an unstored step); with
 * ser, its series too (*ser NULL if the store has none). */
static int rebuild_id(store *st, const char *id, model **out, sess_series **ser, char *err,
                      size_t errlen)
{
    pthread_mutex_lock(&st->rlock);
    sqlite3_stmt *q;
    int rc = -1;
    json_t *spec = NULL;
    uint64_t seed = 0;
    if (!sqlite3_prepare_v2(st->r, "SELECT owner, spec, seed, seal FROM sessions WHERE id = ?1", -1,
                            &q, NULL)) {
        sqlite3_bind_text(q, 1, id, -1, SQLITE_STATIC);
        if (sqlite3_step(q) == SQLITE_ROW) {
            const char *text = (const char *)sqlite3_column_text(q, 1);
            seed = (uint64_t)sqlite3_column_int64(q, 2);
            char want[SEAL_HEX];
            seal_session(id, (const char *)sqlite3_column_text(q, 0), text, (int64_t)seed, want);
            if (text && seal_matches(want, (const char *)sqlite3_column_text(q, 3)))
                spec = json_loads(text, 0, NULL);
        }
        sqlite3_finalize(q);
    }
    rebuilt rb;
    sess_series *s = NULL;
    size_t bytes = 0;
    uint64_t attach = 0;
    if (!spec)
        snprintf(err, errlen,
                 "session %s is not in the store (or its row no longer matches its seal)", id);
    else if (!ser || session_series(st, st->r, id, spec, &s, &bytes, &attach, err, errlen) == 0)
        rc = rebuild(st->r, id, spec, seed, s, attach, out, &rb, NULL, err, errlen);
    if (ser && rc == 0)
        *ser = s;
    else
        series_free(s);
    json_decref(spec);
    pthread_mutex_unlock(&st->rlock);
    return rc;
}

/* ---- restore ---- */

/* Put a rebuilt session into t with its id, owner and options. */
static int insert_restored(sess_table *t, const char *id, const char *owner, json_t *spec,
                           uint64_t seed, model *m, sess_series *ser, size_t ser_bytes, char *err,
                           size_t errlen)
{
    size_t bytes = model_get_mem_usage(m);
    if (bytes == 0) bytes = 1024;
    sess_status ss = sess_table_reserve(t, owner, bytes);
    if (ss != SESS_OK) {
        model_free(m);
        series_free(ser);
        snprintf(err, errlen,
                 "does not fit this server's limits (%s): raise max-sessions, "
                 "max-sessions-per-user or memory-budget",
                 ss == SESS_ETOTAL    ? "max-sessions"
                 : ss == SESS_EUSER   ? "max-sessions-per-user"
                 : ss == SESS_EMEMORY ? "memory-budget"
                                      : "out of memory");
        return -1;
    }
    json_t *opts = json_deep_copy(spec), *prov = prov_make(m->cls, spec, seed);
    for (size_t i = 0; opts && jm_create_common[i]; i++)
        json_object_del(opts, jm_create_common[i]);
    const char *preset = json_string_value(json_object_get(spec, "preset"));
    session *s = opts && prov
                     ? sess_table_restore(t, id, owner, m->cls, m, preset, seed, opts, prov, bytes)
                     : NULL;
    if (!opts || !prov) {
        json_decref(opts);
        json_decref(prov);
        model_free(m);
        sess_table_unreserve(t, owner, bytes);
    }
    if (!s) {
        series_free(ser);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    model_error me = {0};
    sess_status ss2 = ser ? sess_set_series(t, s, ser, ser_bytes, NULL, NULL, &me) : SESS_OK;
    sess_release(t, s);
    if (ss2 != SESS_OK) {
        snprintf(err, errlen, "its series does not fit (%s)",
                 ss2 == SESS_EMEMORY ? "memory-budget"
                 : me.msg[0]         ? me.msg
                                     : "out of memory");
        return -1;
    }
    return 0;
}

/* A restore runs in three steps. The session rows are read, in rowid order, on the calling
 * thread. A pool of workers (restore-threads, each with its own read connection: SQLite lets
 * threads use separate connections at once) then rebuilds them, each worker taking the next
 * unclaimed row; a rebuild touches only its own row's slot. Last, the calling thread walks the
 * slots in rowid order, inserting each session and its mark: the table, the marks and the
 * first damaged session reported are those of a sequential restore whatever thread ran what.
 * Once a rebuild fails, rows after it are not started (the walk stops at the first failure),
 * rows before it still are (one of them may be the first damaged). */
typedef struct rslot {
    char *id, *owner, *text; /* the session row (NULL: missing in the row) */
    uint64_t seed;
    bool sealed; /* the row matches its seal */
    json_t *spec;
    model *m;
    sess_series *ser;
    size_t ser_bytes;
    uint64_t attach_seq; /* the series records from after this step (0: from creation) */
    rebuilt rb;
    bool done;
    char why[300]; /* "" once done: rebuilt */
} rslot;

typedef struct rpool {
    store *st;
    FILE *log;
    rslot *v;
    size_t n;
    pthread_mutex_t lock; /* guards next and failed */
    size_t next;          /* the next row to claim */
    size_t failed;        /* the first row known damaged (n: none) */
} rpool;

static void rslot_rebuild(store *st, rslot *r, sqlite3 *db, FILE *log)
{
    json_error_t je;
    r->spec = r->text ? json_loads(r->text, 0, &je) : NULL;
    if (!r->id || strlen(r->id) >= sizeof st->marks[0].id || !r->owner)
        snprintf(r->why, sizeof r->why, "a session row without a valid id or owner");
    else if (!r->sealed)
        snprintf(r->why, sizeof r->why,
                 "its row does not match its seal (changed after it was written)");
    else if (!json_is_object(r->spec))
        snprintf(r->why, sizeof r->why, "its create request is not a JSON object (%s)",
                 r->spec ? "not an object" : je.text);
    else if (session_series(st, db, r->id, r->spec, &r->ser, &r->ser_bytes, &r->attach_seq, r->why,
                            sizeof r->why) == 0)
        rebuild(db, r->id, r->spec, r->seed, r->ser, r->attach_seq, &r->m, &r->rb, log, r->why,
                sizeof r->why);
}

typedef struct rworker {
    rpool *p;
    sqlite3 *db;
} rworker;

static void *restore_worker(void *arg)
{
    rworker *w = arg;
    rpool *p = w->p;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        size_t i = p->next < p->failed ? p->next++ : p->n;
        pthread_mutex_unlock(&p->lock);
        if (i >= p->n) break;
        rslot *r = &p->v[i];
        rslot_rebuild(p->st, r, w->db, p->log);
        r->done = true;
        if (r->why[0]) {
            pthread_mutex_lock(&p->lock);
            if (i < p->failed) p->failed = i;
            pthread_mutex_unlock(&p->lock);
        }
    }
    return NULL;
}

/* A malloc'd copy of text (malloc, not strdup: the allocation-failure tests see it); NULL
 * when out of memory. */
static char *text_copy(const char *text)
{
    size_t n = strlen(text) + 1;
    char *c = malloc(n);
    if (c) memcpy(c, text, n);
    return c;
}

/* The session rows, in rowid order, into *out (*n of them). -1 with a message. */
static int read_rows(store *st, rslot **out, size_t *n, char *err, size_t errlen)
{
    sqlite3_stmt *q;
    *out = NULL;
    *n = 0;
    if (sqlite3_prepare_v2(st->r, "SELECT id, owner, spec, seed, seal FROM sessions ORDER BY rowid",
                           -1, &q, NULL)) {
        snprintf(err, errlen, "%s: %s", st->file, sqlite3_errmsg(st->r));
        return -1;
    }
    rslot *v = NULL;
    size_t cap = 0;
    int rc = 0, sr;
    while ((sr = sqlite3_step(q)) == SQLITE_ROW) {
        if (*n == cap) {
            size_t nc = cap ? 2 * cap : 64;
            rslot *nv = realloc(v, nc * sizeof *nv);
            if (!nv) {
                rc = -1;
                break;
            }
            v = nv;
            cap = nc;
        }
        rslot *r = &v[*n];
        memset(r, 0, sizeof *r);
        (*n)++;
        const char *cols[3];
        char **dst[3] = {&r->id, &r->owner, &r->text};
        for (int c = 0; c < 3; c++) {
            cols[c] = (const char *)sqlite3_column_text(q, c);
            if (cols[c] && !(*dst[c] = text_copy(cols[c]))) rc = -1;
        }
        r->seed = (uint64_t)sqlite3_column_int64(q, 3);
        char want[SEAL_HEX];
        seal_session(cols[0], cols[1], cols[2], (int64_t)r->seed, want);
        r->sealed = seal_matches(want, (const char *)sqlite3_column_text(q, 4));
        if (rc) break;
    }
    if (rc)
        snprintf(err, errlen, "out of memory");
    else if (sr != SQLITE_DONE) {
        snprintf(err, errlen, "%s: %s", st->file, sqlite3_errmsg(st->r));
        rc = -1;
    }
    sqlite3_finalize(q);
    *out = v;
    return rc;
}

/* Workers of a restore of n rows: restore-threads (0: the online CPUs), at most n, 1 when
 * this SQLite is built without thread support. */
static size_t restore_nthreads(const store *st, size_t n)
{
    uint64_t k = st->cfg->restore_threads;
    if (k == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        k = c > 0 ? (uint64_t)c : 1;
    }
    if (!sqlite3_threadsafe()) k = 1;
    if (k > n) k = n;
    return k ? (size_t)k : 1;
}

/* Rebuild every row of p: the calling thread works on st->r, the others on their own
 * connections (fewer threads if a connection or a thread cannot be had). */
static void restore_run(rpool *p)
{
    size_t k = restore_nthreads(p->st, p->n);
    rworker *w = calloc(k, sizeof *w);
    pthread_t *tid = calloc(k, sizeof *tid);
    size_t started = 0;
    if (w && tid) {
        for (size_t i = 1; i < k; i++) {
            char e[64];
            w[i].p = p;
            if (db_open(p->st, p->st->file, &w[i].db, e, sizeof e)) break;
            if (pthread_create(&tid[i], NULL, restore_worker, &w[i])) break;
            started = i;
        }
    }
    rworker self = {.p = p, .db = p->st->r};
    restore_worker(&self);
    for (size_t i = 1; i <= started; i++)
        pthread_join(tid[i], NULL);
    for (size_t i = 1; w && i < k; i++)
        sqlite3_close(w[i].db); /* NULL (never opened) is a no-op */
    free(w);
    free(tid);
}

/* Rows of steps, checkpoints or records naming a session the store does not have: a store
 * never writes them (each write needs its session, a delete takes them all). 0, or -1. */
static int check_orphans(store *st, char *err, size_t errlen)
{
    static const char *const tables[] = {"steps", "checkpoints", "records"};
    int rc = 0;
    for (size_t i = 0; i < sizeof tables / sizeof *tables && !rc; i++) {
        char sql[160];
        snprintf(sql, sizeof sql,
                 "SELECT session FROM %s WHERE session IS NULL OR session NOT IN (SELECT id "
                 "FROM sessions) LIMIT 1",
                 tables[i]);
        sqlite3_stmt *q;
        if (sqlite3_prepare_v2(st->r, sql, -1, &q, NULL)) {
            snprintf(err, errlen, "%s: %s", st->file, sqlite3_errmsg(st->r));
            return -1;
        }
        if (sqlite3_step(q) == SQLITE_ROW) {
            const char *who = (const char *)sqlite3_column_text(q, 0);
            snprintf(err, errlen,
                     "%s: table %s has rows of session %.40s, which the store does not have "
                     "(changed after they were written)",
                     st->file, tables[i], who ? who : "NULL");
            rc = -1;
        }
        sqlite3_finalize(q);
    }
    return rc;
}

int store_restore(store *st, sess_table *t, FILE *log, char *err, size_t errlen)
{
    double t0 = sess_now();
    uint64_t n = 0, steps = 0, ckpts = 0;
    rpool p = {.st = st, .log = log};
    pthread_mutex_lock(&st->lock);
    st->log = log; /* the writer's messages go there too */
    pthread_mutex_unlock(&st->lock);
    if (log && st->warn[0]) {
        fputs(st->warn, log);
        fflush(log);
    }
    pthread_mutex_lock(&st->rlock);
    int rc = read_rows(st, &p.v, &p.n, err, errlen);
    if (!rc) rc = check_orphans(st, err, errlen);
    p.failed = p.n;
    pthread_mutex_init(&p.lock, NULL);
    if (!rc) restore_run(&p);
    for (size_t i = 0; !rc && i < p.n; i++) {
        rslot *r = &p.v[i];
        bool records = r->ser != NULL;
        if (!r->done) snprintf(r->why, sizeof r->why, "not rebuilt");
        if (!r->why[0] && t) {
            insert_restored(t, r->id, r->owner, r->spec, r->seed, r->m, r->ser, r->ser_bytes,
                            r->why, sizeof r->why);
            r->m = NULL; /* the table's now, or freed */
            r->ser = NULL;
        }
        if (!r->why[0]) {
            mark *k = mark_add(st, r->id);
            if (k) {
                k->next_seq = r->rb.next_seq;
                k->ckpt_seq = r->rb.ckpt_seq;
                k->replay_s = r->rb.replay_s;
                k->records = records;
            } else {
                snprintf(r->why, sizeof r->why, "out of memory");
            }
            n++;
            steps += r->rb.steps;
            ckpts += r->rb.ckpt_seq > 0;
        }
        if (r->why[0]) {
            snprintf(err, errlen, "%s: session %s: %s", st->file, r->id ? r->id : "?", r->why);
            rc = -1;
        }
    }
    for (size_t i = 0; i < p.n; i++) {
        rslot *r = &p.v[i];
        model_free(r->m);
        series_free(r->ser);
        json_decref(r->spec);
        free(r->id);
        free(r->owner);
        free(r->text);
    }
    free(p.v);
    pthread_mutex_destroy(&p.lock);
    pthread_mutex_unlock(&st->rlock);
    if (!rc && log)
        fprintf(log,
                "foamd: %s %llu sessions from %s (%llu from checkpoints, %llu steps replayed) "
                "in %.2f s\n",
                t ? "restored" : "checked", (unsigned long long)n, st->file,
                (unsigned long long)ckpts, (unsigned long long)steps, sess_now() - t0);
    return rc;
}

/* ---- writes ---- */

store_status store_create(store *st, const char *id, const char *owner, const json_t *body,
                          uint64_t seed, double build_seconds, char *err, size_t errlen)
{
    size_t len;
    char *text = jm_dumps(body, &len);
    if (!text) {
        snprintf(err, errlen, "out of memory");
        return STORE_EFAIL;
    }
    pthread_mutex_lock(&st->lock);
    mark *k = mark_get(st, id) ? NULL : mark_add(st, id);
    if (k) k->replay_s = build_seconds; /* a replay from the request builds it again */
    if (k) k->records = json_object_get(body, "record") != NULL;
    pthread_mutex_unlock(&st->lock);
    if (!k) {
        free(text);
        snprintf(err, errlen, "out of memory");
        return STORE_EFAIL;
    }
    wop o = {.kind = W_CREATE, .id = id, .owner = owner, .spec = text, .seed = seed};
    seal_session(id, owner, text, (int64_t)seed, o.seal);
    store_status ss = o.seal[0] ? submit(st, &o, err, errlen) : STORE_EFAIL;
    if (!o.seal[0]) snprintf(err, errlen, "out of memory");
    free(text);
    if (ss) {
        pthread_mutex_lock(&st->lock);
        mark_del(st, id);
        pthread_mutex_unlock(&st->lock);
    }
    return ss;
}

store_status store_record(store *st, const char *id, const json_t *record, char *err, size_t errlen)
{
    size_t len;
    char *text = jm_dumps(record, &len);
    if (!text) {
        snprintf(err, errlen, "out of memory");
        return STORE_EFAIL;
    }
    pthread_mutex_lock(&st->lock);
    mark *k = mark_get(st, id);
    uint64_t after = k ? k->next_seq - 1 : 0;
    pthread_mutex_unlock(&st->lock);
    store_status ss = STORE_EFAIL;
    if (!k)
        snprintf(err, errlen, "session %s is not in the store", id);
    else {
        wop o = {.kind = W_RECORD, .id = id, .spec = text, .seq = after};
        seal_record(id, (int64_t)after, text, o.seal);
        ss = o.seal[0] ? submit(st, &o, err, errlen) : STORE_EFAIL;
        if (!o.seal[0]) snprintf(err, errlen, "out of memory");
        pthread_mutex_lock(&st->lock);
        if (!ss && (k = mark_get(st, id))) k->records = true;
        pthread_mutex_unlock(&st->lock);
    }
    free(text);
    return ss;
}

store_status store_delete(store *st, const char *id, char *err, size_t errlen)
{
    wop o = {.kind = W_DELETE, .id = id};
    store_status ss = submit(st, &o, err, errlen);
    if (!ss) {
        pthread_mutex_lock(&st->lock);
        mark_del(st, id);
        pthread_mutex_unlock(&st->lock);
    }
    return ss;
}

/* The checkpoint policy, after a step that took seconds and leaves its session replay_s of
 * replay: checkpoint when that session's replay would exceed checkpoint-seconds, or when the
 * replay of all n sessions that checkpoint would exceed restore-seconds R in total and this
 * one holds at least R / 2n of it. Sessions below R / 2n hold at most R / 2 together, and a
 * larger share only grows by its own steps, each of which checkpoints it once the total is
 * over R: so the total stays within 1.5 R (plus one step), and only sessions with a real share
 * pay for a checkpoint. Sessions whose model cannot save, and those that record a series, are
 * replayed in full, outside it. */
static bool checkpoint_due(store *st, double replay_s, double seconds)
{
    if (replay_s >= (double)st->cfg->checkpoint_seconds) return true;
    pthread_mutex_lock(&st->lock);
    double total = seconds;
    size_t n = 1;
    for (size_t i = 0; i < st->nmarks; i++)
        if (!st->marks[i].unsaved && !st->marks[i].records) total += st->marks[i].replay_s, n++;
    pthread_mutex_unlock(&st->lock);
    double bound = (double)st->cfg->restore_seconds;
    return total >= bound && replay_s >= bound / (2.0 * (double)n);
}

int store_persist_step(void *ctx, const char *id, model **m, sess_series **series,
                       const model_step_req *req, uint64_t performed, double seconds, char *err,
                       size_t errlen)
{
    store *st = ctx;
    pthread_mutex_lock(&st->lock);
    mark *k = mark_get(st, id);
    mark now = k ? *k : (mark){0};
    pthread_mutex_unlock(&st->lock);
    if (!k) return 0; /* deleted (the store has forgotten it): nothing to keep */
    if (now.diverged) {
        snprintf(err, errlen,
                 "session %s is no longer in step with the store (an earlier step could not be "
                 "stored nor undone): delete it",
                 id);
        return SESS_PERSIST_FAILED;
    }
    model_summary sum;
    model_get_summary(*m, &sum);
    double replay_s = now.replay_s + seconds;
    model_buf blob = {0};
    bool tried = !now.records && checkpoint_due(st, replay_s, seconds) && model_can_save(*m);
    bool ckpt = tried && model_save(*m, &blob, NULL) == MODEL_OK;
    wop o = {.kind = W_STEP,
             .id = id,
             .seq = now.next_seq,
             .ruptures = req->ruptures > (uint64_t)INT64_MAX ? -1 : (int64_t)req->ruptures,
             .until_time = req->until_time,
             .performed = performed,
             .total = sum.ruptures,
             .seconds = seconds,
             .blob = ckpt ? blob.data : NULL,
             .blen = blob.len};
    if (state_digest(*m, o.digest)) o.digest[0] = '\0';
    step_row row = {.session = id,
                    .seq = (int64_t)o.seq,
                    .has_ruptures = o.ruptures >= 0,
                    .ruptures = o.ruptures,
                    .has_until = o.until_time >= 0,
                    .until_time = o.until_time,
                    .performed = (int64_t)o.performed,
                    .total = (int64_t)o.total,
                    .seconds = o.seconds,
                    .digest = o.digest[0] ? o.digest : NULL};
    seal_step(&row, o.seal);
    if (ckpt) seal_checkpoint(id, (int64_t)o.seq, blob.data, blob.len, o.cseal);
    if (ckpt && !o.cseal[0]) o.blob = NULL; /* out of memory for its seal: no checkpoint */
    ckpt = ckpt && o.blob;
    char why[256] = "out of memory";
    store_status ss = o.seal[0] ? submit(st, &o, why, sizeof why) : STORE_EFAIL;
    model_buf_free(&blob);
    pthread_mutex_lock(&st->lock);
    k = mark_get(st, id);
    if (k && !ss) {
        k->next_seq = now.next_seq + 1;
        k->replay_s = ckpt ? 0 : replay_s;
        if (ckpt) k->ckpt_seq = now.next_seq;
        if (tried) k->unsaved = !ckpt;
    }
    pthread_mutex_unlock(&st->lock);
    if (!ss || !k) return 0;
    /* not stored: put the session back where the store has it */
    model *back = NULL;
    sess_series *ser_back = NULL;
    char rerr[200];
    if (rebuild_id(st, id, &back, *series ? &ser_back : NULL, rerr, sizeof rerr) == 0) {
        model_summary b;
        model_get_summary(back, &b);
        model_free(*m);
        *m = back;
        if (ser_back) *series = ser_back; /* its points back at the stored step too */
        snprintf(err, errlen,
                 "could not store the step: %s; the step is undone (the session is back at "
                 "%llu ruptures)",
                 why, (unsigned long long)b.ruptures);
    } else {
        pthread_mutex_lock(&st->lock);
        if ((k = mark_get(st, id))) k->diverged = true;
        pthread_mutex_unlock(&st->lock);
        snprintf(err, errlen, "could not store the step: %s; nor undo it: %s", why, rerr);
    }
    return ss == STORE_EFULL ? SESS_PERSIST_FULL : SESS_PERSIST_FAILED;
}

bool store_failed(store *st, char *why, size_t len)
{
    pthread_mutex_lock(&st->lock);
    bool broken = st->broken[0] != 0;
    snprintf(why, len, "%s", st->broken);
    pthread_mutex_unlock(&st->lock);
    return broken;
}

static int save_fn(const model *m, void *ctx)
{
    return model_save(m, ctx, NULL);
}

void store_checkpoint_all(store *st, sess_table *t)
{
    session **v;
    size_t n = sess_table_list(t, NULL, &v);
    for (size_t i = 0; i < n; i++) {
        const char *id = sess_id(v[i]);
        pthread_mutex_lock(&st->lock);
        mark *k = mark_get(st, id);
        mark now = k ? *k : (mark){0};
        pthread_mutex_unlock(&st->lock);
        model_buf blob = {0};
        int rc = -1;
        if (k && !now.diverged && !now.records && now.next_seq - 1 > now.ckpt_seq &&
            sess_with_model(v[i], save_fn, &blob, &rc) == SESS_OK && rc == MODEL_OK) {
            wop o = {.kind = W_CHECKPOINT,
                     .id = id,
                     .seq = now.next_seq - 1,
                     .blob = blob.data,
                     .blen = blob.len};
            seal_checkpoint(id, (int64_t)o.seq, blob.data, blob.len, o.cseal);
            char err[256];
            if (o.cseal[0] && submit(st, &o, err, sizeof err) == STORE_OK) {
                pthread_mutex_lock(&st->lock);
                if ((k = mark_get(st, id))) {
                    k->ckpt_seq = now.next_seq - 1;
                    k->replay_s = 0;
                }
                pthread_mutex_unlock(&st->lock);
            }
        }
        model_buf_free(&blob);
        sess_release(t, v[i]);
    }
    free(v);
}

int store_check(const char *dir, const srv_config *cfg, FILE *out)
{
    char err[768];
    store *st = open_checked(dir, cfg, false, err, sizeof err);
    int rc = st ? store_restore(st, NULL, out, err, sizeof err) : -1;
    if (rc)
        fprintf(out, "foamd: damaged store: %s\n", err);
    else
        fprintf(out, "foamd: %s/%s is sound\n", dir, STORE_FILE);
    store_close(st);
    return rc ? 1 : 0;
}
