/* test_network_rules.c -- the chain under typical and relaxed rules.
 *
 * Typical rules must be unchanged bit for bit: the same seeds give the same trajectories as
 * before relaxed rules existed (hashes recorded on main before the change). Relaxed rules:
 * the validator after every rupture until absorption on small foams, and hand-built cases
 * with known answers for each atypical reaction. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chain.h"
#include "dcel.h"
#include "lattice.h"
#include "rng.h"
#include "test.h"
#include "voronoi.h"

static char msg[512];

static bool valid(const dcel *d)
{
    int rc = dcel_validate(d, msg, sizeof msg);
    if (rc) fprintf(stderr, "invalid: %s\n", msg);
    return rc == 0;
}

/* FNV-1a over bytes */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

/* The whole store's topology. */
static uint64_t dcel_hash(uint64_t h, const dcel *d)
{
    h = fnv(h, d->he, (size_t)d->nh * sizeof *d->he);
    h = fnv(h, d->sides, (size_t)d->nf * sizeof *d->sides);
    h = fnv(h, d->fhalf, (size_t)d->nf * sizeof *d->fhalf);
    h = fnv(h, d->vhalf, (size_t)d->nv * sizeof *d->vhalf);
    return fnv(h, d->vwall, d->nv);
}

static dcel *start(int voronoi, dcel_domain dom, uint32_t n, uint64_t seed)
{
    dcel *d = NULL;
    int rc = voronoi ? vor_generate(n, seed, dom, false, &d, msg, sizeof msg)
                     : lat_hex(n, dom, false, &d, msg, sizeof msg);
    if (rc) fprintf(stderr, "start: %s\n", msg);
    return d;
}

/* ---- typical rules: unchanged ---- */

/* Run to absorption in steps of 37, hashing the store after each call. */
static uint64_t typical_trajectory(int voronoi, dcel_domain dom, uint32_t n, uint64_t seed)
{
    dcel *d = start(voronoi, dom, n, seed);
    if (!d) return 0;
    chain *c = chain_new(d);
    rng *r = rng_alloc(seed + 1000);
    uint64_t h = 1469598103934665603ull, got = 0;
    do {
        chain_step(c, r, 37, &got);
        h = dcel_hash(h, d);
    } while (got == 37);
    chain_stats st;
    chain_get_stats(c, &st);
    h = fnv(h, &st.ruptures, sizeof st.ruptures);
    h = fnv(h, st.by_type, 3 * sizeof st.by_type[0]); /* the typical kinds */
    chain_free(c);
    rng_free(r);
    dcel_free(d);
    return h;
}

static void test_typical_unchanged(void)
{
    static const struct {
        int voronoi;
        dcel_domain dom;
        uint32_t n;
        uint64_t seed, hash;
    } runs[] = {
        {0, DCEL_SQUARE, 300, 1, 0x85c7157ca1f750f3ull},
        {0, DCEL_TORUS, 300, 2, 0x58423fee3cc1d255ull},
        {1, DCEL_SQUARE, 500, 3, 0x39843d413639b284ull},
        {1, DCEL_TORUS, 500, 4, 0x2c1c93e2c9695357ull},
        {1, DCEL_SQUARE, 2000, 5, 0x4801a08f26730f94ull},
    };
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        uint64_t h = typical_trajectory(runs[i].voronoi, runs[i].dom, runs[i].n, runs[i].seed);
        printf("typical run %zu: hash %016llx\n", i, (unsigned long long)h);
        CHECKF(h == runs[i].hash, "run %zu: hash %016llx, recorded %016llx", i,
               (unsigned long long)h, (unsigned long long)runs[i].hash);
    }
}

/* ---- relaxed rules: every state valid ---- */

/* Relaxed chain to absorption, one rupture at a time, validating the store and the chain
 * after each; the reaction counts by kind are added to kinds. Returns the ruptures. */
