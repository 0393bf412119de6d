/* imd_curve: a sensor's calibration curve with hysteresis (seed Sec. 3.8.1,
 * App. C4): two branches, one for a rising input and one for a falling input,
 * each a monotone piecewise cubic without spurious extrema (GSL's Steffen
 * method, which serves the purpose of the seed's TRPLV/TRPLS), inverted to
 * give the input from the output. */
#ifndef IMD_CURVE_H
#define IMD_CURVE_H

#include <stddef.h>

#include <gsl/gsl_interp.h>

#include "imd_err.h"

/* A branch is the function input(output): calib's direction, evaluated
 * directly.  The forward direction (for encoders) is its exact inverse,
 * found by bisection, so that encoding and calibrating undo each other. */
typedef struct imd_branch {
    size_t n;
    double *in;  /* ascending */
    double *out; /* strictly monotone in `in` */
    double *out_sorted, *in_by_out; /* the same nodes, output ascending */
    gsl_interp *inverse;            /* input of output: GSL's Steffen (checks the nodes; the
                                       tests' reference for the evaluation below) */
    double *coef;                   /* per interval of out_sorted: the cubic's a, b, c, d */
    size_t *cell, ncell;            /* a table of the output range: the interval at each cell */
    double cell_scale;              /* cells per output unit */
    double in_lo, in_hi, out_lo, out_hi;
} imd_branch;

enum { IMD_FALLING = 0, IMD_RISING = 1 };

typedef struct imd_curve {
    char path[256];
    imd_branch branch[2]; /* [IMD_FALLING], [IMD_RISING]: by the input's direction */
    int slope;            /* +1: the output rises with the input; -1: it falls (the gyros) */
    int merged;           /* readings merged at turning points (loop files) */
} imd_curve;

/* Read a curve file.  Two shapes (docs/calib.md):
 *   a loop, as measured:  step,INPUT_unit,OUTPUT_unit   (rows in the order taken)
 *   two branches:         INPUT_unit,output_rising_unit,output_falling_unit
 * In a loop a point joins the rising branch when the input rose into it or
 * rises out of it, the falling branch likewise; the two readings of a turning
 * point (inputs closer than a tenth of the median step) are merged by
 * averaging.  Empty cells are left out (unreadable values).  A branch that is
 * not strictly monotone after that is refused, naming the file and row. */
imd_status imd_curve_read(imd_curve *curve, const char *path, imd_err *err);
void imd_curve_free(imd_curve *curve);

/* One branch: the input for an output, or the output for an input.
 * Returns 0, or 1 when the argument lies outside the branch (nothing is
 * extrapolated; *result is then NAN). */
int imd_branch_input(const imd_branch *b, double out, double *in);
int imd_branch_output(const imd_branch *b, double in, double *out);

/* The hysteresis rule (seed Sec. 3.8.1): each reading is compared with the
 * previous present reading of the same series to tell whether the input was
 * rising or falling, and that branch is used.  The output's change is turned
 * into the input's by the curve's slope (a gyro's voltage falls as the rate
 * rises).  A reading equal to the previous one keeps the last direction.
 * Until a direction is known (the first reading) the mean of both branches
 * is used. */
typedef struct imd_hysteresis {
    int direction; /* IMD_RISING, IMD_FALLING, or -1: not known yet */
    int have_previous;
    double previous;
} imd_hysteresis;

void imd_hysteresis_init(imd_hysteresis *h);

/* The input for output `out`; returns 0, or 1 when out of range (*in = NAN). */
int imd_curve_input(const imd_curve *c, imd_hysteresis *h, double out, double *in);

/* The forward direction, for encoders: the output for input `in` reached
 * from `previous_in` (equal inputs keep *direction). */
int imd_curve_output(const imd_curve *c, int *direction, double previous_in, double in,
                     double *out);

#endif
