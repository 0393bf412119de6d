#include "imd_flight.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "imd_axes.h"
#include "imd_sim.h"

void imd_flight_free(imd_flight *f)
{
    double **a[] = {&f->t,      &f->euler[0], &f->euler[1], &f->euler[2], &f->rate[0],
                    &f->rate[1], &f->rate[2],  &f->vel[0],   &f->vel[1],   &f->vel[2],
                    &f->pos[0], &f->pos[1],   &f->pos[2]};
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++) {
        free(*a[i]);
        *a[i] = NULL;
    }
    for (int k = 0; k < IMD_KIN_NCH; k++) {
        free(f->input[k]);
        f->input[k] = NULL;
    }
    f->n = 0;
}

static imd_status alloc(imd_flight *f, uint64_t n, imd_err *err)
{
    memset(f, 0, sizeof *f);
    f->n = n;
    size_t bytes = (n ? n : 1) * sizeof(double);
    int bad = !(f->t = malloc(bytes));
    for (int i = 0; i < 3; i++) {
        bad |= !(f->euler[i] = malloc(bytes));
        bad |= !(f->rate[i] = malloc(bytes));
        bad |= !(f->vel[i] = malloc(bytes));
        bad |= !(f->pos[i] = malloc(bytes));
    }
    for (int k = 0; k < IMD_KIN_NCH; k++)
        bad |= !(f->input[k] = malloc(bytes));
    if (bad) {
        imd_flight_free(f);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    return IMD_OK;
}

/* The Pitot factors at t: F1 times F2's unity-ramp-constant gain (Fig. 3.52), as kin
 * applies them. */
static double pitot_factor(const imd_kin_config *drop, double t)
{
    double slope;
    return drop->F1 * imd_kin_F2(drop, t, &slope);
}

imd_status imd_flight_prescribed(imd_flight *f, const imd_motion *motion,
                                 const imd_kin_config *drop, double rate_hz, uint64_t n,
                                 imd_err *err)
{
    double e0[3], d0[3];
    imd_motion_euler(motion, 0, e0, d0);
    if (fabs(e0[0] - drop->phi0) > 1e-9 || fabs(e0[1] - drop->theta0) > 1e-9 ||
        fabs(drop->psi0) > 1e-12 || fabs(motion->z0 - drop->z0) > 1e-12)
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "the drop configuration's initial state (phi %.6g, theta %.6g deg, "
                           "z0 %.6g m) is not the motion's at t = 0 (%.6g, %.6g deg, %.6g m)",
                           drop->phi0 * 180 / M_PI, drop->theta0 * 180 / M_PI, drop->z0,
                           e0[0] * 180 / M_PI, e0[1] * 180 / M_PI, motion->z0);
    imd_status s = alloc(f, n, err);
    if (s)
        return s;
    double XO[3] = {0, 0, 0};
    for (uint64_t i = 0; i < n; i++) {
        double t = (double)i / rate_hz, e[3], ed[3], w[3], v[3], L[3][3], in[7];
        if (i) /* O's trajectory over the sample step, 10 Simpson panels */
            imd_motion_advance(motion, f->t[i - 1], t, 10, XO);
        f->t[i] = t;
        imd_motion_euler(motion, t, e, ed);
        imd_motion_rates(motion, t, w);
        imd_motion_velocity_body(motion, t, v);
        imd_axes_lio(e[0], e[1], e[2], L);
        imd_motion_sensors(motion, t, drop->accel_pos, drop->g, pitot_factor(drop, t), drop->rho,
                           in);
        for (int j = 0; j < 3; j++) {
            f->euler[j][i] = e[j], f->rate[j][i] = w[j], f->vel[j][i] = v[j];
            f->pos[j][i] = XO[j] + L[j][2] * drop->z_ref;
        }
        for (int k = 0; k < IMD_KIN_NCH; k++)
            f->input[k][i] = in[k];
    }
    return IMD_OK;
}

typedef struct flying {
    imd_flight *f;
    const imd_model *m;
    const imd_kin_config *drop;
    double z_P;
    uint64_t k;
} flying;