static uint64_t relaxed_run(dcel *d, uint64_t seed, uint64_t *kinds, bool *ok)
{
    chain *c = chain_new_rules(d, CHAIN_RELAXED);
    rng *r = rng_alloc(seed);
    uint64_t got = 1, n = 0;
    *ok = c && r;
    while (*ok && got) {
        chain_step(c, r, 1, &got);
        n += got;
        if (dcel_validate(d, msg, sizeof msg)) {
            fprintf(stderr, "rupture %llu: invalid store: %s\n", (unsigned long long)n, msg);
            *ok = false;
        } else if (chain_check(c, msg, sizeof msg)) {
            fprintf(stderr, "rupture %llu: chain: %s\n", (unsigned long long)n, msg);
            *ok = false;
        }
    }
    chain_stats st;
    chain_get_stats(c, &st);
    for (int k = 0; k < CHAIN_KINDS; k++)
        kinds[k] += st.by_type[k];
    /* an absorbed state: nothing rupturable, by recomputation too */
    for (uint32_t e = 0; *ok && e < d->nh / 2; e++)
        if (chain_edge_status_relaxed(d, e) == CHAIN_RUPTURABLE) *ok = false;
    chain_free(c);
    rng_free(r);
    return n;
}

static void test_relaxed_valid(void)
{
    uint64_t kinds[CHAIN_KINDS] = {0}, total = 0;
    for (int voronoi = 0; voronoi <= 1; voronoi++)
        for (int dom = 0; dom <= 1; dom++)
            for (uint64_t seed = 1; seed <= 4; seed++) {
                dcel *d = start(voronoi, (dcel_domain)dom, voronoi ? 300 : 200, seed);
                CHECK(d != NULL);
                if (!d) continue;
                uint32_t cells = d->live_f;
                bool ok;
                uint64_t n = relaxed_run(d, 77 + seed, kinds, &ok);
                CHECKF(ok, "%s %s seed %llu", voronoi ? "voronoi" : "hex", dom ? "torus" : "square",
                       (unsigned long long)seed);
                /* each rupture removes a cell unless it was an isthmus */
                CHECK(cells - d->live_f + d->live_holes == n);
                total += n;
                dcel_free(d);
            }
    /* and two larger squares, where the giant cell collects islands */
    for (int voronoi = 0; voronoi <= 1; voronoi++) {
        dcel *d = start(voronoi, DCEL_SQUARE, 1500, 11);
        CHECK(d != NULL);
        if (!d) continue;
        bool ok;
        total += relaxed_run(d, 5, kinds, &ok);
        CHECKF(ok, "%s square 1500 cells", voronoi ? "voronoi" : "hex");
        dcel_free(d);
    }
    printf("relaxed runs: %llu ruptures; by kind:", (unsigned long long)total);
    for (int k = 0; k < CHAIN_KINDS; k++)
        printf(" %llu", (unsigned long long)kinds[k]);
    printf("\n");
    /* the runs reach the atypical reactions (else the test above proves little) */
    CHECK(kinds[CHAIN_HALO] > 0 && kinds[CHAIN_ISTHMUS_NEIGHBOUR] > 0 && kinds[CHAIN_ISTHMUS] > 0);
}

/* ---- hand-built: an isthmus from a wall to an island ---- */

/* A square foam from coordinates and edges: rotations by angle, face loops to the left,
 * the loop of negative area the outside. NULL if a vertex has degree > 3. */
