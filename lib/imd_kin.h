/* imd_kin: the seed's programme KIN (Sec. 3.8.5, App. C2, Secs 2.3.4, 3.8.3,
 * 3.8.4): calibrated rates and accelerations to Euler angles, velocities,
 * trajectory, airspeed and the simulator's initial conditions.
 *
 * Axes (App. C2.1): body Oxyz with Oz down the axis of symmetry, O the IMU's
 * virtual origin; inertial IXYZ with I at O at t = 0 and IZ down the local
 * vertical.  Euler angles phi, theta, psi as Eqn 2.21/2.23 (L_IO). */
#ifndef IMD_KIN_H
#define IMD_KIN_H

#include <stddef.h>

#include "imd_err.h"
#include "imd_table.h"

/* Standard gravity, m/s^2 (the calibration tables' "Gn"); also the pascals
 * in a millimetre of water (dp_mmH2O to Pa). */
#define IMD_G_N 9.80665

enum { IMD_KIN_P, IMD_KIN_Q, IMD_KIN_R, IMD_KIN_AX, IMD_KIN_AY, IMD_KIN_AZ, IMD_KIN_DP,
       IMD_KIN_NCH };

/* The column names of kin's input channels, in the order above (units in the names). */
extern const char *const imd_kin_channel[IMD_KIN_NCH];

/* The ranges a drop configuration's numbers are held to (docs/kin.md). */
#define IMD_KIN_STEP_MIN 1e-4       /* s: the output step */
#define IMD_KIN_STEP_MAX 1e4
#define IMD_KIN_TIME_MAX 1e9        /* s: times given (the initial conditions', the ramp's) */
#define IMD_KIN_LENGTH_MAX 1000     /* m: points on the axis, lever arms */
#define IMD_KIN_THETA_MAX_DEG 89.5  /* theta0: kin stops within 0.5 deg of +-90 (Eqn 2.21) */

/* GSL odeiv2 steppers for the kinematics, in the order of their names "rk8pd msadams":
 * Prince-Dormand 8(9), a one-step method that starts afresh at each sample, where the
 * inputs' cubics meet with a jump in their second derivative; and variable-order Adams,
 * the seed's kind, whose history carries every such jump (docs/kin.md measures both). */
typedef enum imd_kin_integrator { IMD_KIN_RK8PD, IMD_KIN_MSADAMS } imd_kin_integrator;
#define IMD_KIN_INTEGRATORS "rk8pd msadams"

/* A drop's reduction configuration (drops/NAME.ini; format in docs/kin.md). */
typedef struct imd_kin_config {
    char name[96];
    double phi0, theta0, psi0;   /* rad: the initial Euler angles (from film; psi0 = 0) */
    double z0;                   /* m: the suspension point lies z0 above O on the axis (C2.8) */
    double g;                    /* m/s^2: local gravity (C2.6) */
    double accel_pos[3][3];      /* m: the x, y, z accelerometers' centres wrt O (C2.7) */
    double bias[IMD_KIN_NCH];    /* added to each channel, in its unit */
    char calibration_set[64];    /* the calibration set the corrections belong to; "": none */
    double rho;                  /* kg/m^3: from the station's temperature and pressure */
    double F1, F2;               /* Pitot factors (3.8.4): U_inf/U_i and the canopy's */
    double F2_t0, F2_t1;         /* s: F2 ramps from 1 at F2_t0 to F2 at F2_t1 (Fig. 3.52) */
    double t_sub;                /* s: w_N replaces w_O until then (C2.4); INFINITY: always */
    double z_cp, z_nose, z_ref;  /* m: points on the axis: canopy cp, store nose, P of the ICs */
    int spline_derivative;       /* 1: p' q' r' from the interpolant's slope, not TRPLS */
    double step;                 /* s: output step */
    double t_ic;                 /* s: time of the initial conditions */
    double t_touchdown;          /* s: the record ends at touchdown (Table 3.3); 0: not given */
    double release_altitude;     /* m: [drop] release_altitude_ft, an upper bound of the
                                  * distance fallen (Sec. 3.8.7); 0: not given */
    imd_kin_integrator integrator; /* IMD_KIN_RK8PD unless asked (docs/kin.md) */
    double tolerance;            /* the integrator's absolute and relative; 0: 1e-10 */
} imd_kin_config;

