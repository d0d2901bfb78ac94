/* libFuzzer target: the flight library's strapdown front end (gis_strapdown.h) under
 * arbitrary inputs.
 *
 * The bytes become a configuration (alignment window, heading source, levelling time
 * constant; a start at a fuzzed attitude or by alignment) and a sequence of increments and
 * navigation solutions whose fields are drawn from typical values, extremes, NaN, ±Inf and
 * denormals, with random time steps. After every call the invariants are checked:
 *   - a known status is returned;
 *   - after a refusal the front end is bitwise unchanged;
 *   - an output given (ready) has a finite specific force and rate, and the attitude is a
 *     unit quaternion (to 1e-6) that turns the lever arm into a finite vector of its
 *     length (to 1e-5 of it), whose up component gis_strapdown_lever_up gives;
 *   - the heading aid, given that output with a fuzzed GNSS velocity, returns a known
 *     status, leaves the front end bitwise unchanged when it refuses, and otherwise keeps
 *     the attitude a unit quaternion and gives a finite correction of at most 1 rad.
 * A violated invariant aborts, which libFuzzer reports as a crash. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_bytes.h"
#include "gis/gis_strapdown.h"

static void check_output(const gis_strapdown *fe, const gis_input *in)
{
    static const gis_real lever[3] = {0.5, 0.0, -1.5};
    gis_real q[4];
    gis_real up = 0.0;
    gis_real lp[3];
    double n = 0.0;
    int i;
    for (i = 0; i < 3; ++i) {
        if (!isfinite(in->f[i]) || !isfinite(in->w[i])) {
            abort();
        }
    }
    if (gis_strapdown_attitude(fe, q) != GIS_OK) {
        abort(); /* an output comes only from an aligned front end */
    }
    for (i = 0; i < 4; ++i) {
        n += (double)q[i] * (double)q[i];
    }
    if (!(fabs(n - 1.0) < 1e-6)) {
        abort();
    }
    if (gis_strapdown_lever(fe, lever, lp) != GIS_OK ||
        gis_strapdown_lever_up(fe, lever, &up) != GIS_OK || !isfinite(up) || up != lp[2]) {
        abort();
    }
    n = 0.0;
    for (i = 0; i < 3; ++i) {
        if (!isfinite(lp[i])) {
            abort();
        }
        n += (double)lp[i] * (double)lp[i];
    }
    if (!(fabs(sqrt(n) - sqrt(2.5)) < 1e-5 * sqrt(2.5))) {
        abort(); /* a rotation keeps the lever arm's length, sqrt(0.25 + 2.25) m */
    }
}

/* The heading aid on the output just given, its GNSS drawn from the bytes. */
static void check_aid(gis_strapdown *fe, gis_input *in, bytes *b, unsigned mode)
{
    static gis_strapdown before;
    gis_real eps = 0.0;
    gis_status st;
    in->has_gnss = (mode & 4) != 0;
    in->has_vh = (mode & 8) != 0;
    in->vh[0] = pick(b, 55.0);
    in->vh[1] = pick(b, -20.0);
    in->r = pick(b, 6.38e6);
    in->lat = pick(b, 1.1);
    in->rdot = pick(b, 0.5);
    memcpy(&before, fe, sizeof *fe);
    st = gis_strapdown_heading_aid(fe, in, &eps);
    if ((int)st < (int)GIS_OK || (int)st > (int)GIS_ERR_NUMERIC) {
        abort();
    }
    if (st != GIS_OK) {
        if (memcmp(&before, fe, sizeof *fe) != 0) {
            abort(); /* a refused epoch changed the front end */
        }
        return;
    }
    if (!isfinite(eps) || fabs(eps) > 1.0) {
        abort();
    }
    check_output(fe, in);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static gis_strapdown fe;
    static gis_strapdown before;
    bytes b;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    unsigned setup;
    int64_t sec = 1418601600;
    double frac = 0.0;
    int epochs = 0;
    b.p = data;
    b.n = size;
    setup = take(&b);
    cfg.align_s = setup & 1 ? pick(&b, 0.5) : 0.3;
    cfg.heading = setup & 2 ? GIS_SD_HEADING_GYROCOMPASS : GIS_SD_HEADING_GIVEN;
    cfg.level_tau_s = setup & 4 ? pick(&b, 300.0) : 300.0;
    if (gis_strapdown_init(&fe, &cfg) != GIS_OK) {
        return 0; /* a refused configuration: nothing to run */
    }
    if (setup & 8) {
        gis_real q[4];
        int i;
        for (i = 0; i < 4; ++i) {
            q[i] = pick(&b, 0.5);
        }
        memcpy(&before, &fe, sizeof fe);
        if (gis_strapdown_set_attitude(&fe, q) != GIS_OK &&
            memcmp(&before, &fe, sizeof fe) != 0) {
            abort();
        }
    }
    memset(&nav, 0, sizeof nav);
    while (b.n > 0 && epochs < 4000) {
        gis_imu_increment inc;
        gis_input in;
        gis_status st;
        int ready = -1;
        int i;
        const unsigned mode = take(&b);
        const double dt = mode & 0x80 ? pick(&b, 0.01) : 0.01;
        const double t = frac + (isfinite(dt) && fabs(dt) < 1e6 ? dt : 0.01);
        sec += (int64_t)floor(t);
        frac = t - floor(t);
        inc.t.sec = sec;
        inc.t.frac = mode & 0x40 ? pick(&b, frac) : frac;
        for (i = 0; i < 3; ++i) {
            inc.dtheta[i] = pick(&b, i == 2 ? 1e-5 : 1e-4);
            inc.dv[i] = pick(&b, i == 2 ? -0.098 : 0.002);
        }
        if (mode & 1 || epochs == 0) {
            nav.p[0] = pick(&b, 400.0);
            nav.p[1] = pick(&b, -50.0);
            nav.p[2] = pick(&b, 0.5);
            nav.q[0] = mode & 2 ? pick(&b, 1.0) : 0.0;
            nav.q[1] = mode & 2 ? pick(&b, -1.0) : 0.0;
            nav.r = pick(&b, 6.38e6);
            nav.lat = pick(&b, 1.1);
            nav.heading = pick(&b, 3.5);
            nav.has_tilt = (mode & 2) != 0;
        }
        memcpy(&before, &fe, sizeof fe);
        st = gis_strapdown_step(&fe, &inc, &nav, &in, &ready);
        if ((int)st < (int)GIS_OK || (int)st > (int)GIS_ERR_NUMERIC || ready < 0 || ready > 1) {
            abort();
        }
        if (st != GIS_OK) {
            if (ready != 0 || memcmp(&before, &fe, sizeof fe) != 0) {
                abort(); /* a refused sample changed the front end */
            }
        } else if (ready) {
            check_output(&fe, &in);
            check_aid(&fe, &in, &b, mode);
        }
        ++epochs;
    }
    return 0;
}
