/* imd_steffen: Steffen's monotone cubic (A&A 239, 443, 1990), GSL's
 * gsl_interp_steffen to the bit, for the loops that evaluate it most: calib's
 * curves (imd_curve) and kin's sampled inputs (imd_kin).  GSL's own evaluation
 * goes through a function pointer, a range check and a search per value; here
 * the caller finds the interval once and evaluates the cubic inline. */
#ifndef IMD_STEFFEN_H
#define IMD_STEFFEN_H

#include <stddef.h>

/* The coefficients of the n - 1 intervals of nodes x (strictly increasing), y,
 * n >= 3: coef[4 i .. 4 i + 3] are interval i's a, b, c, d (eqs 2-5), with the
 * arithmetic of GSL 2.7's steffen_init, step for step. */
void imd_steffen_coef(const double *x, const double *y, size_t n, double *coef);

/* Interval i's cubic (coef + 4 i) at d = t - x[i], and its slope: GSL's
 * steffen_eval and steffen_eval_deriv, the same operations in the same order. */
static inline double imd_steffen_eval(const double *c, double d)
{
    return c[3] + d * (c[2] + d * (c[1] + d * c[0]));
}

static inline double imd_steffen_slope(const double *c, double d)
{
    return c[2] + d * (2 * c[1] + d * 3 * c[0]);
}

#endif
