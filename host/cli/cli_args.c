#include "cli_args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHOICE_MAX 128

static const cli_option *find(const cli_option *opts, size_t n, const char *name)
{
    size_t k;
    for (k = 0; k < n; ++k) {
        if (strcmp(opts[k].name, name) == 0) {
            return &opts[k];
        }
    }
    return NULL;
}

/* The index of v among "a|b|c", or −1. */
static int choice_index(const char *choices, const char *v)
{
    const char *p = choices;
    const size_t len = strlen(v);
    int idx = 0;
    for (;;) {
        const char *bar = strchr(p, '|');
        const size_t n = bar ? (size_t)(bar - p) : strlen(p);
        if (n == len && strncmp(p, v, n) == 0) {
            return idx;
        }
        if (!bar) {
            return -1;
        }
        p = bar + 1;
        ++idx;
    }
}

/* Store the value v of option o: 0, or −1 with the reason printed. */
static int store(const char *cmd, const cli_option *o, const char *v)
{
    char *end = NULL;
    errno = 0;
    switch (o->kind) {
    case CLI_TEXT:
        *(const char **)o->dest = v;
        return 0;
    case CLI_CHOICE: {
        const int idx = choice_index(o->choices, v);
        if (idx < 0) {
            char list[CHOICE_MAX];
            size_t i;
            size_t n = 0;
            for (i = 0; o->choices[i] != '\0' && n + 3 < sizeof list; ++i) {
                if (o->choices[i] == '|') {
                    list[n++] = ',';
                    list[n++] = ' ';
                } else {
                    list[n++] = o->choices[i];
                }
            }
            list[n] = '\0';
            fprintf(stderr, "gis %s: %s takes one of %s, not '%s'\n", cmd, o->name, list, v);
            return -1;
        }
        *(int *)o->dest = idx;
        return 0;
    }
    case CLI_REAL: {
        const double x = strtod(v, &end);
        if (end == v || *end != '\0' || !isfinite(x) || !(x > 0.0)) {
            fprintf(stderr, "gis %s: %s takes %s, a number > 0, not '%s'\n", cmd, o->name, o->what, v);
            return -1;
        }
        *(double *)o->dest = x;
        return 0;
    }
    case CLI_LONG: {
        const long x = strtol(v, &end, 10);
        if (end == v || *end != '\0' || errno != 0 || x < o->lo || x > o->hi) {
            fprintf(stderr, "gis %s: %s takes %s, a whole number in %ld..%ld, not '%s'\n", cmd,
                    o->name, o->what, o->lo, o->hi, v);
            return -1;
        }
        *(long *)o->dest = x;
        return 0;
    }
    case CLI_COUNT: {
        const unsigned long long x = strtoull(v, &end, 10);
        if (end == v || *end != '\0' || errno != 0 || v[0] == '-' || v[0] == '+') {
            fprintf(stderr, "gis %s: %s takes %s, a whole number >= 0, not '%s'\n", cmd, o->name,
                    o->what, v);
            return -1;
        }
        *(unsigned long long *)o->dest = x;
        return 0;
    }
    case CLI_FLAG:
    default:
        *(int *)o->dest = 1;
        return 0;
    }
}

int cli_parse(const char *cmd, void (*usage)(void), const cli_option *opts, size_t n_opts,
              int argc, char **argv, const char **positional)
{
    int i;
    *positional = NULL;
    for (i = 0; i < argc; ++i) {
        const char *a = argv[i];
        const cli_option *o;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage();
            return 0;
        }
        if (a[0] != '-' || a[1] == '\0') {
            if (*positional) {
                fprintf(stderr, "gis %s: unexpected argument '%s'\n", cmd, a);
                usage();
                return 2;
            }
            *positional = a;
            continue;
        }
        o = find(opts, n_opts, a);
        if (!o) {
            fprintf(stderr, "gis %s: unknown option '%s'\n", cmd, a);
            usage();
            return 2;
        }
        if (o->kind != CLI_FLAG && i + 1 >= argc) {
            fprintf(stderr, "gis %s: %s needs a value\n", cmd, a);
            usage();
            return 2;
        }
        if (store(cmd, o, o->kind == CLI_FLAG ? "" : argv[++i]) != 0) {
            usage();
            return 2;
        }
        if (o->given) {
            *o->given = 1;
        }
    }
    return -1;
}
