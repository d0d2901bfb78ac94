#include "gis/gis_qc.h"

#include <stddef.h>

void gis_qc_default_config(gis_qc_config *cfg)
{
    if (cfg == NULL) {
        return;
    }
    cfg->window_s = GIS_R(300.0);
    cfg->window_min_n = 30;
    cfg->nis_far = GIS_R(2.0);
    cfg->max_gated_fraction = GIS_R(0.02);
    cfg->max_outage_s = GIS_R(30.0);
    cfg->max_float_fraction = GIS_R(0.05);
    cfg->settle_s = GIS_R(120.0);
    cfg->target_sigma = GIS_R(0.0);
}

static int fraction_ok(gis_real f)
{
    return gis_isfinite(f) && f >= GIS_R(0.0) && f <= GIS_R(1.0);
}

gis_status gis_qc_init(gis_qc *qc, const gis_qc_config *cfg)
{
    int k;
    if (qc == NULL || cfg == NULL) {
        return GIS_ERR_NULL;
    }
    if (!gis_isfinite(cfg->window_s) || !(cfg->window_s > GIS_R(0.0)) || cfg->window_min_n < 1 ||
        !gis_isfinite(cfg->nis_far) || !(cfg->nis_far > GIS_R(1.0)) ||
        !fraction_ok(cfg->max_gated_fraction) || !fraction_ok(cfg->max_float_fraction) ||
        !gis_isfinite(cfg->max_outage_s) || !(cfg->max_outage_s > GIS_R(0.0)) ||
        !gis_isfinite(cfg->settle_s) || !(cfg->settle_s >= GIS_R(0.0)) ||
        !gis_isfinite(cfg->target_sigma) || !(cfg->target_sigma >= GIS_R(0.0))) {
        return GIS_ERR_CONFIG;
    }
    qc->cfg = *cfg;
    qc->started = 0;
    qc->t_first.sec = 0;
    qc->t_first.frac = GIS_R(0.0);
    qc->t_last = qc->t_first;
    qc->window_t = qc->t_first;
    for (k = 0; k < GIS_QC_KINDS; ++k) {
        qc->nis[k].sum = GIS_R(0.0);
        qc->nis[k].n = 0;
        qc->nis[k].windows = 0;
        qc->nis[k].far = 0;
        /* the radius's worst is the furthest from 1 either way, the velocity's the highest */
        qc->nis[k].worst = k == GIS_QC_RADIUS ? GIS_R(1.0) : GIS_R(0.0);
        qc->nis[k].worst_t = qc->t_first;
    }
    qc->tried = 0;
    qc->gated = 0;
    qc->last_update_t = qc->t_first;
    qc->longest_outage = GIS_R(0.0);
    qc->outage_from = qc->t_first;
    qc->sigma_sum = GIS_R(0.0);
    qc->sigma_n = 0;
    qc->lag_sigma_sum = GIS_R(0.0);
    qc->lag_sigma_max = GIS_R(0.0);
    qc->lag_n = 0;
    qc->fixes_fixed = 0;
    qc->fixes_float = 0;
    qc->fixes_rejected = 0;
    return GIS_OK;
}

/* How far a window's mean m is from 1, as a ratio (≥ 1): the radius's NIS is judged both
 * ways, so 0.4 is as far as 2.5. */
static gis_real ratio_from_one(gis_real m)
{
    return m >= GIS_R(1.0) ? m : GIS_R(1.0) / m;
}

/* A window's verdict on one kind: judged when it holds window_min_n innovations. The
 * velocity's σ (the GNSS velocity's, set wide on purpose for the fixes that successive
 * fits share) makes its NIS run near 0.04 on a line told the truth, so only its high side
 * (a noise stated too low) is judged. */
static void judge_window(const gis_qc_config *cfg, int kind, const gis_qc_nis *in, gis_time from,
                         gis_qc_nis *out)
{
    *out = *in;
    if (in->n >= cfg->window_min_n) {
        const gis_real mean = in->sum / (gis_real)in->n;
        out->windows += 1;
        if (mean > cfg->nis_far || (kind == GIS_QC_RADIUS && mean < GIS_R(1.0) / cfg->nis_far)) {
            out->far += 1;
        }
        if (kind == GIS_QC_RADIUS ? ratio_from_one(mean) > ratio_from_one(in->worst)
                                  : mean > in->worst) {
            out->worst = mean;
            out->worst_t = from;
        }
    }
    out->sum = GIS_R(0.0);
    out->n = 0;
}

