#include "text.h"

#include <string.h>

char *text_trim(char *s, char **end_out)
{
    char *end;
    while (*s == ' ' || *s == '\t') {
        ++s;
    }
    end = s + strlen(s);
    while (end > s && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r' || end[-1] == '\n')) {
        --end;
    }
    *end = '\0';
    if (end_out) {
        *end_out = end;
    }
    return s;
}
