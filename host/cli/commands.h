/* Sub-commands of build/gis (docs/design.md §8). Each returns the process exit status. */
#ifndef GIS_HOST_COMMANDS_H
#define GIS_HOST_COMMANDS_H

int cmd_run(int argc, char **argv);
int cmd_sim(int argc, char **argv);
int cmd_post(int argc, char **argv);

/* "gis VERSION, double precision, N states": the version is `git describe` at build time
 * (GIS_VERSION from the Makefile), the rest from the library build. For --version and
 * for every output header. */
const char *gis_build_description(void);

#endif
