/* model_save.c -- checkpoint framing: a model's saved state wrapped with its class, format
 * version, length and checksum, so that a damaged or foreign blob is refused with what is
 * wrong and where before any class decodes it.
 *
 * The layout is in model.h. The checksum covers the header too: a flipped byte anywhere is
 * a checksum mismatch, a short blob is "truncated", and only a blob that passes both reaches
 * the class's load, which then checks the meaning of every field. */
#include <string.h>

#include "model.h"

#define CKPT_MAGIC "FOAMCKPT"
#define CKPT_MAGIC_LEN 8
#define CKPT_NAME_MAX 64 /* longest class name a checkpoint may carry */

/* Format 1's checksum: FNV-1a 64, a byte at a time (a multiply per byte: 17-23% of loading
 * a network checkpoint). Still read. */
static uint64_t checksum_v1(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

static uint64_t le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

static uint64_t rotl(uint64_t x, int k)
{
    return x << k | x >> (64 - k);
}

#define SUM_K1 0x9e3779b97f4a7c15ULL /* odd: multiplying by it is a bijection */
#define SUM_K2 0xc2b2ae3d27d4eb4fULL

/* Four lanes of 8-byte words, each step h = rotl(h ^ w, 29) * K1: a bijection of h for each
 * w, and of w for each h, so changing any one word (any burst of up to 8 bytes inside it)
 * always changes its lane and then the result; the lanes run in parallel (a multiply per 8
 * bytes each). The tail's bytes and the length make the last word. */
uint64_t model_checksum(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h[4] = {SUM_K2, SUM_K2 ^ 1, SUM_K2 ^ 2, SUM_K2 ^ 3};
    size_t i = 0;
    for (; i + 32 <= n; i += 32)
        for (int l = 0; l < 4; l++)
            h[l] = rotl(h[l] ^ le64(p + i + 8 * l), 29) * SUM_K1;
    for (int l = 0; i + 8 <= n; i += 8, l++)
        h[l] = rotl(h[l] ^ le64(p + i), 29) * SUM_K1;
    uint64_t last = (uint64_t)n << 56 ^ (uint64_t)n;
    for (int k = 0; i < n; i++, k++)
        last ^= (uint64_t)p[i] << (8 * k);
    uint64_t x = (uint64_t)n * SUM_K2;
    for (int l = 0; l < 4; l++)
        x = rotl(x ^ h[l], 31) * SUM_K2;
    x = rotl(x ^ last, 31) * SUM_K1;
    return x ^ x >> 32;
}

int model_buf_put_u64(model_buf *b, uint64_t v)
{
    unsigned char x[8];
    for (int i = 0; i < 8; i++)
        x[i] = (unsigned char)(v >> (8 * i));
    return model_buf_append(b, (const char *)x, sizeof x);
}

int model_get_bytes(model_reader *r, void *out, size_t n)
{
    if (r->left < n) return -1;
    memcpy(out, r->p, n);
    r->p += n;
    r->left -= n;
    return 0;
}

int model_get_u64(model_reader *r, uint64_t *v)
{
    unsigned char x[8];
    if (model_get_bytes(r, x, sizeof x)) return -1;
    uint64_t y = 0;
    for (int i = 0; i < 8; i++)
        y |= (uint64_t)x[i] << (8 * i);
    *v = y;
    return 0;
}

static int put_u32(model_buf *b, uint32_t v)
{
    unsigned char x[4];
    for (int i = 0; i < 4; i++)
        x[i] = (unsigned char)(v >> (8 * i));
    return model_buf_append(b, (const char *)x, sizeof x);
}

static int get_u32(model_reader *r, uint32_t *v)
{
    unsigned char x[4];
    if (model_get_bytes(r, x, sizeof x)) return -1;
    *v = (uint32_t)x[0] | (uint32_t)x[1] << 8 | (uint32_t)x[2] << 16 | (uint32_t)x[3] << 24;
    return 0;
}

bool model_can_save(const model *m)
{
    return m && m->cls->save && m->cls->load;
}

int model_save(const model *m, model_buf *out, model_error *err)
{
    if (!model_can_save(m))
        return model_error_set(err, MODEL_ENOTSUP, "model '%s' has no checkpoints", m->cls->name);
    size_t start = out->len;
    uint32_t nlen = (uint32_t)strlen(m->cls->name);
    int rc = model_buf_append(out, CKPT_MAGIC, CKPT_MAGIC_LEN);
    rc = rc ? rc : put_u32(out, MODEL_CKPT_VERSION);
    rc = rc ? rc : put_u32(out, nlen);
    rc = rc ? rc : model_buf_append(out, m->cls->name, nlen);
    size_t lenpos = out->len;
    rc = rc ? rc : model_buf_put_u64(out, 0); /* payload length, filled in below */
    size_t payload = out->len;
    if (!rc) rc = m->cls->save(m, out, err);
    if (rc) {
        out->len = start;
        return rc == MODEL_ENOMEM ? model_error_set(err, rc, "out of memory") : rc;
    }
    uint64_t plen = out->len - payload;
    for (int i = 0; i < 8; i++)
        out->data[lenpos + i] = (char)(plen >> (8 * i));
    rc = model_buf_put_u64(out, model_checksum(out->data + start, out->len - start));
    if (rc) {
        out->len = start;
        return model_error_set(err, rc, "out of memory");
    }
    return MODEL_OK;
}

int model_load(const void *data, size_t len, model **out, model_error *err)
{
    *out = NULL;
    model_reader r = {data, len};
    char magic[CKPT_MAGIC_LEN];
    uint32_t version, nlen;
    if (model_get_bytes(&r, magic, sizeof magic) || memcmp(magic, CKPT_MAGIC, sizeof magic))
        return model_error_set(err, MODEL_EINVAL, "not a checkpoint (no '%s' at byte 0)",
                               CKPT_MAGIC);
    if (get_u32(&r, &version))
        return model_error_set(err, MODEL_EINVAL, "checkpoint truncated at byte %zu of %zu",
                               len - r.left, len);
    if (version != MODEL_CKPT_VERSION && version != 1)
        return model_error_set(err, MODEL_EINVAL,
                               "checkpoint format version %u is unknown (this build reads 1 to %u)",
                               version, MODEL_CKPT_VERSION);
    char name[CKPT_NAME_MAX + 1];
    uint64_t plen, sum;
    if (get_u32(&r, &nlen) || nlen > CKPT_NAME_MAX || model_get_bytes(&r, name, nlen) ||
        model_get_u64(&r, &plen) || plen > r.left || r.left - plen < 8)
        return model_error_set(err, MODEL_EINVAL,
                               "checkpoint truncated or its header damaged (%zu bytes)", len);
    name[nlen] = '\0';
    const unsigned char *payload = r.p;
    r.p += plen;
    r.left -= plen;
    size_t sumpos = len - r.left;
    model_get_u64(&r, &sum);
    if (r.left)
        return model_error_set(err, MODEL_EINVAL,
                               "checkpoint has %zu bytes after its checksum at byte %zu", r.left,
                               sumpos + 8);
    uint64_t have = version == 1 ? checksum_v1(data, sumpos) : model_checksum(data, sumpos);
    if (have != sum)
        return model_error_set(err, MODEL_EINVAL,
                               "checkpoint checksum mismatch (stored %016llx, computed %016llx)",
                               (unsigned long long)sum, (unsigned long long)have);
    const model_class *cls = model_find(name);
    if (!cls) return model_error_set(err, MODEL_EINVAL, "checkpoint of unknown model '%s'", name);
    if (!cls->load)
        return model_error_set(err, MODEL_EINVAL, "model '%s' cannot load checkpoints", name);
    model_error e = {0};
    int rc = cls->load(payload, (size_t)plen, out, &e);
    if (rc) {
        *out = NULL;
        return model_error_set(err, rc, "%s checkpoint: %s", name, e.msg);
    }
    return MODEL_OK;
}
