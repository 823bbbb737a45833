/* network.h -- the network model class (paper Sec. 2): a dcel foam under the rupture chain. */
#ifndef FOAM_NETWORK_H
#define FOAM_NETWORK_H

#include "chain.h"
#include "dcel.h"
#include "model.h"

/* Hard model limit on N: 6N half-edge ids must fit in 32 bits with room to spare, and at
 * ~150 bytes per cell 2^28 cells is already ~40 GB (the server's limit is lower). */
#define NET_CELLS_MAX (1u << 28)

#define NET_RELAX_EVERY_MAX (1ll << 40) /* relax_every: at most this many ruptures apart */
#define NET_RELAX_SWEEPS_MAX 1000       /* relax_sweeps per relaxation */

extern const model_class network_class;

/* Create an instance around a foam d built elsewhere (tests, custom starts): takes
 * ownership of d (freed on failure too), which must pass dcel_validate (checked here, O(N)).
 * seed drives the chain. Returns MODEL_OK with *out, MODEL_EINVAL if d is invalid (msg
 * says why), MODEL_ENOMEM. Free with model_free. */
int net_create_from(dcel *d, uint64_t seed, model **out, model_error *err);

/* The instance's store and chain, for tests and benchmarks (borrowed; valid until the
 * next step or free). These functions can't fail. */
const dcel *net_dcel(const model *m);
const chain *net_chain(const model *m);

#endif
