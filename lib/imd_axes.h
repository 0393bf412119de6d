/* imd_axes: the body and inertial axes of the seed (Sec. 2.3.4, App. C2.1) and
 * what follows from the attitude alone.
 *
 * Body Oxyz with Oz along the axis of symmetry, downwards in descent; inertial
 * IXYZ with IZ down the local vertical.  Euler angles phi, theta, psi: the
 * rotations about Ox, the new Oy, then Oz that carry IXYZ into Oxyz
 * (Eqn 2.21-2.23).  A unit quaternion (q0, q1, q2, q3) holds the same rotation
 * without the singularity of Eqn 2.21 at theta = +-90 deg. */
#ifndef IMD_AXES_H
#define IMD_AXES_H

/* L_IO of Eqn 2.23 (body to inertial), row-major. */
void imd_axes_lio(double phi, double theta, double psi, double L[3][3]);

/* The Euler angles of L_IO (phi, psi in (-pi, pi], theta in [-pi/2, pi/2]). */
void imd_axes_euler(double L[3][3], double e[3]);

/* Eqn 2.21: the Euler angles' rates from the body rates w = (p, q, r).
 * Returns -1 (and leaves edot) where cos(theta) is below 1e-9: singular. */
int imd_axes_euler_rates(const double e[3], const double w[3], double edot[3]);

/* The quaternion of Euler angles (scalar first), and its L_IO.  The quaternion
 * need not be of unit length: L_IO is that of q / |q|. */
void imd_axes_quat(const double e[3], double q[4]);
void imd_axes_quat_lio(const double q[4], double L[3][3]);

/* q' = q (x) (0, p, q, r) / 2, the attitude's rate in body rates. */
void imd_axes_quat_rates(const double q[4], const double w[3], double qdot[4]);

/* What the seed derives from the attitude (L_IO and its Euler angles e) and the
 * rates w for output. */
typedef struct imd_axes_derived {
    double attitude;      /* rad: the axis from the vertical (2.28) */
    double gamma;         /* rad: the axis's azimuth in IXY (2.29, as kin reads it) */
    double gamma_printed; /* rad: 2.29 as printed, atan(-sin phi cot theta); NAN at 0/0 */
    double omega_I[3];    /* rad/s: the rates in inertial axes (2.30) */
    double omega_XY;      /* rad/s: their resultant in IXY (2.32) */
    double delta;         /* rad: its direction from IX (2.33) */
} imd_axes_derived;

void imd_axes_derive(double L[3][3], const double e[3], const double w[3], imd_axes_derived *d);

/* y = L x (body to inertial) and y = L^T x (inertial to body). */
void imd_axes_to_inertial(double L[3][3], const double x[3], double y[3]);
void imd_axes_to_body(double L[3][3], const double x[3], double y[3]);

#endif
