#define _POSIX_C_SOURCE 200809L
#include "csv_read.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "parse_real.h"
#include "text.h"

/* Read one line; 1 read, 0 EOF, -1 error. */
static int read_line(csv_reader *rd)
{
    ssize_t n = getline(&rd->buf, &rd->cap, rd->fp);
    if (n < 0) {
        return ferror(rd->fp) ? -1 : 0;
    }
    rd->line += 1;
    rd->offset_bytes += (long)n;
    return 1;
}

static int is_blank(const char *s)
{
    while (*s) {
        if (!isspace((unsigned char)*s)) {
            return 0;
        }
        ++s;
    }
    return 1;
}

static const char *skip_space(const char *s)
{
    while (*s == ' ' || *s == '\t') {
        ++s;
    }
    return s;
}

int csv_split_time(const char *text, long long *sec, double *frac)
{
    const char *s = text;
    const char *dot;
    char *end;
    long long whole;
    int neg;
    while (*s == ' ' || *s == '\t') {
        ++s;
    }
    neg = *s == '-';
    dot = strchr(s, '.');
    if (strpbrk(s, "eEnNiI") != NULL) {
        /* exponent, nan or inf: through strtod (no more digits to keep than a double has) */
        double v;
        errno = 0;
        v = strtod(s, &end);
        if (end == s || !isfinite(v) || fabs(v) > 9.0e15) {
            return -1;
        }
        *sec = (long long)floor(v);
        *frac = v - floor(v);
        return 0;
    }
    errno = 0;
    whole = strtoll(s, &end, 10);
    if (errno != 0 || (end == s && end != dot)) {
        return -1;
    }
    *sec = whole;
    *frac = 0.0;
    if (*end == '.') {
        char buf[40];
        double f;
        char *fend;
        size_t n = strspn(end + 1, "0123456789");
        if (n + 2 >= sizeof buf) {
            n = sizeof buf - 3; /* beyond 1e-37 s: nothing to keep */
        }
        buf[0] = '0';
        memcpy(buf + 1, end, n + 1);
        buf[n + 2] = '\0';
        f = parse_real(buf, &fend);
        end += 1 + strspn(end + 1, "0123456789");
        *frac = f;
    }
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n') {
        ++end;
    }
    if (*end != '\0') {
        return -1;
    }
    if (neg && *frac > 0.0) {
        /* -12.25 = -13 + 0.75 */
        *sec -= 1;
        *frac = 1.0 - *frac;
    }
    return 0;
}

int csv_meta(const csv_reader *rd, const char *key, char *out, size_t len)
{
    const size_t klen = strlen(key);
    const char *line = rd->meta;
    while (*line) {
        const char *end = strchr(line, '\n');
        const size_t n = end ? (size_t)(end - line) : strlen(line);
        if (n > klen && strncmp(line, key, klen) == 0 && line[klen] == '=') {
            char tmp[512];
            snprintf(tmp, sizeof tmp, "%.*s", (int)(n - klen - 1), line + klen + 1);
            snprintf(out, len, "%s", text_trim(tmp, NULL));
            return 1;
        }
        line += n + (end ? 1 : 0);
    }
    return 0;
}

/* A reader on path with nothing read yet: its size for progress, no week, no time column. */
static int open_file(csv_reader *rd, const char *path, char *err, size_t errlen)
{
    memset(rd, 0, sizeof(*rd));
    rd->path = path;
    rd->size_bytes = -1;
    rd->week = -1;
    rd->time_col = -1;
    rd->fp = fopen(path, "rb");
    if (!rd->fp) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (fseek(rd->fp, 0, SEEK_END) == 0) {
        rd->size_bytes = ftell(rd->fp);
        rewind(rd->fp);
    }
    return 0;
}

