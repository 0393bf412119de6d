#include "imd_axes.h"

#include <math.h>

void imd_axes_lio(double phi, double theta, double psi, double L[3][3])
{
    double sf = sin(phi), cf = cos(phi), st = sin(theta), ct = cos(theta), sp = sin(psi),
           cp = cos(psi);
    /* Eqn 2.23 */
    L[0][0] = ct * cp, L[0][1] = sf * st * cp - cf * sp, L[0][2] = cf * st * cp + sf * sp;
    L[1][0] = ct * sp, L[1][1] = sf * st * sp + cf * cp, L[1][2] = cf * st * sp - sf * cp;
    L[2][0] = -st, L[2][1] = sf * ct, L[2][2] = cf * ct;
}

void imd_axes_euler(double L[3][3], double e[3])
{
    e[0] = atan2(L[2][1], L[2][2]);
    e[1] = asin(fmax(-1, fmin(1, -L[2][0])));
    e[2] = atan2(L[1][0], L[0][0]);
}

int imd_axes_euler_rates(const double e[3], const double w[3], double edot[3])
{
    double sf = sin(e[0]), cf = cos(e[0]), ct = cos(e[1]);
    if (fabs(ct) < 1e-9)
        return -1;
    /* Eqn 2.21 */
    double qr = w[1] * sf + w[2] * cf;
    edot[0] = w[0] + qr * tan(e[1]);
    edot[1] = w[1] * cf - w[2] * sf;
    edot[2] = qr / ct;
    return 0;
}

void imd_axes_quat(const double e[3], double q[4])
{
    double cf = cos(e[0] / 2), sf = sin(e[0] / 2), ct = cos(e[1] / 2), st = sin(e[1] / 2),
           cp = cos(e[2] / 2), sp = sin(e[2] / 2);
    /* the rotations of Eqn 2.23 in turn: psi about z, theta about y, phi about x */
    q[0] = cf * ct * cp + sf * st * sp;
    q[1] = sf * ct * cp - cf * st * sp;
    q[2] = cf * st * cp + sf * ct * sp;
    q[3] = cf * ct * sp - sf * st * cp;
}

void imd_axes_quat_lio(const double q[4], double L[3][3])
{
    double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    double a = q[0], b = q[1], c = q[2], d = q[3], s = 2 / n;
    L[0][0] = 1 - s * (c * c + d * d), L[0][1] = s * (b * c - a * d), L[0][2] = s * (b * d + a * c);
    L[1][0] = s * (b * c + a * d), L[1][1] = 1 - s * (b * b + d * d), L[1][2] = s * (c * d - a * b);
    L[2][0] = s * (b * d - a * c), L[2][1] = s * (c * d + a * b), L[2][2] = 1 - s * (b * b + c * c);
}

void imd_axes_quat_rates(const double q[4], const double w[3], double qdot[4])
{
    qdot[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]);
    qdot[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
    qdot[2] = 0.5 * (q[0] * w[1] - q[1] * w[2] + q[3] * w[0]);
    qdot[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
}

void imd_axes_to_inertial(double L[3][3], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++)
        y[i] = L[i][0] * x[0] + L[i][1] * x[1] + L[i][2] * x[2];
}

void imd_axes_to_body(double L[3][3], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++)
        y[i] = L[0][i] * x[0] + L[1][i] * x[1] + L[2][i] * x[2];
}

void imd_axes_derive(double L[3][3], const double e[3], const double w[3], imd_axes_derived *d)
{
    d->attitude = acos(fmax(-1, fmin(1, L[2][2]))); /* 2.28 */
    d->gamma = atan2(L[1][2], L[0][2]);             /* 2.29: the axis in IXY (docs/kin.md) */
    d->gamma_printed = atan(-sin(e[0]) * cos(e[1]) / sin(e[1])); /* 2.29 as printed */
    imd_axes_to_inertial(L, w, d->omega_I);         /* 2.30 */
    d->omega_XY = hypot(d->omega_I[0], d->omega_I[1]); /* 2.32 */
    d->delta = atan2(d->omega_I[1], d->omega_I[0]);    /* 2.33 */
}
