/* svg.c -- SVG snapshot of a foam with geometry (cells coloured by side number). The domain
 * (the unit square or torus, or an imported rectangle: dcel width x height) is drawn with
 * its longer side SVG_UNITS long. */
#include "svg.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define NCLASS 10 /* side classes 3..11 and 12+ */

/* 3..11 from red to dark blue; the large cells (12+) light grey so their borders show */
static const char *const palette[NCLASS] = {
    "#d73027", "#fc8d59", "#fee090", "#ffffbf", "#e0f3f8",
    "#abd9e9", "#74add1", "#4575b4", "#313695", "#d0d0d0",
};

/* Buffered writer into a model_buf; the first failure sticks. */
typedef struct emitter {
    model_buf *b;
    double k, height; /* SVG units per model unit; the domain's height (y is flipped) */
    int err;
    size_t n;
    char tmp[4096];
} emitter;

static void em_flush(emitter *e)
{
    if (!e->err && e->n) e->err = model_buf_append(e->b, e->tmp, e->n);
    e->n = 0;
}

static void em_str(emitter *e, const char *s)
{
    size_t len = strlen(s);
    if (e->n + len > sizeof e->tmp) em_flush(e);
    if (len > sizeof e->tmp) {
        if (!e->err) e->err = model_buf_append(e->b, s, len);
        return;
    }
    memcpy(e->tmp + e->n, s, len);
    e->n += len;
}

/* An integer; a space first when it is nonnegative and follows a number. */
static void em_int(emitter *e, long v, bool sep)
{
    char s[24];
    snprintf(s, sizeof s, sep && v >= 0 ? " %ld" : "%ld", v);
    em_str(e, s);
}

static int class_of(uint32_t sides)
{
    return sides >= 12 ? NCLASS - 1 : (int)sides - 3;
}

static long ux(const emitter *e, double x)
{
    return lround(x * e->k);
}
static long uy(const emitter *e, double y)
{
    return lround((e->height - y) * e->k);
} /* y up in the model */

/* Unwrapped integer position of the destination of h given the origin's (torus shifts). */
static void step_pos(const dcel *d, uint32_t h, double *ax, double *ay)
{
    if (d->shift_x) {
        *ax += d->shift_x[h];
        *ay += d->shift_y[h];
    }
}

/* Emit the loop of face f as one subpath starting at (ox, oy) periods. */
static void emit_loop(emitter *e, const dcel *d, uint32_t f, int ox, int oy)
{
    uint32_t h0 = d->fhalf[f], h = h0;
    double ax = ox, ay = oy;
    uint32_t v = d->he[h].origin;
    long px = ux(e, d->x[v] + ax), py = uy(e, d->y[v] + ay);
    em_str(e, "M");
    em_int(e, px, false);
    em_int(e, py, true);
    em_str(e, "l");
    bool first = true;
    for (;;) {
        step_pos(d, h, &ax, &ay);
        h = d->he[h].next;
        if (h == h0) break;
        v = d->he[h].origin;
        long qx = ux(e, d->x[v] + ax), qy = uy(e, d->y[v] + ay);
        em_int(e, qx - px, !first);
        em_int(e, qy - py, true);
        first = false;
        px = qx, py = qy;
    }
    em_str(e, "z");
}

/* Torus: the unwrapped bounding box of f's loop, in unit-square coordinates. */
static void loop_bbox(const dcel *d, uint32_t f, double bb[4])
{
    uint32_t h0 = d->fhalf[f], h = h0;
    double ax = 0, ay = 0;
    bb[0] = bb[2] = INFINITY;
    bb[1] = bb[3] = -INFINITY;
    do {
        uint32_t v = d->he[h].origin;
        double x = d->x[v] + ax, y = d->y[v] + ay;
        if (x < bb[0]) bb[0] = x;
        if (x > bb[1]) bb[1] = x;
        if (y < bb[2]) bb[2] = y;
        if (y > bb[3]) bb[3] = y;
        step_pos(d, h, &ax, &ay);
        h = d->he[h].next;
    } while (h != h0);
}

