#include "imd_kin.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "imd_ini.h"

const char *const imd_kin_channel[IMD_KIN_NCH] = {"p_rad_s", "q_rad_s", "r_rad_s", "ax_m_s2",
                                                   "ay_m_s2", "az_m_s2", "dp_mmH2O"};

/* ---- configuration ---------------------------------------------------------------------- */

typedef struct cfg_ctx {
    imd_kin_config *c;
    const char *path;
    long line;
    imd_err *err;
    int failed;
    double temperature_C, pressure_hPa;
    unsigned seen;
} cfg_ctx;

static int bad(cfg_ctx *x, const char *section, const char *name, const char *why)
{
    if (!x->failed)
        imd_err_set(x->err, IMD_EINPUT, x->path, x->line, "[%s] %s: %s", section, name, why);
    x->failed = 1;
    return 0;
}

/* n numbers separated by spaces */
static int numbers(const char *s, double *out, int n)
{
    char *end;
    for (int i = 0; i < n; i++) {
        errno = 0;
        out[i] = strtod(s, &end);
        if (end == s || errno || !isfinite(out[i]))
            return -1;
        s = end;
    }
    while (*s == ' ' || *s == '\t')
        s++;
    return *s ? -1 : 0;
}

enum { SEEN_PHI = 1, SEEN_THETA = 2, SEEN_Z0 = 4, SEEN_G = 8, SEEN_T = 16, SEEN_P = 32,
       SEEN_F1 = 64 };

