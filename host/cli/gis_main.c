/* build/gis: the host harness around the flight library (docs/design.md §8). */
#include <stdio.h>
#include <string.h>

#include "commands.h"

static void usage(void)
{
    fprintf(stderr,
            "usage: gis COMMAND ...\n"
            "  gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]\n"
            "      truth by CVODE integration and simulated sensors: DIR/stream.csv, truth.csv\n"
            "      (also DIR/imu.csv and DIR/gnss.pos: an IMU log and an RTKLIB GNSS solution)\n"
            "  gis run STREAM.csv -o EST.csv [--config FILTER.ini] [--scheme dalembert-2d|radius-3d]\n"
            "  gis run IMU.csv --gnss SOLUTION.pos -o EST.csv [--config FILTER.ini]\n"
            "      causal estimate of the gravity anomaly through the flight library\n"
            "      (--smooth adds the fixed-interval RTS smoothed g3_rts, g3_rts_sigma)\n"
            "  gis post EST.csv -o FINAL.csv [--method NAME]\n"
            "      a posteriori processing: wavelet thresholds (phi = the paper), butterworth, rts\n"
            "See README.md for formats (gis-stream/1, gis-estimate/1) and units.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
        usage();
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("%s\n", gis_build_description());
        return 0;
    }
    if (strcmp(argv[1], "sim") == 0) {
        return cmd_sim(argc - 2, argv + 2);
    }
    if (strcmp(argv[1], "post") == 0) {
        return cmd_post(argc - 2, argv + 2);
    }
    if (strcmp(argv[1], "run") == 0) {
        return cmd_run(argc - 2, argv + 2);
    }
    fprintf(stderr, "gis: unknown command '%s'\n", argv[1]);
    usage();
    return 2;
}
