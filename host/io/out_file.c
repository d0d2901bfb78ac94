#define _POSIX_C_SOURCE 200809L
#include "out_file.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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

int out_rewrite_begin(out_file *of, out_file *merged, const char *out_path, char *err,
                      size_t errlen)
{
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    if (fclose(of->fp) != 0) {
        of->fp = NULL;
        snprintf(err, errlen, "%.900s: write failed", of->tmp_path);
        return -1;
    }
    of->fp = fopen(of->tmp_path, "r");
    if (!of->fp) {
        snprintf(err, errlen, "%.900s: cannot reread the forward pass", of->tmp_path);
        return -1;
    }
    if (out_open(merged, out_path, err, errlen) != 0) {
        return -1;
    }
    while ((len = getline(&line, &cap, of->fp)) > 0) {
        fputs(line, merged->fp);
        if (line[0] != '#') {
            break; /* that was the column line */
        }
    }
    free(line);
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

int out_commit_with_header(out_file *of, const char *lines, char *err, size_t errlen)
{
    out_file copy;
    FILE *in;
    char buf[1 << 16];
    int in_header = 1;
    int at_line_start = 1;
    size_t got;
    if (fflush(of->fp) != 0 || ferror(of->fp) || !(in = fopen(of->tmp_path, "rb"))) {
        snprintf(err, errlen, "%s: write failed: %s", of->final_path, strerror(errno));
        out_abort(of);
        return -1;
    }
    if (out_open(&copy, of->final_path, err, errlen) != 0) {
        fclose(in);
        out_abort(of);
        return -1;
    }
    while ((got = fread(buf, 1, sizeof buf, in)) > 0) {
        size_t i = 0;
        while (in_header && i < got) { /* the header, line by line, up to its first non-# line */
            if (at_line_start && buf[i] != '#') {
                fputs(lines, copy.fp);
                in_header = 0;
                break;
            }
            at_line_start = buf[i] == '\n';
            fputc(buf[i], copy.fp);
            ++i;
        }
        if (i < got && fwrite(buf + i, 1, got - i, copy.fp) != got - i) {
            break;
        }
    }
    if (in_header) {
        fputs(lines, copy.fp); /* a file of header lines only */
    }
    if (ferror(in)) {
        snprintf(err, errlen, "%s: cannot read back the temporary output", of->final_path);
        fclose(in);
        out_abort(&copy);
        out_abort(of);
        return -1;
    }
    fclose(in);
    out_abort(of); /* the first temporary: its data are in the copy */
    return out_commit(&copy, err, errlen);
}

/* Powers of ten 1e-330 .. 1e330, filled on first use (host code). */
static double pow10_table[661];
static int pow10_ready;

static inline double pow10_of(int k)
{
    if (!pow10_ready) {
        int i;
        for (i = 0; i < 661; ++i) {
            pow10_table[i] = pow(10.0, (double)(i - 330));
        }
        pow10_ready = 1;
    }
    if (k < -330 || k > 330) {
        return pow(10.0, (double)k);
    }
    return pow10_table[k + 330];
}

int out_format_real(char *buf, double v)
{
    /* A fixed 13-significant-digit scientific format by integer arithmetic: printf's %e
     * costs several times more and gis run writes tens of millions of numbers. The decimal
     * exponent comes from the binary one (log10 2 ≈ 0.30103) and is corrected by one
     * comparison with a table of powers of ten. */
    char digits[24];
    char *p = buf;
    double a;
    int e;
    int be;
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
    {
        /* the binary exponent from the bits (frexp's, for normal numbers) */
        unsigned long long bits;
        memcpy(&bits, &a, sizeof bits);
        be = (int)((bits >> 52) & 0x7ffu) - 1022;
        if (be == -1022) {
            frexp(a, &be); /* subnormal */
        }
    }
    e = (int)floor((double)(be - 1) * 0.30102999566398120);
    if (a >= pow10_of(e + 1)) {
        e += 1;
    } else if (a < pow10_of(e)) {
        e -= 1;
    }
    {
        const int k = 12 - e; /* scale so that m has 13 digits */
        /* two steps below 1e-296, where 10^k itself would overflow */
        const double scaled = k > 300 ? (a * 1e300) * pow10_of(k - 300)
                                      : (k >= 0 ? a * pow10_of(k) : a / pow10_of(-k));
        /* scaled is positive and below 2^52, so scaled + 0.5 is exact and truncating it
         * is llround's half-away-from-zero */
        m = (long long)(scaled + 0.5);
    }
    if (m >= 10000000000000LL) {
        m = (long long)((double)m / 10.0 + 0.5);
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

int out_format_count(char *buf, unsigned long long v)
{
    char tmp[24];
    int n = 0;
    int i;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    for (i = 0; i < n; ++i) {
        buf[i] = tmp[n - 1 - i];
    }
    buf[n] = '\0';
    return n;
}

int out_format_time(char *buf, long long sec, double frac)
{
    char fr[24];
    size_t n;
    if (sec < 0) {
        return out_format_real(buf, (double)sec + frac); /* before the epoch: no digits to keep */
    }
    if (frac == 0.0) {
        return out_format_count(buf, (unsigned long long)sec);
    }
    if (frac >= 0x1p-11) {
        /* frac 2^64 is an integer below 2^64 (53 bits from 2^-11 up), so frac 10^12 is
         * formed exactly in 128 bits and rounded as printf's %.12f rounds: to nearest,
         * ties to even */
        __extension__ typedef unsigned __int128 u128;
        const unsigned long long x = (unsigned long long)(frac * 0x1p64);
        const u128 y = (u128)x * 1000000000000ULL;
        unsigned long long pico = (unsigned long long)(y >> 64);
        const unsigned long long rest = (unsigned long long)y;
        int k;
        int len;
        if (rest > (1ULL << 63) || (rest == (1ULL << 63) && (pico & 1u))) {
            pico += 1u;
        }
        if (pico == 1000000000000ULL) { /* the fraction rounded up to a whole second */
            return out_format_count(buf, (unsigned long long)sec + 1u);
        }
        len = out_format_count(buf, (unsigned long long)sec);
        if (pico == 0u) {
            return len;
        }
        buf[len++] = '.';
        for (k = 11; k >= 0; --k) {
            buf[len + k] = (char)('0' + (int)(pico % 10u));
            pico /= 10u;
        }
        len += 12;
        while (buf[len - 1] == '0') {
            --len;
        }
        buf[len] = '\0';
        return len;
    }
    snprintf(fr, sizeof fr, "%.12f", frac);
    n = strlen(fr);
    while (n > 2 && fr[n - 1] == '0') {
        fr[--n] = '\0';
    }
    if (fr[0] == '1') { /* the fraction rounded up to a whole second */
        return sprintf(buf, "%lld", sec + 1);
    }
    if (n == 2) { /* below 0.5e-12 s: no decimal left */
        return sprintf(buf, "%lld", sec);
    }
    return sprintf(buf, "%lld%s", sec, fr + 1);
}

int out_is_an_input(const char *out_path, const char *const *inputs, int n)
{
    struct stat so;
    int i;
    if (stat(out_path, &so) != 0) {
        return 0; /* does not exist yet: cannot be an input */
    }
    for (i = 0; i < n; ++i) {
        struct stat si;
        if (inputs[i] && stat(inputs[i], &si) == 0 && si.st_dev == so.st_dev &&
            si.st_ino == so.st_ino) {
            return 1;
        }
    }
    return 0;
}
