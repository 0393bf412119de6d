#include "imd_sim.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "imd_axes.h"

int imd_sim_dim(const imd_model *m)
{
    return m->euler ? 12 : 13;
}

/* The attitude's L_IO from the state's first 3 (Euler) or 4 (quaternion) values. */
static int attitude(const imd_model *m, const double *y, double L[3][3])
{
    if (m->euler)
        imd_axes_lio(y[0], y[1], y[2], L);
    else
        imd_axes_quat_lio(y, L);
    return m->euler ? 3 : 4;
}

imd_status imd_sim_initial(const imd_model *m, const imd_sim_ic *ic, double *y, double *z_P,
                           imd_err *err)
{
    double z = m->z_imu + ic->point_z, apex = m->z_base - m->h_c;
    if (!(z >= apex && z <= m->z_nose))
        return imd_err_set(err, IMD_EINPUT, ic->source, ic->line,
                           "point_z_m: the initial conditions' point lies %g m from the IMU's "
                           "origin, %g m from O: off the body (apex %g m, nose %g m)",
                           ic->point_z, z, apex, m->z_nose);
    *z_P = z;
    double e[3] = {ic->phi, ic->theta, ic->psi};
    int a = 3;
    if (m->euler)
        memcpy(y, e, sizeof e);
    else {
        imd_axes_quat(e, y);
        a = 4;
    }
    /* the point moves at V_O + w x (0, 0, z) = (u + q z, v - p z, w) (Eqn 2.27) over the
     * ground; the state holds O's velocity through the air, which a steady wind moves */
    double L[3][3], wind[3];
    imd_axes_lio(e[0], e[1], e[2], L);
    imd_axes_to_body(L, m->wind, wind);
    y[a + 0] = ic->u - ic->q * z - wind[0];
    y[a + 1] = ic->v + ic->p * z - wind[1];
    y[a + 2] = ic->w - wind[2];
    y[a + 3] = ic->p, y[a + 4] = ic->q, y[a + 5] = ic->r;
    y[a + 6] = ic->X, y[a + 7] = ic->Y, y[a + 8] = ic->Z;
    return IMD_OK;
}

/* The velocity of the point z of the axis in body axes, V_O + w x (0, 0, z) (Eqn
 * 2.27), plus `add` (the wind, for the velocity over the ground). */
static void at_point(const double nu[6], double z, const double add[3], double a[3])
{
    a[0] = nu[0] + nu[4] * z + add[0];
    a[1] = nu[1] - nu[3] * z + add[1];
    a[2] = nu[2] + add[2];
}

static const double still[3] = {0, 0, 0};

