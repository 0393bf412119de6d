#include "imd_kin.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_statistics_double.h>

#include "imd_axes.h"
#include "imd_ini.h"
#include "imd_steffen.h"

const char *const imd_kin_channel[IMD_KIN_NCH] = {"p_rad_s", "q_rad_s", "r_rad_s", "ax_m_s2",
                                                   "ay_m_s2", "az_m_s2", "dp_mmH2O"};

/* ---- configuration ---------------------------------------------------------------------- */

/* The drop configuration's keys (docs/kin.md), each number in a range a drop can have: angles
 * in degrees, lengths on the axis in metres, the station's air as it can be on the ground. */
enum { K_NAME, K_RELEASE_ALTITUDE, K_PHI, K_THETA, K_PSI, K_Z0, K_G, K_AX, K_AY, K_AZ, K_DERIVATIVE, K_F1, K_F2,
       K_RAMP, K_TEMPERATURE, K_PRESSURE, K_SUBSTITUTE, K_CP, K_NOSE, K_REFERENCE, K_STEP, K_IC,
       K_TOUCHDOWN, K_CALIBRATION_SET, K_BIAS, K_N = K_BIAS + IMD_KIN_NCH };

#define LENGTH 1, -IMD_KIN_LENGTH_MAX, IMD_KIN_LENGTH_MAX
#define TIME 1, -IMD_KIN_TIME_MAX, IMD_KIN_TIME_MAX
static const imd_ini_key drop_keys[K_BIAS] = {
    [K_NAME] = {"drop", "name", 0, 0, 0, 0},
    [K_RELEASE_ALTITUDE] = {"drop", "release_altitude_ft", IMD_INI_ABOVE_LO, 1, 0, 1e5},
    [K_PHI] = {"initial", "phi_deg", IMD_INI_REQUIRED, 1, -180, 180},
    [K_THETA] = {"initial", "theta_deg", IMD_INI_REQUIRED, 1, -IMD_KIN_THETA_MAX_DEG,
                 IMD_KIN_THETA_MAX_DEG},
    [K_PSI] = {"initial", "psi_deg", 0, 1, -180, 180},
    [K_Z0] = {"initial", "suspension_above_O_m", IMD_INI_REQUIRED, LENGTH},
    [K_G] = {"imu", "g_m_s2", IMD_INI_REQUIRED | IMD_INI_ABOVE_LO, 1, 0, 100},
    [K_AX] = {"imu", "ax_position_m", 0, 3, -IMD_KIN_LENGTH_MAX, IMD_KIN_LENGTH_MAX},
    [K_AY] = {"imu", "ay_position_m", 0, 3, -IMD_KIN_LENGTH_MAX, IMD_KIN_LENGTH_MAX},
    [K_AZ] = {"imu", "az_position_m", 0, 3, -IMD_KIN_LENGTH_MAX, IMD_KIN_LENGTH_MAX},
    [K_DERIVATIVE] = {"imu", "rate_derivative", 0, 0, 0, 0},
    [K_F1] = {"pitot", "F1", IMD_INI_REQUIRED | IMD_INI_ABOVE_LO, 1, 0, 10},
    [K_F2] = {"pitot", "F2", IMD_INI_ABOVE_LO, 1, 0, 10},
    [K_RAMP] = {"pitot", "F2_ramp_s", 0, 2, -IMD_KIN_TIME_MAX, IMD_KIN_TIME_MAX},
    [K_TEMPERATURE] = {"pitot", "temperature_C", IMD_INI_REQUIRED, 1, -100, 100},
    [K_PRESSURE] = {"pitot", "pressure_hPa", IMD_INI_REQUIRED, 1, 100, 1100},
    [K_SUBSTITUTE] = {"pitot", "substitute_until_s", 0, 0, 0, 0}, /* a time, or "always" */
    [K_CP] = {"points", "cp_z_m", 0, LENGTH},
    [K_NOSE] = {"points", "nose_z_m", 0, LENGTH},
    [K_REFERENCE] = {"points", "reference_z_m", 0, LENGTH},
    [K_STEP] = {"output", "step_s", 0, 1, IMD_KIN_STEP_MIN, IMD_KIN_STEP_MAX},
    [K_IC] = {"output", "initial_conditions_s", 0, TIME},
    [K_TOUCHDOWN] = {"output", "touchdown_s", IMD_INI_ABOVE_LO, 1, 0, IMD_KIN_TIME_MAX},
    [K_CALIBRATION_SET] = {"bias", "calibration_set", 0, 0, 0, 0},
};
#undef LENGTH
#undef TIME