static dcel *build_square(uint32_t nv, const double *x, const double *y, uint32_t ne,
                          const uint32_t (*ed)[2])
{
    uint32_t nh = 2 * ne, out[32][3], deg[32] = {0}, nxt[64], lab[64];
    double ang[64];
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t v = ed[h / 2][h & 1], w = ed[h / 2][!(h & 1)];
        ang[h] = atan2(y[w] - y[v], x[w] - x[v]);
        if (deg[v] == 3) return NULL;
        uint32_t i = deg[v]++;
        while (i > 0 && ang[out[v][i - 1]] > ang[h])
            out[v][i] = out[v][i - 1], i--;
        out[v][i] = h;
    }
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t v = ed[h / 2][!(h & 1)], k = 0;
        while (out[v][k] != (h ^ 1u))
            k++;
        nxt[h] = out[v][(k + deg[v] - 1) % deg[v]];
        lab[h] = DCEL_NONE;
    }
    uint32_t nloops = 0, outer = DCEL_NONE;
    for (uint32_t h = 0; h < nh; h++) {
        if (lab[h] != DCEL_NONE) continue;
        double area = 0;
        uint32_t g = h;
        do {
            uint32_t p = ed[g / 2][g & 1], q = ed[g / 2][!(g & 1)];
            area += x[p] * y[q] - x[q] * y[p];
            lab[g] = nloops;
            g = nxt[g];
        } while (g != h);
        if (area < 0) outer = nloops;
        nloops++;
    }
    dcel *d = dcel_alloc(nv, ne, nloops - 1, false, false);
    d->domain = DCEL_SQUARE;
    for (uint32_t h = 0; h < nh; h++) {
        d->he[h].origin = ed[h / 2][h & 1];
        d->he[h].next = nxt[h];
        d->he[nxt[h]].prev = h;
        uint32_t l = lab[h];
        d->he[h].face = l == outer ? DCEL_OUTER : l > outer ? l - 1 : l;
    }
    for (uint32_t h = 0; h < nh; h++)
        if (d->he[h].face != DCEL_OUTER) d->sides[d->he[h].face]++, d->fhalf[d->he[h].face] = h;
    for (uint32_t v = 0; v < nv; v++) {
        d->vhalf[v] = out[v][0];
        d->vwall[v] = x[v] == 0 || x[v] == 1 || y[v] == 0 || y[v] == 1;
    }
    d->live_v = nv, d->live_e = ne, d->live_f = nloops - 1;
    return d;
}

/* Components of the live graph (by repeated merging of edge endpoints). */
static uint32_t components(const dcel *d)
{
    uint32_t *up = malloc(d->nv * sizeof *up), n = 0;
    for (uint32_t v = 0; v < d->nv; v++)
        up[v] = v;
    for (uint32_t h = 0; h < d->nh; h += 2) {
        if (d->he[h].origin == DCEL_NONE) continue;
        uint32_t p = d->he[h].origin, q = dcel_dest(d, h);
        while (up[p] != p)
            p = up[p];
        while (up[q] != q)
            q = up[q];
        up[p] = q;
    }
    for (uint32_t v = 0; v < d->nv; v++)
        n += d->vhalf[v] != DCEL_NONE && up[v] == v;
    free(up);
    return n;
}

/* Sides of face f counted from scratch (half-edges labelled f). */
static uint32_t count_face(const dcel *d, uint32_t f)
{
    uint32_t n = 0;
    for (uint32_t h = 0; h < d->nh; h++)
        n += d->he[h].origin != DCEL_NONE && d->he[h].face == f;
    return n;
}