gis_status gis_qc_epoch(gis_qc *qc, const gis_output *out)
{
    int k;
    int axis;
    if (qc == NULL || out == NULL) {
        return GIS_ERR_NULL;
    }
    if (!gis_time_valid(out->t) || (qc->started && gis_time_diff(out->t, qc->t_last) < GIS_R(0.0))) {
        return GIS_ERR_TIME;
    }
    if (!qc->started) {
        qc->started = 1;
        qc->t_first = out->t;
        qc->window_t = out->t;
        qc->last_update_t = out->t;
        qc->outage_from = out->t;
    } else if (gis_time_diff(out->t, qc->window_t) >= qc->cfg.window_s) {
        for (k = 0; k < GIS_QC_KINDS; ++k) {
            const gis_qc_nis before = qc->nis[k];
            judge_window(&qc->cfg, k, &before, qc->window_t, &qc->nis[k]);
        }
        qc->window_t = out->t;
    } else {
        /* the window goes on */
    }
    qc->t_last = out->t;
    if ((out->flags & (GIS_FLAG_UPDATED | GIS_FLAG_GATED)) != 0u) {
        qc->tried += 1;
        qc->gated += (out->flags & GIS_FLAG_GATED) != 0u ? 1 : 0;
    }
    if ((out->flags & GIS_FLAG_UPDATED) != 0u) {
        const gis_real gap = gis_time_diff(out->t, qc->last_update_t);
        if (gap > qc->longest_outage) {
            qc->longest_outage = gap;
            qc->outage_from = qc->last_update_t;
        }
        qc->last_update_t = out->t;
        /* gated updates are the gate's business, not the noise's */
        if (out->nis >= GIS_R(0.0)) {
            qc->nis[GIS_QC_RADIUS].sum += out->nis;
            qc->nis[GIS_QC_RADIUS].n += 1;
        }
    }
    for (axis = 0; axis < 2; ++axis) {
        const gis_real s = out->vh_innovation_sigma[axis];
        if (s > GIS_R(0.0)) {
            const gis_real y = out->vh_innovation[axis] / s;
            qc->nis[GIS_QC_VELOCITY].sum += y * y;
            qc->nis[GIS_QC_VELOCITY].n += 1;
        }
    }
    if (gis_time_diff(out->t, qc->t_first) >= qc->cfg.settle_s && out->g_sigma[2] > GIS_R(0.0)) {
        qc->sigma_sum += out->g_sigma[2];
        qc->sigma_n += 1;
    }
    return GIS_OK;
}

gis_status gis_qc_lag(gis_qc *qc, const gis_lag_output *lo)
{
    if (qc == NULL || lo == NULL) {
        return GIS_ERR_NULL;
    }
    if (lo->valid && !lo->closed) {
        const gis_real sigma = lo->est.g3_sigma_tied; /* the line's offset apart */
        if (!gis_isfinite(sigma) || sigma < GIS_R(0.0)) {
            return GIS_ERR_NONFINITE;
        }
        qc->lag_sigma_sum += sigma;
        qc->lag_sigma_max = sigma > qc->lag_sigma_max ? sigma : qc->lag_sigma_max;
        qc->lag_n += 1;
    }
    return GIS_OK;
}

gis_status gis_qc_fixes(gis_qc *qc, long fixed, long floating, long rejected)
{
    if (qc == NULL) {
        return GIS_ERR_NULL;
    }
    if (fixed < 0 || floating < 0 || rejected < 0) {
        return GIS_ERR_RANGE;
    }
    qc->fixes_fixed += fixed;
    qc->fixes_float += floating;
    qc->fixes_rejected += rejected;
    return GIS_OK;
}

static gis_real ratio_or_zero(long part, long whole)
{
    return whole > 0 ? (gis_real)part / (gis_real)whole : GIS_R(0.0);
}

gis_status gis_qc_report_now(const gis_qc *qc, gis_qc_report *rep)
{
    int k;
    gis_real running;
    unsigned why = 0u;
    if (qc == NULL || rep == NULL) {
        return GIS_ERR_NULL;
    }
    for (k = 0; k < GIS_QC_KINDS; ++k) {
        gis_qc_nis now;
        /* the current window counts once it holds enough innovations */
        judge_window(&qc->cfg, k, &qc->nis[k], qc->window_t, &now);
        rep->windows[k] = now.windows;
        rep->far[k] = now.far;
        rep->worst[k] = now.worst;
        rep->worst_from_s[k] = gis_time_diff(now.worst_t, qc->t_first);
    }
    rep->tried = qc->tried;
    rep->gated = qc->gated;
    rep->gated_fraction = ratio_or_zero(qc->gated, qc->tried);
    /* a line that ends in an outage: the one running at the last epoch counts */
    running = gis_time_diff(qc->t_last, qc->last_update_t);
    rep->longest_outage_s = qc->longest_outage;
    rep->outage_from_s = gis_time_diff(qc->outage_from, qc->t_first);
    if (running > qc->longest_outage) {
        rep->longest_outage_s = running;
        rep->outage_from_s = gis_time_diff(qc->last_update_t, qc->t_first);
    }
    rep->fixes_used = qc->fixes_fixed + qc->fixes_float;
    rep->fixes_float = qc->fixes_float;
    rep->fixes_rejected = qc->fixes_rejected;
    rep->float_fraction = ratio_or_zero(qc->fixes_float, rep->fixes_used);
    rep->sigma_mean = qc->sigma_n > 0 ? qc->sigma_sum / (gis_real)qc->sigma_n : GIS_R(-1.0);
    rep->lag_sigma_mean = qc->lag_n > 0 ? qc->lag_sigma_sum / (gis_real)qc->lag_n : GIS_R(-1.0);
    rep->lag_sigma_max = qc->lag_sigma_max;
    rep->lag_n = qc->lag_n;
    rep->duration_s = gis_time_diff(qc->t_last, qc->t_first);
    why |= qc->tried == 0 ? GIS_QC_NO_UPDATE : 0u;
    why |= rep->far[GIS_QC_RADIUS] > 0 ? GIS_QC_NIS_RADIUS : 0u;
    why |= rep->far[GIS_QC_VELOCITY] > 0 ? GIS_QC_NIS_VELOCITY : 0u;
    why |= rep->gated_fraction > qc->cfg.max_gated_fraction ? GIS_QC_GATED : 0u;
    why |= rep->longest_outage_s > qc->cfg.max_outage_s ? GIS_QC_OUTAGE : 0u;
    why |= rep->float_fraction > qc->cfg.max_float_fraction ? GIS_QC_FLOAT : 0u;
    why |= (qc->lag_n > 0 && qc->cfg.target_sigma > GIS_R(0.0) &&
            rep->lag_sigma_mean > qc->cfg.target_sigma) ? GIS_QC_LAG_SIGMA : 0u;
    rep->reasons = why;
    return GIS_OK;
}