static void emit_cell(emitter *e, const dcel *d, uint32_t f)
{
    if (d->domain == DCEL_SQUARE) {
        emit_loop(e, d, f, 0, 0);
        return;
    }
    double bb[4];
    loop_bbox(d, f, bb);
    /* every copy shifted by whole periods that meets the square */
    for (int oy = (int)floor(-bb[3]); oy <= (int)ceil(1 - bb[2]); oy++)
        for (int ox = (int)floor(-bb[1]); ox <= (int)ceil(1 - bb[0]); ox++)
            if (bb[1] + ox > 0 && bb[0] + ox < 1 && bb[3] + oy > 0 && bb[2] + oy < 1)
                emit_loop(e, d, f, ox, oy);
}

int svg_draw(const dcel *d, const char *title, model_buf *out)
{
    if (!d->x || (d->domain == DCEL_TORUS && !d->shift_x)) return MODEL_ENOTSUP;
    static const int legend_w = 3000;
    emitter *e = &(emitter){.b = out, .height = d->height};
    e->k = SVG_UNITS / fmax(d->width, d->height);
    long bw = ux(e, d->width), bh = lround(d->height * e->k); /* the domain's box */
    uint64_t count[NCLASS] = {0};
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f]) count[class_of(d->sides[f])]++;
    char s[512];
    const int m = 200, top = title ? 500 : 0;
    snprintf(s, sizeof s,
             "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"%d %d %d %d\" width=\"%d\" "
             "height=\"%d\">\n",
             -m, -m - top, SVG_UNITS + legend_w + 2 * m, SVG_UNITS + top + 2 * m,
             (SVG_UNITS + legend_w + 2 * m) / 12, (SVG_UNITS + top + 2 * m) / 12);
    em_str(e, s);
    em_str(e, "<style>path{stroke:#000;stroke-width:5;stroke-linejoin:round}"
              "text{font-family:sans-serif;font-size:280px}</style>\n");
    snprintf(s, sizeof s,
             "<defs><clipPath id=\"sq\"><rect width=\"%ld\" height=\"%ld\"/></clipPath>"
             "</defs>\n",
             bw, bh);
    em_str(e, s);
    if (title) {
        em_str(e, "<text x=\"0\" y=\"-250\">");
        for (const char *c = title; *c; c++) { /* escape the few XML specials */
            char one[2] = {*c, 0};
            em_str(e, *c == '<' ? "&lt;" : *c == '>' ? "&gt;" : *c == '&' ? "&amp;" : one);
        }
        em_str(e, "</text>\n");
    }
    em_str(e, "<g clip-path=\"url(#sq)\">\n");
    for (int k = 0; k < NCLASS; k++) {
        if (!count[k]) continue;
        snprintf(s, sizeof s, "<path fill=\"%s\" d=\"", palette[k]);
        em_str(e, s);
        for (uint32_t f = 0; f < d->nf; f++)
            if (d->sides[f] && class_of(d->sides[f]) == k) emit_cell(e, d, f);
        em_str(e, "\"/>\n");
    }
    em_str(e, "</g>\n");
    snprintf(s, sizeof s,
             "<rect width=\"%ld\" height=\"%ld\" fill=\"none\" stroke=\"#000\" "
             "stroke-width=\"%d\"/>\n",
             bw, bh, d->domain == DCEL_SQUARE ? 40 : 10);
    em_str(e, s);
    int row = 0;
    for (int k = 0; k < NCLASS; k++) {
        if (!count[k]) continue;
        int y = 200 + 420 * row++;
        snprintf(s, sizeof s,
                 "<rect x=\"%d\" y=\"%d\" width=\"300\" height=\"300\" fill=\"%s\" "
                 "stroke=\"#000\" stroke-width=\"10\"/><text x=\"%d\" y=\"%d\">%s%d: "
                 "%llu</text>\n",
                 SVG_UNITS + 300, y, palette[k], SVG_UNITS + 700, y + 260,
                 k == NCLASS - 1 ? "&#8805;" : "", k + 3, (unsigned long long)count[k]);
        em_str(e, s);
    }
    em_str(e, "</svg>\n");
    em_flush(e);
    return e->err ? MODEL_ENOMEM : MODEL_OK;
}
