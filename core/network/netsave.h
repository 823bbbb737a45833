/* netsave.h -- the network model's checkpoint payload (network.c's save and load call it). */
#ifndef FOAM_NETSAVE_H
#define FOAM_NETSAVE_H

#include <stdbool.h>
#include <stdint.h>

#include "chain.h"
#include "dcel.h"
#include "model.h"
#include "rng.h"

#define NET_TITLE_MAX 96 /* bytes of an instance's picture title, its NUL included */

/* Everything a network instance is: the foam, its chain and stream, and the options that
 * steer its steps. A field added to the instance that a step reads is added here and to a
 * section of netsave.c. */
typedef struct net_state {
    dcel *d;
    chain *c;
    rng *r;
    uint64_t N;            /* initial cells: t = ruptures / N */
    uint64_t relax_every;  /* relax after every this many ruptures (0: never) */
    uint32_t relax_sweeps; /* sweeps per relaxation */
    uint64_t relaxations;  /* relaxations done */
    bool by_length;        /* length-weighted selection */
    char title[NET_TITLE_MAX];
} net_state;

/* Append s's payload to out. MODEL_OK or MODEL_ENOMEM. */
int netsave_put(const net_state *s, model_buf *out, model_error *err);
/* Rebuild a state from a payload, checking every field (the dcel by dcel_validate, the chain
 * by chain_import, the options against the network's limits): MODEL_OK with s->d, s->c and
 * s->r owned by the caller, or MODEL_EINVAL naming the first field that does not validate
 * (MODEL_ENOMEM), with nothing to free. */
int netsave_get(const void *data, size_t len, net_state *s, model_error *err);

#endif
