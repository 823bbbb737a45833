/* commands.c -- foamctl's table of commands with their usage and help texts; the commands
 * themselves are in cmd_*.c. */
#include "commands.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "cmd_entries.h"

/* ---- table ---- */

#define CMD_CREATE_OPTS                                                                            \
    "  MODEL, --model M      meanfield (default), network, kinetic (see 'foamctl presets')\n"      \
    "  PRESET, --preset P    initial foam, e.g. hex or custom (default: the first)\n"              \
    "  --cells N             number of initial cells (1e6 is accepted)\n"                          \
    "  --seed S              random seed\n"                                                        \
    "  --NAME VALUE          a model option, typed from the server's list: e.g.\n"                 \
    "                        --domain torus, --geometry (or --no-geometry),\n"                     \
    "                        --histogram 5:10,6:80, --equations gel\n"                             \
    "  --set NAME=JSON       send an option verbatim (JSON value, else a string)\n"                \
    "  --set NAME=@FILE      send the JSON document in FILE (e.g. a foam to import)\n"

/* cmd_ensemble.c: ensembles and a session's series */
int cmd_ensemble(cmd_ctx *c, int argc, char **argv);
int cmd_series(cmd_ctx *c, int argc, char **argv);
/* cmd_figure.c: the paper's figures */
int cmd_figure(cmd_ctx *c, int argc, char **argv);
/* cmd_watch.c: live progress */
int cmd_watch(cmd_ctx *c, int argc, char **argv);

