/* A small INI reader: [section] headers, key = value lines, '#' or ';' comments.
 * Each pair goes to a callback that returns NULL to accept it or a message; every error
 * names file:line (and the key). */
#ifndef GIS_HOST_INI_H
#define GIS_HOST_INI_H

#include <stddef.h>

typedef const char *(*ini_handler)(void *user, const char *section, const char *key,
                                   const char *value);

/* 0 on success, -1 with a message in err. */
int ini_parse(const char *path, ini_handler handler, void *user, char *err, size_t errlen);

/* Parse a whole string as a finite double: 0 ok, -1 otherwise. */
int ini_to_double(const char *text, double *out);

#endif
