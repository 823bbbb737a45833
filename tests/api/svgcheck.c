/* svgcheck.c -- see svgcheck.h. The PNG reader handles what rsvg-convert writes (8-bit RGBA or
 * RGB, not interlaced): chunks, zlib-inflated IDAT, the five row filters. */
#include "svgcheck.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#ifdef FOAM_HAVE_ZLIB
#include <zlib.h>
#endif

size_t svg_find(const char *doc, const char *prefix, const char **out, size_t cap)
{
    size_t n = 0, len = strlen(prefix);
    for (const char *p = strstr(doc, prefix); p; p = strstr(p + len, prefix)) {
        if (n < cap) out[n] = p;
        n++;
    }
    return n;
}

char *svg_attr(const char *tag, const char *name)
{
    const char *end = strchr(tag, '>');
    size_t len = strlen(name);
    for (const char *p = tag; p && (!end || p < end); p = strstr(p + 1, name)) {
        if (p > tag && p[-1] == ' ' && strncmp(p, name, len) == 0 && p[len] == '=' &&
            p[len + 1] == '"') {
            const char *v = p + len + 2, *q = strchr(v, '"');
            if (!q) return NULL;
            char *s = malloc((size_t)(q - v) + 1);
            memcpy(s, v, (size_t)(q - v));
            s[q - v] = '\0';
            return s;
        }
    }
    return NULL;
}

size_t svg_numbers(const char *list, double *out, size_t cap)
{
    size_t n = 0;
    const char *p = list;
    for (;;) {
        char *end;
        double v = strtod(p, &end);
        if (end == p) break;
        if (n < cap) out[n] = v;
        n++;
        p = end;
    }
    return n;
}

size_t svg_points(const char *d, double *xy, size_t cap)
{
    size_t n = 0;
    const char *p = d;
    while (*p == 'M' || *p == 'L') {
        char *end;
        double x = strtod(p + 1, &end);
        if (*end != ',') break;
        double y = strtod(end + 1, &end);
        if (n < cap) xy[2 * n] = x, xy[2 * n + 1] = y;
        n++;
        p = end;
    }
    return n;
}

int svg_scale_of(const char *doc, svg_scale *s)
{
    const char *g = strstr(doc, "<g class=\"plot\"");
    if (!g) return -1;
    const char *names[] = {"data-x0",   "data-x1",  "data-y0",    "data-y1",
                           "data-left", "data-top", "data-width", "data-height"};
    double *v[] = {&s->x0, &s->x1, &s->y0, &s->y1, &s->left, &s->top, &s->width, &s->height};
    for (int i = 0; i < 8; i++) {
        char *a = svg_attr(g, names[i]);
        if (!a) return -1;
        *v[i] = strtod(a, NULL);
        free(a);
    }
    return 0;
}

double svg_sx(const svg_scale *s, double x)
{
    return s->left + (x - s->x0) / (s->x1 - s->x0) * s->width;
}
double svg_sy(const svg_scale *s, double y)
{
    return s->top + s->height - (y - s->y0) / (s->y1 - s->y0) * s->height;
}

/* ---- PNG ---- */
#ifdef FOAM_HAVE_ZLIB

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Decode file into *px (w x h pixels of bpp bytes, malloc'd): 0 or -1. */
static int png_read(const char *file, unsigned char **px, uint32_t *w, uint32_t *h, int *bpp)
{
    FILE *f = fopen(file, "rb");
    if (!f) return -1;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    rewind(f);
    unsigned char *buf = malloc((size_t)size);
    bool ok = buf && fread(buf, 1, (size_t)size, f) == (size_t)size;
    fclose(f);
    if (!ok || size < 33 || memcmp(buf, "\x89PNG\r\n\x1a\n", 8) != 0) {
        free(buf);
        return -1;
    }
    *w = be32(buf + 16), *h = be32(buf + 20);
    int depth = buf[24], color = buf[25], interlace = buf[28];
    *bpp = color == 6 ? 4 : color == 2 ? 3 : 0;
    if (depth != 8 || !*bpp || interlace || *w == 0 || *h == 0 || *w > 20000 || *h > 20000) {
        free(buf);
        return -1;
    }
    size_t stride = (size_t)*w * (size_t)*bpp, rawlen = (stride + 1) * *h;
    unsigned char *raw = malloc(rawlen), *out = malloc(stride * *h);
    z_stream z = {0};
    inflateInit(&z);
    z.next_out = raw;
    z.avail_out = (uInt)rawlen;
    int zr = Z_OK;
    for (long p = 8; p + 12 <= size && zr == Z_OK;) {
        uint32_t len = be32(buf + p);
        if (p + 12 + (long)len > size) break;
        if (memcmp(buf + p + 4, "IDAT", 4) == 0) {
            z.next_in = buf + p + 8;
            z.avail_in = len;
            zr = inflate(&z, Z_NO_FLUSH);
        }
        p += 12 + (long)len;
    }
    inflateEnd(&z);
    free(buf);
    if (zr != Z_STREAM_END || z.total_out != rawlen) {
        free(raw), free(out);
        return -1;
    }
    for (uint32_t y = 0; y < *h; y++) {
        const unsigned char *in = raw + y * (stride + 1) + 1;
        unsigned char *row = out + y * stride, *up = y ? row - stride : NULL;
        int filter = in[-1];
        for (size_t i = 0; i < stride; i++) {
            int a = i >= (size_t)*bpp ? row[i - (size_t)*bpp] : 0, b = up ? up[i] : 0;
            int c = up && i >= (size_t)*bpp ? up[i - (size_t)*bpp] : 0;
            int pred = filter == 1   ? a
                       : filter == 2 ? b
                       : filter == 3 ? (a + b) / 2
                       : filter == 4 ? paeth(a, b, c)
                                     : 0;
            row[i] = (unsigned char)(in[i] + pred);
        }
    }
    free(raw);
    *px = out;
    return 0;
}

#endif

int svg_render_check(const char *path, char *why, size_t cap)
{
    if (system("command -v rsvg-convert >/dev/null 2>&1") != 0) {
        snprintf(why, cap,
                 "rsvg-convert is not installed (librsvg2-bin, scripts/install-test-deps)");
        return 77;
    }
    char png[1100], cmd[2400];
    snprintf(png, sizeof png, "%s.png", path);
    snprintf(cmd, sizeof cmd, "rsvg-convert -b white -o '%s' '%s' 2>&1", png, path);
    int st = system(cmd);
    if (st != 0) {
        snprintf(why, cap, "rsvg-convert could not render %s (status %d)", path, st);
        return -1;
    }
#ifndef FOAM_HAVE_ZLIB
    snprintf(why, cap,
             "%s rendered; zlib (zlib1g-dev) was not found at build time, so its "
             "pixels are not read",
             png);
    return 77;
#else
    unsigned char *px;
    uint32_t w, h;
    int bpp;
    if (png_read(png, &px, &w, &h, &bpp)) {
        snprintf(why, cap, "%s is not a PNG this reader knows", png);
        return -1;
    }
    /* the background: the top-left pixel (every picture here has a margin there) */
    size_t n = (size_t)w * h, differ = 0;
    unsigned char bg[4];
    memcpy(bg, px, (size_t)bpp);
    for (size_t i = 0; i < n; i++)
        differ += memcmp(px + i * (size_t)bpp, bg, (size_t)bpp) != 0;
    free(px);
    if (differ * 100 < n) {
        snprintf(why, cap, "%s is blank: %zu of %zu pixels differ from the background", png, differ,
                 n);
        return -1;
    }
    return 0;
#endif
}
