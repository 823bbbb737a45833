/* tls.c -- the daemon's certificate and key (--tls-cert, --tls-key), handed to
 * libmicrohttpd's GnuTLS session by a certificate callback, and replaced on SIGHUP.
 *
 * libmicrohttpd takes a certificate either once at start (MHD_OPTION_HTTPS_MEM_CERT/KEY) or
 * from a callback asked at each handshake (MHD_OPTION_HTTPS_CERT_CALLBACK, GnuTLS's
 * gnutls_certificate_retrieve_function2). The callback is what lets a renewed certificate
 * take effect without restarting the listening daemon, which would drop every connection
 * and event stream: new handshakes get the new pair, connections already open keep theirs.
 *
 * Each loaded pair is a generation; the callback hands out the newest under a mutex. A
 * session may refer to the pair it was given until it ends, so old generations are kept
 * until tls_free (at shutdown, after the HTTP daemon): a renewal costs a few kilobytes. The
 * callback learns nothing of which server asked, so the pairs in force are one per process
 * (a second tls_load replaces the first's as the current one). */
#include "tls.h"

#include <errno.h>
#include <gnutls/abstract.h>
#include <gnutls/gnutls.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define TLS_MAX_CHAIN 8 /* certificates in --tls-cert: the server's and its intermediates */

typedef struct tls_gen {
    gnutls_pcert_st chain[TLS_MAX_CHAIN];
    unsigned n;
    gnutls_privkey_t key;
    struct tls_gen *older;
} tls_gen;

struct tls_creds {
    char cert_path[4096], key_path[4096];
    tls_gen *current; /* newest first; older ones kept for sessions that hold them */
};

static pthread_mutex_t current_lock = PTHREAD_MUTEX_INITIALIZER;
static tls_gen *current_gen; /* the pair new handshakes get */

/* path's bytes into *d (gnutls_free'd by the caller). */
static int read_pem(const char *what, const char *path, gnutls_datum_t *d, char *err, size_t errlen)
{
    errno = 0;
    int rc = gnutls_load_file(path, d);
    if (rc < 0) {
        snprintf(err, errlen, "%s: cannot read '%s': %s", what, path,
                 errno ? strerror(errno) : gnutls_strerror(rc));
        return -1;
    }
    return 0;
}

static void gen_free(tls_gen *g)
{
    while (g) {
        tls_gen *o = g->older;
        for (unsigned i = 0; i < g->n; i++)
            gnutls_pcert_deinit(&g->chain[i]);
        if (g->key) gnutls_privkey_deinit(g->key);
        free(g);
        g = o;
    }
}

/* The key must be its owner's (and its group's, e.g. ssl-cert) only. */
static int check_key_mode(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, errlen, "--tls-key: cannot read '%s': %s", path, strerror(errno));
        return -1;
    }
    if (st.st_mode & (S_IROTH | S_IWOTH)) {
        snprintf(err, errlen,
                 "--tls-key: '%s' is readable or writable by others; refusing it (chmod o-rw, "
                 "e.g. chmod 600)",
                 path);
        return -1;
    }
    return 0;
}