imd_status imd_kin_config_read(imd_kin_config *c, const char *path, imd_err *err);

/* The sampled inputs, interpolated between samples by Steffen's monotone cubic
 * (as calib's curves: imd_steffen, GSL's to the bit), and the rate derivatives
 * at the samples by the seed's TRPLS rule (3.8.3). */
typedef struct imd_kin_signals {
    size_t n;
    double *t;
    double *x[IMD_KIN_NCH];   /* p q r (rad/s), ax ay az (m/s^2), dp (mm H2O) */
    double *rate_dot[3];      /* p', q', r' at the samples (rad/s^2) */
    int have_dp;
    double *coef[IMD_KIN_NCH + 3]; /* each series' cubics, 4 an interval (imd_steffen_coef) */
    double per_dt;                 /* 1/s: intervals per second, to guess t's interval */
    char name[256];                /* the stream they came from, for messages; "": none */
    long *line;                    /* each sample's line in it; NULL: not known */
} imd_kin_signals;

/* How many of the n samples (times increasing) lie at or before the configuration's
 * touchdown: the seed's record ends at impact, and its output 0.2 s before (Sec. 3.8.5,
 * Sec. 4.3: "179.3 m at 0.2 s before impact").  All n when no touchdown is given. */
size_t imd_kin_until_touchdown(const imd_kin_config *c, const double *t, size_t n);

/* kin's inputs from a stream read whole: t_s uniform (imd_table_times, *rate
 * the sample rate), the six channels of imd_kin_channel with every sample and
 * dp_mmH2O when there (no Pitot channel: no airspeed), up to c's touchdown
 * (imd_kin_until_touchdown; c may be NULL: every sample).  IMD_EINPUT names a
 * missing column, or the line and time of a missing sample.  The table's
 * cells are dropped after (its header and metadata stay); s->n is the samples
 * kept; s->name and s->line name the stream and the samples' lines. */
imd_status imd_kin_signals_load(imd_kin_signals *s, imd_table *t, const imd_kin_config *c,
                                double *rate, imd_err *err);

/* Take the n samples (times strictly increasing); copies them. */
imd_status imd_kin_signals_init(imd_kin_signals *s, size_t n, const double *t,
                                double *const x[IMD_KIN_NCH], imd_err *err);
void imd_kin_signals_free(imd_kin_signals *s);

/* Series k at t: a channel of imd_kin_channel (no bias added), or IMD_KIN_NCH + j
 * the TRPLS derivative of rate j; Steffen's cubic between the samples (the value
 * of gsl_interp_steffen's gsl_interp_eval to the bit), the end sample's value
 * outside them.  *slope (when not NULL): the cubic's slope there (gsl_interp_eval_deriv's;
 * 0 outside the samples). */
double imd_kin_signal_at(const imd_kin_signals *s, int k, double t, double *slope);

/* The TRPLS rule: the mean of the backward and forward slopes when both have
 * the same sign, else zero; one-sided at the ends. */
void imd_trpls(const double *t, const double *x, size_t n, double *dx);

/* One output row. */
typedef struct imd_kin_state {
    double t;
    double phi, theta, psi;          /* rad */
    double p, q, r;                  /* rad/s, bias-corrected */
    double u, v, w;                  /* m/s: O in body axes */
    double X, Y, Z;                  /* m: the reference point P in inertial axes */
    double uP, vP, wP;               /* m/s: P in body axes */
    double ucp, vcp, wcp, Vcp;       /* m/s: the canopy centre of pressure */
    double alpha_cp, beta_cp;        /* rad (2.10, 2.11) */
    double Vnose, alpha_r_nose;      /* m/s, rad: resultant at the nose (2.7, 2.8) */
    double wN;                       /* m/s: Pitot airspeed at the nose; NAN: none */
    double dp;                       /* Pa: the Pitot pressure it is from; 0: no Pitot channel */
    double attitude, gamma;          /* rad (2.28; 2.29 read as the axis's azimuth in IXY) */
    double gamma_printed;            /* rad: 2.29 as printed, atan(-sin phi cot theta); NAN: 0/0 */
    double omega_I[3], omega_XY, delta; /* rad/s, rad/s, rad (2.30-2.33) */
    int substituted;                 /* w_O was w_N here */
    int no_airspeed;                 /* dp <= 0 where w_N was wanted */
} imd_kin_state;

