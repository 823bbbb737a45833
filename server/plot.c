/* plot.c -- line charts as SVG and CSV (plot.h). A port of the dashboard's drawing
 * (ui/chart.js: sizes, margins, ticks, colours), written once here so that a curl user gets the
 * picture the dashboard shows. Pixel coordinates are printed to 0.01 px. */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { W = 640, H = 360, ML = 58, MR = 150, MB = 42 };
static int top_margin(const plot_chart *c)
{
    return c->subtitle[0] ? 46 : c->title[0] ? 32 : 12;
}

plot_line *plot_add_line(plot_chart *c, size_t n, bool with_se)
{
    if (c->nlines == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 8;
        plot_line *l = realloc(c->lines, cap * sizeof *l);
        if (!l) return NULL;
        c->lines = l;
        c->cap = cap;
    }
    size_t m = n ? n : 1;
    double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
    double *se = with_se ? malloc(m * sizeof *se) : NULL;
    if (!x || !y || (with_se && !se)) {
        free(x), free(y), free(se);
        return NULL;
    }
    plot_line *l = &c->lines[c->nlines++];
    *l = (plot_line){.n = n, .x = x, .y = y, .se = se, .width = 2.2, .opacity = 1, .replica = -1};
    return l;
}

void plot_chart_free(plot_chart *c)
{
    for (size_t i = 0; i < c->nlines; i++) {
        free(c->lines[i].x);
        free(c->lines[i].y);
        free(c->lines[i].se);
    }
    free(c->lines);
    c->lines = NULL;
    c->nlines = c->cap = 0;
}

const char *plot_side_color(long n)
{
    /* the snapshot's palette (core/network/svg.c), darkened where a line on white is faint */
    static const char *const side[] = {"#d73027", "#f46d43", "#b8860b",
                                       "#1a9850", "#4575b4", "#313695"};
    static const char *const more[] = {"#762a83", "#8c510a", "#01665e", "#c51b7d", "#555555"};
    if (n >= 3 && n <= 8) return side[n - 3];
    return more[(unsigned long)(n < 3 ? 0 : n - 9) % 5];
}

const char *plot_ramp_color(size_t i, size_t k, char buf[8])
{
    static const unsigned char ramp[][3] = {{0x31, 0x36, 0x95}, {0x45, 0x75, 0xb4},
                                            {0x1a, 0x98, 0x50}, {0xb8, 0x86, 0x0b},
                                            {0xf4, 0x6d, 0x43}, {0xd7, 0x30, 0x27}};
    double f = k > 1 ? (double)i / (double)(k - 1) * 5 : 0;
    int a = (int)floor(f);
    if (a >= 5) a = 4;
    double w = f - a;
    int rgb[3];
    for (int j = 0; j < 3; j++)
        rgb[j] = (int)lround(ramp[a][j] * (1 - w) + ramp[a + 1][j] * w);
    snprintf(buf, 8, "#%02x%02x%02x", rgb[0] & 255, rgb[1] & 255, rgb[2] & 255);
    return buf;
}

/* ---- scale ---- */

typedef struct scale {
    double x0, x1, y0, y1;
    double left, top, pw, ph;
} scale;

static bool drawn(const plot_line *l, size_t i)
{
    return isfinite(l->x[i]) && isfinite(l->y[i]);
}

static void extent(const plot_chart *c, scale *s)
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t j = 0; j < c->nlines; j++) {
        const plot_line *l = &c->lines[j];
        for (size_t i = 0; i < l->n; i++) {
            if (!drawn(l, i)) continue;
            double e = l->se && isfinite(l->se[i]) ? l->se[i] : 0;
            x0 = fmin(x0, l->x[i]), x1 = fmax(x1, l->x[i]);
            y0 = fmin(y0, l->y[i] - e), y1 = fmax(y1, l->y[i] + e);
        }
    }
    if (!isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    if (x0 == x1) x0 -= 0.5, x1 += 0.5;
    y0 = fmin(0, y0);
    if (y0 == y1) y1 = y0 + 1;
    s->x0 = x0, s->x1 = x1, s->y0 = y0, s->y1 = y1;
    s->left = ML;
    s->top = top_margin(c);
    s->pw = W - ML - MR;
    s->ph = H - s->top - MB;
}

static double sx(const scale *s, double x)
{
    return s->left + (x - s->x0) / (s->x1 - s->x0) * s->pw;
}
static double sy(const scale *s, double y)
{
    return s->top + s->ph - (y - s->y0) / (s->y1 - s->y0) * s->ph;
}

