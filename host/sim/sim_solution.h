/* The GNSS solution of a simulated line, as a receiver's post-processing writes it: an
 * RTKLIB .pos file of geodetic latitude, longitude and ellipsoidal height in GPST with the
 * errors of scenario section [solution] (white, Gauss–Markov and random walk on h, north
 * and east; float intervals; height jumps; the [gnss] gaps). gis sim writes it beside
 * imu.csv, the IMU log in the chosen GPS time base (docs/design.md §7a). */
#ifndef GIS_HOST_SIM_SOLUTION_H
#define GIS_HOST_SIM_SOLUTION_H

#include <stdio.h>

#include "scenario.h"

/* Whole GPS seconds (in the IMU file's time base: week seconds or GPS seconds) and the
 * fraction of the time that t = 0 of the simulation has there. */
void sim_solution_time_base(const scenario *scn, long long *sec, double *frac);

/* Write t (s since the simulation's start) in the IMU file's time base with every digit. */
int sim_solution_format_time(char *buf, size_t len, const scenario *scn, double t);

/* Integrate the truth at the fix times and write the solution to fp (.pos): the IMU's
 * position with the solution's errors, or, with fp_imu (a strapdown line), the antenna's at
 * the lever arm of [strapdown] turned with the true attitude (strapdown_attitude) to fp and
 * the IMU's, with the same errors, to fp_imu. Returns the number of fixes, -1 with a message
 * in err. */
long sim_solution_write(FILE *fp, FILE *fp_imu, const scenario *scn, int noise,
                        const char *scn_path, char *err, size_t errlen);

#endif
