/* cli.h -- what every foamctl command shares on its command line: option and number parsing,
 * session IDs, and the usage and error messages printed on stderr. */
#ifndef FOAMCTL_CLI_H
#define FOAMCTL_CLI_H

#include <stdint.h>

/* Print "foamctl CMD: message" and the help hint on stderr; returns CMD_EUSAGE. */
int cli_usage(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Print "foamctl: message" on stderr. */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* If argv[*i] is option name ("--name value" or "--name=value"), set *val, advance *i past
 * the value and return 1; -1 if the value is missing (message printed); 0 if not name. */
int cli_opt(const char *cmd, int argc, char **argv, int *i, const char *name, const char **val);
/* Parse a nonnegative integer (also written like 1e6); 0 on success, -1 otherwise. */
int cli_parse_u64(const char *s, uint64_t *out);
/* Parse a finite real; 0 on success, -1 otherwise (*out unchanged). */
int cli_parse_real(const char *s, double *out);

/* CMD_OK if id is a usable session ID, else CMD_EUSAGE (printed). */
int cli_need_id(const char *cmd, const char *id);
/* Reject an option or argument a command doesn't know: prints why, returns CMD_EUSAGE. */
int cli_unknown(const char *cmd, const char *arg);
/* Parse "COMMAND ID" (no options); *id on success. Returns CMD_OK or CMD_EUSAGE (printed). */
int cli_one_id(int argc, char **argv, const char **id);

#endif