typedef struct cfg_ctx {
    imd_kin_config *c;
    double temperature_C, pressure_hPa;
} cfg_ctx;

static imd_status drop_value(imd_ini *ini, int key, const char *value, const double *v,
                             void *user)
{
    cfg_ctx *x = user;
    imd_kin_config *c = x->c;
    const double deg = M_PI / 180;
    switch (key) {
    case K_NAME: snprintf(c->name, sizeof c->name, "%s", value); break;
    case K_RELEASE_ALTITUDE: c->release_altitude = v[0] * 0.3048; break; /* the international foot */
    case K_PHI: c->phi0 = v[0] * deg; break;
    case K_THETA: c->theta0 = v[0] * deg; break;
    case K_PSI: c->psi0 = v[0] * deg; break;
    case K_Z0: c->z0 = v[0]; break;
    case K_G: c->g = v[0]; break;
    case K_AX:
    case K_AY:
    case K_AZ: memcpy(c->accel_pos[key - K_AX], v, 3 * sizeof *v); break;
    case K_DERIVATIVE:
        if (strcmp(value, "trpls") != 0 && strcmp(value, "spline") != 0)
            return imd_ini_bad(ini, "not trpls or spline");
        c->spline_derivative = value[0] == 's';
        break;
    case K_F1: c->F1 = v[0]; break;
    case K_F2: c->F2 = v[0]; break;
    case K_RAMP:
        if (!(v[1] >= v[0]))
            return imd_ini_bad(ini, "the ramp must end after it starts");
        c->F2_t0 = v[0];
        c->F2_t1 = v[1];
        break;
    case K_TEMPERATURE: x->temperature_C = v[0]; break;
    case K_PRESSURE: x->pressure_hPa = v[0]; break;
    case K_SUBSTITUTE: {
        if (strcmp(value, "always") == 0) {
            c->t_sub = INFINITY;
            break;
        }
        static const imd_ini_key time = {"pitot", "substitute_until_s", 0, 1, -IMD_KIN_TIME_MAX,
                                         IMD_KIN_TIME_MAX};
        return imd_ini_numbers(ini, &time, value, &c->t_sub);
    }
    case K_CP: c->z_cp = v[0]; break;
    case K_NOSE: c->z_nose = v[0]; break;
    case K_REFERENCE: c->z_ref = v[0]; break;
    case K_STEP: c->step = v[0]; break;
    case K_IC: c->t_ic = v[0]; break;
    case K_TOUCHDOWN: c->t_touchdown = v[0]; break;
    case K_CALIBRATION_SET: {
        /* a set's name (calib's [set] name), compared with the stream's #@ calib.set */
        size_t len = strlen(value);
        if (len == 0 || len >= sizeof c->calibration_set ||
            strspn(value, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") != len)
            return imd_ini_bad(ini, "not a set name (letters, digits, '.', '_', '-'; 1-63)");
        memcpy(c->calibration_set, value, len + 1);
        break;
    }
    default: c->bias[key - K_BIAS] = v[0]; break; /* [bias]: one key per channel */
    }
    return IMD_OK;
}

imd_status imd_kin_config_read(imd_kin_config *c, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(c, 0, sizeof *c);
    c->F1 = c->F2 = 1;
    c->t_sub = -1;
    c->step = 0.1;
    c->t_ic = 0;
    imd_ini_key keys[K_N];
    memcpy(keys, drop_keys, sizeof drop_keys);
    for (int k = 0; k < IMD_KIN_NCH; k++) /* [bias]: named as the channels' columns */
        keys[K_BIAS + k] = (imd_ini_key){"bias", imd_kin_channel[k], 0, 1, -1e6, 1e6};
    cfg_ctx x = {.c = c};
    imd_status s = imd_ini_read(path, "drop configuration", keys, K_N, drop_value, &x, err);
    if (s)
        return s;
    /* the ideal gas: rho = p / (R T), R of dry air 287.05 J/(kg K) */
    c->rho = x.pressure_hPa * 100 / (287.05 * (x.temperature_C + 273.15));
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
    for (int k = 0; k < IMD_KIN_NCH + 3; k++)
        free(s->coef[k]);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        free(s->x[k]);
    for (int k = 0; k < 3; k++)
        free(s->rate_dot[k]);
    free(s->t);
    free(s->line);
    memset(s, 0, sizeof *s);
}

imd_status imd_kin_signals_init(imd_kin_signals *s, size_t n, const double *t,
                                double *const x[IMD_KIN_NCH], imd_err *err)
{
    memset(s, 0, sizeof *s);
    if (n < 3)
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "%zu samples: kin needs 3 or more", n);
    for (size_t i = 1; i < n; i++)
        if (!(t[i] > t[i - 1]))
            return imd_err_set(err, IMD_EINPUT, NULL, 0, "times must increase strictly");
    s->n = n;
    s->have_dp = x[IMD_KIN_DP] != NULL;
    s->t = malloc(n * sizeof *s->t);
    if (!s->t)
        goto oom;
    memcpy(s->t, t, n * sizeof *t);
    s->per_dt = (double)(n - 1) / (t[n - 1] - t[0]);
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
        s->coef[k] = malloc(4 * (n - 1) * sizeof **s->coef);
        if (!s->coef[k])
            goto oom;
        imd_steffen_coef(s->t, y, n, s->coef[k]);
    }
    return IMD_OK;
oom:
    imd_kin_signals_free(s);
    return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
}

