/* svgcheck.h -- reading back the daemon's SVG plots in tests: elements by their opening text,
 * attributes, number lists, path coordinates; and rendering a file to PNG with a real renderer
 * (Debian's librsvg rsvg-convert) to check that it parses and is not blank. */
#ifndef FOAM_TEST_SVGCHECK_H
#define FOAM_TEST_SVGCHECK_H

#include <stdbool.h>
#include <stddef.h>

/* Pointers to the start of every tag of doc beginning with prefix (e.g. "<path class=\"mean\""),
 * at most cap of them; returns how many there are (maybe more than cap). */
size_t svg_find(const char *doc, const char *prefix, const char **out, size_t cap);
/* The value of attribute name in the tag at tag (up to its '>'), malloc'd; NULL if absent. */
char *svg_attr(const char *tag, const char *name);
/* The numbers of a space-separated list into out (at most cap); returns how many. */
size_t svg_numbers(const char *list, double *out, size_t cap);
/* The M/L points of path data d into xy (x0, y0, x1, y1, ...; at most cap pairs). */
size_t svg_points(const char *d, double *xy, size_t cap);

/* The scale of a plot (its <g class="plot"> data attributes): 0, or -1 if absent. */
typedef struct svg_scale {
    double x0, x1, y0, y1, left, top, width, height;
} svg_scale;
int svg_scale_of(const char *doc, svg_scale *s);
double svg_sx(const svg_scale *s, double x);
double svg_sy(const svg_scale *s, double y);

/* Render the SVG file path to PNG (beside it, .png added) with rsvg-convert and check the
 * image: 0 if it rendered and at least 1% of its pixels differ from the top-left (background) one,
 * 77 if rsvg-convert is not installed, -1 otherwise (why in why[cap]). */
int svg_render_check(const char *path, char *why, size_t cap);

#endif