int csv_open(csv_reader *rd, const char *path, char *err, size_t errlen)
{
    if (open_file(rd, path, err, errlen) != 0) {
        return -1;
    }
    for (;;) {
        int st = read_line(rd);
        const char *s;
        if (st <= 0) {
            snprintf(err, errlen, "%s:%ld: no header line (file is empty or only comments)",
                     path, rd->line + 1);
            return -1;
        }
        if (rd->line == 1 && (unsigned char)rd->buf[0] == 0xEF &&
            (unsigned char)rd->buf[1] == 0xBB && (unsigned char)rd->buf[2] == 0xBF) {
            /* a UTF-8 byte-order mark, as spreadsheet exports write */
            memmove(rd->buf, rd->buf + 3, strlen(rd->buf + 3) + 1);
        }
        s = skip_space(rd->buf);
        if (*s == '#') {
            const char *key = skip_space(s + 1);
            if (strchr(key, '=') && strlen(rd->meta) + strlen(key) + 2 < sizeof rd->meta) {
                strcat(rd->meta, key);
                if (rd->meta[strlen(rd->meta) - 1] != '\n') {
                    strcat(rd->meta, "\n");
                }
            }
            if (strncmp(key, "format=", 7) == 0) {
                char tmp[64];
                char *v;
                snprintf(tmp, sizeof tmp, "%s", key + 7);
                v = text_trim(tmp, NULL);
                snprintf(rd->format, sizeof rd->format, "%s", v);
            } else if (strncmp(key, "time=", 5) == 0) {
                /* "# time=gps-week-seconds week=2345" or "# time=gps-seconds" */
                char tmp[128];
                char *w;
                snprintf(tmp, sizeof tmp, "%s", key + 5);
                w = strstr(tmp, "week=");
                if (w) {
                    char *wend;
                    long wk = strtol(w + 5, &wend, 10);
                    rd->week = (wend != w + 5 && wk >= 0) ? wk : -2; /* -2: unreadable */
                    *w = '\0';
                }
                snprintf(rd->time_base, sizeof rd->time_base, "%s", text_trim(tmp, NULL));
            } else if (strncmp(key, "week=", 5) == 0) {
                char *wend;
                long wk = strtol(key + 5, &wend, 10);
                rd->week = (wend != key + 5 && wk >= 0) ? wk : -2;
            }
            continue;
        }
        if (is_blank(s)) {
            continue;
        }
        break;
    }
    {
        char *p = rd->buf;
        int col = 0;
        for (;;) {
            char *comma = strchr(p, ',');
            char *name;
            int k;
            if (comma) {
                *comma = '\0';
            }
            name = text_trim(p, NULL);
            if (col >= CSV_MAX_COLUMNS) {
                snprintf(err, errlen, "%s:%ld: more than %d columns", path, rd->line,
                         CSV_MAX_COLUMNS);
                return -1;
            }
            if (*name == '\0' || strlen(name) >= CSV_MAX_NAME) {
                snprintf(err, errlen, "%s:%ld:%ld: header column %d has an empty or too long name",
                         path, rd->line, (long)(p - rd->buf) + 1, col + 1);
                return -1;
            }
            for (k = 0; k < col; ++k) {
                if (strcmp(rd->names[k], name) == 0) {
                    snprintf(err, errlen, "%s:%ld: column '%s' appears twice in the header",
                             path, rd->line, name);
                    return -1;
                }
            }
            strcpy(rd->names[col], name);
            ++col;
            if (!comma) {
                break;
            }
            p = comma + 1;
        }
        rd->ncols = col;
    }
    rd->data_offset = rd->offset_bytes;
    return 0;
}

/* Field col of a data line (a comment or a blank line is no data line): 1 found, 0 not. */
/* The next field of a blank-separated line from p: its start, with its end written as
 * '\0' when a blank follows; NULL when no field is left. *next is where to go on. */
static char *blank_field(char *p, char **next)
{
    char *end;
    while (*p == ' ' || *p == '\t') {
        ++p;
    }
    if (*p == '\0' || *p == '\n' || *p == '\r') {
        return NULL;
    }
    end = p;
    while (*end && !isspace((unsigned char)*end)) {
        ++end;
    }
    *next = *end ? end + 1 : end;
    *end = '\0';
    return p;
}

static int line_field_time(char *line, int col, int blank_sep, long long *sec, double *frac)
{
    char *p = line;
    char *end;
    int k;
    const char *s = skip_space(line);
    if (*s == '#' || is_blank(s)) {
        return 0;
    }
    if (blank_sep) {
        char *next = p;
        char *field = NULL;
        for (k = 0; k <= col; ++k) {
            field = blank_field(next, &next);
            if (!field) {
                return 0;
            }
        }
        return field && csv_split_time(field, sec, frac) == 0; /* no field for col < 0 */
    }
    for (k = 0; k < col; ++k) {
        p = strchr(p, ',');
        if (!p) {
            return 0;
        }
        ++p;
    }
    end = strchr(p, ',');
    if (end) {
        *end = '\0';
    }
    return csv_split_time(text_trim(p, NULL), sec, frac) == 0;
}

