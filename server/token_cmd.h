/* token_cmd.h -- `foamd token ...`: adding, listing, revoking and converting the tokens of
 * the token file. */
#ifndef FOAMD_TOKEN_CMD_H
#define FOAMD_TOKEN_CMD_H

/* Run the command argv[0..argc) ("token", verb, [user]) on the token file path ("" if none
 * is configured). Returns the process exit status (0 done, 1 failed, 2 usage); messages on
 * stderr, a new token alone on stdout. */
int token_command(const char *path, int argc, char **argv);

#endif
