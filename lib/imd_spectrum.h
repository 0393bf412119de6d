/* imd_spectrum: Fourier analysis of a record (seed Sec. 3.8.2, App. C5).
 *
 * For samples x_0 .. x_{N-1} at rate fs, T = N / fs, frequencies f_k = k / T
 * for k = 0 .. N/2, with X_k = sum x_n exp(-2 pi i k n / N) (FFTW's r2c):
 *   A_k = (2/N) Re X_k,  B_k = -(2/N) Im X_k   so that  x = sum A_k cos + B_k sin;
 *   A_0 and, for even N, A_{N/2} carry 1/N instead of 2/N (A_0 is the mean);
 *   F_k = sqrt(A_k^2 + B_k^2), the amplitude of the component, in the signal's unit;
 *   P_k, the one-sided power spectral density in unit^2/Hz, scaled so that
 *   sum_k P_k * fs / N = the mean square of the (windowed) record (Parseval);
 *   Fnorm_k = F_k / max_{k >= 1} F_k (the seed's normalised spectra).
 * A window w_n other than the uniform one weights the record: A, B and F are
 * divided by its mean (the coherent gain), P by its mean square. */
#ifndef IMD_SPECTRUM_H
#define IMD_SPECTRUM_H

#include <stddef.h>

#include <fftw3.h>

#include "imd_err.h"
#include "imd_stream.h"

typedef enum imd_window { IMD_WINDOW_UNIFORM, IMD_WINDOW_HANN } imd_window;
extern const char imd_window_words[]; /* "uniform hann" */

/* One FFTW plan pair per record length, made once and reused: r2c and c2r, or
 * for records of IMD_FFT_HALFCOMPLEX_MAX samples or fewer planned by FFTW_ESTIMATE
 * the halfcomplex r2hc and hc2r, whose planner does a sixth of the work (a record
 * of 408 samples: 2 M instructions against 12 M) while above about 2^17 samples
 * their transforms run slower (docs/performance.md).  Either way the spectrum is
 * in X, k = 0 .. n/2. */
#define IMD_FFT_HALFCOMPLEX_MAX 65536
typedef struct imd_fft {
    size_t n;
    double *x;
    fftw_complex *X;
    double *hc; /* the halfcomplex spectrum, r_0 .. r_n/2, i_(n+1)/2-1 .. i_1; NULL: r2c */
    fftw_plan forward, backward;
} imd_fft;

imd_status imd_fft_init(imd_fft *fft, size_t n, unsigned flags, imd_err *err);
void imd_fft_free(imd_fft *fft);

/* FFTW's wisdom in a file, kept between runs.  imd_wisdom_load, before any
 * input is read: a file that exists is read (an empty one is no wisdom
 * yet); one that is not FFTW wisdom is IMD_EINPUT (it would be overwritten);
 * a path that cannot be written after is IMD_EIO (imd_writable).
 * imd_wisdom_save writes a temporary file beside it and renames it, so that
 * a failed write leaves the old file as it was. */
imd_status imd_wisdom_load(const char *path, imd_err *err);
imd_status imd_wisdom_save(const char *path, imd_err *err);

typedef struct imd_spectrum {
    size_t n, nf; /* samples; frequencies (n/2 + 1) */
    double fs, df;
    imd_window window;
    double *A, *B, *F, *P, *Fnorm;
} imd_spectrum;

imd_status imd_spectrum_alloc(imd_spectrum *s, size_t n, imd_err *err);
void imd_spectrum_free(imd_spectrum *s);

/* The spectrum of x[0..fft->n) sampled at fs. */
void imd_spectrum_compute(imd_fft *fft, const double *x, double fs, imd_window window,
                          imd_spectrum *s);

/* Low-pass by truncating the Fourier series (seed Sec. 3.8.2): components at
 * and above cutoff_hz are removed.  With taper_hz > 0 the gain falls as a
 * raised cosine from 1 at cutoff_hz - taper_hz to 0 at cutoff_hz (against
 * ringing).  x[0..fft->n) is replaced. */
void imd_lowpass(imd_fft *fft, double *x, double fs, double cutoff_hz, double taper_hz);

typedef struct imd_peak {
    double f_hz, amplitude; /* interpolated */
    size_t bin;
} imd_peak;

/* The strongest local maxima of F at k >= 1, strongest first.  The frequency
 * is refined by a parabola through the log amplitudes of the peak bin and its
 * neighbours (offset delta bins; not when a neighbour is below 1e-6 of the
 * peak: a tone on its bin); the amplitude is the peak bin's divided by
 * the window's response at delta (sinc for the uniform window, sinc/(1 -
 * delta^2) for Hann).  Peaks below 1e-6 of the strongest (rounding noise)
 * are left out.  Returns how many were found (at most max). */
int imd_spectrum_peaks(const imd_spectrum *s, int max, imd_peak *peaks);

/* The share of the record's variance (k >= 1) at frequencies of at least
 * `fraction` of the Nyquist frequency. */
double imd_spectrum_share_above(const imd_spectrum *s, double fraction);

#endif
