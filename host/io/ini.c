#define _POSIX_C_SOURCE 200809L
#include "ini.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "text.h"

int ini_to_double(const char *text, double *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        return -1;
    }
    *out = v;
    return 0;
}

int ini_parse(const char *path, ini_handler handler, void *user, char *err, size_t errlen)
{
    FILE *fp = fopen(path, "r");
    char line[1024];
    char section[128] = "";
    long lineno = 0;
    if (!fp) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    while (fgets(line, sizeof line, fp)) {
        char *s;
        char *eq;
        const char *msg;
        ++lineno;
        if (strchr(line, '\n') == NULL && !feof(fp)) {
            snprintf(err, errlen, "%s:%ld: line longer than %zu characters", path, lineno,
                     sizeof line - 2);
            fclose(fp);
            return -1;
        }
        s = text_trim(line, NULL);
        if (*s == '\0' || *s == '#' || *s == ';') {
            continue;
        }
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (!close || close[1] != '\0') {
                snprintf(err, errlen, "%s:%ld: malformed section header '%s'", path, lineno, s);
                fclose(fp);
                return -1;
            }
            *close = '\0';
            snprintf(section, sizeof section, "%s", text_trim(s + 1, NULL));
            continue;
        }
        eq = strchr(s, '=');
        if (!eq) {
            snprintf(err, errlen, "%s:%ld: expected 'key = value', got '%s'", path, lineno, s);
            fclose(fp);
            return -1;
        }
        *eq = '\0';
        {
            char *key = text_trim(s, NULL);
            char *value = eq + 1;
            char *hash = strpbrk(value, "#;");
            if (hash) {
                *hash = '\0'; /* inline comment */
            }
            value = text_trim(value, NULL);
            if (*key == '\0') {
                snprintf(err, errlen, "%s:%ld: empty key", path, lineno);
                fclose(fp);
                return -1;
            }
            msg = handler(user, section, key, value);
            if (msg) {
                snprintf(err, errlen, "%s:%ld: [%s] %s: %s", path, lineno, section, key, msg);
                fclose(fp);
                return -1;
            }
        }
    }
    fclose(fp);
    return 0;
}