/* One frame of the model's flight: the motion, and the sensors on it. */
static int take_frame(const imd_kin_state *s, const double *y, void *user)
{
    flying *x = user;
    imd_flight *f = x->f;
    const imd_model *m = x->m;
    uint64_t i = x->k++;
    if (i >= f->n)
        return 0;
    double L[3][3], dy[IMD_SIM_MAXDIM];
    imd_axes_lio(s->phi, s->theta, s->psi, L);
    imd_sim_derivs(m, x->z_P, y, dy, NULL);
    int a = imd_sim_dim(m) - 9; /* the attitude's share of the state */
    const double *nu = y + a, *nud = dy + a, w[3] = {s->p, s->q, s->r};
    f->t[i] = s->t;
    double e[3] = {s->phi, s->theta, s->psi}, v[3] = {s->u, s->v, s->w}, X[3] = {s->X, s->Y, s->Z};
    for (int j = 0; j < 3; j++) {
        f->euler[j][i] = e[j], f->rate[j][i] = w[j], f->vel[j][i] = v[j];
        f->pos[j][i] = X[j] + L[j][2] * x->drop->z_ref; /* P is z_ref from the IMU's origin */
        f->input[j][i] = w[j];
    }
    /* O's acceleration in body axes, u' + w x V (V through the air: a steady wind adds
     * nothing), the rates' derivatives, gravity's specific force */
    double A[3] = {nud[0] + w[1] * nu[2] - w[2] * nu[1], nud[1] + w[2] * nu[0] - w[0] * nu[2],
                   nud[2] + w[0] * nu[1] - w[1] * nu[0]};
    double g0[3] = {-m->g * L[2][0], -m->g * L[2][1], -m->g * L[2][2]}, at[3][3], out[3];
    for (int k = 0; k < 3; k++) { /* the accelerometers' places from O */
        at[k][0] = x->drop->accel_pos[k][0];
        at[k][1] = x->drop->accel_pos[k][1];
        at[k][2] = x->drop->accel_pos[k][2] + m->z_imu;
    }
    imd_motion_accelerometers(A, w, nud + 3, (const double(*)[3])at, g0, out);
    for (int k = 0; k < 3; k++)
        f->input[IMD_KIN_AX + k][i] = out[k];
    /* the nose's axial airspeed, what the Pitot probe sees */
    f->input[IMD_KIN_DP][i] = imd_motion_pitot(nu[2], pitot_factor(x->drop, s->t), x->drop->rho);
    return 0;
}

imd_status imd_flight_model(imd_flight *f, const imd_model *model, const double w0[3],
                            const imd_kin_config *drop, double rate_hz, uint64_t n,
                            imd_err *err)
{
    memset(f, 0, sizeof *f);
    struct { double model, drop, tol; const char *what; } same[] = {
        {model->g, drop->g, 1e-12, "g (m/s^2)"},
        {model->rho, drop->rho, 1e-4, "the air's density (kg/m^3)"},
        {model->z_cp - model->z_imu, drop->z_cp, 1e-6, "the cp's z from the IMU's origin (m)"},
        {model->z_nose - model->z_imu, drop->z_nose, 1e-6, "the nose's z from the IMU's origin (m)"},
    };
    for (size_t i = 0; i < sizeof same / sizeof same[0]; i++)
        if (!(fabs(same[i].model - same[i].drop) <= same[i].tol * fmax(1, fabs(same[i].drop))))
            return imd_err_set(err, IMD_EINPUT, model->path, 0,
                               "%s: the model has %.9g, the drop configuration %.9g", same[i].what,
                               same[i].model, same[i].drop);
    if (n < 2 || !(rate_hz > 0))
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "a flight of %llu frames",
                           (unsigned long long)n);
    imd_status s = alloc(f, n, err);
    if (s)
        return s;
    imd_model m = *model; /* the same model, its rows at the frames */
    m.step = 1 / rate_hz;
    m.t_end = (double)(n - 1) / rate_hz;
    imd_sim_ic ic = {0};
    ic.phi = drop->phi0, ic.theta = drop->theta0, ic.psi = drop->psi0;
    ic.p = w0[0], ic.q = w0[1], ic.r = w0[2];
    ic.u = w0[1] * drop->z0, ic.v = -w0[0] * drop->z0; /* C2.8: w x (0, 0, z0) */
    flying x = {f, &m, drop, m.z_imu, 0};
    imd_sim_result res;
    s = imd_sim_run(&m, &ic, take_frame, &x, &res, err);
    if (!s && (res.stopped || x.k != n))
        s = imd_err_set(err, IMD_EINPUT, model->path, 0,
                        "the model's flight stopped at t = %g s, frame %llu of %llu: %s",
                        res.stopped ? res.t_stop : res.t_end, (unsigned long long)x.k,
                        (unsigned long long)n, res.stopped ? res.stopped : "too few rows");
    if (s)
        imd_flight_free(f);
    return s;
}
