/* libFuzzer targets for everything that reads a user's file: built once per target with
 * -DFUZZ_TARGET=...:
 *   FUZZ_STREAM  gis run on a gis-stream/1 file (the reader, the row policy, the filter);
 *   FUZZ_GNSS    the RTKLIB .pos / gis-gnss/1 reader;
 *   FUZZ_INI     the filter configuration and the scenario parsers.
 * The bytes are written to a file (the readers take paths); nothing may crash, leak or
 * touch undefined behaviour (ASan, UBSan), whatever the file holds. */
#define _POSIX_C_SOURCE 200809L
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

static const char *as_file(const uint8_t *data, size_t size, const char *name)
{
    static char path[128];
    FILE *fp;
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/gis-fuzz-XXXXXX");
        if (!mkdtemp(dir)) {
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
        if (gnss_load(as_file(data, size, "gnss.pos"), NULL, &sol, err, sizeof err) == 0) {
            gnss_free(&sol);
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
        (void)filter_config_load(path, &cfg, &tune, err, sizeof err);
        scenario_default(&scn);
        (void)scenario_load(path, &scn, err, sizeof err);
    }
#else
#error "define FUZZ_STREAM, FUZZ_GNSS or FUZZ_INI"
#endif
    return 0;
}