/* About five round ticks over [lo, hi] into t (at most 16); returns how many. */
static size_t ticks(double lo, double hi, bool integer, double t[16])
{
    double span = hi - lo > 0 ? hi - lo : 1;
    double step = pow(10, floor(log10(span / 5)));
    static const double mult[] = {1, 2, 5, 10};
    for (size_t i = 0; i < 4; i++)
        if (span / (step * mult[i]) <= 6) {
            step *= mult[i];
            break;
        }
    if (integer) step = fmax(1, round(step));
    size_t n = 0;
    for (double v = ceil(lo / step) * step; v <= hi + step * 1e-9 && n < 16; v += step)
        t[n++] = fabs(v) < step * 1e-9 ? 0 : v;
    return n;
}

static void tick_label(double v, char *buf, size_t cap)
{
    double a = fabs(v);
    if (v == 0)
        snprintf(buf, cap, "0");
    else if (a >= 1e4 || a < 1e-3)
        snprintf(buf, cap, "%.0e", v);
    else
        snprintf(buf, cap, "%.4g", v);
}

/* ---- SVG ---- */

static int put_escaped(model_buf *b, const char *s)
{
    int rc = 0;
    for (; *s && !rc; s++) {
        switch (*s) {
        case '<':
            rc = plot_put(b, "&lt;");
            break;
        case '>':
            rc = plot_put(b, "&gt;");
            break;
        case '&':
            rc = plot_put(b, "&amp;");
            break;
        case '"':
            rc = plot_put(b, "&quot;");
            break;
        default:
            rc = model_buf_append(b, s, 1);
        }
    }
    return rc;
}

static int put_axes(const plot_chart *c, const scale *s, model_buf *b)
{
    int rc = model_buf_printf(b, "<g class=\"axes\" font-size=\"11\" font-family=\"sans-serif\" "
                                 "fill=\"#333\">\n");
    double t[16];
    size_t n = ticks(s->x0, s->x1, c->xinteger, t);
    char lab[32];
    for (size_t i = 0; i < n && !rc; i++) {
        tick_label(t[i], lab, sizeof lab);
        rc = model_buf_printf(b,
                              "<line x1=\"%.2f\" x2=\"%.2f\" y1=\"%.2f\" y2=\"%.2f\" "
                              "stroke=\"#e3e3e3\"/><text class=\"xtick\" x=\"%.2f\" y=\"%.2f\" "
                              "text-anchor=\"middle\">%s</text>\n",
                              sx(s, t[i]), sx(s, t[i]), s->top, s->top + s->ph, sx(s, t[i]),
                              s->top + s->ph + 15, lab);
    }
    n = ticks(s->y0, s->y1, false, t);
    for (size_t i = 0; i < n && !rc; i++) {
        tick_label(t[i], lab, sizeof lab);
        rc = model_buf_printf(b,
                              "<line x1=\"%.2f\" x2=\"%.2f\" y1=\"%.2f\" y2=\"%.2f\" "
                              "stroke=\"#e3e3e3\"/><text class=\"ytick\" x=\"%.2f\" y=\"%.2f\" "
                              "text-anchor=\"end\">%s</text>\n",
                              s->left, s->left + s->pw, sy(s, t[i]), sy(s, t[i]), s->left - 6,
                              sy(s, t[i]) + 4, lab);
    }
    if (!rc)
        rc = model_buf_printf(b,
                              "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                              "fill=\"none\" stroke=\"#888\"/>\n"
                              "<text class=\"xlabel\" x=\"%.2f\" y=\"%d\" text-anchor=\"middle\" "
                              "font-size=\"13\">",
                              s->left, s->top, s->pw, s->ph, s->left + s->pw / 2, H - 8);
    if (!rc) rc = put_escaped(b, c->xlabel);
    if (!rc)
        rc = model_buf_printf(b,
                              "</text>\n<text class=\"ylabel\" x=\"14\" y=\"%.2f\" "
                              "text-anchor=\"middle\" font-size=\"13\" "
                              "transform=\"rotate(-90 14 %.2f)\">",
                              s->top + s->ph / 2, s->top + s->ph / 2);
    if (!rc) rc = put_escaped(b, c->ylabel);
    if (!rc) rc = plot_put(b, "</text>\n</g>\n");
    return rc;
}

