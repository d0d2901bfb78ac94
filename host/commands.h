/* Sub-commands of build/gis (docs/design.md §8). Each returns the process exit status. */
#ifndef GIS_HOST_COMMANDS_H
#define GIS_HOST_COMMANDS_H

int cmd_run(int argc, char **argv);
int cmd_sim(int argc, char **argv);
int cmd_post(int argc, char **argv);

#endif
