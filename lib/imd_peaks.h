/* imd_peaks: the seed's frequency and damping post-processor (Sec. 2.3.7,
 * L829-849): the peaks of a signal, and for successive peaks of the same sign
 * the period, the frequency and the damping ratio by the logarithmic decrement,
 * counted from the second peak after the start; their means; the last peak's
 * amplitude (the limit cycle's, |theta^| of Sec. 2.4). */
#ifndef IMD_PEAKS_H
#define IMD_PEAKS_H

#include <stddef.h>

#include "imd_err.h"

typedef struct imd_peak {
    double t, value;  /* the vertex of the parabola through the extreme sample and its neighbours */
    int sign;         /* +1: a peak above the reference, -1: below */
    /* to the next peak of the same sign, for the peaks counted (NAN otherwise) */
    double period;    /* s */
    double frequency; /* Hz */
    double damping;   /* zeta = delta / sqrt(4 pi^2 + delta^2), delta = ln(a_i / a_i+1) */
} imd_peak;

typedef struct imd_peaks {
    imd_peak *peak;
    size_t n;
    size_t first;     /* the peak counted from: the second after the start */
    size_t pairs;     /* successive same-sign pairs from it: the means' count */
    double mean_period, mean_frequency, mean_damping; /* NAN without pairs */
    double mean_amplitude; /* |value - reference| over the peaks counted; NAN without any */
    double last_amplitude; /* of the last peak; NAN without peaks */
} imd_peaks;

/* The peaks of x(t) (n samples, t increasing, every x finite) about the
 * reference `about`: the extreme of each excursion to one side, an excursion
 * beginning where x passes `band` beyond the reference (a band of 0 counts
 * every crossing; a band above the noise keeps noise from making peaks).  An
 * extreme at the record's first or last sample is no peak: the record cut it. */
imd_status imd_peaks_find(const double *t, const double *x, size_t n, double about, double band,
                          imd_peaks *out, imd_err *err);
void imd_peaks_free(imd_peaks *p);

#endif
