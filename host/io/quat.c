#include "quat.h"

#include <math.h>

void quat_mul(const double a[4], const double b[4], double c[4])
{
    c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

void quat_rotate(const double q[4], const double v[3], double out[3])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    out[0] = (1 - 2 * (y * y + z * z)) * v[0] + 2 * (x * y - w * z) * v[1] + 2 * (x * z + w * y) * v[2];
    out[1] = 2 * (x * y + w * z) * v[0] + (1 - 2 * (x * x + z * z)) * v[1] + 2 * (y * z - w * x) * v[2];
    out[2] = 2 * (x * z - w * y) * v[0] + 2 * (y * z + w * x) * v[1] + (1 - 2 * (x * x + y * y)) * v[2];
}

void quat_rotate_inv(const double q[4], const double v[3], double out[3])
{
    const double c[4] = {q[0], -q[1], -q[2], -q[3]};
    quat_rotate(c, v, out);
}

void quat_from_rotvec(const double th[3], double q[4])
{
    const double a = sqrt(th[0] * th[0] + th[1] * th[1] + th[2] * th[2]);
    /* sin(a/2)/a, by its series below 1e-4 rad (the quotient loses digits there) */
    const double s = a < 1e-4 ? 0.5 - a * a / 48.0 : sin(0.5 * a) / a;
    q[0] = cos(0.5 * a);
    q[1] = s * th[0];
    q[2] = s * th[1];
    q[3] = s * th[2];
}
