/* series.h -- a session's time series: a recorder (core/record.h) that the session's steps
 * drive, and a copy of its points that requests read while a step runs.
 *
 * The stepping thread takes points through rec_step; each point is copied under the
 * series' own lock as it is taken, so readers never touch the recorder and never wait for a
 * step. The session owns its series (session.c: sess_set_series, sess_series_text). */
#ifndef FOAMD_SERIES_H
#define FOAMD_SERIES_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>

#include <jansson.h>

#include "jsonensemble.h"
#include "record.h"

typedef struct sess_series sess_series;

/* A series recording at times[0..n) (copied) with p_3..p_kmax and the scalar statistics
 * stats[0..nstats) (model_stat_name's static names; rec_set_stats). NULL with err set on
 * failure. */
sess_series *series_new(const double *times, size_t n, unsigned kmax, const char *const *stats,
                        size_t nstats, model_error *err);
void series_free(sess_series *s); /* NULL is a no-op */

/* Bytes a series of n times holds at most (for the memory budget). This can't fail. */
size_t series_mem_estimate(size_t n, unsigned kmax);

/* The series a "record" request (a create's or POST .../record's body) asks of a session of
 * cls, at most max_times times: 0 with *out and its *bytes, or -1 with e (status 422 for the
 * request, 503 out of memory). The create handler, the record handler and the store's
 * restore read it here alike. */
int series_from_record(json_t *record, const model_class *cls, uint64_t max_times,
                       sess_series **out, size_t *bytes, ensj_error *e);

/* Take the points m has reached already (when recording starts), and publish them. */
int series_catch_up(sess_series *s, const model *m, model_error *err);
/* Readers (renders, series_count, series_point_json) see every point taken so far: called
 * under the session's lock as it publishes a state (between chunks, and once a step's end is
 * committed). Points taken since the last call stay unseen. */
void series_publish(sess_series *s);
/* model_step for a recorded session: as rec_step. Called by the one stepping thread. */
int series_step(sess_series *s, model *m, const model_step_req *req, model_step_result *res,
                model_error *err);

/* The points so far as JSON ({"K", "times", "points", ["statistics": the names,] "t": [...],
 * "cells": [...], ..., one list per statistic,
 * "provenance": a copy of prov, the session's, when not NULL}) or CSV (header row, one row per
 * point), ending in a newline; malloc'd, NULL on ENOMEM. */
char *series_render(sess_series *s, const model_class *cls, const json_t *prov, bool csv,
                    size_t *len);

/* The same in two parts, for a rendering with no lock held: a copy of the first count points
 * (at most those published) and what names them, then its text; prov is the provenance's
 * jm_dumps text (plen bytes; NULL: none; JSON only). series_text_bound is what a copy of
 * count points and its text hold at most, in bytes. */
typedef struct series_copy series_copy;
series_copy *series_copy_take(sess_series *s, size_t count); /* NULL on ENOMEM */
char *series_copy_render(const series_copy *c, const model_class *cls, const char *prov,
                         size_t plen, bool csv, size_t *len);
void series_copy_free(series_copy *c);
size_t series_text_bound(sess_series *s, size_t count, bool csv);
/* A number no other series of this process has (what a rendering of it is keyed by). */
uint64_t series_serial(const sess_series *s);
/* Points published so far. */
size_t series_count(sess_series *s);
/* Point i as one object with the columns of series_render's JSON ("index", "time", "t",
 * "cells", "gel_fraction", ...): a live event. NULL if i is not taken yet or on ENOMEM. */
json_t *series_point_json(sess_series *s, const model_class *cls, size_t i);

#endif