/* data-NAME="v0 v1 ..." over the drawn points of l. */
static int put_data(model_buf *b, const plot_line *l, const char *name, const double *v)
{
    int rc = model_buf_printf(b, " data-%s=\"", name);
    bool first = true;
    for (size_t i = 0; i < l->n && !rc; i++) {
        if (!drawn(l, i)) continue;
        if (!first) rc = plot_put(b, " ");
        if (!rc) rc = model_buf_printf(b, PLOT_NUM, v[i]);
        first = false;
    }
    return rc ? rc : plot_put(b, "\"");
}

static const char *role_name(plot_role r)
{
    return r == PLOT_MEAN ? "mean" : r == PLOT_PATH ? "path" : "value";
}

/* The common attributes of a line's elements. */
static int put_ident(model_buf *b, const plot_line *l, const char *cls)
{
    int rc = model_buf_printf(b, "<path class=\"%s\" data-key=\"", cls);
    if (!rc) rc = put_escaped(b, l->key);
    if (!rc) rc = plot_put(b, "\" data-group=\"");
    if (!rc) rc = put_escaped(b, l->group);
    if (!rc && l->replica >= 0) rc = model_buf_printf(b, "\" data-replica=\"%ld", l->replica);
    return rc ? rc : plot_put(b, "\"");
}

static int put_band(const scale *s, const plot_line *l, model_buf *b)
{
    size_t k = 0;
    for (size_t i = 0; i < l->n; i++)
        k += drawn(l, i) && isfinite(l->se[i]);
    if (!k) return 0;
    int rc = put_ident(b, l, "band");
    if (!rc)
        rc =
            model_buf_printf(b, " fill=\"%s\" fill-opacity=\"0.2\" stroke=\"none\" d=\"", l->color);
    char op = 'M';
    for (size_t i = 0; i < l->n && !rc; i++) {
        if (!drawn(l, i) || !isfinite(l->se[i])) continue;
        rc = model_buf_printf(b, "%c%.2f,%.2f", op, sx(s, l->x[i]), sy(s, l->y[i] + l->se[i]));
        op = 'L';
    }
    for (size_t i = l->n; i-- > 0 && !rc;) {
        if (!drawn(l, i) || !isfinite(l->se[i])) continue;
        rc = model_buf_printf(b, "L%.2f,%.2f", sx(s, l->x[i]), sy(s, l->y[i] - l->se[i]));
    }
    return rc ? rc : plot_put(b, "Z\"/>\n");
}

static int put_line(const scale *s, const plot_line *l, model_buf *b)
{
    int rc = put_ident(b, l, role_name(l->role));
    if (!rc) rc = put_data(b, l, "x", l->x);
    if (!rc) rc = put_data(b, l, "y", l->y);
    if (!rc && l->se) rc = put_data(b, l, "se", l->se);
    if (!rc)
        rc = model_buf_printf(b,
                              " fill=\"none\" stroke=\"%s\" stroke-width=\"%g\" "
                              "stroke-linejoin=\"round\" stroke-opacity=\"%g\"%s%s%s d=\"",
                              l->color, l->width, l->opacity, l->dash ? " stroke-dasharray=\"" : "",
                              l->dash ? l->dash : "", l->dash ? "\"" : "");
    char op = 'M';
    size_t k = 0;
    for (size_t i = 0; i < l->n && !rc; i++) {
        if (!drawn(l, i)) continue;
        rc = model_buf_printf(b, "%c%.2f,%.2f", op, sx(s, l->x[i]), sy(s, l->y[i]));
        op = 'L';
        k++;
    }
    if (!rc) rc = plot_put(b, "\"/>\n");
    /* a single point draws no line: a dot shows it */
    for (size_t i = 0; i < l->n && !rc && (l->marks || k == 1); i++)
        if (drawn(l, i))
            rc = model_buf_printf(b, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"2.5\" fill=\"%s\"/>\n",
                                  sx(s, l->x[i]), sy(s, l->y[i]), l->color);
    return rc;
}

static int put_legend(const plot_chart *c, const scale *s, model_buf *b)
{
    int rc = plot_put(b, "<g class=\"legend\" font-size=\"12\" font-family=\"sans-serif\">\n");
    double y = s->top + 10, x = W - MR + 8;
    for (size_t i = 0; i < c->nlines && !rc && y < H - 4; i++) {
        const plot_line *l = &c->lines[i];
        if (!l->label[0]) continue;
        rc = model_buf_printf(b,
                              "<line x1=\"%.2f\" x2=\"%.2f\" y1=\"%.2f\" y2=\"%.2f\" "
                              "stroke=\"%s\" stroke-width=\"3\"%s%s%s/><text x=\"%.2f\" "
                              "y=\"%.2f\" fill=\"#222\">",
                              x, x + 22, y, y, l->color, l->dash ? " stroke-dasharray=\"" : "",
                              l->dash ? l->dash : "", l->dash ? "\"" : "", x + 27, y + 4);
        if (!rc) rc = put_escaped(b, l->label);
        if (!rc) rc = plot_put(b, "</text>\n");
        y += 17;
    }
    return rc ? rc : plot_put(b, "</g>\n");
}

