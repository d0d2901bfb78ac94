/* Rows of a gis-stream/1 file (or of an IMU log with a GNSS solution beside it) as the
 * flight library's inputs, in the row policy of gis run (README "Row policy"): the
 * columns, the time origin, the checks of t, and the GNSS fix attached to each epoch. */
#ifndef GIS_HOST_STREAM_ROWS_H
#define GIS_HOST_STREAM_ROWS_H

#include "csv_prefetch.h"
#include "csv_read.h"
#include "gis/gis_filter.h"
#include "gnss_feed.h"
#include "gnss_read.h"
#include "strapdown_feed.h"

/* The stream's columns (docs/design.md §7). */
enum { C_T, C_F1, C_F2, C_F3, C_W1, C_W2, C_W3, C_R, C_RDOT, C_RDDOT, C_LAT, C_DW1, C_DW2,
       C_DW3, C_RSIG, C_COUNT };
extern const char *const stream_col_names[C_COUNT];
#define N_REQUIRED C_DW1   /* a stream with GNSS columns: t .. lat */
#define N_REQUIRED_IMU C_R /* an IMU log for --gnss: t, f, w */
#define T_TEXT_MAX 40

/* One parsed stream row, as the filter takes it; also the record of the replay file that
 * tuning passes read (README "Tuning the anomaly model"). */
typedef struct {
    gis_input in;                 /* in.t: whole seconds since the run's time origin (see
                                     run_input) and the fraction */
    double t_rel;                 /* s, the same as one number, for the host's own use */
    long line;                    /* of the row in the stream file, for warnings */
} epoch_record;

/* The replay file's record of an epoch_record, packed: t (whole seconds, int64, and the
 * fraction), f, w, dw, r, rdot, rddot, lat, r_sigma and vh as gis_real, the three has_*
 * flags in one byte and the line as int64. t_rel is not stored: it is t's sum, as every
 * reader forms it. 153 bytes in the double build, against 176 for the struct with its
 * padding (what the smoother spills per epoch, docs/design.md §6). */
#define REPLAY_REALS 17
#define REPLAY_RECORD_BYTES (8 + REPLAY_REALS * sizeof(gis_real) + 1 + 8)

/* Write rec at the file's position: 0, or −1 on a write error. */
int replay_write(FILE *fp, const epoch_record *rec);

/* Read the record at the file's position into rec (t_rel formed again): 0, or −1 on a
 * short read. */
int replay_read(FILE *fp, epoch_record *rec);

/* Position fp at record index (0-based): 0, or −1. */
int replay_seek(FILE *fp, long index);

/* Where rows come from: the stream, its columns, and the time origin. The library gets
 * t − origin, origin being the whole seconds of the first row's t, split from the text
 * (csv_split_time): GPS seconds (1.4e9 s) would otherwise lose digits in a double. */
typedef struct {
    csv_prefetch *pf;
    const int *col;
    const char *path;
    double t_prev;       /* s since origin */
    long long origin;    /* s */
    int have_origin;
    gnss_feed *gnss;     /* --gnss: fixes attached to the epochs, else NULL */
    int week_seconds;    /* the log's t is GPS seconds of week (time=gps-week-seconds) */
    strapdown_feed *sd;  /* a strapdown log (gis-imu/1): its front end, else NULL */
} run_input;

/* t of a record as the output writes it (whole seconds and fraction in the file's own time
 * base, stream_time_text's text round-trips). */
void stream_time_text(const run_input *ri, const epoch_record *rec, char text[T_TEXT_MAX]);

/* Next row of the stream as a filter input: 1 row, 0 end, -1 error (message in err). */
int stream_read_record(run_input *ri, epoch_record *rec, long *offset, char *err, size_t errlen);

/* An open stream: its reader, columns and reader thread, and with --gnss the solution and
 * its feed. */
typedef struct {
    csv_reader rd;
    int rd_open;
    int col[C_COUNT];    /* the column of each C_*, −1 when absent */
    csv_prefetch *pf;    /* the reader thread */
    run_input ri;        /* what stream_read_record reads from */
    gnss_solution sol;   /* --gnss: the solution */
    gnss_feed feed;      /* --gnss: its fixes on the IMU epochs */
    int feed_on;
    strapdown_feed sd;   /* a gis-imu/1 log: the front end that makes it a platform stream */
    double (*antenna)[3]; /* m, per fix: the antenna's ECEF offset from the IMU
                             (stream_antenna_pass), else NULL */
} stream_source;

/* Open in_path (a gis-stream/1 stream, or with gnss_path a platform IMU log or a
 * strapdown one (gis-imu/1, strapdown_feed.h; with kfgins_week ≥ 0 a KF-GINS IMU text file
 * of that GPS week, csv_open_kfgins) and that GNSS
 * solution in the form gfmt, fixes above max_sdu (m) refused), check its columns and, with
 * GNSS, the time bases and the overlap of the two files; start the reader thread.
 * 0 ok; −1 with the message in err (stream_close releases what was opened). */
int stream_open(stream_source *s, const char *in_path, long kfgins_week, const char *gnss_path,
                const gnss_format *gfmt, double max_sdu, char *err, size_t errlen);

/* A strapdown log with a lever arm and a GNSS solution: the antenna's positions moved to the
 * IMU's before the line is run (docs/design.md §11, lever arm). The log is read once more
 * (same paths and arguments as stream_open) through a copy of s's front end, configured as
 * s's is and not yet stepped, which records the lever arm's ECEF offset at each fix with
 * the attitude there (strapdown_feed_record_antenna); s's GNSS feed then takes it off every
 * fix, so that the radius, the radial rate and the ±1 s velocity fits are the IMU's.
 * Nothing is done without a lever arm, nor when the front end never aligns (the line's run
 * then refuses the log with the reason). Progress on stderr when it is a terminal. 0 ok; −1
 * with the message in err (the log's or the solution's, as the run would give it). */
int stream_antenna_pass(stream_source *s, const char *in_path, long kfgins_week,
                        const char *gnss_path, const gnss_format *gfmt, double max_sdu,
                        char *err, size_t errlen);

/* Stop the reader thread (the rest stays open). */
void stream_stop_reader(stream_source *s);

/* Release everything stream_open opened; safe on a zeroed or partly opened source. */
void stream_close(stream_source *s);

#endif