static const cmd_def cmd_defs[] = {
    {"health", "", "check that the server answers", "Prints the server's status and version.\n",
     cmd_health},
    {"presets", "[MODEL]", "list models, their presets and options",
     "Lists every model the server offers (or only MODEL) with its presets and options.\n",
     cmd_presets},
    {"create", "[MODEL [PRESET]] [OPTIONS]", "create a session",
     CMD_CREATE_OPTS "  -q, --quiet           print only the new session's ID\n", cmd_create},
    {"list", "", "list sessions", "Lists your sessions, one per line.\n", cmd_list},
    {"show", "ID", "show a session", "Prints the session's state, options and diagnostics.\n",
     cmd_show},
    {"step", "ID (K | --until-time T | --time DT) [--no-wait]", "advance a session",
     "  K                     perform K ruptures\n"
     "  --until-time T        step until the time t = ruptures/N reaches T\n"
     "  --time DT             step for a time span DT\n"
     "  --no-wait             start the step and return at once (poll with 'show')\n"
     "Long steps draw a progress bar on a terminal; Ctrl-C cancels the step (exit 130).\n"
     "With --json: the step's answer (with performed and stop), or for a step the server\n"
     "runs as an operation (202), the session as it was when the operation ended.\n",
     cmd_step},
    {"cancel", "ID", "cancel a running step", "Asks the server to stop the session's step.\n",
     cmd_cancel},
    {"hist", "ID", "print the n-gon histogram",
     "Prints count, fraction (count/cells) and count/N of every side number present.\n", cmd_hist},
    {"gel", "ID", "print the gel measures", "Prints gel fraction, max sides and total sides.\n",
     cmd_gel},
    {"snapshot", "ID -o FILE.svg", "save a picture of the foam",
     "  -o, --output FILE     write the SVG to FILE ('-' for stdout)\n"
     "Only sessions with geometry (e.g. network --geometry) have pictures.\n",
     cmd_snapshot},
    {"delete", "ID", "delete a session", "Deletes the session and frees its memory.\n", cmd_delete},
    {"run", "[MODEL [PRESET]] [OPTIONS] [--times LIST] [--csv] [--normalized]",
     "create a session, step it through times and tabulate it",
     "Prints one row per time: t, cells, gel fraction and the 3..8-gon fractions.\n" CMD_CREATE_OPTS
     "  --times LIST          times, e.g. 0,0.5,1 or 0,0.1,...,0.9 (the default)\n"
     "  --normalized          fractions p_n = count/cells (default: u_n = count/N,\n"
     "                        the sub-probabilities of the paper)\n"
     "  --csv                 comma-separated output\n"
     "  --keep                keep the session afterwards (default: delete it)\n"
     "  --session ID          tabulate an existing session instead of creating one\n"
     "With --json: {\"session\": ID, \"rows\": [{\"requested_time\", \"histogram\", \"gel\"}]}\n"
     "holding the server's histogram and gel answers.\n",
     cmd_run},
    {"ensemble", "MODEL PRESET --times LIST [--cells N] [--replicas R] [--seed S] [OPTIONS]",
     "run an ensemble and print mean +- standard error per time",
     "Runs R replicas on the server (Ctrl-C cancels) and prints, per time t, mean +- SE of\n"
     "cells, gel fraction and p_3..p_8 (p_3..p_K with --K), the SE rounded to two significant\n"
     "digits and the mean to the same place, in at most 120 columns when it fits (fractions\n"
     "then in percent). A progress line is drawn on stderr only when it is a terminal.\n"
     "  --times LIST          T1,T2,... or FROM:TO:EVERY (e.g. 0:0.9:0.01)\n"
     "  --cells N, --replicas R, --seed S, --K K   the spec's fields (K default 12)\n"
     "  --set NAME=JSON       a model option, sent verbatim (JSON value, else a string)\n"
     "  --paths               also every replica's values: one row per replica and time\n"
     "                        after the table (and in --json; not with --csv)\n"
     "  --csv                 the server's CSV (one row per time, mean and SE columns)\n"
     "  --keep                keep the ensemble on the server (default: delete it)\n",
     cmd_ensemble},
    {"series", "ID [--csv]", "print a session's recorded time series",
     "Prints the points recorded so far (start recording with \"record\" at create or\n"
     "POST /v1/sessions/ID/record): time, t, cells, gel fraction, p_3..p_K.\n"
     "  --csv                 the server's CSV\n",
     cmd_series},
    {"figure", "(NAME | --all) --out DIR [--cells N] [--replicas R] [--seed S]",
     "regenerate the paper's figures as SVG + CSV",
     "Creates what the figure needs on the server (ensembles, a session), writes DIR/NAME.svg\n"
     "and DIR/NAME.csv (the numbers it draws) and deletes what it created. NAME is one of\n"
     "  snapshots-voronoi, snapshots-hex   G(0), G(N/10), ..., G(8N/10) of one foam\n"
     "  fractions-voronoi, fractions-hex   u_n against t, network (solid) vs mean-field\n"
     "  topologies-voronoi, topologies-hex u_n and p_n over n at t = 0.06k, both models\n"
     "  gel                                gel fractions, both models, both starts\n"
     "  --all                 all seven (the four ensembles shared)\n"
     "  --cells N             cells of every foam created (default: the paper's 2500 for\n"
     "                        the snapshots, 30000 network, 100000 mean-field)\n"
     "  --replicas R          replicas per ensemble (default 50)\n"
     "  --seed S              base seed of every ensemble and session (default 1)\n"
     "Ensembles record t = 0..0.9 every 0.02 with sample paths. Prints the files written.\n",
     cmd_figure},
    {"watch", "ID", "follow a session's (or ensemble's) live progress until it ends",
     "Prints a line per progress event of the running (or next) step and per recorded series\n"
     "point, until the step ends or the session is deleted. For an ensemble (an ID starting\n"
     "with 'e'): a line per replica done (with the ETA), until the run ends. Ctrl-C stops\n"
     "watching (exit 130, the work goes on). With --json: one {\"event\", \"data\"} object\n"
     "per line.\n",
     cmd_watch},
    {NULL, NULL, NULL, NULL, NULL},
};

const cmd_def *cmd_table(void)
{
    return cmd_defs;
}

const cmd_def *cmd_find(const char *name)
{
    for (const cmd_def *d = cmd_defs; d->name; d++)
        if (strcmp(d->name, name) == 0) return d;
    return NULL;
}

void cmd_print_help(const cmd_def *cmd, FILE *f)
{
    fprintf(f, "Usage: foamctl [GLOBAL OPTIONS] %s%s%s\n%c%s.\n\n%s", cmd->name,
            *cmd->synopsis ? " " : "", cmd->synopsis, toupper((unsigned char)cmd->summary[0]),
            cmd->summary + 1, cmd->help);
    fprintf(f, "\nGlobal options: --server URL, --token T, --json (see 'foamctl help').\n");
}