int plot_svg(const plot_chart *c, model_buf *out)
{
    scale s;
    extent(c, &s);
    int rc = model_buf_printf(out,
                              "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %d %d\" "
                              "width=\"%d\" height=\"%d\" role=\"img\" class=\"foamd-plot\">\n"
                              "<rect width=\"%d\" height=\"%d\" fill=\"#fff\"/>\n",
                              W, H, W, H, W, H);
    const char *heads[2] = {c->title, c->subtitle};
    for (int i = 0; i < 2 && !rc; i++) {
        if (!heads[i][0]) continue;
        rc = model_buf_printf(out,
                              "<text class=\"%s\" x=\"%d\" y=\"%d\" font-size=\"13\" "
                              "font-family=\"sans-serif\" font-weight=\"600\" fill=\"#222\">",
                              i ? "subtitle" : "title", ML, 18 + 15 * i);
        if (!rc) rc = put_escaped(out, heads[i]);
        if (!rc) rc = plot_put(out, "</text>\n");
    }
    if (!rc) rc = put_axes(c, &s, out);
    if (!rc)
        rc = model_buf_printf(out,
                              "<defs><clipPath id=\"plotclip\"><rect x=\"%.2f\" y=\"%.2f\" "
                              "width=\"%.2f\" height=\"%.2f\"/></clipPath></defs>\n"
                              "<g class=\"plot\" clip-path=\"url(#plotclip)\" data-x0=\"" PLOT_NUM
                              "\" data-x1=\"" PLOT_NUM "\" data-y0=\"" PLOT_NUM
                              "\" data-y1=\"" PLOT_NUM "\" data-left=\"%.2f\" data-top=\"%.2f\" "
                              "data-width=\"%.2f\" data-height=\"%.2f\">\n",
                              s.left, s.top, s.pw, s.ph, s.x0, s.x1, s.y0, s.y1, s.left, s.top,
                              s.pw, s.ph);
    for (size_t i = 0; i < c->nlines && !rc; i++)
        if (c->lines[i].se) rc = put_band(&s, &c->lines[i], out);
    for (size_t i = 0; i < c->nlines && !rc; i++)
        rc = put_line(&s, &c->lines[i], out);
    if (!rc) rc = plot_put(out, "</g>\n");
    if (!rc) rc = put_legend(c, &s, out);
    if (!rc) rc = plot_put(out, "</svg>\n");
    return rc ? MODEL_ENOMEM : MODEL_OK;
}

/* A CSV field: quoted when it holds a comma or a quote. */
static int csv_field(model_buf *b, const char *s)
{
    if (!strpbrk(s, ",\"\n")) return model_buf_append(b, s, strlen(s));
    int rc = plot_put(b, "\"");
    for (; *s && !rc; s++)
        rc = *s == '"' ? plot_put(b, "\"\"") : model_buf_append(b, s, 1);
    return rc ? rc : plot_put(b, "\"");
}

int plot_csv(const plot_chart *c, model_buf *out)
{
    int rc = plot_put(out, "group,key,role,replica,x,y,se\n");
    for (size_t j = 0; j < c->nlines && !rc; j++) {
        const plot_line *l = &c->lines[j];
        for (size_t i = 0; i < l->n && !rc; i++) {
            if (!drawn(l, i)) continue;
            rc = csv_field(out, l->group);
            if (!rc) rc = plot_put(out, ",");
            if (!rc) rc = csv_field(out, l->key);
            if (!rc) rc = model_buf_printf(out, ",%s,", role_name(l->role));
            if (!rc && l->replica >= 0) rc = model_buf_printf(out, "%ld", l->replica);
            if (!rc) rc = model_buf_printf(out, "," PLOT_NUM "," PLOT_NUM ",", l->x[i], l->y[i]);
            if (!rc && l->se && isfinite(l->se[i])) rc = model_buf_printf(out, PLOT_NUM, l->se[i]);
            if (!rc) rc = plot_put(out, "\n");
        }
    }
    return rc ? MODEL_ENOMEM : MODEL_OK;
}