static void loads_of(const imd_model *m, double L[3][3], const double nu[6],
                     imd_sim_loads *ld)
{
    /* gravity at the mass centre z_G = K1/m: g_b = L_OI (0, 0, g) (Sec. 2.3.1, C2.6) */
    double gb[3] = {m->g * L[2][0], m->g * L[2][1], m->g * L[2][2]};
    for (int i = 0; i < 3; i++)
        ld->F[i] = m->m * gb[i];
    ld->M[0] = -m->K1 * gb[1];
    ld->M[1] = m->K1 * gb[0];
    ld->M[2] = 0;
    ld->alpha = ld->V_cp = 0;
    ld->beyond_table = 0;
    if (m->aero_off)
        return;
    double c[3], s[3];

    /* the canopy (Eqns 2.7-2.9): N along the cross-flow of its own airspeed, T against the
     * axis (docs/sim.md gives the signs and the seed's evidence for them) */
    at_point(nu, m->z_cp, still, c);
    double cross = hypot(c[0], c[1]), V = sqrt(cross * cross + c[2] * c[2]);
    double alpha = m->alpha_def == IMD_ALPHA_PRINTED && V > 0 ? atan(cross / V) /* Eqn 2.8 */
                                                              : atan2(cross, c[2]);
    ld->alpha = alpha, ld->V_cp = V;
    ld->beyond_table = alpha > M_PI / 2 + 1e-12;
    double cn, ct, cm, qS = 0.5 * m->rho * V * V * m->S_p;
    imd_canopy_eval(&m->table, alpha, &cn, &ct, &cm);
    double ex = cross > 0 ? c[0] / cross : 0, ey = cross > 0 ? c[1] / cross : 0;
    double Fc[3] = {cn * qS * ex, cn * qS * ey, -ct * qS};
    /* the forces act at the cp (the [A] couple alone supplies the steady moment), or, with a
     * measured moment, at the apex where the table's C_MA is taken (L920-922) */
    double arm = m->moment == IMD_MOMENT_COUPLE ? m->z_cp : m->z_base - m->h_c;
    double Mc[3] = {-arm * Fc[1], arm * Fc[0], 0};
    if (m->moment != IMD_MOMENT_COUPLE) { /* restoring-positive C_MA turns z into the flow */
        Mc[0] -= cm * qS * m->D_p * ey;
        Mc[1] += cm * qS * m->D_p * ex;
    }
    /* pitch and yaw damping (2.12, 2.13): L_p = M_q = lp rho V_rcp pi D_p^4 / 4 */
    double Lp = m->lp * m->rho * V * m->S_p * m->D_p * m->D_p;
    Mc[0] += Lp * nu[3];
    Mc[1] += Lp * nu[4];

    /* the store (2.15-2.17): drag against its own airspeed, acting at its centre S */
    at_point(nu, m->z_S, still, s);
    double cross_s = hypot(s[0], s[1]), kn = m->C_Ns * m->rho * m->d_s * m->l_s / 2,
           kt = m->C_Ts * M_PI * m->rho * m->d_s * m->d_s / 8;
    double Fs[3] = {-kn * s[0] * cross_s, -kn * s[1] * cross_s, -kt * s[2] * fabs(s[2])};
    for (int i = 0; i < 3; i++)
        ld->F[i] += Fc[i] + Fs[i];
    ld->M[0] += Mc[0] - m->z_S * Fs[1];
    ld->M[1] += Mc[1] + m->z_S * Fs[0];
}

int imd_sim_derivs(const imd_model *m, double z_P, const double *y, double *dy,
                   imd_sim_loads *loads)
{
    double L[3][3];
    int a = attitude(m, y, L);
    const double *nu = y + a;
    double u = nu[0], v = nu[1], w = nu[2], p = nu[3], q = nu[4], r = nu[5];
    imd_sim_loads ld;
    loads_of(m, L, nu, &ld);
    if (loads)
        *loads = ld;
    if (m->euler) {
        if (imd_axes_euler_rates(y, nu + 3, dy) != 0)
            return -1;
    } else {
        imd_axes_quat_rates(y, nu + 3, dy);
    }
    const double *F = ld.F, *M = ld.M;
    /* B1.22/B1.23 with A15 = 0, solved for the accelerations: (u', q') and (v', p') in
     * 2x2 blocks, w' and r' alone.  The [A] couples (A33 - A11)(v w, -u w) stay unless the
     * moment is the table's alone (Sec. 2.2.1: counted once) */
    double mu = m->m + m->A11, mw = m->m + m->A33, K1 = m->K1, Iy = m->Ixx + m->A55,
           Ix = Iy, Iz = m->Izz;
    double couple = m->moment == IMD_MOMENT_MEASURED ? 0 : m->A33 - m->A11;
    double det = mu * Iy - K1 * K1;
    double b1 = F[0] + mu * v * r - mw * w * q - K1 * r * p;
    double b2 = M[1] - K1 * (w * q - v * r) - (Ix - Iz) * p * r + couple * u * w;
    double *nd = dy + a;
    nd[0] = (Iy * b1 - K1 * b2) / det;
    nd[4] = (mu * b2 - K1 * b1) / det;
    double c1 = F[1] - mu * u * r + mw * w * p - K1 * q * r;
    double c2 = M[0] - K1 * (w * p - u * r) + (Iy - Iz) * q * r - couple * v * w;
    nd[1] = (Ix * c1 + K1 * c2) / det;
    nd[3] = (mu * c2 + K1 * c1) / det;
    nd[2] = (F[2] + mu * (u * q - v * p) + K1 * (p * p + q * q)) / mw;
    nd[5] = M[2] / Iz; /* Izz r' = N - (Iyy - Ixx) p q, and Iyy = Ixx: axisymmetric */
    /* the trajectory of P: V_P = V_O + w x r_PO to inertial axes (2.27, 2.23), carried by
     * the wind */
    double VP[3] = {u + q * z_P, v - p * z_P, w};
    imd_axes_to_inertial(L, VP, nd + 6);
    for (int i = 0; i < 3; i++)
        nd[6 + i] += m->wind[i];
    return 0;
}