int csv_open_kfgins(csv_reader *rd, const char *path, long week, char *err, size_t errlen)
{
    static const char *const names[7] = {"t", "dthx", "dthy", "dthz", "dvx", "dvy", "dvz"};
    char *line = NULL;
    size_t cap = 0;
    int i;
    int fields = 0;
    int numeric = 1;
    long n = 0;
    if (open_file(rd, path, err, errlen) != 0) {
        return -1;
    }
    rd->week = week;
    rd->blank_sep = 1;
    /* the shape of the first data line, read through the same handle and then rewound */
    while (getline(&line, &cap, rd->fp) >= 0 && ++n < 1000) {
        char *next = line;
        char *field;
        const char *s = skip_space(line);
        if (*s == '#' || is_blank(s)) {
            continue;
        }
        while ((field = blank_field(next, &next)) != NULL) {
            char *endp;
            (void)parse_real(field, &endp);
            numeric = numeric && *endp == '\0';
            ++fields;
        }
        break;
    }
    free(line);
    rewind(rd->fp);
    if (fields != 7 || !numeric) {
        snprintf(err, errlen, "%s: not a KF-GINS IMU text file (--imu-format kfgins): its first "
                 "data line has %d %sfields, expected 7 blank-separated numbers (GPS seconds of "
                 "week, dtheta x y z rad, dv x y z m/s, front-right-down)", path, fields,
                 numeric ? "" : "not all numeric ");
        return -1;
    }
    rd->ncols = 7;
    for (i = 0; i < 7; ++i) {
        snprintf(rd->names[i], sizeof rd->names[i], "%s", names[i]);
    }
    snprintf(rd->format, sizeof rd->format, "gis-imu/1");
    snprintf(rd->time_base, sizeof rd->time_base, "gps-week-seconds");
    snprintf(rd->meta, sizeof rd->meta, "format=gis-imu/1\naxes=frd\n");
    rd->data_offset = 0;
    return 0;
}

#define CSV_TAIL_BYTES 8192L

int csv_time_span(const csv_reader *rd, int col, long long *first_sec, double *first_frac,
                  long long *last_sec, double *last_frac)
{
    char *line = NULL;
    size_t cap = 0;
    char tail[CSV_TAIL_BYTES + 1];
    size_t got;
    long start;
    int have_first = 0;
    int have_last = 0;
    long n_lines = 0;
    FILE *fp = fopen(rd->path, "rb");
    if (!fp || col < 0 || fseek(fp, rd->data_offset, SEEK_SET) != 0) {
        if (fp) {
            fclose(fp);
        }
        return -1;
    }
    /* the first data line: comment lines among the first 1000 are skipped */
    while (!have_first && n_lines < 1000 && getline(&line, &cap, fp) >= 0) {
        have_first = line_field_time(line, col, rd->blank_sep, first_sec, first_frac);
        ++n_lines;
    }
    free(line);
    start = rd->size_bytes > CSV_TAIL_BYTES ? rd->size_bytes - CSV_TAIL_BYTES : rd->data_offset;
    if (have_first && start >= 0 && fseek(fp, start, SEEK_SET) == 0) {
        char *nl;
        got = fread(tail, 1, (size_t)CSV_TAIL_BYTES, fp);
        tail[got] = '\0';
        /* the last complete data line: scan back over trailing newlines and blank lines */
        while (!have_last && got > 0) {
            while (got > 0 && (tail[got - 1] == '\n' || tail[got - 1] == '\r')) {
                tail[--got] = '\0';
            }
            nl = strrchr(tail, '\n');
            if (!nl && start > rd->data_offset) {
                break; /* a line longer than the tail: not read this way */
            }
            have_last = line_field_time(nl ? nl + 1 : tail, col, rd->blank_sep, last_sec, last_frac);
            got = nl ? (size_t)(nl - tail) : 0;
            if (nl) {
                *nl = '\0';
            }
        }
    }
    fclose(fp);
    return have_first && have_last ? 0 : -1;
}

int csv_head_interval(const csv_reader *rd, int col, int n, double *interval)
{
    char *line = NULL;
    size_t cap = 0;
    long long sec0 = 0, sec = 0;
    double frac0 = 0.0, frac = 0.0;
    int rows = 0;
    long n_lines = 0;
    FILE *fp = fopen(rd->path, "rb");
    if (!fp || col < 0 || n < 1 || fseek(fp, rd->data_offset, SEEK_SET) != 0) {
        if (fp) {
            fclose(fp);
        }
        return -1;
    }
    /* comment lines among the first rows are skipped, as csv_next does */
    while (rows <= n && n_lines < 1000L + n && getline(&line, &cap, fp) >= 0) {
        ++n_lines;
        if (line_field_time(line, col, rd->blank_sep, rows == 0 ? &sec0 : &sec,
                            rows == 0 ? &frac0 : &frac)) {
            ++rows;
        }
    }
    free(line);
    fclose(fp);
    if (rows < 2) {
        return -1;
    }
    *interval = ((double)(sec - sec0) + (frac - frac0)) / (double)(rows - 1);
    return 0;
}

