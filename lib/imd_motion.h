/* imd_motion: a prescribed rigid-body motion of the store and what the IMU's
 * sensors read on it: the forward model that kin inverts.  The closed-loop
 * tests use it, and the synthetic drop generator will.
 *
 * The motion: Euler angles phi, theta about their means as sines (a swing),
 * psi at a constant rate (a spin); the inertial velocity of O that of a
 * pendulum about a suspension point z0 above O, w(t) x (0, 0, z0) in body
 * axes (C2.8), plus a drift D(t) with D(0) = 0 (the descent, building up). */
#ifndef IMD_MOTION_H
#define IMD_MOTION_H

typedef struct imd_motion {
    double phi_mean, phi_amp, phi_hz, phi_phase;       /* rad, rad, Hz, rad */
    double theta_mean, theta_amp, theta_hz, theta_phase;
    double psi_rate;                                   /* rad/s */
    double z0;                                         /* m */
    double drift_X, drift_Y, descent, descent_tau;     /* m/s, m/s, m/s, s */
} imd_motion;

/* Euler angles (rad) and their rates (rad/s) at t. */
void imd_motion_euler(const imd_motion *m, double t, double e[3], double edot[3]);
/* Body rates p, q, r (rad/s): Eqn 2.21 inverted. */
void imd_motion_rates(const imd_motion *m, double t, double w[3]);
/* The velocity of O in inertial axes (m/s). */
void imd_motion_velocity(const imd_motion *m, double t, double V[3]);
/* Add O's displacement over [t0, t1] (m, inertial axes) to X: its velocity
 * integrated by Simpson's rule on n panels (the truth of the trajectory). */
void imd_motion_advance(const imd_motion *m, double t0, double t1, int n, double X[3]);
/* The velocity of O in body axes (m/s). */
void imd_motion_velocity_body(const imd_motion *m, double t, double v[3]);

/* What the sensors read at t: p q r (rad/s); the specific force (m/s^2) at
 * each accelerometer's position pos[i] in body axes, the component along its
 * own axis i (C2.4 with C2.6: a_O + w' x r + w x (w x r) + L_OI (0, 0, -g));
 * and the Pitot dp (mm of water) that gives the nose's axial speed with the
 * factors F (= F1 F2) and density rho: dp = rho (w_N / F)^2 / 2 / g_n
 * (0 while the store moves tail first). */
void imd_motion_sensors(const imd_motion *m, double t, const double pos[3][3], double g,
                        double F, double rho, double out[7]);

/* What the accelerometers read on any motion (C2.4 with C2.6): O's acceleration a, the
 * rates w and their derivatives wd, gravity's specific force g0 = L_OI (0, 0, -g), all in
 * body axes; accelerometer k at pos[k] reads out[k] = (a + wd x r + w x (w x r) + g0)_k. */
void imd_motion_accelerometers(const double a[3], const double w[3], const double wd[3],
                               const double pos[3][3], const double g0[3], double out[3]);
/* The Pitot dp (mm of water) that gives the axial airspeed w at the nose with the factors
 * F = F1 F2 and density rho (Sec. 3.8.4): rho (w / F)^2 / 2 / g_n; 0 tail first. */
double imd_motion_pitot(double w, double F, double rho);

#endif