void imd_sim_row(const imd_model *m, double z_P, double t, const double *y, imd_kin_state *s)
{
    double L[3][3], e[3];
    int a = attitude(m, y, L);
    const double *nu = y + a;
    imd_sim_loads ld;
    loads_of(m, L, nu, &ld);
    memset(s, 0, sizeof *s);
    s->t = t;
    if (m->euler)
        memcpy(e, y, sizeof e);
    else
        imd_axes_euler(L, e);
    s->phi = e[0], s->theta = e[1], s->psi = e[2];
    s->p = nu[3], s->q = nu[4], s->r = nu[5];
    /* over the ground, as kin's: its O (the IMU's virtual origin) and P */
    double wind[3], o[3], c[3], n[3];
    imd_axes_to_body(L, m->wind, wind);
    at_point(nu, m->z_imu, wind, o);
    s->u = o[0], s->v = o[1], s->w = o[2];
    s->X = y[a + 6], s->Y = y[a + 7], s->Z = y[a + 8];
    at_point(nu, z_P, wind, o);
    s->uP = o[0], s->vP = o[1], s->wP = o[2];
    /* through the air: at the cp (2.7, 2.10, 2.11), at the nose */
    at_point(nu, m->z_cp, still, c);
    s->ucp = c[0], s->vcp = c[1], s->wcp = c[2];
    s->Vcp = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    s->alpha_cp = atan2(c[0], c[2]);
    s->beta_cp = atan2(c[1], c[0]);
    at_point(nu, m->z_nose, still, n);
    s->Vnose = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    s->alpha_r_nose = atan2(hypot(n[0], n[1]), n[2]);
    s->wN = n[2]; /* what a Pitot probe along the axis at the nose would read (Sec. 3.8.4) */
    imd_axes_derived d;
    imd_axes_derive(L, e, nu + 3, &d);
    s->attitude = d.attitude, s->gamma = d.gamma, s->gamma_printed = d.gamma_printed;
    memcpy(s->omega_I, d.omega_I, sizeof d.omega_I);
    s->omega_XY = d.omega_XY, s->delta = d.delta;
}

/* t0 + k step as the decimal it stands for, when t0 and step are decimals of up
 * to nine places: then the row's time prints as that decimal, not as
 * 8.300000000000001 (docs/formats.md). */
static double grid_time(double t0, double step, long k)
{
    double scale = 1;
    for (int d = 0; d <= 9; d++, scale *= 10) {
        double a = round(t0 * scale), b = round(step * scale);
        if (a / scale == t0 && b / scale == step && fabs(a) < 1e15 && fabs(b) * (double)k < 1e15)
            return (a + (double)k * b) / scale;
    }
    return t0 + (double)k * step;
}

/* Why a flight cannot go on: the reason a derivative was refused. */
enum { FLIES, BEYOND_TABLE, SINGULAR, NOT_FINITE };

typedef struct ode_ctx {
    const imd_model *m;
    double z_P;
    int why;
} ode_ctx;

