#include "tfixture.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int header(tfx_csv *c)
{
    char *p = c->line;
    c->ncol = 0;
    while (c->ncol < TFX_MAX_COLS) {
        char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strcspn(p, "\r\n");
        if (len >= sizeof c->names[0]) {
            return -1;
        }
        memcpy(c->names[c->ncol], p, len);
        c->names[c->ncol][len] = '\0';
        c->ncol += 1;
        if (!comma) {
            return 0;
        }
        p = comma + 1;
    }
    return -1;
}

int tfx_open(tfx_csv *c, const char *path)
{
    memset(c, 0, sizeof *c);
    c->fp = fopen(path, "r");
    if (!c->fp) {
        return -1;
    }
    while (fgets(c->line, sizeof c->line, c->fp)) {
        if (c->line[0] == '#') {
            if (strncmp(c->line, "# scheme=", 9) == 0) {
                size_t len = strcspn(c->line + 9, "\r\n");
                if (len < sizeof c->scheme) {
                    memcpy(c->scheme, c->line + 9, len);
                    c->scheme[len] = '\0';
                }
            }
            continue;
        }
        return header(c);
    }
    return -1;
}

int tfx_next(tfx_csv *c)
{
    char *p;
    int i;
    if (!fgets(c->line, sizeof c->line, c->fp)) {
        return 0;
    }
    p = c->line;
    for (i = 0; i < c->ncol; ++i) {
        char *end;
        if (*p == ',' || *p == '\n' || *p == '\0') {
            c->v[i] = NAN; /* empty field */
            end = p;
        } else {
            c->v[i] = strtod(p, &end);
            if (end == p) {
                return -1;
            }
        }
        p = end;
        if (i + 1 < c->ncol) {
            if (*p != ',') {
                return -1;
            }
            ++p;
        }
    }
    return 1;
}

int tfx_col(const tfx_csv *c, const char *name)
{
    int i;
    for (i = 0; i < c->ncol; ++i) {
        if (strcmp(c->names[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

void tfx_close(tfx_csv *c)
{
    if (c->fp) {
        fclose(c->fp);
        c->fp = NULL;
    }
}
