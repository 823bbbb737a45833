/* problems.h -- the one table of problem types foamd answers with (application/problem+json,
 * RFC 9457): each slug's status, title, meaning and remedy, and the page GET /v1/problems/<slug>
 * serves from it, so every "type" in an error answer is a link a person can follow. */
#ifndef FOAMD_PROBLEMS_H
#define FOAMD_PROBLEMS_H

#include "http.h"

typedef struct problem_type {
    const char *slug;    /* the last segment of the type, /v1/problems/<slug> */
    unsigned status;     /* the HTTP status it is sent with (the usual one when several) */
    const char *title;   /* a short name */
    const char *meaning; /* what happened, in a sentence or two */
    const char *remedy;  /* what the client can do about it */
} problem_type;

/* The problem type called slug, or NULL. This function can't fail. */
const problem_type *problem_find(const char *slug);

/* GET /v1/problems/<slug>: the type's page as text/html, or 404 not-found. */
enum MHD_Result h_problem_page(http_req *r);

#endif
