/* imd_fit: a drop's bias corrections by nonlinear least squares.
 *
 * The seed found its a_x and a_y corrections by trial and error (Secs
 * 3.8.7-3.8.8, L1227-1243): adjusted until w_P fitted the Pitot airspeed w_N
 * and the monotonic divergences of u_P, v_P and V_rcp were gone.  Here GSL's
 * gsl_multifit_nlinear (trust region, Levenberg-Marquardt) adjusts the chosen
 * corrections, each evaluation of the residuals a run of the kinematics
 * (imd_kin_run).  The residuals (docs/kinfit.md), in m/s, each group times
 * its weight:
 *   pitot  w_P - w_N where w_N exists (dp > 0), after the substitution window
 *          (before it w_P is w_N) and inside the Pitot window;
 *   drift  over the rigid-body window, the horizontal velocity of P in level
 *          (inertial) axes, X and Y, each less its mean over the window: a
 *          parachute drifting with a steady wind keeps it constant, and an
 *          uncorrected bias makes it diverge;
 *   vcp    V_rcp, the resultant speed at the canopy's cp, less its window mean.
 * The standard errors come from the Jacobian and the residuals: their
 * variance, and their autocorrelation within each group (the swing and the
 * integrated noise are not white), by Morelli and Klein's correction of the
 * least-squares covariance for coloured residuals; to which is added what
 * the residuals cannot show whole, the sensors' noise (an error of the
 * attitude reads as an accelerometer bias of g times the tilt), propagated
 * by Monte Carlo through the kinematics at the noise level found in each
 * channel, with the film's uncertainty of the initial angles. */
#ifndef IMD_FIT_H
#define IMD_FIT_H

#include <stddef.h>

#include "imd_err.h"
#include "imd_kin.h"

enum { IMD_FIT_MAXPAR = 6 }; /* p q r ax ay az: the channels IMD_KIN_P .. IMD_KIN_AZ */

enum { IMD_FIT_PITOT, IMD_FIT_DRIFT_X, IMD_FIT_DRIFT_Y, IMD_FIT_VCP, IMD_FIT_NGROUPS };

/* The groups' names as the tool and the docs use them. */
extern const char *const imd_fit_group[IMD_FIT_NGROUPS];

typedef struct imd_fit_config {
    int free[IMD_KIN_NCH];        /* 1: the channel's correction is fitted (p .. az only) */
    double drift_t0, drift_t1;    /* s: the rigid-body window of the drift and vcp groups */
    double pitot_t0, pitot_t1;    /* s: the Pitot group's window (and after the substitution) */
    double weight[IMD_FIT_NGROUPS]; /* s/m; 0 leaves a group out */
    long min_rows;                /* the fewest rows a weighted group may have */
    double attitude_sd;           /* rad: the initial phi and theta's uncertainty (film) */
    int mc;                       /* realisations of the sensors' noise; 0: none */
    int max_iter;                 /* trust-region iterations */
} imd_fit_config;

/* a_x and a_y free (the seed's, Sec. 3.8.7); the drift window from the
 * configuration's rigid-body time (its initial-conditions time) to the end,
 * the Pitot window the whole record; weights 10 s/m for the Pitot's, 1 for
 * the others; 20 rows; 50 iterations; 20 realisations of the noise; no film
 * uncertainty. */
void imd_fit_defaults(imd_fit_config *f, const imd_kin_config *c);

/* What the fit looks at, one entry per output row of a run. */
typedef struct imd_fit_track {
    size_t n, cap;
    double *t, *uP, *vP, *wP, *wN; /* s, m/s (P in body axes), m/s; wN NAN where none */
    double *VX, *VY, *Vcp, *Z;     /* m/s: P in level axes; the cp's speed; m: Z of P */
    unsigned char *group;          /* bit g: the row is in group g */
    double *block;                 /* the one allocation behind the arrays */
} imd_fit_track;

typedef struct imd_fit_result {
    int npar;
    int ch[IMD_FIT_MAXPAR];       /* the free channels, in channel order */
    double start[IMD_FIT_MAXPAR]; /* the starting corrections (the configuration's) */
    double value[IMD_FIT_MAXPAR]; /* the fitted corrections, in each channel's unit */
    double se[IMD_FIT_MAXPAR];    /* standard errors: both shares below */
    double se_fit[IMD_FIT_MAXPAR]; /* the fit's: the residuals' variance and autocorrelation */
    double se_sensors[IMD_FIT_MAXPAR]; /* the sensors' noise propagated (Monte Carlo) */
    double se_white[IMD_FIT_MAXPAR]; /* the fit's if the residuals were white */
    double noise[IMD_KIN_NCH];    /* each channel's white-noise level, in its unit */
    double corr[IMD_FIT_MAXPAR][IMD_FIT_MAXPAR]; /* correlations of the estimates */
    long n[IMD_FIT_NGROUPS];      /* rows in each group */
    double rms_start[IMD_FIT_NGROUPS], rms_fit[IMD_FIT_NGROUPS]; /* m/s, unweighted */
    double cost_start, cost_fit;  /* rms of all weighted residuals (no unit) */
    long runs;                    /* runs of the kinematics */
    long iterations;
    double fallen_start, fallen_fit; /* m: Z of P at the last row less at the first */
    double t_first, t_last;       /* s: the rows' times */
    imd_fit_track track_start, track_fit;
} imd_fit_result;

/* Fit cfg's corrections of the free channels, starting from cfg->bias.
 * IMD_EINPUT, with the cause, when the fit cannot give a result: a group
 * with too few rows (no Pitot airspeed after the substitution, say), a
 * correction the residuals cannot see or cannot tell from another (a
 * singular Jacobian), no convergence in max_iter iterations, a run of the
 * kinematics that fails or stops at theta = +-90 deg.  Free res with
 * imd_fit_free, whatever the status. */
imd_status imd_fit_run(const imd_kin_config *cfg, imd_kin_signals *sig, const imd_fit_config *f,
                       imd_fit_result *res, imd_err *err);
void imd_fit_free(imd_fit_result *res);

#endif
