#include "imd_steffen.h"

#include <math.h>

/* The slope at each inner node is eq. 11's, (sign s[i-1] + sign s[i])
 * min(|s[i-1]|, |s[i]|, |p[i]|/2) with p[i] eq. 8's; at the two ends the
 * secant's ("the simplest possibility", Sec. 2.2); then eqs 2-5 give each
 * interval's cubic.  The slopes wait in the c's. */
void imd_steffen_coef(const double *x, const double *y, size_t n, double *coef)
{
    coef[2] = (y[1] - y[0]) / (x[1] - x[0]);
    for (size_t i = 1; i + 1 < n; i++) {
        double h = x[i + 1] - x[i], h0 = x[i] - x[i - 1];
        double si = (y[i + 1] - y[i]) / h, s0 = (y[i] - y[i - 1]) / h0;
        double pi = (s0 * h + si * h0) / (h0 + h);
        double least = fabs(si) < 0.5 * fabs(pi) ? fabs(si) : 0.5 * fabs(pi);
        least = fabs(s0) < least ? fabs(s0) : least;
        coef[4 * i + 2] = ((s0 < 0 ? -1.0 : 1.0) + (si < 0 ? -1.0 : 1.0)) * least;
    }
    double last = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
    for (size_t i = 0; i + 1 < n; i++) {
        double h = x[i + 1] - x[i], si = (y[i + 1] - y[i]) / h;
        double y0 = coef[4 * i + 2], y1 = i + 2 < n ? coef[4 * (i + 1) + 2] : last;
        coef[4 * i + 0] = (y0 + y1 - 2 * si) / h / h;
        coef[4 * i + 1] = (3 * si - 2 * y0 - y1) / h;
        coef[4 * i + 3] = y[i];
    }
}
