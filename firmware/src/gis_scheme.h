/* One measurement scheme (docs/design.md §3): its mechanisation, its measurement and its
 * share of the error model, behind one table that gis_filter.c reaches and nothing else
 * looks past. Each scheme is one module with a typed INS state of its own
 * (gis_filter_impl.h): dalembert-2d in gis_scheme_dalembert.c, radius-3d in
 * gis_scheme_radius.c. A new scheme, or a front end that feeds one, is a new module and an
 * entry in gis_scheme.c; the per-epoch sequence of gis_filter.c stays as it is.
 *
 * The calls are through function pointers: tools/stack_usage.py counts an indirect call as
 * a call to every function of the gis_scheme_*.c modules, so the stack bound stays whole.
 * Private to the library. */
#ifndef GIS_SCHEME_H
#define GIS_SCHEME_H

#include <stddef.h>

#include "gis_filter_impl.h"

typedef struct {
    /* The scheme's own flags on top of gis_errmodel_active_common: its kinematic states
     * and the GNSS error state. */
    void (*active_states)(const gis_config *cfg, unsigned char active[GIS_NX]);
    /* At the initialising epoch: its INS state from the input (docs/design.md §3) and the
     * prior variances of the states only it has. */
    void (*start)(gis_filter_impl *filter, const gis_input *in);
    /* r and ṙ of this epoch's mechanisation sample b (whose f, ω and latitude the caller
     * has set), then the INS integrated from filter->prev to b over dt (s). */
    void (*mechanise)(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      gis_real dt, gis_ins_sample *b);
    /* The computed position q (m) and specific momentum p (m/s) in full 3D form, at the
     * measured rate w (rad/s). */
    void (*computed_qp)(const gis_filter_impl *filter, const gis_real w[3], gis_real q[3],
                        gis_real p[3]);
    /* The computed radius r (m) and horizontal momentum p1 p2 (m/s) the level-platform
     * alignment compares with its ideal. */
    void (*align_point)(const gis_filter_impl *filter, gis_real *r, gis_real p[2]);
    /* The measurement of this epoch at the linearisation point: residual z (measurement
     * minus its nominal value), row h; returns the noise variance R. */
    gis_real (*measurement)(const gis_filter_impl *filter, const gis_input *in,
                            const gis_real dw[3], gis_real h[GIS_NX], gis_real *z);
    /* Closed loop: subtract the estimated kinematic errors kf.x from its INS state (the
     * caller records and then zeroes them). */
    void (*correct)(gis_filter_impl *filter);
    /* After the epoch's updates: what the scheme carries to the next epoch, given its
     * corrected computed position q (m) and momentum p (m/s). */
    void (*end_epoch)(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      const gis_real q[3], const gis_real p[3]);
    /* 1 when the covariance prediction takes the block form of gis_predict2d.h. */
    int (*block_predict)(const unsigned char active[GIS_NX]);
    /* The continuous system matrix A on the whole layout (docs/design.md §3). */
    void (*system)(const gis_errmodel_point *pt, const gis_config *cfg, gis_matrix *a);
    /* The discrete process noise over dt on the whole layout. */
    void (*process_noise)(const gis_errmodel_point *pt, const gis_config *cfg,
                          const unsigned char active[GIS_NX], gis_real dt_s, gis_matrix *qd);
    /* The variance of the measurement noise from the sensor specification ((m/s²)² or m²). */
    gis_real (*measurement_variance)(const gis_errmodel_point *pt,
                                     const gis_sensor_spec *sensors);
} gis_scheme_ops;

extern const gis_scheme_ops gis_scheme_dalembert_2d;
extern const gis_scheme_ops gis_scheme_radius_3d;

/* The table entry of a scheme; NULL for a value that names none. */
static inline const gis_scheme_ops *gis_scheme_ops_of(gis_scheme scheme)
{
    return scheme == GIS_SCHEME_DALEMBERT_2D ? &gis_scheme_dalembert_2d
           : scheme == GIS_SCHEME_RADIUS_3D  ? &gis_scheme_radius_3d
                                             : NULL;
}

/* Every state flag of a configuration: the common ones, then the scheme's. The scheme
 * must be valid (gis_config_check). */
void gis_scheme_active(const gis_config *cfg, unsigned char active[GIS_NX]);

#endif