typedef int (*imd_kin_sink)(const imd_kin_state *s, void *user);

typedef struct imd_kin_result {
    double t_end;        /* the last output time */
    int stopped_theta;   /* integration stopped: theta within 0.5 deg of +-90 deg */
    double theta_stop;   /* rad */
    long no_airspeed;    /* rows where w_N was wanted but dp <= 0 */
    imd_kin_state ic;    /* the state at cfg->t_ic (if reached) */
    int have_ic;
    unsigned long steps; /* the integrator's steps (accepted: GSL's driver counts those) */
} imd_kin_result;

/* The output times t_k = t0 + k step, k = 0 .. n - 1, from the first sample
 * to 0.2 s before the last (as the seed, 3.8.5).  When t0 and the step are
 * decimals of at most 15 digits, t_k is the double nearest the exact decimal
 * (0.1 s gives 0.3, never 0.30000000000000004), as decode's times are. */
#define IMD_KIN_ROWS_MAX 1000000 /* output rows at most (docs/kin.md) */
typedef struct imd_kin_grid {
    double t0, step, t_end; /* s: the first and last output times */
    size_t n;
    long long first, per_step; /* decimal: t_k = (first + k per_step) 10^(+-e) */
    double scale;              /* 10^e */
    int decimal;               /* -1: divide by scale, 1: multiply, 0: t0 + k step */
} imd_kin_grid;

/* The grid of cfg->step over the samples.  Refused: a record shorter than
 * 0.2 s (IMD_EINPUT), a step longer than the record (IMD_EUSAGE), more than
 * IMD_KIN_ROWS_MAX rows, or times too large to be told apart a step
 * (IMD_EINPUT). */
imd_status imd_kin_grid_make(const imd_kin_config *cfg, const imd_kin_signals *sig,
                             imd_kin_grid *g, imd_err *err);
double imd_kin_grid_time(const imd_kin_grid *g, size_t k);

/* The output row of cfg->t_ic: IMD_EUSAGE when it lies before the first, after
 * the last, or between two output times. */
imd_status imd_kin_ic_row(const imd_kin_config *cfg, const imd_kin_grid *g, size_t *k,
                          imd_err *err);

/* F2's unity-ramp-constant gain at t (Fig. 3.52): 1 until the ramp starts, F2 after it
 * ends, linear between; *dF2 its slope, 1/s. */
double imd_kin_F2(const imd_kin_config *c, double t, double *dF2);

/* Integrate (GSL odeiv2's driver, cfg->integrator, cfg->tolerance) over
 * imd_kin_grid_make's times, calling sink at every output step.  The driver stops
 * at every sample time (and at the ends of F2's ramp and of the substitution),
 * where the inputs' cubics join, so that no step straddles a join.  It may take
 * at most 1000 steps per input sample (and 2000 more) in one output step: a
 * signal it cannot follow (one sample of 1e8 rad/s) stops it with IMD_EINPUT and
 * the time, instead of running for minutes.  A slope of the state (at any of
 * the driver's evaluations) or an output row's quantity, the state among them,
 * that is not finite (one sample of 1e308 rad/s overflows them) is IMD_EINPUT
 * too, naming the quantity and the time.  Each of these refusals (and GSL's
 * failures) names, by its line in sig's stream (sig->line), the sample that
 * stands out most until there; the rows before it have gone to the sink, that
 * row and the result's ic have not. */
imd_status imd_kin_run(const imd_kin_config *cfg, imd_kin_signals *sig, imd_kin_sink sink,
                       void *user, imd_kin_result *res, imd_err *err);


#endif
