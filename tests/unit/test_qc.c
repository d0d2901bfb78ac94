/* The flight library's in-flight quality control (gis/gis_qc.h) on hand-made output
 * sequences whose numbers are known: the innovation windows (both sides of the radius's,
 * the high side only of the velocity's), the gated fraction, the outages (one inside the
 * line, one running at its end), the quality classes, the lagged σ against its target, and
 * what it refuses. The same numbers through a real line and its injected faults are
 * tests/py/test_qc.py's. */
#include <math.h>
#include <string.h>

#include "gis/gis_qc.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static gis_qc qc;

static gis_output epoch_at(long t_s, unsigned flags, gis_real nis)
{
    gis_output o;
    memset(&o, 0, sizeof o);
    o.t.sec = t_s;
    o.t.frac = GIS_R(0.25);
    o.flags = flags;
    o.nis = nis;
    o.g_sigma[2] = GIS_R(1e-5);
    return o;
}

static void start(gis_real target_sigma)
{
    gis_qc_config c;
    gis_qc_default_config(&c);
    c.target_sigma = target_sigma;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_init(&qc, &c));
}

/* n_s epochs at 1 Hz from t0, each with an applied update of the given NIS */
static void updates(long t0, long n_s, gis_real nis)
{
    long k;
    for (k = 0; k < n_s; ++k) {
        gis_output o = epoch_at(t0 + k, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, nis);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
}

static gis_qc_report report(void)
{
    gis_qc_report r;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_report_now(&qc, &r));
    return r;
}

