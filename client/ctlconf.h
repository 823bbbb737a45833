/* ctlconf.h -- foamctl's configuration file (~/.config/foamctl/config): server, token, CA. */
#ifndef FOAMCTL_CTLCONF_H
#define FOAMCTL_CTLCONF_H

#include <stddef.h>

typedef struct ctl_conf {
    char server[1024]; /* "" when not set */
    char token[1024];
    char cacert[4096];
} ctl_conf;

/* Read the file if it exists (a missing file is empty). Returns 0, or -1 with a message in
 * err naming the file (and the line) for a bad line or a token others may read. */
int ctl_conf_read(ctl_conf *c, char *err, size_t errlen);

#endif
