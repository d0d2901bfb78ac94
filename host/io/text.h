/* Small text helpers of the readers (CSV, INI). */
#ifndef GIS_HOST_TEXT_H
#define GIS_HOST_TEXT_H

/* s without its leading blanks and tabs and its trailing blanks, tabs, CR and LF (the end
 * is cut in place); *end_out, if not NULL, gets the new end. */
char *text_trim(char *s, char **end_out);

#endif
