#define _POSIX_C_SOURCE 200809L
#include "gnss_read.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv_read.h"
#include "geodesy.h"
#include "parse_real.h"

#define DEG (3.14159265358979323846 / 180.0)

/* The forms this reader accepts, for the message that refuses another. */
#define GNSS_ACCEPTED_FORMS                                                                    \
    "accepted are an RTKLIB .pos file ('%%' header lines, then '%%  GPST  latitude(deg) "    \
    "longitude(deg) height(m) ...', blank- or comma-separated), gis-gnss/1 CSV ('# "         \
    "format=gis-gnss/1', columns t, lat, lon, h and optionally sd_h), and, with --gnss-format " \
    "sow7 --week N, a text of seven numbers a line: GPS seconds of week, latitude, longitude " \
    "(deg, geodetic), ellipsoidal height, sdN, sdE, sdU (m)"
#define MAX_TOKENS 32

static int push(gnss_solution *sol, const gnss_fix *f)
{
    if (sol->n == sol->cap) {
        const size_t cap = sol->cap ? 2 * sol->cap : 4096;
        gnss_fix *p = realloc(sol->fix, cap * sizeof *p);
        if (!p) {
            return -1;
        }
        sol->fix = p;
        sol->cap = cap;
    }
    sol->fix[sol->n++] = *f;
    return 0;
}

void gnss_free(gnss_solution *sol)
{
    free(sol->fix);
    memset(sol, 0, sizeof *sol);
}

#define BLANKS " \t\r\n"
#define BLANKS_AND_COMMAS " \t\r\n,"

/* Split s in place at blanks (and commas, for RTKLIB's "field separator ,": the calendar
 * time "YYYY/MM/DD HH:MM:SS" then splits at its blank as in the blank-separated form);
 * returns the token count (at most MAX_TOKENS). */
static int tokens(char *s, char *tok[MAX_TOKENS], long pos[MAX_TOKENS], const char *line_start,
                  const char *seps)
{
    int n = 0;
    char *save = NULL;
    char *t = strtok_r(s, seps, &save);
    while (t && n < MAX_TOKENS) {
        pos[n] = (long)(t - line_start) + 1;
        tok[n++] = t;
        t = strtok_r(NULL, seps, &save);
    }
    return n;
}

/* A comma-separated line with an empty field (",," or ", ,"): 1-based character position
 * of the second comma, 0 if none. */
static long empty_field(const char *line)
{
    const char *prev = strchr(line, ',');
    while (prev) {
        const char *next = strchr(prev + 1, ',');
        const char *q = prev + 1;
        if (!next) {
            break;
        }
        while (q < next && (*q == ' ' || *q == '\t')) {
            ++q;
        }
        if (q == next) {
            return (long)(next - line) + 1;
        }
        prev = next;
    }
    return 0;
}

static int number(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = parse_real(s, &end);
    return end != s && *end == '\0';
}

/* Fix times must increase: a repeated or earlier time is an error. */
static int check_order(const gnss_solution *sol, const gnss_fix *f, const char *path,
                       char *err, size_t errlen)
{
    if (sol->n > 0) {
        const gnss_fix *p = &sol->fix[sol->n - 1];
        const double d = (double)(f->sec - p->sec) + (f->frac - p->frac);
        if (!(d > 0.0)) {
            snprintf(err, errlen, "%s:%ld: time %s (%.3f s after line %ld): fix times must "
                     "increase", path, f->line, d == 0.0 ? "repeats" : "goes back", d, p->line);
            return -1;
        }
    }
    return 0;
}

/* A fix appended after its time is checked against the previous one; 0 ok, -1 with the
 * message in err (time not increasing, out of memory). */
static int append_fix(gnss_solution *sol, const gnss_fix *f, const char *path, char *err,
                      size_t errlen)
{
    if (check_order(sol, f, path, err, errlen) != 0) {
        return -1;
    }
    if (push(sol, f) != 0) {
        snprintf(err, errlen, "%s: out of memory at line %ld", path, f->line);
        return -1;
    }
    return 0;
}

typedef struct {
    int lat, lon, h, q, sdu; /* index among the value tokens after the two time tokens */
    int ncols;
    int comma;               /* RTKLIB's output with the field separator ',' */
} pos_columns;