imd_status imd_kin_signals_load(imd_kin_signals *s, imd_table *t, const imd_kin_config *c,
                                double *rate, imd_err *err)
{
    memset(s, 0, sizeof *s);
    size_t n = t->nrows ? t->nrows : 1;
    double *times = malloc(n * sizeof *times), *x[IMD_KIN_NCH] = {0};
    if (!times)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_status st = imd_table_times(t, times, rate, err);
    /* the record ends at touchdown: the landing's samples are left out (Sec. 3.8.5) */
    size_t keep = st ? 0 : c ? imd_kin_until_touchdown(c, times, t->nrows) : t->nrows;
    for (int k = 0; !st && k < IMD_KIN_NCH; k++) {
        int col = imd_in_col(&t->in, imd_kin_channel[k]);
        if (col < 0 && k == IMD_KIN_DP)
            continue; /* no Pitot channel: no airspeed */
        if (col < 0) {
            st = imd_err_set(err, IMD_EINPUT, t->in.name, 0, "no column '%s'", imd_kin_channel[k]);
            break;
        }
        size_t missing = 0;
        x[k] = malloc(n * sizeof *x[k]);
        st = x[k] ? imd_table_numbers(t, (size_t)col, x[k], &missing, err)
                  : imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        for (size_t r = 0; !st && missing && r < keep; r++)
            if (isnan(x[k][r]))
                st = imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                                 "column '%s' is missing at t = %g s: the kinematics need every "
                                 "sample (fftspec --fill linear bridges gaps)",
                                 imd_kin_channel[k], times[r]);
    }
    if (!st && keep < 3) /* as imd_kin_signals_init refuses it, with the stream's name */
        st = imd_err_set(err, IMD_EINPUT, t->in.name, 0, "%zu samples: kin needs 3 or more", keep);
    if (!st)
        st = imd_kin_signals_init(s, keep, times, x, err);
    if (!st) { /* the samples' lines, for a message of the integration's (imd_kin_run) */
        snprintf(s->name, sizeof s->name, "%s", t->in.name);
        s->line = malloc((s->n ? s->n : 1) * sizeof *s->line);
        if (s->line)
            memcpy(s->line, t->line, s->n * sizeof *s->line);
        else
            st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    if (!st)
        imd_table_drop_cells(t);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        free(x[k]);
    free(times);
    return st;
}