/* Load the pair into a new generation, checking the key belongs to the certificate. */
static tls_gen *load_gen(const char *cert, const char *key, char *err, size_t errlen)
{
    if (check_key_mode(key, err, errlen)) return NULL;
    gnutls_datum_t c = {NULL, 0}, k = {NULL, 0};
    tls_gen *g = calloc(1, sizeof *g);
    gnutls_certificate_credentials_t probe = NULL;
    int rc;
    if (!g) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    if (read_pem("--tls-cert", cert, &c, err, errlen) ||
        read_pem("--tls-key", key, &k, err, errlen))
        goto fail;
    /* GnuTLS's own check that the key is the certificate's (GNUTLS_E_CERTIFICATE_KEY_MISMATCH) */
    if ((rc = gnutls_certificate_allocate_credentials(&probe)) < 0 ||
        (rc = gnutls_certificate_set_x509_key_mem2(probe, &c, &k, GNUTLS_X509_FMT_PEM, NULL, 0)) <
            0) {
        snprintf(err, errlen, "--tls-cert '%s' and --tls-key '%s': %s", cert, key,
                 gnutls_strerror(rc));
        goto fail;
    }
    g->n = TLS_MAX_CHAIN;
    if ((rc = gnutls_pcert_list_import_x509_raw(g->chain, &g->n, &c, GNUTLS_X509_FMT_PEM, 0)) < 0) {
        g->n = 0;
        snprintf(err, errlen, "--tls-cert: '%s': %s (at most %d certificates)", cert,
                 gnutls_strerror(rc), TLS_MAX_CHAIN);
        goto fail;
    }
    if ((rc = gnutls_privkey_init(&g->key)) < 0 ||
        (rc = gnutls_privkey_import_x509_raw(g->key, &k, GNUTLS_X509_FMT_PEM, NULL, 0)) < 0) {
        snprintf(err, errlen, "--tls-key: '%s': %s", key, gnutls_strerror(rc));
        goto fail;
    }
    gnutls_certificate_free_credentials(probe);
    gnutls_free(c.data);
    gnutls_free(k.data);
    return g;
fail:
    if (probe) gnutls_certificate_free_credentials(probe);
    gnutls_free(c.data);
    gnutls_free(k.data);
    gen_free(g);
    return NULL;
}

static void make_current(tls_creds *t, tls_gen *g)
{
    g->older = t->current;
    pthread_mutex_lock(&current_lock);
    t->current = g;
    current_gen = g;
    pthread_mutex_unlock(&current_lock);
}

tls_creds *tls_load(const char *cert, const char *key, char *err, size_t errlen)
{
    if (!cert[0] || !key[0]) {
        snprintf(err, errlen, "--tls-cert and --tls-key go together (one is missing)");
        return NULL;
    }
    tls_creds *t = calloc(1, sizeof *t);
    if (!t) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    snprintf(t->cert_path, sizeof t->cert_path, "%s", cert);
    snprintf(t->key_path, sizeof t->key_path, "%s", key);
    tls_gen *g = load_gen(cert, key, err, errlen);
    if (!g) {
        free(t);
        return NULL;
    }
    make_current(t, g);
    return t;
}

int tls_reload(tls_creds *t, char *err, size_t errlen)
{
    tls_gen *g = load_gen(t->cert_path, t->key_path, err, errlen);
    if (!g) return -1;
    make_current(t, g);
    return 0;
}

void tls_free(tls_creds *t)
{
    if (!t) return;
    pthread_mutex_lock(&current_lock);
    for (tls_gen *g = t->current; g; g = g->older)
        if (g == current_gen) current_gen = NULL;
    pthread_mutex_unlock(&current_lock);
    gen_free(t->current);
    free(t);
}

/* GnuTLS asks for the server's certificate at each handshake. */
static int retrieve(gnutls_session_t session, const gnutls_datum_t *req_ca_dn, int nreqs,
                    const gnutls_pk_algorithm_t *algos, int nalgos, gnutls_pcert_st **pcert,
                    unsigned *pcert_length, gnutls_privkey_t *pkey)
{
    (void)session;
    (void)req_ca_dn;
    (void)nreqs;
    (void)algos;
    (void)nalgos;
    pthread_mutex_lock(&current_lock);
    tls_gen *g = current_gen;
    if (g) {
        *pcert = g->chain;
        *pcert_length = g->n;
        *pkey = g->key;
    }
    pthread_mutex_unlock(&current_lock);
    return g ? 0 : -1;
}

void *tls_callback(void)
{
    /* MHD_OptionItem carries it as a void * (ISO C has no cast between the two kinds of
     * pointer; POSIX makes them the same size and representation) */
    gnutls_certificate_retrieve_function2 *fn = retrieve;
    void *p;
    _Static_assert(sizeof p == sizeof fn, "function and object pointers differ in size");
    memcpy(&p, &fn, sizeof p);
    return p;
}
