/* ui_assets.h -- the dashboard's files as the build embeds them (ui/embed.cmake writes the
 * table into the build directory's ui_assets.c; h_ui.c serves it). */
#ifndef FOAMD_UI_ASSETS_H
#define FOAMD_UI_ASSETS_H

#include <stddef.h>

typedef struct ui_asset {
    const char *name;  /* "index.html", or the hashed name "app.0123456789ab.js" */
    const char *ctype; /* Content-Type */
    const char *etag;  /* quoted content hash */
    const unsigned char *data;
    size_t len;
} ui_asset;

extern const ui_asset ui_assets[]; /* index.html first */
extern const size_t ui_nassets;

#endif
