/* tls.h -- HTTPS: the certificate and key the daemon presents, reloadable (tls.c). */
#ifndef FOAMD_TLS_H
#define FOAMD_TLS_H

#include <stddef.h>

typedef struct tls_creds tls_creds;

/* Load a PEM certificate (chain) and its PEM private key. Refuses a key file readable or
 * writable by others, a key that is not the certificate's, and unreadable files. Returns
 * NULL with a message in err. The loaded pair is the one handshakes get from then on. */
tls_creds *tls_load(const char *cert, const char *key, char *err, size_t errlen);
/* Read the same files again; new handshakes get the new pair, open connections keep theirs.
 * On failure the pair in force stays. Returns 0, or -1 with a message in err. */
int tls_reload(tls_creds *t, char *err, size_t errlen);
/* Free every pair loaded (after the HTTP daemon has stopped). NULL is a no-op. */
void tls_free(tls_creds *t);
/* The certificate callback for MHD_OPTION_HTTPS_CERT_CALLBACK (a pointer to a
 * gnutls_certificate_retrieve_function2). */
void *tls_callback(void);

#endif
