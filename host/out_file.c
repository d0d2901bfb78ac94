#define _POSIX_C_SOURCE 200809L
#include "out_file.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int out_open(out_file *of, const char *path, char *err, size_t errlen)
{
    int fd;
    memset(of, 0, sizeof(*of));
    if (strlen(path) >= sizeof of->final_path) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    strcpy(of->final_path, path);
    snprintf(of->tmp_path, sizeof of->tmp_path, "%s.tmp.XXXXXX", path);
    fd = mkstemp(of->tmp_path);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create temporary output: %s", path, strerror(errno));
        return -1;
    }
    of->fp = fdopen(fd, "w");
    if (!of->fp) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        close(fd);
        unlink(of->tmp_path);
        return -1;
    }
    setvbuf(of->fp, NULL, _IOFBF, 1 << 20);
    return 0;
}

int out_commit(out_file *of, char *err, size_t errlen)
{
    int bad = ferror(of->fp) != 0;
    if (fflush(of->fp) != 0) {
        bad = 1;
    }
    if (fsync(fileno(of->fp)) != 0 && errno != EINVAL) {
        bad = 1;
    }
    if (fclose(of->fp) != 0) {
        bad = 1;
    }
    of->fp = NULL;
    if (bad) {
        snprintf(err, errlen, "%s: write failed: %s", of->final_path, strerror(errno));
        unlink(of->tmp_path);
        return -1;
    }
    if (rename(of->tmp_path, of->final_path) != 0) {
        snprintf(err, errlen, "%s: cannot rename temporary output: %s", of->final_path,
                 strerror(errno));
        unlink(of->tmp_path);
        return -1;
    }
    return 0;
}

void out_abort(out_file *of)
{
    if (of->fp) {
        fclose(of->fp);
        of->fp = NULL;
    }
    if (of->tmp_path[0]) {
        unlink(of->tmp_path);
    }
}

int out_format_real(char *buf, double v)
{
    /* A fixed 13-significant-digit scientific format by integer arithmetic: printf's %e
     * costs several times more and gis run writes tens of millions of numbers. */
    static const double pow10_pos[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9,
                                       1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16};
    char digits[24];
    char *p = buf;
    double a;
    int e;
    long long m;
    int i;
    if (isnan(v)) {
        strcpy(buf, "nan");
        return 3;
    }
    if (isinf(v)) {
        strcpy(buf, v > 0 ? "inf" : "-inf");
        return v > 0 ? 3 : 4;
    }
    if (v == 0.0) {
        strcpy(buf, "0");
        return 1;
    }
    if (v < 0) {
        *p++ = '-';
        a = -v;
    } else {
        a = v;
    }
    e = (int)floor(log10(a));
    {
        const int k = 12 - e; /* scale so that m has 13 digits */
        double scaled;
        if (k >= 0 && k <= 16) {
            scaled = a * pow10_pos[k];
        } else if (k < 0 && -k <= 16) {
            scaled = a / pow10_pos[-k];
        } else {
            scaled = a * pow(10.0, (double)k);
        }
        m = llround(scaled);
    }
    if (m >= 10000000000000LL) {
        m = llround((double)m / 10.0);
        e += 1;
    } else if (m < 1000000000000LL) {
        m *= 10;
        e -= 1;
    }
    for (i = 12; i >= 0; --i) {
        digits[i] = (char)('0' + (int)(m % 10));
        m /= 10;
    }
    *p++ = digits[0];
    *p++ = '.';
    for (i = 1; i <= 12; ++i) {
        *p++ = digits[i];
    }
    *p++ = 'e';
    if (e < 0) {
        *p++ = '-';
        e = -e;
    } else {
        *p++ = '+';
    }
    if (e >= 100) {
        *p++ = (char)('0' + e / 100);
    }
    *p++ = (char)('0' + (e / 10) % 10);
    *p++ = (char)('0' + e % 10);
    *p = '\0';
    return (int)(p - buf);
}