static void test_isthmus_to_wall(void)
{
    /* corners 0-3, wall vertex 4 = W, P = 5 on the island's side A-B, island A 6, B 7,
     * C 8, centre Z 9 (K4 with the side A-B subdivided by P); the bridge W-P. */
    static const double x[] = {0, 1, 1, 0, 0.5, 0.5, 0.3, 0.7, 0.5, 0.5};
    static const double y[] = {0, 0, 1, 1, 0, 0.5, 0.6, 0.6, 0.9, 0.7};
    static const uint32_t ed[][2] = {{0, 4}, {4, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {6, 5},
                                     {5, 7}, {6, 9}, {7, 9}, {8, 9}, {6, 8}, {7, 8}};
    dcel *d = build_square(10, x, y, 13, ed);
    CHECK(d && valid(d));
    if (!d) return;
    uint32_t O = d->he[10].face; /* the cell around the island, on the bridge's two sides */
    CHECK(d->he[11].face == O && d->sides[O] == 11 && d->live_f == 4);
    CHECK(chain_edge_status(d, 5) == CHAIN_NOT);                /* typical: an isthmus */
    CHECK(chain_edge_status_relaxed(d, 5) == CHAIN_RUPTURABLE); /* relaxed: it may go */
    chain *c = chain_new_rules(d, CHAIN_RELAXED);
    CHECK(valid(d)); /* holes enabled, none yet */
    chain_reaction rx;
    CHECK(chain_rupture(c, 5, &rx) == 0);
    CHECK(rx.type == CHAIN_ISTHMUS_WALL && rx.merged == O && rx.merged_sides == 7);
    /* O: the four walls and the island's 3 outer sides; the island's three triangles */
    CHECK(d->sides[O] == 7 && count_face(d, O) == 7);
    for (uint32_t f = 0; f < d->nf; f++)
        if (f != O) CHECK(d->sides[f] == 3 && count_face(d, f) == 3);
    CHECK(d->live_f == 4 && d->live_v == 8 && d->live_e == 10 && d->live_holes == 1);
    CHECK(components(d) == 2);
    /* Euler for a plane graph with 2 components: V - E + F = 2 */
    CHECK((int)d->live_v - (int)d->live_e + (int)d->live_f == 2);
    CHECK(valid(d));
    CHECK(chain_check(c, msg, sizeof msg) == 0);
    CHECK(chain_count(c) == 0); /* the island is a K4: every rupture would double an edge */
    /* the validator refuses the island unrecorded */
    uint32_t r = d->fhole[O];
    uint32_t half = d->hole[r].half;
    dcel_hole_del(d, r);
    CHECK(dcel_validate(d, msg, sizeof msg) != 0);
    dcel_hole_add(d, O, half);
    CHECK(valid(d));
    /* ... or recorded in the wrong cell */
    uint32_t other = (O + 1) % d->nf;
    dcel_hole_del(d, d->fhole[O]);
    dcel_hole_add(d, other, half);
    CHECK(dcel_validate(d, msg, sizeof msg) != 0);
    chain_free(c);
    dcel_free(d);
}

/* ---- each atypical reaction, found in relaxed runs and checked from scratch ---- */

static uint64_t all_sides(const dcel *d)
{
    uint64_t n = 0;
    for (uint32_t h = 0; h < d->nh; h++)
        n += d->he[h].origin != DCEL_NONE && d->he[h].face != DCEL_OUTER;
    return n;
}

/* The kind of a rupture of e by chain.h's order, from the cells around e and the walls. */
static chain_type kind_of(const dcel *d, uint32_t e, uint32_t f[5])
{
    uint32_t h = 2 * e, t = h + 1;
    f[3] = d->he[h].face, f[4] = d->he[t].face;
    f[1] = d->he[d->he[h].prev ^ 1u].face, f[2] = d->he[d->he[h].next ^ 1u].face;
    int walls = d->vwall[d->he[h].origin] + d->vwall[d->he[t].origin];
    bool in1 = f[1] == f[3] || f[1] == f[4], in2 = f[2] == f[3] || f[2] == f[4];
    if (f[3] == f[4]) return walls ? CHAIN_ISTHMUS_WALL : CHAIN_ISTHMUS;
    if (in1 && in2) return CHAIN_ISTHMUS_NEIGHBOURS;
    if (in1 || in2) return walls ? CHAIN_ISTHMUS_NEIGHBOUR_WALL : CHAIN_ISTHMUS_NEIGHBOUR;
    if (f[1] == f[2] && !walls) return CHAIN_HALO;
    return (chain_type)walls;
}

/* Rupture e of kind k and check the paper's products for that kind from side counts taken
 * from scratch, the cell and island counts, Euler, and both validators. */
static void check_reaction(chain *c, dcel *d, uint32_t e, chain_type k)
{
    uint32_t f[5];
    kind_of(d, e, f);
    uint32_t S3 = count_face(d, f[3]), S4 = count_face(d, f[4]);
    uint32_t S1 = f[1] == DCEL_OUTER ? 0 : count_face(d, f[1]);
    uint32_t S2 = f[2] == DCEL_OUTER ? 0 : count_face(d, f[2]);
    uint32_t cells = d->live_f, islands = d->live_holes, comps = components(d);
    uint64_t total = all_sides(d);
    int walls = d->vwall[d->he[2 * e].origin] + d->vwall[d->he[2 * e + 1].origin];
    chain_reaction rx;
    CHECK(chain_rupture(c, e, &rx) == 0 && rx.type == k);
    uint32_t M = count_face(d, rx.merged);
    CHECKF(all_sides(d) == total - (uint64_t)(6 - walls), "kind %d: sides %llu -> %llu", k,
           (unsigned long long)total, (unsigned long long)all_sides(d));
    /* the vertex neighbour outside the merged cell (kinds with one inside) */
    uint32_t other = f[1] == f[3] || f[1] == f[4] ? f[2] : f[1];
    uint32_t Sother = other == f[1] ? S1 : S2;
    switch (k) {
    case CHAIN_HALO: /* C_i + C_j + C_k -> C_(i+j-4) + C_(k-2) */
        CHECK(M == S3 + S4 - 4 && count_face(d, f[1]) == S1 - 2);
        break;
    case CHAIN_ISTHMUS_NEIGHBOUR: /* C_i + C_j + C_k -> C_(i+j-5) + C_(k-1) */
        CHECK(M == S3 + S4 - 5 && other != DCEL_OUTER && count_face(d, other) == Sother - 1);
        break;
    case CHAIN_ISTHMUS_NEIGHBOUR_WALL: /* C_i + C_j -> C_(i+j-5) */
        CHECK(M == S3 + S4 - 5 && other == DCEL_OUTER);
        break;
    case CHAIN_ISTHMUS_NEIGHBOURS: /* C_i + C_j -> C_(i+j-6) */
        CHECK(M == S3 + S4 - 6);
        break;
    case CHAIN_ISTHMUS:
    case CHAIN_ISTHMUS_WALL: { /* C_i (+ C_k + C_l) -> C_(i-4-m) (+ ...), m vertex
                                * neighbours that are the cell itself; an island */
        int m = (f[1] == f[3]) + (f[2] == f[3]);
        CHECK(rx.merged == f[3] && M == S3 - 4 - (uint32_t)m);
        if (f[1] != DCEL_OUTER && f[1] != f[3])
            CHECK(count_face(d, f[1]) == S1 - 1 - (f[2] == f[1]));
        if (f[2] != DCEL_OUTER && f[2] != f[3] && f[2] != f[1])
            CHECK(count_face(d, f[2]) == S2 - 1);
        break;
    }
    default:
        CHECK(M == S3 + S4 - 4);
    }
    bool isthmus = k == CHAIN_ISTHMUS || k == CHAIN_ISTHMUS_WALL;
    CHECK(d->live_f == cells - !isthmus && d->live_holes == islands + isthmus);
    CHECK(components(d) == comps + isthmus);
    int64_t chi = (int64_t)d->live_v - d->live_e + d->live_f;
    CHECK(chi == (d->domain == DCEL_SQUARE ? (int64_t)components(d) : 0));
    CHECK(valid(d));
    CHECK(chain_check(c, msg, sizeof msg) == 0);
}

static void test_each_reaction(void)
{
    uint32_t seen[CHAIN_KINDS] = {0};
    for (uint64_t seed = 1; seed <= 24; seed++) {
        dcel_domain dom = seed % 3 == 0 ? DCEL_TORUS : DCEL_SQUARE;
        dcel *d = start((int)(seed & 1), dom, 250, seed);
        chain *c = chain_new_rules(d, CHAIN_RELAXED);
        rng *r = rng_alloc(seed);
        uint64_t got = 1;
        while (got) {
            /* the first rupturable edge of a kind seen fewer than 3 times so far */
            for (uint32_t i = 0; i < chain_count(c); i++) {
                uint32_t e = chain_edge_at(c, i), f[5];
                chain_type k = kind_of(d, e, f);
                if (seen[k] < 3) {
                    seen[k]++;
                    check_reaction(c, d, e, k);
                    break;
                }
            }
            chain_step(c, r, 1, &got);
        }
        chain_free(c);
        rng_free(r);
        dcel_free(d);
    }
    for (int k = 0; k < CHAIN_KINDS; k++)
        CHECKF(seen[k] == 3, "kind %d checked %u times", k, seen[k]);
}

int main(void)
{
    test_each_reaction();
    test_isthmus_to_wall();
    test_typical_unchanged();
    test_relaxed_valid();
    return TEST_DONE();
}