static int handle(void *user, const char *section, const char *name, const char *value)
{
    cfg_ctx *x = user;
    imd_kin_config *c = x->c;
    if (x->failed)
        return 0;
    double v[3];
    const double deg = M_PI / 180;
#define IS(s, n) (strcmp(section, s) == 0 && strcmp(name, n) == 0)
    if (IS("drop", "name")) {
        snprintf(c->name, sizeof c->name, "%s", value);
        return 1;
    }
    if (IS("bias", "calibration_set")) {
        /* a set's name (calib's [set] name), compared with the stream's #@ calib.set */
        size_t len = strlen(value);
        if (len == 0 || len >= sizeof c->calibration_set ||
            strspn(value, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") != len)
            return bad(x, section, name, "not a set name (letters, digits, '.', '_', '-'; 1-63)");
        memcpy(c->calibration_set, value, len + 1);
        return 1;
    }
    if (IS("imu", "rate_derivative")) {
        if (strcmp(value, "trpls") != 0 && strcmp(value, "spline") != 0)
            return bad(x, section, name, "not trpls or spline");
        c->spline_derivative = value[0] == 's';
        return 1;
    }
    if (IS("pitot", "substitute_until_s") && strcmp(value, "always") == 0) {
        c->t_sub = INFINITY;
        return 1;
    }
    static const struct { const char *section, *name; int n; } keys[] = {
        {"drop", "release_altitude_ft", 1}, {"initial", "phi_deg", 1},
        {"initial", "theta_deg", 1}, {"initial", "psi_deg", 1},
        {"initial", "suspension_above_O_m", 1}, {"imu", "g_m_s2", 1},
        {"imu", "ax_position_m", 3}, {"imu", "ay_position_m", 3}, {"imu", "az_position_m", 3},
        {"pitot", "F1", 1}, {"pitot", "F2", 1},
        {"pitot", "F2_ramp_s", 2}, {"pitot", "temperature_C", 1}, {"pitot", "pressure_hPa", 1},
        {"pitot", "substitute_until_s", 1}, {"points", "cp_z_m", 1}, {"points", "nose_z_m", 1},
        {"points", "reference_z_m", 1}, {"output", "step_s", 1},
        {"output", "initial_conditions_s", 1}, {"output", "touchdown_s", 1}};
    int n = 0, bias = -1; /* [bias]: one key per channel, named as its column */
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (IS(keys[i].section, keys[i].name))
            n = keys[i].n;
    for (int k = 0; k < IMD_KIN_NCH; k++)
        if (IS("bias", imd_kin_channel[k]))
            bias = k, n = 1;
    if (!n)
        return bad(x, section, name, "unknown key");
    if (numbers(value, v, n) != 0)
        return bad(x, section, name, n == 1 ? "not a number" : "not the numbers it needs");
    if (IS("drop", "release_altitude_ft")) {
        if (!(v[0] > 0))
            return bad(x, section, name, "not a positive altitude");
        c->release_altitude = v[0] * 0.3048; /* the international foot */
    } else if (IS("initial", "phi_deg")) {
        c->phi0 = v[0] * deg;
        x->seen |= SEEN_PHI;
    } else if (IS("initial", "theta_deg")) {
        c->theta0 = v[0] * deg;
        x->seen |= SEEN_THETA;
    } else if (IS("initial", "psi_deg")) {
        c->psi0 = v[0] * deg;
    } else if (IS("initial", "suspension_above_O_m")) {
        c->z0 = v[0];
        x->seen |= SEEN_Z0;
    } else if (IS("imu", "g_m_s2")) {
        if (!(v[0] > 0))
            return bad(x, section, name, "not a positive gravity");
        c->g = v[0];
        x->seen |= SEEN_G;
    } else if (strcmp(section, "imu") == 0 && strstr(name, "_position_m") &&
               (name[0] == 'a' && name[1] >= 'x' && name[1] <= 'z' && name[2] == '_')) {
        memcpy(c->accel_pos[name[1] - 'x'], v, sizeof v);
    } else if (bias >= 0) {
        c->bias[bias] = v[0];
    } else if (IS("pitot", "F1")) {
        c->F1 = v[0];
        x->seen |= SEEN_F1;
    } else if (IS("pitot", "F2")) {
        c->F2 = v[0];
    } else if (IS("pitot", "F2_ramp_s")) {
        if (!(v[1] >= v[0]))
            return bad(x, section, name, "the ramp must end after it starts");
        c->F2_t0 = v[0];
        c->F2_t1 = v[1];
    } else if (IS("pitot", "temperature_C")) {
        x->temperature_C = v[0];
        x->seen |= SEEN_T;
    } else if (IS("pitot", "pressure_hPa")) {
        x->pressure_hPa = v[0];
        x->seen |= SEEN_P;
    } else if (IS("pitot", "substitute_until_s")) {
        c->t_sub = v[0];
    } else if (IS("points", "cp_z_m")) {
        c->z_cp = v[0];
    } else if (IS("points", "nose_z_m")) {
        c->z_nose = v[0];
    } else if (IS("points", "reference_z_m")) {
        c->z_ref = v[0];
    } else if (IS("output", "step_s")) {
        if (!(v[0] > 0))
            return bad(x, section, name, "not a positive step");
        c->step = v[0];
    } else if (IS("output", "initial_conditions_s")) {
        c->t_ic = v[0];
    } else if (IS("output", "touchdown_s")) {
        if (!(v[0] > 0))
            return bad(x, section, name, "not a positive time");
        c->t_touchdown = v[0];
    } else {
        return bad(x, section, name, "unknown key");
    }
#undef IS
    return 1;
}

imd_status imd_kin_config_read(imd_kin_config *c, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(c, 0, sizeof *c);
    c->F1 = c->F2 = 1;
    c->t_sub = -1;
    c->step = 0.1;
    c->t_ic = 0;
    cfg_ctx x = {.c = c, .path = path, .err = err};
    int rc = imd_ini_parse(path, handle, &x, &x.line);
    if (rc < 0)
        return imd_err_set(err, IMD_EIO, path, 0, "cannot open drop configuration: %s",
                           strerror(errno));
    if (x.failed)
        return err->status;
    if (rc > 0)
        return imd_err_set(err, IMD_EINPUT, path, rc, "not a key = value line");
    static const struct { unsigned bit; const char *key; } required[] = {
        {SEEN_PHI, "[initial] phi_deg"}, {SEEN_THETA, "[initial] theta_deg"},
        {SEEN_Z0, "[initial] suspension_above_O_m"}, {SEEN_G, "[imu] g_m_s2"},
        {SEEN_T, "[pitot] temperature_C"}, {SEEN_P, "[pitot] pressure_hPa"},
        {SEEN_F1, "[pitot] F1"}};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++)
        if (!(x.seen & required[i].bit))
            return imd_err_set(err, IMD_EINPUT, path, 0, "missing key %s", required[i].key);
    /* the ideal gas: rho = p / (R T), R of dry air 287.05 J/(kg K) */
    double T = x.temperature_C + 273.15;
    if (!(T > 0) || !(x.pressure_hPa > 0))
        return imd_err_set(err, IMD_EINPUT, path, 0, "[pitot] temperature or pressure impossible");
    c->rho = x.pressure_hPa * 100 / (287.05 * T);
    return IMD_OK;
}

/* ---- signals ---------------------------------------------------------------------------- */

size_t imd_kin_until_touchdown(const imd_kin_config *c, const double *t, size_t n)
{
    if (!(c->t_touchdown > 0))
        return n;
    size_t k = 0;
    while (k < n && t[k] <= c->t_touchdown + 1e-9) /* a sample at touchdown itself is kept */
        k++;
    return k;
}

void imd_trpls(const double *t, const double *x, size_t n, double *dx)
{
    for (size_t i = 0; i < n; i++) {
        if (n < 2) {
            dx[i] = 0;
            continue;
        }
        double back = i > 0 ? (x[i] - x[i - 1]) / (t[i] - t[i - 1]) : NAN;
        double fwd = i + 1 < n ? (x[i + 1] - x[i]) / (t[i + 1] - t[i]) : NAN;
        if (isnan(back))
            dx[i] = fwd;
        else if (isnan(fwd))
            dx[i] = back;
        else
            dx[i] = back * fwd > 0 ? 0.5 * (back + fwd) : 0;
    }
}

void imd_kin_signals_free(imd_kin_signals *s)
{
    for (int k = 0; k < IMD_KIN_NCH + 3; k++) {
        if (s->interp[k])
            gsl_interp_free(s->interp[k]);
        if (s->accel[k])
            gsl_interp_accel_free(s->accel[k]);
    }
    for (int k = 0; k < IMD_KIN_NCH; k++)
        free(s->x[k]);
    for (int k = 0; k < 3; k++)
        free(s->rate_dot[k]);
    free(s->t);
    memset(s, 0, sizeof *s);
}

imd_status imd_kin_signals_init(imd_kin_signals *s, size_t n, const double *t,
                                double *const x[IMD_KIN_NCH], imd_err *err)
{
    memset(s, 0, sizeof *s);
    if (n < 3)
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "%zu samples: kin needs 3 or more", n);
    s->n = n;
    s->have_dp = x[IMD_KIN_DP] != NULL;
    s->t = malloc(n * sizeof *s->t);
    if (!s->t)
        goto oom;
    memcpy(s->t, t, n * sizeof *t);
    for (int k = 0; k < IMD_KIN_NCH + 3; k++) {
        double *y;
        if (k < IMD_KIN_NCH) {
            s->x[k] = malloc(n * sizeof **s->x);
            if (!s->x[k])
                goto oom;
            if (x[k])
                memcpy(s->x[k], x[k], n * sizeof **s->x);
            else
                memset(s->x[k], 0, n * sizeof **s->x);
            y = s->x[k];
        } else {
            s->rate_dot[k - IMD_KIN_NCH] = malloc(n * sizeof **s->rate_dot);
            if (!s->rate_dot[k - IMD_KIN_NCH])
                goto oom;
            y = s->rate_dot[k - IMD_KIN_NCH];
            imd_trpls(t, s->x[k - IMD_KIN_NCH], n, y);
        }
        s->interp[k] = gsl_interp_alloc(gsl_interp_steffen, n);
        s->accel[k] = gsl_interp_accel_alloc();
        if (!s->interp[k] || !s->accel[k])
            goto oom;
        if (gsl_interp_init(s->interp[k], s->t, y, n) != GSL_SUCCESS) {
            imd_kin_signals_free(s);
            return imd_err_set(err, IMD_EINPUT, NULL, 0, "times must increase strictly");
        }
    }
    return IMD_OK;
oom:
    imd_kin_signals_free(s);
    return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
}

