/* Known-bad input of the static-analysis step of make test: gcc -fanalyzer must report the
 * use after free below. If it does not, the analyzer is missing or not working, and the
 * step's "no findings" over firmware/ and host/ would mean nothing. Never linked. */
#include <stdlib.h>

int analyzer_known_bad(int n)
{
    int *p = malloc(sizeof *p);
    int v;
    if (!p) {
        return 0;
    }
    *p = n;
    free(p);
    v = *p; /* use after free: -Wanalyzer-use-after-free */
    return v;
}
