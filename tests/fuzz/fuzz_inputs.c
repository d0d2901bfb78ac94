/* libFuzzer targets for everything that reads a user's file: built once per target with
 * -DFUZZ_TARGET=...:
 *   FUZZ_STREAM  gis run on a gis-stream/1 file (the reader, the row policy, the filter);
 *   FUZZ_GNSS    the RTKLIB .pos / gis-gnss/1 reader (a load that succeeds must give
 *                finite positions in range and strictly increasing times), then gis run
 *                --gnss with that solution on a fixed 100 s IMU log of GPS week 2345
 *                (the seeds' week), through the fix feed and the span checks;
 *   FUZZ_INI     the filter configuration and the scenario parsers.
 * The bytes are written to a file (the readers take paths); nothing may crash, leak or
 * touch undefined behaviour (ASan, UBSan), whatever the file holds. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "filter_config.h"
#include "gnss_read.h"
#include "scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char dir[64];

/* The files the targets write into dir, removed with it when the fuzzer exits (a crash
 * aborts and leaves them: libFuzzer keeps the input that caused it elsewhere). */
static void remove_dir(void)
{
    static const char *const names[] = {"stream.csv", "gnss.pos", "imu.csv", "placeholder",
                                         "config.ini", "est.csv"};
    size_t k;
    for (k = 0; k < sizeof names / sizeof names[0]; ++k) {
        char path[128];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        (void)unlink(path);
    }
    (void)rmdir(dir);
}

static const char *as_file(const uint8_t *data, size_t size, const char *name)
{
    static char path[128];
    FILE *fp;
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/gis-fuzz-XXXXXX");
        if (!mkdtemp(dir) || atexit(remove_dir) != 0) {
            abort();
        }
    }
    snprintf(path, sizeof path, "%s/%s", dir, name);
    fp = fopen(path, "wb");
    if (!fp || fwrite(data, 1, size, fp) != size || fclose(fp) != 0) {
        abort();
    }
    return path;
}

#if defined(FUZZ_GNSS)
/* A level, static 100 s IMU log at 10 Hz in GPS week 2345 from 345600 s (the seeds' span),
 * written once. */
static const char *imu_log(void)
{
    static char path[128];
    if (!path[0]) {
        FILE *fp;
        int k;
        (void)as_file((const uint8_t *)"", 0, "placeholder");
        snprintf(path, sizeof path, "%s/imu.csv", dir);
        fp = fopen(path, "w");
        if (!fp) {
            abort();
        }
        fprintf(fp, "# format=gis-stream/1\n# time=gps-week-seconds week=2345\n"
                    "t,f1,f2,f3,w1,w2,w3\n");
        for (k = 0; k < 1000; ++k) {
            fprintf(fp, "%.1f,0,0,9.806,0,5.156e-05,5.156e-05\n", 345600.0 + 0.1 * k);
        }
        if (fclose(fp) != 0) {
            abort();
        }
    }
    return path;
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[1024];
#if defined(FUZZ_STREAM)
    {
        char out[128];
        char *argv[4];
        const char *in = as_file(data, size, "stream.csv");
        snprintf(out, sizeof out, "%s/est.csv", dir);
        argv[0] = (char *)in;
        argv[1] = (char *)"-o";
        argv[2] = out;
        argv[3] = NULL;
        (void)cmd_run(3, argv);
        unlink(out);
    }
#elif defined(FUZZ_GNSS)
    {
        gnss_solution sol;
        const char *imu = imu_log();
        const char *path = as_file(data, size, "gnss.pos");
        if (gnss_load(path, NULL, &sol, err, sizeof err) == 0) {
            size_t k;
            char out[128];
            char *argv[6];
            for (k = 0; k < sol.n; ++k) {
                const gnss_fix *f = &sol.fix[k];
                if (!isfinite(f->lat) || !isfinite(f->lon) || !isfinite(f->h) ||
                    fabs(f->lat) > 1.5707963268 || !(f->frac >= 0.0 && f->frac < 1.0) ||
                    f->q < GNSS_Q_FIX || f->q > GNSS_Q_PPP || (!isnan(f->sdu) && !(f->sdu > 0.0))) {
                    abort(); /* a loaded fix out of range */
                }
                if (k > 0 && !((double)(f->sec - sol.fix[k - 1].sec) + (f->frac - sol.fix[k - 1].frac) > 0.0)) {
                    abort(); /* fix times must increase */
                }
            }
            gnss_free(&sol);
            snprintf(out, sizeof out, "%s/est.csv", dir);
            argv[0] = (char *)imu;
            argv[1] = (char *)"--gnss";
            argv[2] = (char *)path;
            argv[3] = (char *)"-o";
            argv[4] = out;
            argv[5] = NULL;
            (void)cmd_run(5, argv);
            unlink(out);
        }
    }
#elif defined(FUZZ_INI)
    {
        gis_config cfg;
        filter_tuning tune;
        scenario scn;
        const char *path = as_file(data, size, "config.ini");
        gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
        tune.key = FILTER_TUNE_NONE;
        tune.has_lever_arm = 0;
        tune.heading_aid_s = NAN;
        imu_datasheet_clear(&tune.sheet);
        (void)filter_config_load(path, &cfg, &tune, err, sizeof err);
        scenario_default(&scn);
        (void)scenario_load(path, &scn, err, sizeof err);
    }
#else
#error "define FUZZ_STREAM, FUZZ_GNSS or FUZZ_INI"
#endif
    return 0;
}
