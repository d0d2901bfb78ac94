/* Unit quaternions (w x y z, double) for the host: the simulator's attitude and the
 * antenna pass of the strapdown feed. q represents the rotation C(q) of a vector from the
 * frame it is "from" into the frame it is "to" (body→platform for q_bp). */
#ifndef GIS_HOST_QUAT_H
#define GIS_HOST_QUAT_H

/* c = a ⊗ b (C(c) = C(a) C(b)). */
void quat_mul(const double a[4], const double b[4], double c[4]);

/* out = C(q) v, and out = C(q)ᵀ v. */
void quat_rotate(const double q[4], const double v[3], double out[3]);
void quat_rotate_inv(const double q[4], const double v[3], double out[3]);

/* The rotation by the rotation vector th (rad): (cos ½|θ|, sin ½|θ| θ/|θ|). */
void quat_from_rotvec(const double th[3], double q[4]);

#endif
