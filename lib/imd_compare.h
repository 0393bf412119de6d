/* imd_compare: the simulated descent laid over the reduced one, as the seed
 * judges its model (Sec. 4.3, 4.4): the differences of the quantities both
 * streams carry on their common time, the distance fallen by P at the same
 * instant since the measured stream's start, the release (Table 4.1), the mean descent speed (Table 3.4), and the mean
 * frequency, damping and peak amplitude of phi, theta and the attitude of each
 * ("good agreement ... between the mean frequency and mean peak amplitude",
 * L1399). */
#ifndef IMD_COMPARE_H
#define IMD_COMPARE_H

#include <stddef.h>

#include "imd_err.h"
#include "imd_peaks.h"
#include "imd_table.h"

/* The quantities compared, as kin and sim name them; the first ones every
 * stream must carry. */
enum {
    IMD_CMP_PHI, IMD_CMP_THETA, IMD_CMP_ATTITUDE, IMD_CMP_UP, IMD_CMP_VP, IMD_CMP_WP,
    IMD_CMP_ALPHA_CP, IMD_CMP_ZP, IMD_CMP_NREQUIRED,
    IMD_CMP_PSI = IMD_CMP_NREQUIRED, IMD_CMP_VCP, IMD_CMP_BETA_CP, IMD_CMP_XP, IMD_CMP_YP,
    IMD_CMP_NCOLS
};
extern const char *const imd_compare_column[IMD_CMP_NCOLS];
/* 1 for the angles that wrap at +-180 deg (psi, beta): unwrapped to interpolate,
 * their differences wrapped back */
extern const int imd_compare_wraps[IMD_CMP_NCOLS];

/* One stream's motion: its times and the columns it has (NULL where it has none). */
typedef struct imd_track {
    const char *name;
    size_t n;
    double *t;
    double *col[IMD_CMP_NCOLS];
} imd_track;

/* The track of a stream read whole: t_s strictly increasing, every required
 * column there and complete; IMD_EINPUT naming the stream otherwise. */
imd_status imd_track_from_table(imd_track *tr, const imd_table *t, imd_err *err);
void imd_track_free(imd_track *tr);

/* The three signals whose oscillation is compared, each stream's. */
enum { IMD_CMP_OSC_PHI, IMD_CMP_OSC_THETA, IMD_CMP_OSC_ATTITUDE, IMD_CMP_NOSC };

typedef struct imd_comparison {
    double t0, t1;       /* the common window */
    size_t n;            /* rows: the measured stream's samples in it */
    double *t;
    double *measured[IMD_CMP_NCOLS], *simulated[IMD_CMP_NCOLS]; /* NULL: not both have it */
    double rms[IMD_CMP_NCOLS];          /* of simulated - measured, NAN where not compared */
    double t_release;    /* the measured stream's first time: kin's is the release */
    double fallen[2];    /* m: P's fall from there to t1, measured and simulated (Table 4.1) */
    double window_fallen[2]; /* m: P's fall over the window (the seed's comparison interval) */
    double descent[2];   /* mean descent speed over the window (m/s) */
    double t_stop[2];    /* each stream's last time */
    imd_peaks osc[2][IMD_CMP_NOSC]; /* about each signal's mean over the window */
    int resampled;       /* the simulated stream was interpolated at the measured times */
} imd_comparison;

/* Compare over [t0, t1] (clipped to the common window; -INFINITY, INFINITY for
 * all of it): the simulated stream at the measured stream's times, exactly
 * where they share them, else by Steffen's monotone cubic.  IMD_EINPUT when the
 * streams share no window of two samples or more.  `band` goes to the peaks. */
imd_status imd_compare_run(const imd_track *measured, const imd_track *simulated, double t0,
                           double t1, double band, imd_comparison *c, imd_err *err);
void imd_comparison_free(imd_comparison *c);

#endif
