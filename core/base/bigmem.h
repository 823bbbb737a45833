/* bigmem.h -- big arrays on transparent huge pages where the system offers them: the foam's
 * half-edges, faces and vertices, the chain's set and index, and the Voronoi builder's
 * temporaries.
 *
 * At 10^6..10^7 cells these arrays hold 0.1..1.4 GB and a rupture reads them at scattered
 * places, so with 4 KiB pages nearly every such read misses the TLB as well as the cache (and
 * first touch costs a fault per 4 KiB). An array of at least BIGMEM_HUGE bytes is aligned to
 * BIGMEM_HUGE and advised MADV_HUGEPAGE before its first touch (Linux: honoured when
 * transparent huge pages are "madvise" or "always"; elsewhere, or if the kernel declines, the
 * array simply keeps small pages). Contents and results are the same either way. */
#ifndef FOAM_BIGMEM_H
#define FOAM_BIGMEM_H

#include <stddef.h>

#define BIGMEM_HUGE ((size_t)2 << 20) /* the x86-64 and arm64 huge page: 2 MiB */
#define BIGMEM_ALIGN 64               /* every array's alignment at least: a cache line */

/* bytes of uninitialised memory (at least one byte), aligned to BIGMEM_ALIGN, and on huge
 * pages from BIGMEM_HUGE bytes on. NULL on allocation failure. Free with free(). */
void *big_alloc(size_t bytes);
/* n elements of size bytes, zeroed; NULL on overflow or allocation failure. */
void *big_calloc(size_t n, size_t size);

#endif
