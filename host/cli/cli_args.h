/* The command line of every gis command: one parser over a table of the command's
 * options, so that each command states its options and their values once and all share
 * the same refusals: an unknown option, a missing or malformed value, a second positional
 * argument — each with exit status 2, a message that names the option and the command's
 * usage. */
#ifndef GIS_HOST_CLI_ARGS_H
#define GIS_HOST_CLI_ARGS_H

#include <stddef.h>

typedef enum {
    CLI_FLAG,   /* no value: *(int *)dest = 1 */
    CLI_TEXT,   /* any text: *(const char **)dest */
    CLI_CHOICE, /* one of choices ("a|b|c"): *(int *)dest = its index */
    CLI_REAL,   /* a finite number > 0: *(double *)dest */
    CLI_LONG,   /* a whole number in [lo, hi]: *(long *)dest */
    CLI_COUNT   /* a whole number >= 0, up to 2^64 − 1: *(unsigned long long *)dest */
} cli_kind;

typedef struct {
    const char *name;    /* "-o", "--seed" */
    cli_kind kind;
    void *dest;          /* where the value goes (type by kind) */
    const char *choices; /* CLI_CHOICE: the accepted values, '|'-separated */
    long lo, hi;         /* CLI_LONG: the accepted range */
    const char *what;    /* the value in words for the refusal: "a period in seconds" */
    int *given;          /* if not NULL: set to 1 when the option appears */
} cli_option;

/* Parse argv (the command's arguments, without its name) against opts. The one
 * positional argument goes to *positional (NULL if none). Returns −1 to go on, 0 after
 * -h/--help (usage printed), 2 on a refusal (message on stderr as "gis CMD: ...", then the
 * usage). */
int cli_parse(const char *cmd, void (*usage)(void), const cli_option *opts, size_t n_opts,
              int argc, char **argv, const char **positional);

#endif