/* Where t lies among the samples: in interval i, d after its start; or at or
 * beyond an end (`end`: i is that sample), where the series hold their end
 * values.  One search serves every series at t: they share the times. */
typedef struct spot {
    size_t i;
    double d;
    int end;
} spot;

static spot spot_of(const imd_kin_signals *s, double t)
{
    const double *x = s->t;
    size_t n = s->n;
    if (t <= x[0])
        return (spot){0, 0, 1};
    if (t >= x[n - 1])
        return (spot){n - 1, 0, 1};
    /* the last sample not after t, the one GSL's search finds: the record's
     * times are uniform, so the guess from the mean step is right or one off;
     * a bisection settles any other case (and a NaN t: interval 0, a NaN value) */
    double u = (t - x[0]) * s->per_dt;
    size_t i = u > 0 ? (size_t)u : 0;
    i = i < n - 2 ? i : n - 2;
    if (t < x[i] || t >= x[i + 1]) {
        if (i > 0 && t < x[i] && t >= x[i - 1])
            i--;
        else if (i + 2 < n && t >= x[i + 1] && t < x[i + 2])
            i++;
        else {
            size_t lo = 0, hi = n - 1;
            while (hi - lo > 1) {
                size_t mid = (lo + hi) / 2;
                if (x[mid] > t)
                    hi = mid;
                else
                    lo = mid;
            }
            i = lo;
        }
    }
    return (spot){i, t - x[i], 0};
}

static const double *series(const imd_kin_signals *s, int k)
{
    return k < IMD_KIN_NCH ? s->x[k] : s->rate_dot[k - IMD_KIN_NCH];
}

static inline double value_at(const imd_kin_signals *s, int k, const spot *w)
{
    return w->end ? series(s, k)[w->i] : imd_steffen_eval(s->coef[k] + 4 * w->i, w->d);
}

static inline double slope_at(const imd_kin_signals *s, int k, const spot *w)
{
    return w->end ? 0 : imd_steffen_slope(s->coef[k] + 4 * w->i, w->d);
}

double imd_kin_signal_at(const imd_kin_signals *s, int k, double t, double *slope)
{
    spot w = spot_of(s, t);
    if (slope)
        *slope = slope_at(s, k, &w);
    return value_at(s, k, &w);
}

/* ---- the equations ---------------------------------------------------------------------- */

typedef struct inputs {
    double p, q, r, pd, qd, rd, a[3], dp, wN, wN_dot;
    int have_wN;
} inputs;

typedef struct run_ctx {
    const imd_kin_config *c;
    imd_kin_signals *s;
    int bad;      /* rhs met a slope of the state (0-8) that is not finite; -1: none */
    double bad_t; /* s: where */
} run_ctx;