static int ode_rhs(double t, const double y[], double dy[], void *params)
{
    (void)t; /* the loads do not depend on time: a steady wind */
    ode_ctx *x = params;
    imd_sim_loads ld;
    /* Eqn 2.21 is singular at theta = +-90 deg: the Euler angles stop within 0.5 deg */
    if (x->m->euler && fabs(cos(y[1])) < sin(0.5 * M_PI / 180))
        return x->why = SINGULAR, GSL_EBADFUNC;
    if (imd_sim_derivs(x->m, x->z_P, y, dy, &ld) != 0)
        return x->why = SINGULAR, GSL_EBADFUNC;
    if (ld.beyond_table) /* no table reaches past 90 deg: the flight ends where it goes there */
        return x->why = BEYOND_TABLE, GSL_EBADFUNC;
    for (int i = 0; i < imd_sim_dim(x->m); i++)
        if (!isfinite(dy[i]))
            return x->why = NOT_FINITE, GSL_EBADFUNC;
    return GSL_SUCCESS;
}

double imd_sim_rows(double span, double step)
{
    return floor(span / step * (1 + 1e-12)) + 1;
}

imd_status imd_sim_run(const imd_model *m, const imd_sim_ic *ic, imd_sim_sink sink, void *user,
                       imd_sim_result *res, imd_err *err)
{
    memset(res, 0, sizeof *res);
    double y[IMD_SIM_MAXDIM] = {0};
    ode_ctx x = {m, 0, FLIES};
    imd_status status = imd_sim_initial(m, ic, y, &x.z_P, err);
    if (status)
        return status;
    if (!(m->t_end > ic->t))
        return imd_err_set(err, IMD_EINPUT, m->path, 0,
                           "[run] end_s %g s does not lie after the initial conditions' %g s",
                           m->t_end, ic->t);
    if (imd_sim_rows(m->t_end - ic->t, m->step) > IMD_SIM_MAX_ROWS)
        return imd_err_set(err, IMD_EINPUT, m->path, 0,
                           "[run] %g s to %g s every %g s is more than %d rows", ic->t,
                           m->t_end, m->step, IMD_SIM_MAX_ROWS);
    int dim = imd_sim_dim(m);
    gsl_odeiv2_system sys = {ode_rhs, NULL, (size_t)dim, &x};
    const gsl_odeiv2_step_type *stepper[] = {gsl_odeiv2_step_rkck, gsl_odeiv2_step_msadams,
                                              gsl_odeiv2_step_rk8pd};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, stepper[m->integrator],
                                                         fmin(m->step, 1e-3), m->atol, m->rtol);
    if (!d)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    /* a bound on the work between rows: a flight that needs more has left the model */
    gsl_odeiv2_driver_set_nmax(d, 200000);
    static const char *const why[] = {
        [FLIES] = "the integration failed",
        [BEYOND_TABLE] = "the angle of attack passed 90 deg, beyond the tables",
        [SINGULAR] = "theta came within 0.5 deg of +-90 deg, where Eqn 2.21 is singular",
        [NOT_FINITE] = "the accelerations stopped being finite numbers"};
    double t = ic->t;
    for (long k = 0;; k++) {
        double target = grid_time(ic->t, m->step, k);
        if (target > m->t_end * (1 + 1e-12) + 1e-12)
            break;
        if (target > t) {
            int rc = gsl_odeiv2_driver_apply(d, &t, target, y);
            if (rc != GSL_SUCCESS) {
                res->stopped = rc == GSL_EMAXITER ? "the integrator needed too many steps"
                                                  : why[x.why];
                res->t_stop = t;
                break;
            }
        } else {
            double dy[IMD_SIM_MAXDIM];
            if (ode_rhs(t, y, dy, &x) != GSL_SUCCESS) { /* the start itself */
                res->stopped = why[x.why];
                res->t_stop = t;
                break;
            }
        }
        imd_kin_state s;
        imd_sim_row(m, x.z_P, target, y, &s);
        res->t_end = target;
        res->rows++;
        if (sink && sink(&s, y, user) != 0) {
            status = imd_err_set(err, IMD_EIO, NULL, 0, "write failed");
            break;
        }
    }
    memcpy(res->y_end, y, (size_t)dim * sizeof *y);
    res->z_P = x.z_P;
    gsl_odeiv2_driver_free(d);
    return status;
}
