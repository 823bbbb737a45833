/* alloc_fail.c -- the allocation-failure wrappers of alloc_fail.h: one definition of the
 * counting and the injected failure for every allocation test. */
#include "alloc_fail.h"

#include <errno.h>
#include <stdatomic.h>
#include <stddef.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
void *__real_aligned_alloc(size_t a, size_t n);
int __real_posix_memalign(void **p, size_t a, size_t n);
void __real_free(void *p);

void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t k, size_t n);
void *__wrap_realloc(void *p, size_t n);
void *__wrap_aligned_alloc(size_t a, size_t n);
int __wrap_posix_memalign(void **p, size_t a, size_t n);
void __wrap_free(void *p);

static atomic_long countdown = -1; /* allocations left before one fails; < 0: none fails */
static atomic_long injected;       /* failures injected since the last arm */
static atomic_long live;           /* blocks allocated through the wrappers and not freed */
static atomic_long seen;           /* allocations since the last arm or count_from_now */

void alloc_fail_arm(long k)
{
    atomic_store(&injected, 0);
    atomic_store(&seen, 0);
    atomic_store(&countdown, k);
}

long alloc_fail_disarm(void)
{
    return atomic_exchange(&countdown, -1);
}

void alloc_fail_rearm(long saved)
{
    atomic_store(&countdown, saved);
}

long alloc_fail_injected(void)
{
    return atomic_load(&injected);
}

long alloc_fail_seen(void)
{
    return atomic_load(&seen);
}

void alloc_fail_count_from_now(void)
{
    atomic_store(&seen, 0);
}

long alloc_fail_live(void)
{
    return atomic_load(&live);
}

/* Is this allocation the one to fail? Counts it as seen either way. */
static bool fail_now(void)
{
    atomic_fetch_add(&seen, 1);
    long c = atomic_load(&countdown);
    while (c >= 0 && !atomic_compare_exchange_weak(&countdown, &c, c - 1))
        ;
    if (c != 0) return false; /* c < 0: disarmed; c > 0: not yet */
    atomic_fetch_add(&injected, 1);
    return true;
}

static void *counted(void *p)
{
    if (p) atomic_fetch_add(&live, 1);
    return p;
}

void *__wrap_malloc(size_t n)
{
    return fail_now() ? NULL : counted(__real_malloc(n));
}

void *__wrap_calloc(size_t k, size_t n)
{
    return fail_now() ? NULL : counted(__real_calloc(k, n));
}

void *__wrap_realloc(void *p, size_t n)
{
    if (fail_now()) return NULL;
    void *q = __real_realloc(p, n);
    if (!p && q) atomic_fetch_add(&live, 1);
    if (p && !q && n == 0) atomic_fetch_sub(&live, 1); /* realloc(p, 0) freed p */
    return q;
}

void *__wrap_aligned_alloc(size_t a, size_t n)
{
    return fail_now() ? NULL : counted(__real_aligned_alloc(a, n));
}

int __wrap_posix_memalign(void **p, size_t a, size_t n)
{
    if (fail_now()) return ENOMEM;
    int rc = __real_posix_memalign(p, a, n);
    if (rc == 0) atomic_fetch_add(&live, 1);
    return rc;
}

void __wrap_free(void *p)
{
    if (p) atomic_fetch_sub(&live, 1);
    __real_free(p);
}