/* The column header line of an RTKLIB file: "%  GPST  latitude(deg) longitude(deg) ...". */
static int pos_header(char *line, const char *path, long lineno, pos_columns *pc, int *seen,
                      char *err, size_t errlen)
{
    char *tok[MAX_TOKENS];
    long pos[MAX_TOKENS];
    const int comma = strchr(line, ',') != NULL;
    int n = tokens(line + 1, tok, pos, line, comma ? BLANKS_AND_COMMAS : BLANKS);
    int i;
    if (n < 2) {
        return 0;
    }
    if (strcmp(tok[0], "GPST") == 0 || strcmp(tok[0], "UTC") == 0 || strcmp(tok[0], "JST") == 0) {
        pc->comma = comma;
    }
    if (strcmp(tok[0], "UTC") == 0 || strcmp(tok[0], "JST") == 0 || strcmp(tok[0], "GPST") == 0) {
        if (strcmp(tok[0], "GPST") != 0) {
            snprintf(err, errlen, "%s:%ld: times are in %s; GPST is required (RTKLIB option "
                     "'time format: GPST'), so that no leap-second table is needed", path,
                     lineno, tok[0]);
            return -1;
        }
    } else {
        return 0; /* another comment */
    }
    pc->lat = pc->lon = pc->h = pc->q = pc->sdu = -1;
    pc->ncols = n - 1;
    for (i = 1; i < n; ++i) {
        const char *c = tok[i];
        if (strcmp(c, "latitude(deg)") == 0) {
            pc->lat = i - 1;
        } else if (strcmp(c, "longitude(deg)") == 0) {
            pc->lon = i - 1;
        } else if (strcmp(c, "height(m)") == 0) {
            pc->h = i - 1;
        } else if (strcmp(c, "Q") == 0) {
            pc->q = i - 1;
        } else if (strcmp(c, "sdu(m)") == 0) {
            pc->sdu = i - 1;
        } else if (strncmp(c, "x-ecef", 6) == 0 || strncmp(c, "e-baseline", 10) == 0) {
            snprintf(err, errlen, "%s:%ld: positions are %s (column '%s'); geodetic "
                     "latitude, longitude and ellipsoidal height are required (RTKLIB "
                     "'solution format: lat/lon/height')", path, lineno,
                     c[0] == 'x' ? "ECEF X Y Z" : "an E N U baseline", c);
            return -1;
        } else if (strncmp(c, "latitude(d", 10) == 0) {
            snprintf(err, errlen, "%s:%ld: latitude is in degrees-minutes-seconds ('%s'); "
                     "decimal degrees are required", path, lineno, c);
            return -1;
        }
    }
    if (pc->lat < 0 || pc->lon < 0 || pc->h < 0) {
        snprintf(err, errlen, "%s:%ld: the column header lacks %s", path, lineno,
                 pc->lat < 0 ? "latitude(deg)" : pc->lon < 0 ? "longitude(deg)" : "height(m)");
        return -1;
    }
    *seen = 1;
    return 0;
}

/* Time of a data line: "YYYY/MM/DD HH:MM:SS.SSS" or "WEEK TOW" (GPST). */
static int pos_time(char *a, char *b, gnss_fix *f)
{
    if (strchr(a, '/')) {
        int y, mo, d, hh, mm;
        char tail[8];
        long long ssec;
        double sfrac;
        char *colon2;
        if (sscanf(a, "%d/%d/%d%7s", &y, &mo, &d, tail) != 3 ||
            sscanf(b, "%d:%d:", &hh, &mm) != 2 || !(colon2 = strrchr(b, ':')) ||
            csv_split_time(colon2 + 1, &ssec, &sfrac) != 0 || ssec < 0 || ssec > 60) {
            return -1;
        }
        if (geo_gpst_from_calendar(y, mo, d, hh, mm, (double)ssec, &f->sec, &f->frac) != 0) {
            return -1;
        }
        f->frac = sfrac;
        return 0;
    } else {
        char *end;
        long long week = strtoll(a, &end, 10);
        long long tsec;
        double tfrac;
        if (*end != '\0' || week < 0 || week > 100000 || csv_split_time(b, &tsec, &tfrac) != 0 ||
            tsec < 0 || tsec > GEO_GPS_WEEK_S) {
            return -1;
        }
        f->sec = week * GEO_GPS_WEEK_S + tsec;
        f->frac = tfrac;
        return 0;
    }
}

