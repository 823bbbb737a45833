/* netstats.h -- statistics of a network foam (the network class's statistics method):
 * neighbour correlations (Aboav-Weaire) for every foam, Lewis's law, the Gini coefficient
 * of areas and the perimeter distribution when it has geometry. */
#ifndef FOAM_NETSTATS_H
#define FOAM_NETSTATS_H

#include "dcel.h"
#include "model.h"

/* Bins of the perimeter distribution (P / <P> from 0 to its largest value). */
#define NETSTATS_PERIMETER_BINS 20

/* Add to out (which holds the side moments, model_get_statistics):
 *  - table "aboav_weaire" (n, cells, m, n_m): m(n) = mean side number of the cells across
 *    the sides of n-sided cells, each shared side counted once per side (walls skipped);
 *    fields "aboav_a", "aboav_mu2" from the weighted least-squares fit (weights: cells)
 *    of n m(n) = (6 - a) n + 6 a + mu2 (with two distinct n or more; on the torus the fit
 *    passes through (6, 36 + mu2), so "aboav_mu2" is mu2 there by Weaire's identity);
 * "weaire_mean_n_m": the mean over cells of n m(n), which on the torus is <n^2> = 36 + mu2 exactly;
 *    "m_uncorrelated": <n^2>/<n>, what m(n) would be for every n without correlations;
 *    "neighbour_side_correlation": Pearson's r of (n, n') over ordered pairs of cells
 *    across a side (omitted if the foam is regular);
 *  - with geometry: table "lewis" (n, cells, mean_area, area_over_mean, mean_perimeter)
 *    and fields "lewis_slope", "lewis_intercept" (fit of A(n)/<A> against n, weights
 *    cells), "area_total", "area_gini" (over the cells' signed areas), "cells_nonpositive_area",
 *    "perimeter_mean"; table "perimeter_distribution" (lo, hi, cells) of P/<P>.
 * O(E + F log F) time, 8 bytes per cell of transient memory (the sorted areas).
 * Returns MODEL_OK or MODEL_ENOMEM (err set). */
int netstats_add(const dcel *d, model_stats *out, model_error *err);
/* The scalar fields above (NULL-terminated): what a series or an ensemble may record. */
extern const char *const netstats_scalars[];

#endif