double imd_kin_F2(const imd_kin_config *c, double t, double *dF2)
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
    const imd_kin_signals *s = x->s;
    spot w = spot_of(s, t); /* (the interpolation was a quarter of the run, through GSL) */
    in->p = value_at(s, IMD_KIN_P, &w) + c->bias[IMD_KIN_P];
    in->q = value_at(s, IMD_KIN_Q, &w) + c->bias[IMD_KIN_Q];
    in->r = value_at(s, IMD_KIN_R, &w) + c->bias[IMD_KIN_R];
    if (c->spline_derivative) { /* the slope of the same monotone cubic */
        in->pd = slope_at(s, IMD_KIN_P, &w);
        in->qd = slope_at(s, IMD_KIN_Q, &w);
        in->rd = slope_at(s, IMD_KIN_R, &w);
    } else { /* the seed's TRPLS values at the samples, interpolated (3.8.3) */
        in->pd = value_at(s, IMD_KIN_NCH + 0, &w);
        in->qd = value_at(s, IMD_KIN_NCH + 1, &w);
        in->rd = value_at(s, IMD_KIN_NCH + 2, &w);
    }
    for (int i = 0; i < 3; i++)
        in->a[i] = value_at(s, IMD_KIN_AX + i, &w) + c->bias[IMD_KIN_AX + i];
    in->have_wN = 0;
    in->wN = in->wN_dot = NAN;
    in->dp = 0;
    if (s->have_dp) {
        /* w_N = F1 F2(t) sqrt(2 dp / rho), dp in Pa (3.8.4); never the root of dp <= 0 */
        double dp = (value_at(s, IMD_KIN_DP, &w) + c->bias[IMD_KIN_DP]) * IMD_G_N;
        in->dp = dp; /* (not finite where a sample overflows the cubic: no "dp <= 0") */
        double ddp = slope_at(s, IMD_KIN_DP, &w) * IMD_G_N, dF2, F2 = imd_kin_F2(c, t, &dF2);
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
    run_ctx *x = params;
    const imd_kin_config *c = x->c;
    inputs in;
    read_inputs(x, t, &in);
    double phi = y[0], theta = y[1];
    double cth = cos(theta), sth = sin(theta), sph = sin(phi), cph = cos(phi);
    if (fabs(cth) < 1e-9)
        return GSL_EBADFUNC; /* Eqn 2.21 is singular at theta = +-90 deg */
    /* Eqn 2.21 (tan theta from the sine and cosine at hand) */
    dy[0] = in.p + (in.q * sph + in.r * cph) * sth / cth;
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
    /* L_IO (Eqn 2.23) as imd_axes_lio computes it, from the sines and cosines
     * already at hand: a third of the run was these functions */
    double sps = sin(y[2]), cps = cos(y[2]);
    const double L[3][3] = {{cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps},
                            {cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps},
                            {-sth, sph * cth, cph * cth}};
    double VP[3] = {u + q * c->z_ref, v - p * c->z_ref, w};
    for (int i = 0; i < 3; i++)
        dy[6 + i] = L[i][0] * VP[0] + L[i][1] * VP[1] + L[i][2] * VP[2];
    /* a sample far out of range overflows the products (q * q, the cubics' terms): the
     * integration stops at once, rather than carry NaN's the step control lets pass (the
     * state is made of the slopes: an output row's check has the rest).  One sum asks all
     * nine slopes; only when it is not finite (or overflows) is each asked */
    double sum = dy[0] + dy[1] + dy[2] + dy[3] + dy[4] + dy[5] + dy[6] + dy[7] + dy[8];
    for (int i = 0; !isfinite(sum) && i < 9; i++)
        if (!isfinite(dy[i])) {
            x->bad = i;
            x->bad_t = t;
            return GSL_EBADFUNC;
        }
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
    s->dp = in.dp;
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
    imd_axes_lio(s->phi, s->theta, s->psi, L);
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

/* ---- quantities that are not finite ----------------------------------------------------- */

static const char *const state_name[9] = {"phi", "theta", "psi", "u_O", "v_O",
                                          "w_O", "X_P", "Y_P", "Z_P"};

/* The first of an output row's quantities that is not finite, or NULL (w_N is NAN where
 * there is no airspeed and gamma_printed at 0/0, both by design: neither is ever infinite;
 * a dp that is not finite would pass for "not positive", no airspeed). */
static const char *nonfinite_quantity(const imd_kin_state *s)
{
    const double v[] = {s->phi, s->theta, s->psi, s->u, s->v, s->w, s->X, s->Y, s->Z,
                        s->p, s->q, s->r, s->uP, s->vP, s->wP, s->Vcp, s->alpha_cp,
                        s->beta_cp, s->Vnose, s->alpha_r_nose, s->attitude, s->gamma,
                        s->omega_I[0], s->omega_I[1], s->omega_I[2], s->omega_XY, s->delta,
                        s->dp, isnan(s->wN) ? 0 : s->wN,
                        isnan(s->gamma_printed) ? 0 : s->gamma_printed};
    static const char *const name[] = {
        "phi", "theta", "psi", "u_O", "v_O", "w_O", "X_P", "Y_P", "Z_P", "p", "q", "r", "u_P",
        "v_P", "w_P", "V_cp", "alpha_cp", "beta_cp", "V_nose", "alpha_r_nose", "attitude",
        "gamma", "omega_X", "omega_Y", "omega_Z", "omega_XY", "delta", "dp", "w_N",
        "gamma_printed"};
    _Static_assert(sizeof v / sizeof v[0] == sizeof name / sizeof name[0], "one name a value");
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i]))
            return name[i];
    return NULL;
}