static int load_pos(FILE *fp, const char *path, gnss_solution *sol, char *err, size_t errlen)
{
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    pos_columns pc;
    int have_header = 0;
    int rc = -1;
    memset(&pc, 0, sizeof pc);
    sol->gps_time = 1;
    sol->kind = "RTKLIB .pos";
    while (getline(&line, &cap, fp) >= 0) {
        char *tok[MAX_TOKENS];
        long pos[MAX_TOKENS];
        char copy[4096];
        gnss_fix f;
        int n, need;
        double v;
        ++lineno;
        if (line[0] == '%') {
            if (strstr(line, "height=geodetic") || strstr(line, "/geodetic")) {
                snprintf(err, errlen, "%s:%ld: heights are geodetic (above the geoid); "
                         "ellipsoidal heights are required (RTKLIB 'height: ellipsoidal')",
                         path, lineno);
                goto done;
            }
            if (pos_header(line, path, lineno, &pc, &have_header, err, errlen) != 0) {
                goto done;
            }
            continue;
        }
        snprintf(copy, sizeof copy, "%s", line);
        if (have_header && pc.comma) {
            const long at = empty_field(line);
            if (at > 0) {
                snprintf(err, errlen, "%s:%ld:%ld: empty field in a comma-separated line", path,
                         lineno, at);
                goto done;
            }
        }
        n = tokens(line, tok, pos, line, have_header && pc.comma ? BLANKS_AND_COMMAS : BLANKS);
        if (n == 0) {
            continue;
        }
        if (!have_header) {
            snprintf(err, errlen, "%s:%ld: data before the column header line ('%%  GPST  "
                     "latitude(deg) longitude(deg) height(m) ...')", path, lineno);
            goto done;
        }
        need = 2 + (pc.q > pc.sdu ? pc.q : pc.sdu);
        need = need > 2 + pc.h ? need : 2 + pc.h;
        need = need > 2 + pc.lat ? need : 2 + pc.lat;
        need = need > 2 + pc.lon ? need : 2 + pc.lon;
        if (n < need + 1) {
            snprintf(err, errlen, "%s:%ld:%ld: truncated line: %d fields, %d needed", path,
                     lineno, (long)strlen(copy), n, need + 1);
            goto done;
        }
        memset(&f, 0, sizeof f);
        f.line = lineno;
        if (pos_time(tok[0], tok[1], &f) != 0) {
            snprintf(err, errlen, "%s:%ld:%ld: '%s %s' is not a GPST time (YYYY/MM/DD "
                     "HH:MM:SS.SSS or WEEK TOW)", path, lineno, pos[0], tok[0], tok[1]);
            goto done;
        }
        {
            const int idx[3] = {pc.lat, pc.lon, pc.h};
            double val[3];
            int k;
            for (k = 0; k < 3; ++k) {
                if (!number(tok[2 + idx[k]], &val[k]) || !isfinite(val[k])) {
                    snprintf(err, errlen, "%s:%ld:%ld: '%s' is not a finite number", path,
                             lineno, pos[2 + idx[k]], tok[2 + idx[k]]);
                    goto done;
                }
            }
            if (fabs(val[0]) > 90.0 || fabs(val[1]) > 360.0 || fabs(val[2]) > 1e5) {
                snprintf(err, errlen, "%s:%ld: position out of range (lat %g deg, lon %g deg, "
                         "h %g m)", path, lineno, val[0], val[1], val[2]);
                goto done;
            }
            f.lat = val[0] * DEG;
            f.lon = val[1] * DEG;
            f.h = val[2];
        }
        f.q = GNSS_Q_FIX;
        if (pc.q >= 0) {
            if (!number(tok[2 + pc.q], &v) || v != floor(v) || v < 1.0 || v > 6.0) {
                snprintf(err, errlen, "%s:%ld:%ld: quality Q '%s' is not one of RTKLIB's 1-6 "
                         "(fix, float, sbas, dgps, single, ppp)", path, lineno, pos[2 + pc.q],
                         tok[2 + pc.q]);
                goto done;
            }
            f.q = (int)v;
        }
        f.sdu = NAN;
        if (pc.sdu >= 0) {
            if (!number(tok[2 + pc.sdu], &v) || !isfinite(v) || v < 0.0) {
                snprintf(err, errlen, "%s:%ld:%ld: sdu '%s' is not a non-negative number", path,
                         lineno, pos[2 + pc.sdu], tok[2 + pc.sdu]);
                goto done;
            }
            f.sdu = v > 0.0 ? v : NAN; /* 0: not estimated */
        }
        if (append_fix(sol, &f, path, err, errlen) != 0) {
            goto done;
        }
    }
    if (ferror(fp)) {
        snprintf(err, errlen, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    if (!have_header) {
        snprintf(err, errlen, "%s: no RTKLIB column header line ('%%  GPST  latitude(deg) "
                 "longitude(deg) height(m) ...')", path);
        goto done;
    }
    rc = 0;
done:
    free(line);
    return rc;
}

static int load_csv(const char *path, gnss_solution *sol, char *err, size_t errlen)
{
    csv_reader rd;
    double v[CSV_MAX_COLUMNS];
    unsigned char e[CSV_MAX_COLUMNS];
    int ct, clat, clon, ch, csd, got;
    sol->gps_time = 0;
    sol->kind = "gis-gnss/1";
    if (csv_open(&rd, path, err, errlen) != 0) {
        csv_close(&rd);
        return -1;
    }
    if (rd.format[0] && strcmp(rd.format, "gis-gnss/1") != 0) {
        snprintf(err, errlen, "%s: format is '%s', expected gis-gnss/1 or an RTKLIB .pos file",
                 path, rd.format);
        csv_close(&rd);
        return -1;
    }
    ct = csv_column(&rd, "t");
    clat = csv_column(&rd, "lat");
    clon = csv_column(&rd, "lon");
    ch = csv_column(&rd, "h");
    csd = csv_column(&rd, "sd_h");
    if ((ct < 0 || clat < 0 || clon < 0 || ch < 0) && !rd.format[0]) {
        snprintf(err, errlen, "%s:%ld:1: not a GNSS solution of a known form (a CSV header "
                 "without '%s' and no '# format=gis-gnss/1'); " GNSS_ACCEPTED_FORMS, path, rd.line,
                 ct < 0 ? "t" : clat < 0 ? "lat" : clon < 0 ? "lon" : "h");
        csv_close(&rd);
        return -1;
    }
    if (ct < 0 || clat < 0 || clon < 0 || ch < 0) {
        snprintf(err, errlen, "%s:%ld: gis-gnss/1 header lacks the column '%s' (t, lat, lon, "
                 "h are required)", path, rd.line,
                 ct < 0 ? "t" : clat < 0 ? "lat" : clon < 0 ? "lon" : "h");
        csv_close(&rd);
        return -1;
    }
    if (csv_column(&rd, "x") >= 0 || csv_column(&rd, "height_geoid") >= 0) {
        snprintf(err, errlen, "%s:%ld: ECEF or geoid heights are not gis-gnss/1", path, rd.line);
        csv_close(&rd);
        return -1;
    }
    rd.time_col = ct;
    while ((got = csv_next(&rd, v, e, err, errlen)) == 1) {
        gnss_fix f;
        memset(&f, 0, sizeof f);
        f.line = rd.line;
        if (e[ct] || e[clat] || e[clon] || e[ch] || !isfinite(v[clat]) || !isfinite(v[clon]) ||
            !isfinite(v[ch])) {
            snprintf(err, errlen, "%s:%ld: t, lat, lon and h must all be finite numbers", path,
                     rd.line);
            csv_close(&rd);
            return -1;
        }
        f.sec = rd.time_sec;
        f.frac = rd.time_frac;
        f.lat = v[clat] * DEG;
        f.lon = v[clon] * DEG;
        f.h = v[ch];
        f.q = GNSS_Q_FIX;
        f.sdu = csd >= 0 && !e[csd] && isfinite(v[csd]) && v[csd] > 0.0 ? v[csd] : NAN;
        if (fabs(v[clat]) > 90.0 || fabs(v[ch]) > 1e5) {
            snprintf(err, errlen, "%s:%ld: position out of range", path, rd.line);
            csv_close(&rd);
            return -1;
        }
        if (append_fix(sol, &f, path, err, errlen) != 0) {
            csv_close(&rd);
            return -1;
        }
    }
    csv_close(&rd);
    return got < 0 ? -1 : 0;
}

/* A seven-column seconds-of-week text (the form of the KF-GINS and OB_GINS data sets):
 * "SOW LAT LON H SDN SDE SDU" separated by blanks or commas, '#' and '%' lines comments. */
static int load_sow7(FILE *fp, const char *path, long week, gnss_solution *sol, char *err,
                     size_t errlen)
{
    static const char *const names[7] = {"seconds of week", "latitude", "longitude", "height",
                                         "sdN", "sdE", "sdU"};
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    int rc = -1;
    sol->gps_time = 1;
    sol->kind = "sow7 text";
    while (getline(&line, &cap, fp) >= 0) {
        char *tok[MAX_TOKENS];
        long pos[MAX_TOKENS];
        double v[7];
        gnss_fix f;
        long long tsec;
        double tfrac;
        int n, k;
        const char *s = line;
        ++lineno;
        while (*s == ' ' || *s == '\t') {
            ++s;
        }
        if (*s == '#' || *s == '%') {
            continue;
        }
        n = tokens(line, tok, pos, line, BLANKS_AND_COMMAS);
        if (n == 0) {
            continue;
        }
        if (n != 7) {
            snprintf(err, errlen, "%s:%ld:%ld: %d fields; a sow7 line has 7 (seconds of week, "
                     "lat, lon, h, sdN, sdE, sdU)", path, lineno, pos[n < 7 ? n - 1 : 7], n);
            goto done;
        }
        for (k = 0; k < 7; ++k) {
            if (!number(tok[k], &v[k]) || !isfinite(v[k])) {
                snprintf(err, errlen, "%s:%ld:%ld: %s '%s' is not a finite number", path, lineno,
                         pos[k], names[k], tok[k]);
                goto done;
            }
        }
        if (csv_split_time(tok[0], &tsec, &tfrac) != 0 || tsec < 0 || tsec >= GEO_GPS_WEEK_S) {
            snprintf(err, errlen, "%s:%ld:%ld: seconds of week '%s' is not in [0, 604800)", path,
                     lineno, pos[0], tok[0]);
            goto done;
        }
        if (fabs(v[1]) > 90.0 || fabs(v[2]) > 360.0 || fabs(v[3]) > 1e5) {
            snprintf(err, errlen, "%s:%ld:%ld: position out of range (lat %g deg, lon %g deg, "
                     "h %g m)", path, lineno, pos[1], v[1], v[2], v[3]);
            goto done;
        }
        if (v[6] < 0.0) {
            snprintf(err, errlen, "%s:%ld:%ld: sdU '%s' is negative", path, lineno, pos[6], tok[6]);
            goto done;
        }
        memset(&f, 0, sizeof f);
        f.line = lineno;
        f.sec = (long long)week * GEO_GPS_WEEK_S + tsec;
        f.frac = tfrac;
        f.lat = v[1] * DEG;
        f.lon = v[2] * DEG;
        f.h = v[3];
        f.sdu = v[6] > 0.0 ? v[6] : NAN;
        f.q = GNSS_Q_FIX;
        if (sol->n > 0 && (double)(sol->fix[sol->n - 1].sec - f.sec) > 0.5 * (double)GEO_GPS_WEEK_S) {
            snprintf(err, errlen, "%s:%ld:%ld: seconds of week go back from line %ld: a GPS week "
                     "rollover is not supported in sow7 (split the file at the rollover)", path,
                     lineno, pos[0], sol->fix[sol->n - 1].line);
            goto done;
        }
        if (append_fix(sol, &f, path, err, errlen) != 0) {
            goto done;
        }
    }
    if (ferror(fp)) {
        snprintf(err, errlen, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    rc = 0;
done:
    free(line);
    return rc;
}

/* The first line that is neither blank nor a '#' comment: its number and whether it has a
 * comma (a CSV header); 0 when there is none. */
static long first_content_line(FILE *fp, int *has_comma)
{
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    long found = 0;
    while (!found && getline(&line, &cap, fp) >= 0) {
        const char *s = line;
        ++lineno;
        while (isspace((unsigned char)*s)) {
            ++s;
        }
        if (*s != '\0' && *s != '#') {
            found = lineno;
            *has_comma = strchr(s, ',') != NULL;
        }
    }
    free(line);
    rewind(fp);
    return found;
}

int gnss_load(const char *path, const gnss_format *format, gnss_solution *sol, char *err,
              size_t errlen)
{
    FILE *fp;
    int c;
    int rc;
    memset(sol, 0, sizeof *sol);
    fp = fopen(path, "rb");
    if (!fp) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (format && format->kind == GNSS_FORMAT_SOW7) {
        rc = load_sow7(fp, path, format->week, sol, err, errlen);
        fclose(fp);
    } else {
        /* RTKLIB files start with '%' header lines; a CSV header has commas; anything else
         * is refused with the list of the accepted forms */
        do {
            c = fgetc(fp);
        } while (c != EOF && isspace(c));
        if (c == '%') {
            rewind(fp);
            rc = load_pos(fp, path, sol, err, errlen);
            fclose(fp);
        } else {
            int has_comma = 0;
            long at;
            rewind(fp);
            at = first_content_line(fp, &has_comma);
            fclose(fp);
            if (at > 0 && !has_comma) {
                snprintf(err, errlen, "%s:%ld:1: not a GNSS solution of a known form (no RTKLIB "
                         "'%%' header and no comma-separated column header); " GNSS_ACCEPTED_FORMS,
                         path, at);
                rc = -1;
            } else {
                rc = load_csv(path, sol, err, errlen);
            }
        }
    }
    if (rc == 0 && sol->n == 0) {
        snprintf(err, errlen, "%s: no GNSS fixes", path);
        rc = -1;
    }
    if (rc != 0) {
        gnss_free(sol);
    }
    return rc;
}