static double sample(imd_kin_signals *s, int k, double t)
{
    const double *y = k < IMD_KIN_NCH ? s->x[k] : s->rate_dot[k - IMD_KIN_NCH];
    if (t <= s->t[0])
        return y[0];
    if (t >= s->t[s->n - 1])
        return y[s->n - 1];
    return gsl_interp_eval(s->interp[k], s->t, y, t, s->accel[k]);
}

static double sample_deriv(imd_kin_signals *s, int k, double t)
{
    if (t <= s->t[0] || t >= s->t[s->n - 1])
        return 0;
    return gsl_interp_eval_deriv(s->interp[k], s->t, s->x[k], t, s->accel[k]);
}

/* ---- the equations ---------------------------------------------------------------------- */

void imd_kin_lio(double phi, double theta, double psi, double L[3][3])
{
    double sf = sin(phi), cf = cos(phi), st = sin(theta), ct = cos(theta), sp = sin(psi),
           cp = cos(psi);
    /* Eqn 2.23 */
    L[0][0] = ct * cp, L[0][1] = sf * st * cp - cf * sp, L[0][2] = cf * st * cp + sf * sp;
    L[1][0] = ct * sp, L[1][1] = sf * st * sp + cf * cp, L[1][2] = cf * st * sp - sf * cp;
    L[2][0] = -st, L[2][1] = sf * ct, L[2][2] = cf * ct;
}