/* The integration's refusal at t, for the cause fmt gives.  Its cause is a sample far out of
 * its range (the signals are finite numbers: imd_kin_signals_load), so the message names, by
 * its line, the sample that stands out most from its channel (|x| over the channel's median
 * |x|) among those the state at t was built from: every one before t, and the two after t's
 * interval that Steffen's and the TRPLS slopes' cubics reach (a sample of dp = 1e200 mmH2O
 * at 1.9 s, through the w_N it substitutes, stops the demo's integration at 3 s). */
static imd_status refuse_at(const imd_kin_signals *s, double t, imd_err *err, const char *fmt,
                            ...) __attribute__((format(printf, 4, 5)));
static imd_status refuse_at(const imd_kin_signals *s, double t, imd_err *err, const char *fmt,
                            ...)
{
    double *abs_x = malloc(s->n * sizeof *abs_x), most = -1;
    if (!abs_x)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    spot w = spot_of(s, t);
    size_t hi = w.i + 3 < s->n ? w.i + 3 : s->n - 1, at = 0;
    int ch = 0;
    for (int k = 0; k < IMD_KIN_NCH; k++) {
        if (k == IMD_KIN_DP && !s->have_dp)
            continue;
        for (size_t i = 0; i < s->n; i++)
            abs_x[i] = fabs(s->x[k][i]);
        double median = fmax(gsl_stats_select(abs_x, 1, s->n, s->n / 2), DBL_MIN);
        for (size_t i = 0; i <= hi; i++)
            if (fabs(s->x[k][i]) / median > most)
                most = fabs(s->x[k][i]) / median, at = i, ch = k;
    }
    free(abs_x);
    char cause[IMD_ERR_MSG], v[32];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cause, sizeof cause, fmt, ap);
    va_end(ap);
    imd_format_double(v, sizeof v, s->x[ch][at]);
    return imd_err_set(err, IMD_EINPUT, s->name[0] ? s->name : NULL, s->line ? s->line[at] : 0,
                       "%s (the sample that stands out most until there: %s = %s at t = %g s)",
                       cause, imd_kin_channel[ch], v, s->t[at]);
}

/* ---- the output times ------------------------------------------------------------------ */

/* x as mantissa * 10^exp when its shortest round-trip decimal (imd_format_double) has at
 * most 15 digits; -1 otherwise. */
static int decimal_of(double x, long long *mantissa, int *exp10)
{
    char buf[40];
    imd_format_double(buf, sizeof buf, x);
    long long m = 0;
    int digits = 0, e = 0, neg = 0;
    const char *p = buf;
    if (*p == '-')
        neg = 1, p++;
    for (int frac = 0; *p && *p != 'e'; p++) {
        if (*p == '.') {
            frac = 1;
            continue;
        }
        if (digits || *p != '0')
            digits++;
        if (digits > 15)
            return -1;
        m = m * 10 + (*p - '0');
        e -= frac;
    }
    if (*p == 'e')
        e += (int)strtol(p + 1, NULL, 10); /* our own "%g" exponent: e-05, e+17 */
    *mantissa = neg ? -m : m;
    *exp10 = e;
    return 0;
}

