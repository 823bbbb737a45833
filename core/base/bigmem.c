/* bigmem.c -- big arrays on transparent huge pages (bigmem.h says why). */
#define _DEFAULT_SOURCE /* madvise and MADV_HUGEPAGE (glibc hides them under strict POSIX) */
#include "bigmem.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

void *big_alloc(size_t bytes)
{
    size_t align = bytes >= BIGMEM_HUGE ? BIGMEM_HUGE : BIGMEM_ALIGN;
    if (!bytes) bytes = 1;
    if (bytes > SIZE_MAX - align) return NULL;
    bytes = (bytes + align - 1) / align * align; /* aligned_alloc wants a multiple */
    void *p = aligned_alloc(align, bytes);
#ifdef MADV_HUGEPAGE
    if (p && align == BIGMEM_HUGE) (void)madvise(p, bytes, MADV_HUGEPAGE); /* advice only */
#endif
    return p;
}

void *big_calloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) return NULL;
    void *p = big_alloc(n * size);
    if (p) memset(p, 0, n * size);
    return p;
}