typedef struct inputs {
    double p, q, r, pd, qd, rd, a[3], wN, wN_dot;
    int have_wN;
} inputs;

typedef struct run_ctx {
    const imd_kin_config *c;
    imd_kin_signals *s;
} run_ctx;

static double F2_at(const imd_kin_config *c, double t, double *dF2)
{
    *dF2 = 0;
    if (t <= c->F2_t0)
        return 1;
    if (t >= c->F2_t1)
        return c->F2;
    *dF2 = (c->F2 - 1) / (c->F2_t1 - c->F2_t0);
    return 1 + (c->F2 - 1) * (t - c->F2_t0) / (c->F2_t1 - c->F2_t0);
}

static void read_inputs(const run_ctx *x, double t, inputs *in)
{
    const imd_kin_config *c = x->c;
    imd_kin_signals *s = x->s;
    in->p = sample(s, IMD_KIN_P, t) + c->bias[IMD_KIN_P];
    in->q = sample(s, IMD_KIN_Q, t) + c->bias[IMD_KIN_Q];
    in->r = sample(s, IMD_KIN_R, t) + c->bias[IMD_KIN_R];
    if (c->spline_derivative) { /* the slope of the same monotone cubic */
        in->pd = sample_deriv(s, IMD_KIN_P, t);
        in->qd = sample_deriv(s, IMD_KIN_Q, t);
        in->rd = sample_deriv(s, IMD_KIN_R, t);
    } else { /* the seed's TRPLS values at the samples, interpolated (3.8.3) */
        in->pd = sample(s, IMD_KIN_NCH + 0, t);
        in->qd = sample(s, IMD_KIN_NCH + 1, t);
        in->rd = sample(s, IMD_KIN_NCH + 2, t);
    }
    for (int i = 0; i < 3; i++)
        in->a[i] = sample(s, IMD_KIN_AX + i, t) + c->bias[IMD_KIN_AX + i];
    in->have_wN = 0;
    in->wN = in->wN_dot = NAN;
    if (s->have_dp) {
        /* w_N = F1 F2(t) sqrt(2 dp / rho), dp in Pa (3.8.4); never the root of dp <= 0 */
        double dp = (sample(s, IMD_KIN_DP, t) + c->bias[IMD_KIN_DP]) * IMD_G_N;
        double ddp = sample_deriv(s, IMD_KIN_DP, t) * IMD_G_N, dF2, F2 = F2_at(c, t, &dF2);
        if (dp > 0) {
            double root = sqrt(2 * dp / c->rho);
            in->wN = c->F1 * F2 * root;
            in->wN_dot = c->F1 * (dF2 * root + F2 * ddp / (c->rho * root));
            in->have_wN = 1;
        }
    }
}

static int substituting(const imd_kin_config *c, double t)
{
    return c->t_sub > 0 && t < c->t_sub;
}