imd_status imd_kin_grid_make(const imd_kin_config *c, const imd_kin_signals *sig,
                             imd_kin_grid *g, imd_err *err)
{
    memset(g, 0, sizeof *g);
    double t0 = sig->t[0], last = sig->t[sig->n - 1], t_end = last - 0.2; /* as the seed (3.8.5) */
    double slack = 1e-9 * c->step; /* for times that are decimals off by a rounding */
    if (!(t_end >= t0 - slack))
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "the record is %g s long: kin's output ends 0.2 s before the last "
                           "sample (Sec. 3.8.5), so it needs 0.2 s or more", last - t0);
    if (c->step > last - t0 + slack)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the output step %g s is longer than the record (%g s)", c->step,
                           last - t0);
    double rows = floor((t_end - t0) / c->step + 1e-9) + 1;
    if (!(rows <= IMD_KIN_ROWS_MAX))
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "%g s every %g s would be %.3g output rows: more than %d", t_end - t0,
                           c->step, rows, IMD_KIN_ROWS_MAX);
    if (!(c->step >= 1e3 * DBL_EPSILON * fmax(fabs(t0), fabs(last))))
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "times near %g s cannot be told apart by the output step %g s", last,
                           c->step);
    g->t0 = t0, g->step = c->step, g->n = rows > 1 ? (size_t)rows : 1;
    long long m0, ms;
    int e0, es;
    if (decimal_of(t0, &m0, &e0) == 0 && decimal_of(c->step, &ms, &es) == 0) {
        int e = e0 < es ? e0 : es; /* both as integers of 10^e */
        const double limit = 9007199254740992.0; /* 2^53: every integer below is a double */
        double a = (double)m0 * pow(10, e0 - e), b = (double)ms * pow(10, es - e);
        if (e >= -22 && e <= 22 && fabs(a) + (double)(g->n - 1) * fabs(b) < limit) {
            g->first = (long long)a, g->per_step = (long long)b;
            g->scale = pow(10, abs(e)); /* exact: 10^22 is the last power of ten a double holds */
            g->decimal = e < 0 ? -1 : 1;
        }
    }
    g->t_end = imd_kin_grid_time(g, g->n - 1);
    return IMD_OK;
}

double imd_kin_grid_time(const imd_kin_grid *g, size_t k)
{
    if (!g->decimal)
        return g->t0 + (double)k * g->step;
    /* one rounding: the exact integer divided by an exact power of ten (or multiplied) */
    double whole = (double)(g->first + (long long)k * g->per_step);
    return g->decimal < 0 ? whole / g->scale : whole * g->scale;
}

imd_status imd_kin_ic_row(const imd_kin_config *c, const imd_kin_grid *g, size_t *k, imd_err *err)
{
    double at = (c->t_ic - g->t0) / g->step, slack = 1e-6;
    if (at < -slack)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the initial-conditions time %g s lies before the output's start (%g s)",
                           c->t_ic, g->t0);
    if (at > (double)(g->n - 1) + slack)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the initial-conditions time %g s lies past the output's end (%g s)",
                           c->t_ic, g->t_end);
    double row = floor(at + 0.5);
    if (fabs(at - row) > slack)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the initial-conditions time %g s is not an output time (%g s every "
                           "%g s)", c->t_ic, g->t0, g->step);
    *k = (size_t)row;
    return IMD_OK;
}

/* The work the driver may do between t and target: 1000 steps per input sample in the span
 * and 2000 more (the demo drop takes 2 a sample with rk8pd, 18 with msadams). */
static unsigned long bound_work(gsl_odeiv2_driver *d, const imd_kin_signals *sig, double t,
                                double target)
{
    double dt = (sig->t[sig->n - 1] - sig->t[0]) / (double)(sig->n - 1);
    unsigned long nmax = (unsigned long)(1000 * (2 + ceil((target - t) / dt)));
    gsl_odeiv2_driver_set_nmax(d, nmax);
    return nmax;
}

/* The first time after t, and not after target, where a step must end: the next sample,
 * where two of the inputs' cubics join with a jump in their second derivative, or where
 * F2's ramp bends or the substitution ends.  A one-step method that stops there meets
 * only smooth inputs; across a join it would take small steps to find it. */
static double next_join(const run_ctx *x, double t, double target)
{
    const imd_kin_signals *s = x->s;
    const imd_kin_config *c = x->c;
    double next = target;
    if (t < s->t[0])
        next = fmin(next, s->t[0]);
    else if (t < s->t[s->n - 1])
        next = fmin(next, s->t[spot_of(s, t).i + 1]);
    const double bends[] = {c->F2_t0, c->F2_t1, c->t_sub};
    for (size_t i = 0; i < sizeof bends / sizeof bends[0]; i++)
        if (bends[i] > t && bends[i] < next)
            next = bends[i];
    return next;
}

