/* sha256.h -- SHA-256 (FIPS 180-4) of a byte string, as lowercase hex. foamd hashes the specs
 * of its results with it (provenance.c); small enough not to need a crypto library. */
#ifndef FOAMD_SHA256_H
#define FOAMD_SHA256_H

#include <stddef.h>

/* Write the 64 hex digits of SHA-256(data[0..len)) and a NUL into hex. This function can't
 * fail. */
void sha256_hex(const void *data, size_t len, char hex[65]);

#endif