static void test_init_refuses_each_limit_out_of_its_range(void)
{
    gis_qc_config c;
    gis_qc_config bad;
    gis_qc_default_config(&c);
    gis_qc_default_config(NULL); /* nothing to fill: no crash */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_init(&qc, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_init(&qc, &c));
    bad = c; bad.window_s = GIS_R(0.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.window_s = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.window_min_n = 0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.nis_far = GIS_R(1.0); /* a factor 1 calls every window far */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.max_gated_fraction = GIS_R(1.5);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.max_float_fraction = GIS_R(-0.1);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.max_outage_s = GIS_R(0.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.settle_s = GIS_R(-1.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.target_sigma = GIS_R(INFINITY);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.target_sigma = GIS_R(-1e-5);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    /* every limit refused when not finite, each on its own */
    bad = c; bad.nis_far = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.max_gated_fraction = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.max_outage_s = GIS_R(INFINITY);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
    bad = c; bad.settle_s = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_qc_init(&qc, &bad));
}

static void test_a_clean_line_is_good_with_its_numbers(void)
{
    gis_qc_report r;
    gis_qc_report fresh;
    start(GIS_R(0.0));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_report_now(&qc, &fresh));
    TEST_ASSERT_EQUAL_UINT(GIS_QC_NO_UPDATE, fresh.reasons); /* nothing seen yet */
    updates(1000, 900, GIS_R(1.0));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_fixes(&qc, 900, 0, 0));
    r = report();
    TEST_ASSERT_EQUAL_UINT(0u, r.reasons);
    /* 900 s: two windows closed at 300 and 600 s, the third judged with its 300 values */
    TEST_ASSERT_EQUAL_INT(3, r.windows[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_INT(0, r.far[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_INT(0, r.windows[GIS_QC_VELOCITY]);
    TEST_ASSERT_EQUAL_FLOAT(1.0f, (float)r.worst[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_INT32(900, r.tried);
    TEST_ASSERT_EQUAL_INT32(0, r.gated);
    TEST_ASSERT_EQUAL_FLOAT(1.0f, (float)r.longest_outage_s);
    TEST_ASSERT_EQUAL_FLOAT(899.0f, (float)r.duration_s);
    TEST_ASSERT_EQUAL_INT32(900, r.fixes_used);
    /* σ(g3) averaged after the 120 s of settling (an epoch without a σ, 0, not counted);
     * no smoother: no lagged σ */
    {
        gis_output o = epoch_at(1899, 0u, GIS_R(-1.0));
        o.g_sigma[2] = GIS_R(0.0);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
        r = report();
    }
    TEST_ASSERT_FLOAT_WITHIN(1e-10f, 1e-5f, (float)r.sigma_mean);
    TEST_ASSERT_EQUAL_FLOAT(-1.0f, (float)r.lag_sigma_mean);
    TEST_ASSERT_EQUAL_INT32(0, r.lag_n);
}

static void test_a_radius_window_far_from_one_either_way_turns_it(void)
{
    gis_qc_report r;
    start(GIS_R(0.0));
    updates(0, 300, GIS_R(1.0));
    updates(300, 300, GIS_R(2.5)); /* above nis_far = 2 */
    updates(600, 300, GIS_R(1.0));
    r = report();
    TEST_ASSERT_EQUAL_UINT(GIS_QC_NIS_RADIUS, r.reasons);
    TEST_ASSERT_EQUAL_INT(1, r.far[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_FLOAT(2.5f, (float)r.worst[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_FLOAT(300.0f, (float)r.worst_from_s[GIS_QC_RADIUS]);
    /* the low side: a noise stated too high; 0.25 is further from 1 than 2.5 */
    updates(900, 300, GIS_R(0.25));
    r = report();
    TEST_ASSERT_EQUAL_INT(2, r.far[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_FLOAT(0.25f, (float)r.worst[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_FLOAT(900.0f, (float)r.worst_from_s[GIS_QC_RADIUS]);
    /* 1.9 and 0.6 are within the factor 2 */
    start(GIS_R(0.0));
    updates(0, 300, GIS_R(1.9));
    updates(300, 300, GIS_R(0.6));
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons);
}

static void test_a_window_needs_its_least_count_and_gated_updates_are_not_in_it(void)
{
    long k;
    start(GIS_R(0.0));
    /* 29 updates of NIS 9 in a window, the rest of it gated: not judged (30 needed) */
    for (k = 0; k < 300; ++k) {
        gis_output o = epoch_at(k, GIS_FLAG_GNSS | (k < 29 ? GIS_FLAG_UPDATED : GIS_FLAG_GATED),
                                GIS_R(9.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    TEST_ASSERT_EQUAL_INT(0, report().windows[GIS_QC_RADIUS]);
    TEST_ASSERT_EQUAL_INT(0, report().far[GIS_QC_RADIUS]);
    /* an applied update without a NIS (−1: none formed) is not an innovation either */
    {
        gis_output o = epoch_at(299, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(-1.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    TEST_ASSERT_EQUAL_INT(0, report().windows[GIS_QC_RADIUS]);
    /* one more applied in the same window: judged, and far */
    {
        gis_output o = epoch_at(299, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(9.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    TEST_ASSERT_EQUAL_INT(1, report().far[GIS_QC_RADIUS]);
}

static void test_the_velocity_is_judged_on_its_high_side_only(void)
{
    long k;
    gis_qc_report r;
    start(GIS_R(0.0));
    for (k = 0; k < 600; ++k) {
        gis_output o = epoch_at(k, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(1.0));
        /* y/√S = 0.2 (NIS 0.04, a σ set wide) in the first window, 2 (NIS 4) in the second */
        const gis_real y = k < 300 ? GIS_R(0.02) : GIS_R(0.2);
        o.vh_innovation[0] = y;
        o.vh_innovation[1] = -y;
        o.vh_innovation_sigma[0] = GIS_R(0.1);
        o.vh_innovation_sigma[1] = GIS_R(0.1);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    r = report();
    TEST_ASSERT_EQUAL_UINT(GIS_QC_NIS_VELOCITY, r.reasons);
    TEST_ASSERT_EQUAL_INT(2, r.windows[GIS_QC_VELOCITY]);
    TEST_ASSERT_EQUAL_INT(1, r.far[GIS_QC_VELOCITY]);
    TEST_ASSERT_FLOAT_WITHIN(1e-4f, 4.0f, (float)r.worst[GIS_QC_VELOCITY]);
    TEST_ASSERT_EQUAL_FLOAT(300.0f, (float)r.worst_from_s[GIS_QC_VELOCITY]);
}

static void test_the_gated_fraction_is_judged_beyond_its_limit(void)
{
    long k;
    start(GIS_R(0.0));
    for (k = 0; k < 100; ++k) { /* 2 of 100 gated: at the limit 0.02, not beyond it */
        gis_output o = epoch_at(k, GIS_FLAG_GNSS | (k % 50 == 7 ? GIS_FLAG_GATED : GIS_FLAG_UPDATED),
                                GIS_R(1.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons & GIS_QC_GATED);
    TEST_ASSERT_FLOAT_WITHIN(1e-6f, 0.02f, (float)report().gated_fraction);
    {
        gis_output o = epoch_at(100, GIS_FLAG_GNSS | GIS_FLAG_GATED, GIS_R(1.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    TEST_ASSERT_EQUAL_UINT(GIS_QC_GATED, report().reasons & GIS_QC_GATED);
    TEST_ASSERT_EQUAL_INT32(101, report().tried);
    TEST_ASSERT_EQUAL_INT32(3, report().gated);
}

static void test_outages_inside_the_line_and_at_its_end(void)
{
    long k;
    gis_qc_report r;
    start(GIS_R(0.0));
    updates(0, 101, GIS_R(1.0));
    for (k = 101; k < 140; ++k) { /* epochs without GNSS from 101 s to 139 s */
        gis_output o = epoch_at(k, 0u, GIS_R(-1.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    updates(140, 100, GIS_R(1.0));
    r = report();
    TEST_ASSERT_EQUAL_UINT(GIS_QC_OUTAGE, r.reasons);
    TEST_ASSERT_EQUAL_FLOAT(40.0f, (float)r.longest_outage_s);
    TEST_ASSERT_EQUAL_FLOAT(100.0f, (float)r.outage_from_s);
    /* a line that ends without GNSS: the running outage counts, 50 s from 239 s */
    for (k = 240; k < 290; ++k) {
        gis_output o = epoch_at(k, 0u, GIS_R(-1.0));
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
    }
    r = report();
    TEST_ASSERT_EQUAL_FLOAT(50.0f, (float)r.longest_outage_s);
    TEST_ASSERT_EQUAL_FLOAT(239.0f, (float)r.outage_from_s);
    /* 30 s exactly is within the limit */
    start(GIS_R(0.0));
    updates(0, 1, GIS_R(1.0));
    updates(30, 1, GIS_R(1.0));
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons);
}

static void test_float_fixes_beyond_their_fraction_and_counts_refused_below_zero(void)
{
    start(GIS_R(0.0));
    updates(0, 10, GIS_R(1.0));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_fixes(&qc, 95, 5, 40)); /* 5 % float: at the limit */
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons);
    TEST_ASSERT_EQUAL_INT32(40, report().fixes_rejected);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_fixes(&qc, 0, 1, 0));
    TEST_ASSERT_EQUAL_UINT(GIS_QC_FLOAT, report().reasons);
    TEST_ASSERT_EQUAL_INT32(101, report().fixes_used);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_qc_fixes(&qc, -1, 0, 0));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_qc_fixes(&qc, 0, -1, 0));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_qc_fixes(&qc, 0, 0, -1));
    TEST_ASSERT_EQUAL_INT32(101, report().fixes_used); /* unchanged by the refusal */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_fixes(NULL, 1, 0, 0));
}

static void test_the_lagged_sigma_against_its_target(void)
{
    gis_lag_output lo;
    memset(&lo, 0, sizeof lo);
    start(GIS_R(1e-5)); /* 1 mGal */
    updates(0, 10, GIS_R(1.0));
    /* the σ given f3 is judged: the line's offset apart (a survey's ties remove it), so a
     * σ of the whole error of 50 mGal, the offset's, does not turn the verdict */
    lo.est.g3_sigma = GIS_R(5e-4);
    lo.valid = 1;
    lo.est.g3_sigma_tied = GIS_R(0.8e-5);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    lo.est.g3_sigma_tied = GIS_R(1.0e-5);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons); /* mean 0.9 mGal */
    /* a closed estimate (a stretch before a restart) and no estimate count for nothing */
    lo.closed = 1;
    lo.est.g3_sigma_tied = GIS_R(9e-5);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    lo.closed = 0;
    lo.valid = 0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_EQUAL_INT32(2, report().lag_n);
    lo.valid = 1;
    lo.est.g3_sigma_tied = GIS_R(1.5e-5);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_EQUAL_UINT(GIS_QC_LAG_SIGMA, report().reasons); /* mean 1.1 mGal */
    TEST_ASSERT_FLOAT_WITHIN(1e-10f, 1.1e-5f, (float)report().lag_sigma_mean);
    TEST_ASSERT_FLOAT_WITHIN(1e-10f, 1.5e-5f, (float)report().lag_sigma_max);
    lo.est.g3_sigma_tied = GIS_R(0.2e-5); /* below the largest: the largest stays */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_FLOAT_WITHIN(1e-10f, 1.5e-5f, (float)report().lag_sigma_max);
    TEST_ASSERT_FLOAT_WITHIN(1e-10f, 0.875e-5f, (float)report().lag_sigma_mean);
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons);
    lo.est.g3_sigma_tied = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_qc_lag(&qc, &lo));
    lo.est.g3_sigma_tied = GIS_R(-1e-5);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_lag(NULL, &lo));
    TEST_ASSERT_EQUAL_INT32(4, report().lag_n);
    /* target 0: reported, not judged */
    start(GIS_R(0.0));
    updates(0, 10, GIS_R(1.0));
    lo.est.g3_sigma_tied = GIS_R(5e-5);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_lag(&qc, &lo));
    TEST_ASSERT_EQUAL_UINT(0u, report().reasons);
}

static void test_an_epoch_back_in_time_or_invalid_changes_nothing(void)
{
    gis_qc before;
    gis_output o = epoch_at(99, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(1.0));
    gis_qc_report r;
    start(GIS_R(0.0));
    updates(100, 5, GIS_R(1.0));
    memcpy(&before, &qc, sizeof qc);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_qc_epoch(&qc, &o));
    o = epoch_at(200, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(1.0));
    o.t.frac = GIS_R(1.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_qc_epoch(&qc, &o));
    TEST_ASSERT_EQUAL_MEMORY(&before, &qc, sizeof qc);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_epoch(NULL, &o));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_epoch(&qc, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_lag(&qc, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_report_now(NULL, &r));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_qc_report_now(&qc, NULL));
    /* the same epoch again (a zero interval) is in order */
    o = epoch_at(104, GIS_FLAG_GNSS | GIS_FLAG_UPDATED, GIS_R(1.0));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_qc_epoch(&qc, &o));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_refuses_each_limit_out_of_its_range);
    RUN_TEST(test_a_clean_line_is_good_with_its_numbers);
    RUN_TEST(test_a_radius_window_far_from_one_either_way_turns_it);
    RUN_TEST(test_a_window_needs_its_least_count_and_gated_updates_are_not_in_it);
    RUN_TEST(test_the_velocity_is_judged_on_its_high_side_only);
    RUN_TEST(test_the_gated_fraction_is_judged_beyond_its_limit);
    RUN_TEST(test_outages_inside_the_line_and_at_its_end);
    RUN_TEST(test_float_fixes_beyond_their_fraction_and_counts_refused_below_zero);
    RUN_TEST(test_the_lagged_sigma_against_its_target);
    RUN_TEST(test_an_epoch_back_in_time_or_invalid_changes_nothing);
    return UNITY_END();
}