imd_status imd_kin_run(const imd_kin_config *c, imd_kin_signals *sig, imd_kin_sink sink,
                       void *user, imd_kin_result *res, imd_err *err)
{
    memset(res, 0, sizeof *res);
    imd_kin_grid g;
    imd_status status = imd_kin_grid_make(c, sig, &g, err);
    if (status)
        return status;
    size_t k_ic;
    int want_ic = imd_kin_ic_row(c, &g, &k_ic, NULL) == IMD_OK;
    run_ctx x = {c, sig, -1, 0};
    gsl_odeiv2_system sys = {rhs, NULL, 9, &x};
    const gsl_odeiv2_step_type *stepper[] = {gsl_odeiv2_step_rk8pd, gsl_odeiv2_step_msadams};
    double tol = c->tolerance > 0 ? c->tolerance : 1e-10;
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, stepper[c->integrator],
                                                         c->step / 10, tol, tol);
    if (!d)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    double t0 = g.t0;
    /* initial state: the Euler angles from film; V_O(0) = w(0) x (0, 0, z0), the
     * pendulum about a suspension point z0 above O (C2.8; docs/kin.md) */
    inputs in;
    read_inputs(&x, t0, &in);
    double y[9] = {c->phi0, c->theta0, c->psi0, in.q * c->z0, -in.p * c->z0, 0, 0, 0, 0};
    double L[3][3];
    imd_axes_lio(c->phi0, c->theta0, c->psi0, L);
    for (int i = 0; i < 3; i++) /* P starts where the body puts it: I is at O */
        y[6 + i] = L[i][2] * c->z_ref;
    double t = t0;
    unsigned long nmax = 0;
    for (size_t k = 0; k < g.n; k++) {
        double target = imd_kin_grid_time(&g, k);
        if (target > t) {
            int rc = GSL_SUCCESS;
            double to = t;
            while (rc == GSL_SUCCESS && t < target) {
                to = next_join(&x, t, target);
                nmax = bound_work(d, sig, t, to);
                rc = gsl_odeiv2_driver_apply(d, &t, to, y);
                res->steps += d->n;
                if (rc == GSL_SUCCESS && t == c->t_sub) {
                    /* the substitution ends here: the integration goes on from w_N at
                     * t_sub itself */
                    read_inputs(&x, t, &in);
                    if (in.have_wN) {
                        y[5] = in.wN;
                        gsl_odeiv2_driver_reset(d);
                    }
                }
            }
            if (rc == GSL_SUCCESS && substituting(c, t)) {
                /* w_O is w_N here: the state takes it at every output step, so
                 * that the integration goes on from it after t_sub */
                read_inputs(&x, t, &in);
                if (in.have_wN && y[5] != in.wN) {
                    y[5] = in.wN;
                    gsl_odeiv2_driver_reset(d);
                }
            }
            if (rc == GSL_EBADFUNC && x.bad >= 0) {
                status = refuse_at(sig, x.bad_t, err,
                                   "the slope of %s is not finite at t = %g s: the integration "
                                   "cannot follow the signals",
                                   state_name[x.bad], x.bad_t);
                break;
            }
            if (rc == GSL_EBADFUNC || fabs(cos(y[1])) < sin(0.5 * M_PI / 180)) {
                res->stopped_theta = 1;
                res->theta_stop = y[1];
                break;
            }
            if (rc == GSL_EMAXITER) {
                status = refuse_at(sig, t, err,
                                   "the integration cannot follow the signals at t = %g s: "
                                   "more than %lu steps before t = %g s",
                                   t, nmax, to);
                break;
            }
            if (rc != GSL_SUCCESS) {
                status = refuse_at(sig, t, err, "the integration failed at t = %g s (GSL: %s)",
                                   t, gsl_strerror(rc));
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
        const char *bad = nonfinite_quantity(&s);
        if (bad) {
            status = refuse_at(sig, target, err,
                               "%s is not finite at t = %g s: the integration cannot follow "
                               "the signals",
                               bad, target);
            break;
        }
        res->no_airspeed += s.no_airspeed;
        if (want_ic && k == k_ic) {
            res->ic = s;
            res->have_ic = 1;
        }
        res->t_end = target;
        if (sink && sink(&s, user) != 0) {
            status = imd_err_set(err, IMD_EIO, NULL, 0, "write failed");
            break;
        }
    }
    gsl_odeiv2_driver_free(d);
    return status;
}
