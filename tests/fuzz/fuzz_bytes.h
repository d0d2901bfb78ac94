/* The fuzz targets' reading of libFuzzer's bytes: one byte at a time, and values near a
 * typical one or special ones (NaN, ±Inf, denormals, extremes, raw bit patterns). */
#ifndef FUZZ_BYTES_H
#define FUZZ_BYTES_H

#include <math.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    const uint8_t *p;
    size_t n;
} bytes;

static inline unsigned take(bytes *b)
{
    unsigned v = 0;
    if (b->n > 0) {
        v = b->p[0];
        b->p += 1;
        b->n -= 1;
    }
    return v;
}

/* A value near typical (scale), or a special one, chosen by the next byte. */
static inline double pick(bytes *b, double typical)
{
    static const double special[] = {0.0, -0.0, 1e-310, -1e-310, 1e300, -1e300, 1e-30, 1.0};
    const unsigned k = take(b);
    if (k < 160) {
        return typical * (1.0 + ((double)(int)take(b) - 128.0) / 1280.0);
    }
    if (k < 170) {
        return NAN;
    }
    if (k < 180) {
        return k & 1 ? INFINITY : -INFINITY;
    }
    if (k < 200) {
        return special[k % (sizeof special / sizeof special[0])];
    }
    {
        double raw;
        uint8_t buf[8];
        size_t i;
        for (i = 0; i < 8; ++i) {
            buf[i] = (uint8_t)take(b);
        }
        memcpy(&raw, buf, sizeof raw);
        return raw;
    }
}

#endif
