/* h_ui.c -- the dashboard: GET / answers the page, GET /ui/NAME.HASH.EXT its scripts and
 * styles. The files are compiled into the binary (ui/embed.cmake), so a browser on a lab network
 * without internet gets everything from foamd itself. The page talks to the public API only.
 *
 * Caching: an asset's name carries its content hash, so it never changes under its name and is
 * sent as immutable for a year; the page is "no-cache" with an ETag (a new build's page, and
 * through it the new asset names, is seen at the next load). Neither route needs a token: the
 * page holds no data, and its API calls carry the token the user enters. */
#include <string.h>

#include "http.h"
#include "ui_assets.h"

/* Where the page may load from and talk to: scripts and styles only from this server, API
 * calls to any foamd (the connect field), images from data: and blob: URLs (snapshots are
 * fetched with the token, then shown from a blob; exports go through both). */
static const char page_csp[] = "default-src 'none'; script-src 'self'; style-src 'self'; "
                               "img-src 'self' data: blob:; connect-src *; "
                               "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

static enum MHD_Result serve(http_req *r, const ui_asset *a, const char *cache, bool page)
{
    const char *inm = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "If-None-Match");
    bool fresh = inm && strcmp(inm, a->etag) == 0;
    struct MHD_Response *resp = MHD_create_response_from_buffer(
        fresh ? 0 : a->len, fresh ? NULL : (void *)a->data, MHD_RESPMEM_PERSISTENT);
    if (!resp) return MHD_NO;
    MHD_add_response_header(resp, "Content-Type", a->ctype);
    MHD_add_response_header(resp, "Cache-Control", cache);
    MHD_add_response_header(resp, "ETag", a->etag);
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    if (page) {
        MHD_add_response_header(resp, "Content-Security-Policy", page_csp);
        MHD_add_response_header(resp, "Referrer-Policy", "no-referrer");
    }
    return http_queue(r, fresh ? 304 : 200, resp);
}

enum MHD_Result h_ui_page(http_req *r)
{
    return serve(r, &ui_assets[0], "no-cache", true);
}

enum MHD_Result h_ui_asset(http_req *r)
{
    for (size_t i = 1; i < ui_nassets; i++)
        if (strcmp(ui_assets[i].name, r->args[0]) == 0)
            return serve(r, &ui_assets[i], "public, max-age=31536000, immutable", false);
    return http_problem(r, 404, "unknown-asset",
                        "no dashboard asset '%s' (the page names its assets)", r->args[0]);
}
