/* plot.h -- line charts as an SVG document or as the CSV of the numbers they draw: the
 * server's pictures of a session's series and of an ensemble's result (h_plot.c fills a
 * chart from them). The look is the dashboard's (ui/chart.js): a 640 x 360 chart, light grid,
 * means as lines over a band of +-1 standard error, single replicas faint, a legend on the
 * right.
 *
 * Every drawn line carries the numbers it draws (data-x, data-y and, with a band, data-se:
 * space-separated, printed exactly as the CSV prints them), and the plot area carries its
 * scale (data-x0/x1/y0/y1 and its pixel box), so a reader can check the picture against the
 * CSV without trusting either. The chart knows nothing of HTTP or JSON. */
#ifndef FOAMD_PLOT_H
#define FOAMD_PLOT_H

#include <stdbool.h>
#include <stddef.h>

#include <string.h>

#include "model.h"

/* Append the string s to b (model_buf_append's codes). */
static inline int plot_put(model_buf *b, const char *s)
{
    return model_buf_append(b, s, strlen(s));
}

/* The format of every number in data attributes and in the CSV. */
#define PLOT_NUM "%.8g"

typedef enum { PLOT_MEAN, PLOT_PATH, PLOT_VALUE } plot_role;

/* One line: n points (x[i], y[i]), with se[i] (a band of +-se) when se is not NULL. A point
 * whose x or y is not finite is left out (and so is its band). */
typedef struct plot_line {
    char key[24];     /* the quantity: "p3", "u5", "gel_fraction", "t=0.06" */
    char label[64];   /* legend text; "" keeps the line out of the legend */
    char color[8];    /* "#rrggbb" */
    const char *dash; /* a static dash pattern; NULL: solid */
    double width, opacity;
    plot_role role;
    long replica;   /* PLOT_PATH: the replica drawn; else -1 */
    char group[32]; /* which source the line is from ("network", "meanfield", ...) */
    bool marks;     /* a dot at every point */
    size_t n;
    double *x, *y, *se; /* owned by the chart */
} plot_line;

typedef struct plot_chart {
    char title[200], subtitle[200], xlabel[96], ylabel[96];
    bool xinteger; /* integer ticks on x (side numbers) */
    plot_line *lines;
    size_t nlines, cap;
} plot_chart;

/* A new line of n points (arrays allocated, se too when with_se) appended to c, or NULL on
 * ENOMEM (c unchanged). The line is zeroed but for n, arrays, width 2.2, opacity 1,
 * replica -1. */
plot_line *plot_add_line(plot_chart *c, size_t n, bool with_se);
void plot_chart_free(plot_chart *c); /* frees the lines; a zeroed chart is a no-op */

/* Append the chart to out: MODEL_OK or MODEL_ENOMEM (out then holds a partial text the caller
 * frees). Lines are drawn in order: bands first, then paths and means. */
int plot_svg(const plot_chart *c, model_buf *out);
/* The CSV: header "group,key,role,replica,x,y,se", then one row per drawn point. */
int plot_csv(const plot_chart *c, model_buf *out);

/* Colour of side number n (3..8 as the dashboard's; others from a ramp). Can't fail. */
const char *plot_side_color(long n);
/* Colour i of k along the dashboard's ramp (blue to red), as "#rrggbb" into buf[8]. */
const char *plot_ramp_color(size_t i, size_t k, char buf[8]);

#endif