int csv_column(const csv_reader *rd, const char *name)
{
    int i;
    for (i = 0; i < rd->ncols; ++i) {
        if (strcmp(rd->names[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

/* A data row of a blank-separated file (rd->buf): exactly ncols numbers. */
static int next_blank_row(csv_reader *rd, double *values, unsigned char *empty, char *err,
                          size_t errlen)
{
    char *next = rd->buf;
    int col;
    for (col = 0; col <= rd->ncols; ++col) {
        char *field = blank_field(next, &next);
        char *endp;
        if (!field) {
            if (col == rd->ncols) {
                return 0;
            }
            snprintf(err, errlen, "%s:%ld: %d fields, expected %d", rd->path, rd->line, col,
                     rd->ncols);
            return -1;
        }
        if (col == rd->ncols) {
            snprintf(err, errlen, "%s:%ld:%ld: more than %d fields", rd->path, rd->line,
                     (long)(field - rd->buf) + 1, rd->ncols);
            return -1;
        }
        rd->field_pos[col] = (long)(field - rd->buf) + 1;
        values[col] = parse_real(field, &endp);
        if (*endp != '\0' || (col == rd->time_col &&
                               csv_split_time(field, &rd->time_sec, &rd->time_frac) != 0)) {
            snprintf(err, errlen, "%s:%ld:%ld: column '%s': '%s' is not a number", rd->path,
                     rd->line, rd->field_pos[col], rd->names[col], field);
            return -1;
        }
        empty[col] = 0;
    }
    return 0;
}

int csv_next(csv_reader *rd, double *values, unsigned char *empty, char *err, size_t errlen)
{
    for (;;) {
        int st = read_line(rd);
        const char *s;
        char *p;
        int col;
        if (st < 0) {
            snprintf(err, errlen, "%s:%ld: read error: %s", rd->path, rd->line + 1,
                     strerror(errno));
            return -1;
        }
        if (st == 0) {
            return 0;
        }
        s = skip_space(rd->buf);
        if (*s == '#' || is_blank(s)) {
            continue;
        }
        p = rd->buf;
        if (rd->blank_sep) {
            if (next_blank_row(rd, values, empty, err, errlen) != 0) {
                return -1;
            }
            return 1;
        }
        for (col = 0; col < rd->ncols; ++col) {
            char *comma = strchr(p, ',');
            char *field;
            char *field_end;
            long column_pos = (long)(p - rd->buf) + 1;
            rd->field_pos[col] = column_pos;
            if (comma) {
                *comma = '\0';
            } else if (col != rd->ncols - 1) {
                snprintf(err, errlen, "%s:%ld:%ld: %d fields, the header has %d columns",
                         rd->path, rd->line, column_pos + (long)strlen(p), col + 1, rd->ncols);
                return -1;
            }
            field = text_trim(p, &field_end);
            if (*field == '\0') {
                values[col] = NAN;
                empty[col] = 1;
            } else {
                char *endp;
                errno = 0;
                values[col] = parse_real(field, &endp);
                if (endp == field_end && col == rd->time_col &&
                    csv_split_time(field, &rd->time_sec, &rd->time_frac) != 0) {
                    endp = field; /* reported below as not a number */
                }
                if (endp != field_end) {
                    snprintf(err, errlen, "%s:%ld:%ld: column '%s': '%s' is not a number",
                             rd->path, rd->line, column_pos + (long)(field - p), rd->names[col],
                             field);
                    return -1;
                }
                empty[col] = 0;
            }
            if (comma) {
                p = comma + 1;
            } else {
                p = field_end;
            }
            if (col == rd->ncols - 1 && comma) {
                snprintf(err, errlen, "%s:%ld:%ld: more fields than the %d header columns",
                         rd->path, rd->line, (long)(comma - rd->buf) + 1, rd->ncols);
                return -1;
            }
        }
        return 1;
    }
}

void csv_close(csv_reader *rd)
{
    if (rd->fp) {
        fclose(rd->fp);
    }
    free(rd->buf);
    rd->fp = NULL;
    rd->buf = NULL;
}
