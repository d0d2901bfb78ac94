/* The host's monotonic clock, for the timings and progress lines of the commands. */
#ifndef GIS_HOST_CLOCK_H
#define GIS_HOST_CLOCK_H

/* s since an arbitrary fixed origin (CLOCK_MONOTONIC). */
double clock_now_s(void);

#endif