/* y: phi theta psi, u v w (O, body), X Y Z (P, inertial) */
static int rhs(double t, const double y[], double dy[], void *params)
{
    const run_ctx *x = params;
    const imd_kin_config *c = x->c;
    inputs in;
    read_inputs(x, t, &in);
    double phi = y[0], theta = y[1];
    double cth = cos(theta), sth = sin(theta), sph = sin(phi), cph = cos(phi);
    if (fabs(cth) < 1e-9)
        return GSL_EBADFUNC; /* Eqn 2.21 is singular at theta = +-90 deg */
    /* Eqn 2.21 */
    dy[0] = in.p + (in.q * sph + in.r * cph) * tan(theta);
    dy[1] = in.q * cph - in.r * sph;
    dy[2] = (in.q * sph + in.r * cph) / cth;
    double u = y[3], v = y[4], w = y[5];
    int sub = substituting(c, t) && in.have_wN;
    if (sub)
        w = in.wN;
    double p = in.p, q = in.q, r = in.r;
    const double (*D)[3] = c->accel_pos;
    /* Eqn C2.7, with g0 = L_OI (0, 0, -g) (C2.6) */
    dy[3] = in.a[0] + D[0][0] * (q * q + r * r) - D[0][1] * (p * q - in.rd) -
            D[0][2] * (r * p + in.qd) - c->g * sth - (q * w - r * v);
    dy[4] = in.a[1] + D[1][1] * (r * r + p * p) - D[1][2] * (q * r - in.pd) -
            D[1][0] * (p * q + in.rd) + c->g * sph * cth + (p * w - r * u);
    dy[5] = in.a[2] + D[2][2] * (p * p + q * q) - D[2][0] * (r * p - in.qd) -
            D[2][1] * (q * r + in.pd) + c->g * cph * cth - (p * v - q * u);
    if (sub)
        dy[5] = 0; /* w_O is w_N here (C2.4): the state takes w_N at each output step; its
                    * slope is not integrated, being infinite where dp rises from 0 */
    /* C2.9 then C2.10: V_P = V_O + w x r_PO, to inertial axes, integrated */
    /* L_IO (Eqn 2.23) as imd_kin_lio computes it, from the sines and cosines
     * already at hand: a third of the run was these functions */
    double sps = sin(y[2]), cps = cos(y[2]);
    const double L[3][3] = {{cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps},
                            {cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps},
                            {-sth, sph * cth, cph * cth}};
    double VP[3] = {u + q * c->z_ref, v - p * c->z_ref, w};
    for (int i = 0; i < 3; i++)
        dy[6 + i] = L[i][0] * VP[0] + L[i][1] * VP[1] + L[i][2] * VP[2];
    return GSL_SUCCESS;
}

static void fill_state(const run_ctx *x, double t, const double y[], imd_kin_state *s)
{
    const imd_kin_config *c = x->c;
    inputs in;
    read_inputs(x, t, &in);
    memset(s, 0, sizeof *s);
    s->t = t;
    s->phi = y[0], s->theta = y[1], s->psi = y[2];
    s->p = in.p, s->q = in.q, s->r = in.r;
    s->u = y[3], s->v = y[4], s->w = y[5];
    int wanted = substituting(c, t);
    if (wanted && in.have_wN) {
        s->w = in.wN;
        s->substituted = 1;
    }
    s->no_airspeed = wanted && !in.have_wN;
    s->wN = in.wN;
    s->X = y[6], s->Y = y[7], s->Z = y[8];
    /* a point (0, 0, z) of the axis moves at V_O + w x (0, 0, z) = (u + q z, v - p z, w) */
    s->uP = s->u + s->q * c->z_ref, s->vP = s->v - s->p * c->z_ref, s->wP = s->w;
    s->ucp = s->u + s->q * c->z_cp, s->vcp = s->v - s->p * c->z_cp, s->wcp = s->w;
    s->Vcp = sqrt(s->ucp * s->ucp + s->vcp * s->vcp + s->wcp * s->wcp);
    s->alpha_cp = atan2(s->ucp, s->wcp); /* 2.10 */
    s->beta_cp = atan2(s->vcp, s->ucp);  /* 2.11 */
    double un = s->u + s->q * c->z_nose, vn = s->v - s->p * c->z_nose;
    s->Vnose = sqrt(un * un + vn * vn + s->w * s->w);         /* 2.7 */
    s->alpha_r_nose = atan2(sqrt(un * un + vn * vn), s->w);   /* 2.8 */
    double L[3][3];
    imd_kin_lio(s->phi, s->theta, s->psi, L);
    s->attitude = acos(fmax(-1, fmin(1, L[2][2])));           /* 2.28 */
    s->gamma = atan2(L[1][2], L[0][2]);                        /* 2.29: the axis in IXY */
    /* 2.29 as printed, a body angle that leaves psi out: the principal value of the
     * arctangent; at phi = theta = 0 it is 0/0, and left for the writer to show empty */
    s->gamma_printed = atan(-sin(s->phi) * cos(s->theta) / sin(s->theta));
    for (int i = 0; i < 3; i++)                                /* 2.30 */
        s->omega_I[i] = L[i][0] * s->p + L[i][1] * s->q + L[i][2] * s->r;
    s->omega_XY = hypot(s->omega_I[0], s->omega_I[1]);         /* 2.32 */
    s->delta = atan2(s->omega_I[1], s->omega_I[0]);            /* 2.33 */
}

