#include "imd_motion.h"

#include <math.h>

#include "imd_axes.h"
#include "imd_kin.h"

void imd_motion_euler(const imd_motion *m, double t, double e[3], double edot[3])
{
    double a = 2 * M_PI * m->phi_hz, b = 2 * M_PI * m->theta_hz;
    e[0] = m->phi_mean + m->phi_amp * sin(a * t + m->phi_phase);
    e[1] = m->theta_mean + m->theta_amp * sin(b * t + m->theta_phase);
    e[2] = m->psi_rate * t;
    edot[0] = m->phi_amp * a * cos(a * t + m->phi_phase);
    edot[1] = m->theta_amp * b * cos(b * t + m->theta_phase);
    edot[2] = m->psi_rate;
}

void imd_motion_rates(const imd_motion *m, double t, double w[3])
{
    double e[3], d[3];
    imd_motion_euler(m, t, e, d);
    double sf = sin(e[0]), cf = cos(e[0]), st = sin(e[1]), ct = cos(e[1]);
    /* Eqn 2.21 solved for p, q, r */
    w[0] = d[0] - d[2] * st;
    w[1] = d[1] * cf + d[2] * sf * ct;
    w[2] = -d[1] * sf + d[2] * cf * ct;
}

void imd_motion_velocity_body(const imd_motion *m, double t, double v[3])
{
    double w[3], e[3], d[3], L[3][3];
    imd_motion_rates(m, t, w);
    imd_motion_euler(m, t, e, d);
    imd_axes_lio(e[0], e[1], e[2], L);
    double drift[3] = {m->drift_X * sin(0.1 * t), m->drift_Y * (1 - cos(0.15 * t)),
                       m->descent * (1 - exp(-t / m->descent_tau))};
    /* the pendulum part, w x (0, 0, z0), plus the drift in body axes (L_OI = L_IO^T) */
    v[0] = w[1] * m->z0, v[1] = -w[0] * m->z0, v[2] = 0;
    for (int i = 0; i < 3; i++)
        v[i] += L[0][i] * drift[0] + L[1][i] * drift[1] + L[2][i] * drift[2];
}

void imd_motion_velocity(const imd_motion *m, double t, double V[3])
{
    double v[3], e[3], d[3], L[3][3];
    imd_motion_velocity_body(m, t, v);
    imd_motion_euler(m, t, e, d);
    imd_axes_lio(e[0], e[1], e[2], L);
    for (int i = 0; i < 3; i++)
        V[i] = L[i][0] * v[0] + L[i][1] * v[1] + L[i][2] * v[2];
}

void imd_motion_advance(const imd_motion *m, double t0, double t1, int n, double X[3])
{
    double h = (t1 - t0) / n;
    for (int k = 0; k < n; k++) {
        double a[3], b[3], c[3], tk = t0 + k * h;
        imd_motion_velocity(m, tk, a);
        imd_motion_velocity(m, tk + h / 2, b);
        imd_motion_velocity(m, tk + h, c);
        for (int j = 0; j < 3; j++)
            X[j] += h / 6 * (a[j] + 4 * b[j] + c[j]);
    }
}

void imd_motion_sensors(const imd_motion *m, double t, const double pos[3][3], double g,
                        double F, double rho, double out[7])
{
    /* the time derivatives by central differences of the analytic motion: h small
     * against its periods (seconds), large against rounding */
    const double h = 1e-4;
    double w[3], wa[3], wb[3], Va[3], Vb[3], e[3], d[3], L[3][3];
    imd_motion_rates(m, t, w);
    imd_motion_rates(m, t - h, wa);
    imd_motion_rates(m, t + h, wb);
    imd_motion_velocity(m, t - h, Va);
    imd_motion_velocity(m, t + h, Vb);
    imd_motion_euler(m, t, e, d);
    imd_axes_lio(e[0], e[1], e[2], L);
    double wd[3], A[3], a[3], g0[3];
    for (int i = 0; i < 3; i++) {
        wd[i] = (wb[i] - wa[i]) / (2 * h);
        A[i] = (Vb[i] - Va[i]) / (2 * h); /* the inertial acceleration of O */
    }
    for (int i = 0; i < 3; i++) { /* to body axes, and gravity's specific force (C2.6) */
        a[i] = L[0][i] * A[0] + L[1][i] * A[1] + L[2][i] * A[2];
        g0[i] = L[2][i] * -g;
    }
    out[0] = w[0], out[1] = w[1], out[2] = w[2];
    imd_motion_accelerometers(a, w, wd, pos, g0, out + 3);
    double v[3];
    imd_motion_velocity_body(m, t, v);
    out[6] = imd_motion_pitot(v[2], F, rho); /* a point of the axis: its z velocity is w_O */
}

void imd_motion_accelerometers(const double a[3], const double w[3], const double wd[3],
                               const double pos[3][3], const double g0[3], double out[3])
{
    for (int k = 0; k < 3; k++) {
        const double *r = pos[k];
        double wr[3] = {w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]};
        double wwr[3] = {w[1] * wr[2] - w[2] * wr[1], w[2] * wr[0] - w[0] * wr[2],
                         w[0] * wr[1] - w[1] * wr[0]};
        double wdr[3] = {wd[1] * r[2] - wd[2] * r[1], wd[2] * r[0] - wd[0] * r[2],
                         wd[0] * r[1] - wd[1] * r[0]};
        out[k] = a[k] + wdr[k] + wwr[k] + g0[k]; /* C2.4, the component along axis k */
    }
}

double imd_motion_pitot(double w, double F, double rho)
{
    double wN = w / F;
    return wN > 0 ? rho * wN * wN / 2 / IMD_G_N : 0;
}
