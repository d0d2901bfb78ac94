#include "nis_watch.h"

#include <math.h>
#include <stdio.h>

void nis_watch_init(nis_watch *w)
{
    int k;
    w->t_start = 0.0;
    w->started = 0;
    for (k = 0; k < NIS_KINDS; ++k) {
        w->sum[k] = 0.0;
        w->n[k] = 0;
        w->windows[k] = 0;
        w->far[k] = 0;
        w->worst[k] = k == NIS_RADIUS ? 1.0 : 0.0; /* furthest from 1; the velocity's highest */
        w->worst_t[k] = 0.0;
    }
}

static void close_window(nis_watch *w)
{
    int k;
    for (k = 0; k < NIS_KINDS; ++k) {
        if (w->n[k] >= NIS_WATCH_MIN_N) {
            const double mean = w->sum[k] / (double)w->n[k];
            w->windows[k] += 1;
            /* the velocity's σ (gnss_vh_sigma) is set wide on purpose, for the fixes that
             * successive fits share: its NIS runs near 0.04 on a line told the truth, so
             * only its high side (a noise stated too low) is judged */
            if (mean > NIS_WATCH_FAR || (k == NIS_RADIUS && mean < 1.0 / NIS_WATCH_FAR)) {
                w->far[k] += 1;
            }
            if ((k == NIS_RADIUS ? fabs(log(mean)) > fabs(log(w->worst[k]))
                                 : mean > w->worst[k])) {
                w->worst[k] = mean;
                w->worst_t[k] = w->t_start;
            }
        }
        w->sum[k] = 0.0;
        w->n[k] = 0;
    }
}

void nis_watch_epoch(nis_watch *w, double t, const gis_output *out)
{
    int axis;
    if (!w->started) {
        w->started = 1;
        w->t_start = t;
    } else if (t - w->t_start >= NIS_WATCH_WINDOW_S) {
        close_window(w);
        w->t_start = t;
    }
    if ((out->flags & GIS_FLAG_UPDATED) && out->nis >= 0.0) {
        w->sum[NIS_RADIUS] += (double)out->nis;
        w->n[NIS_RADIUS] += 1;
    }
    for (axis = 0; axis < 2; ++axis) {
        const double s = (double)out->vh_innovation_sigma[axis];
        if (s > 0.0) {
            const double y = (double)out->vh_innovation[axis] / s;
            w->sum[NIS_VELOCITY] += y * y;
            w->n[NIS_VELOCITY] += 1;
        }
    }
}

void nis_watch_finish(nis_watch *w)
{
    if (w->started) {
        close_window(w);
    }
}

int nis_watch_verdict(const nis_watch *w, char *text, size_t len)
{
    static const char *const names[NIS_KINDS] = {"GNSS radius", "GNSS horizontal velocity"};
    size_t n = 0;
    int k;
    text[0] = '\0';
    for (k = 0; k < NIS_KINDS; ++k) {
        if (w->far[k] == 0 || n >= len) {
            continue;
        }
        n += (size_t)snprintf(text + n, len - n, "%s%s innovations: mean NIS far from 1 in %d of "
                              "%d windows of %.0f s (worst %.3g, from t = %.0f s)",
                              n ? "; " : "", names[k], w->far[k], w->windows[k],
                              NIS_WATCH_WINDOW_S, w->worst[k], w->worst_t[k]);
    }
    return n > 0;
}
