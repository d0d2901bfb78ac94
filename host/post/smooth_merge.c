#include "smooth_merge.h"

#include <math.h>
#include <string.h>

#include "clock.h"

int rts_merge(out_file *of, rts_store *rts, FILE *replay, const gis_config *cfg, int with_dg,
              rts_row_source next_row, void *ctx, char *err, size_t errlen)
{
    FILE *sm = tmpfile();
    char line[ESTIMATE_ROW_MAX];
    double prev[RTS_VALUES] = {NAN, NAN, NAN};
    long row = 0;
    double tied_sum = 0.0; /* m/s², σ given f3 over the rows that have one */
    long tied_rows = 0;
    double t0 = clock_now_s();
    int got;
    double ref = NAN;
    if (!sm) {
        snprintf(err, errlen, "cannot create a temporary file for the smoother");
        return -1;
    }
    if (rts_backward(rts, replay, cfg, sm, err, errlen) != 0) {
        fclose(sm);
        return -1;
    }
    rewind(sm);
    while ((got = next_row(ctx, line, &ref, err, errlen)) > 0) {
        double v[RTS_VALUES];
        char a[40], b[40], c[40];
        int k, skipped;
        if (fread(v, sizeof(double), RTS_VALUES, sm) != RTS_VALUES) {
            snprintf(err, errlen, "smoother: fewer results than rows at row %ld", row + 1);
            fclose(sm);
            return -1;
        }
        skipped = isnan(v[0]);
        for (k = 0; k < RTS_VALUES; ++k) {
            v[k] = skipped ? prev[k] : v[k]; /* a skipped epoch repeats the last value */
            prev[k] = v[k];
        }
        if (isfinite(v[2])) {
            tied_sum += v[2];
            tied_rows += 1;
        }
        out_format_real(a, v[0]);
        out_format_real(b, v[1]);
        out_format_real(c, v[2]);
        fprintf(of->fp, "%s,%s,%s,%s", line, a, b, c);
        if (with_dg) {
            out_format_real(a, ref - 1e5 * v[0]);
            out_format_real(b, 1e5 * v[1]);
            out_format_real(c, 1e5 * v[2]);
            fprintf(of->fp, ",%s,%s,%s", a, b, c);
        }
        fputc('\n', of->fp);
        ++row;
    }
    fclose(sm);
    if (got < 0) {
        return -1;
    }
    if (row != rts->n_records) {
        snprintf(err, errlen, "smoother: %ld rows given again for %ld epochs smoothed", row,
                 rts->n_records);
        return -1;
    }
    {
        /* what the smoothing holds on disk per epoch: the replay of the inputs, the
         * smoothed values and the checkpoints */
        const double ckpt = row > 0 ? (double)rts->n_checkpoints * (double)sizeof(gis_filter) / (double)row : 0.0;
        const double per_epoch = (double)REPLAY_RECORD_BYTES + RTS_VALUES * sizeof(double) + ckpt;
        fprintf(stderr, "gis run: smoother %ld epochs, %.0f bytes/epoch spilled (replay %zu, "
                "smoothed values %zu, checkpoints %.1f), %.2f s\n", row, per_epoch,
                (size_t)REPLAY_RECORD_BYTES, RTS_VALUES * sizeof(double), ckpt,
                clock_now_s() - t0);
        if (tied_rows > 0) {
            fprintf(stderr, "gis run: smoothed g3: mean sigma given f3 %.3g mGal (the line's "
                    "offset apart, what a survey's ties leave of its error)\n",
                    1e5 * tied_sum / (double)tied_rows);
        }
    }
    return 0;
}