imd_status imd_kin_run(const imd_kin_config *c, imd_kin_signals *sig, imd_kin_sink sink,
                       void *user, imd_kin_result *res, imd_err *err)
{
    memset(res, 0, sizeof *res);
    run_ctx x = {c, sig};
    gsl_odeiv2_system sys = {rhs, NULL, 9, &x};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_msadams,
                                                         c->step / 10, 1e-10, 1e-10);
    if (!d)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    double t0 = sig->t[0], t_end = sig->t[sig->n - 1] - 0.2; /* as the seed (3.8.5) */
    /* initial state: the Euler angles from film; V_O(0) = w(0) x (0, 0, z0), the
     * pendulum about a suspension point z0 above O (C2.8; docs/kin.md) */
    inputs in;
    read_inputs(&x, t0, &in);
    double y[9] = {c->phi0, c->theta0, c->psi0, in.q * c->z0, -in.p * c->z0, 0, 0, 0, 0};
    double L[3][3];
    imd_kin_lio(c->phi0, c->theta0, c->psi0, L);
    for (int i = 0; i < 3; i++) /* P starts where the body puts it: I is at O */
        y[6 + i] = L[i][2] * c->z_ref;
    imd_status status = IMD_OK;
    double t = t0;
    long k = 0;
    for (;;) {
        double target = t0 + (double)k * c->step;
        if (target > t_end + 1e-9)
            break;
        if (target > t) {
            int rc = GSL_SUCCESS;
            if (c->t_sub > t && c->t_sub <= target) {
                /* the substitution ends inside this step: stop there, so that the
                 * integration goes on from w_N at t_sub itself */
                rc = gsl_odeiv2_driver_apply(d, &t, c->t_sub, y);
                read_inputs(&x, t, &in);
                if (rc == GSL_SUCCESS && in.have_wN) {
                    y[5] = in.wN;
                    gsl_odeiv2_driver_reset(d);
                }
            }
            if (rc == GSL_SUCCESS && t < target)
                rc = gsl_odeiv2_driver_apply(d, &t, target, y);
            if (rc == GSL_SUCCESS && substituting(c, t)) {
                /* w_O is w_N here: the state takes it at every output step, so
                 * that the integration goes on from it after t_sub */
                read_inputs(&x, t, &in);
                if (in.have_wN && y[5] != in.wN) {
                    y[5] = in.wN;
                    gsl_odeiv2_driver_reset(d);
                }
            }
            if (rc == GSL_EBADFUNC || fabs(cos(y[1])) < sin(0.5 * M_PI / 180)) {
                res->stopped_theta = 1;
                res->theta_stop = y[1];
                break;
            }
            if (rc != GSL_SUCCESS) {
                status = imd_err_set(err, IMD_EINPUT, NULL, 0,
                                     "the integration failed at t = %g s (GSL: %s)", t,
                                     gsl_strerror(rc));
                break;
            }
        }
        if (fabs(cos(y[1])) < sin(0.5 * M_PI / 180)) { /* within 0.5 deg of +-90 */
            res->stopped_theta = 1;
            res->theta_stop = y[1];
            break;
        }
        imd_kin_state s;
        fill_state(&x, target, y, &s);
        res->no_airspeed += s.no_airspeed;
        if (!res->have_ic && target >= c->t_ic - 1e-9) {
            res->ic = s;
            res->have_ic = 1;
        }
        res->t_end = target;
        if (sink && sink(&s, user) != 0) {
            status = imd_err_set(err, IMD_EIO, NULL, 0, "write failed");
            break;
        }
        k++;
    }
    gsl_odeiv2_driver_free(d);
    return status;
}
