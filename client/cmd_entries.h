/* cmd_entries.h -- the entry points of foamctl's commands, listed by the table in commands.c. Each
 * takes its name in argv[0] and returns a CMD_* status with its messages already printed. */
#ifndef FOAMCTL_CMD_ENTRIES_H
#define FOAMCTL_CMD_ENTRIES_H

#include "commands.h"

/* cmd_info.c: the server and its sessions */
int cmd_health(cmd_ctx *c, int argc, char **argv);
int cmd_presets(cmd_ctx *c, int argc, char **argv);
int cmd_list(cmd_ctx *c, int argc, char **argv);
/* cmd_session.c: a session's life */
int cmd_create(cmd_ctx *c, int argc, char **argv);
int cmd_step(cmd_ctx *c, int argc, char **argv);
int cmd_cancel(cmd_ctx *c, int argc, char **argv);
int cmd_delete(cmd_ctx *c, int argc, char **argv);
/* cmd_query.c: reading a session */
int cmd_show(cmd_ctx *c, int argc, char **argv);
int cmd_hist(cmd_ctx *c, int argc, char **argv);
int cmd_gel(cmd_ctx *c, int argc, char **argv);
int cmd_snapshot(cmd_ctx *c, int argc, char **argv);
/* cmd_run.c: the paper's experiment table */
int cmd_run(cmd_ctx *c, int argc, char **argv);

#endif
