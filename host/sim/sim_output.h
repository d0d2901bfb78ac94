/* The files of gis sim in DIR: stream.csv (gis-stream/1), truth.csv (gis-truth/1),
 * masses.csv, and the same line as a logger and a receiver deliver it, imu.csv and
 * gnss.pos (sim_solution.h): their headers with every unit, their rows, and the commit
 * that makes them appear only when all are complete. */
#ifndef GIS_HOST_SIM_OUTPUT_H
#define GIS_HOST_SIM_OUTPUT_H

#include <stddef.h>

#include "out_file.h"
#include "scenario.h"
#include "truth_sim.h"

#define SIM_N_OUT 8 /* stream, truth, masses, imu, gnss.pos; with [strapdown] imu_body
                       and imu_ref (strapdown_sim.h), and gnss_imu.pos (gnss.pos is then the
                       antenna's, gnss_imu.pos the same fixes at the IMU: sim_solution.h) */
#define SIM_N_PLATFORM 5

typedef struct {
    char path[SIM_N_OUT][4200];
    out_file of[SIM_N_OUT];
    int n_out;  /* outputs of this scenario */
    int opened; /* outputs open, of[0..opened) */
} sim_output;

/* Create dir if needed and open the outputs (temporaries until the commit): five, and the
 * two strapdown logs and gnss_imu.pos when strapdown. 0, or −1 with the message in err. */
int sim_output_open(sim_output *o, const char *dir, int strapdown, char *err, size_t errlen);

/* The headers (units, the scenario and its seed), the masses of ts and the whole GNSS
 * solution file; *n_fixes gets the count of its fixes. 0, or −1 with the message in err. */
int sim_output_headers(sim_output *o, const scenario *scn, const char *scn_path, int noise,
                       const truth_sim *ts, long *n_fixes, char *err, size_t errlen);

/* One IMU epoch at t (s): the stream row (truth plus the accelerometer and gyro errors ea,
 * eg, and the GNSS values gnss when have), the IMU log's row and the truth row. */
void sim_output_epoch(sim_output *o, const scenario *scn, double t, const truth_epoch *te,
                      const double ea[3], const double eg[3], const double gnss[3], int have);

/* The strapdown logs' epoch at t (s): the body log's row (increments over the interval
 * ending at t, or with output=rates the rates at t: rad, m/s or rad/s, m/s², body axes frd,
 * turned to flu when the scenario says) and the reference platform's (ENU F and ω: the
 * truth plus the same sensor errors rotated with the true attitude, ef and ew). */
void sim_output_strapdown(sim_output *o, const scenario *scn, double t, const double body[6],
                          const truth_epoch *te, const double ef[3], const double ew[3]);

/* Every output renamed into place, or none left behind. 0, or −1 with the message. */
int sim_output_commit(sim_output *o, char *err, size_t errlen);

/* Remove what is still open (safe after a commit). */
void sim_output_abort(sim_output *o);

#endif
