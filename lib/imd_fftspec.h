/* imd_fftspec: what the fftspec tool does with a stream (docs/fftspec.md):
 * spectra, dominant modes, partitioned spectra, and the filtered and
 * bias-corrected stream.  Spectra are computed over a record window of
 * whole samples; FFTW plans are made once per record length. */
#ifndef IMD_FFTSPEC_H
#define IMD_FFTSPEC_H

#include "imd_spectrum.h"
#include "imd_table.h"

#define IMD_FFTSPEC_MAX_COLUMNS 32

typedef struct imd_fftspec {
    imd_table table;
    double *times, rate;
    size_t i0, i1;              /* the record window: rows [i0, i1) */
    int ncols;
    int col[IMD_FFTSPEC_MAX_COLUMNS];       /* the columns analysed or filtered */
    double *data[IMD_FFTSPEC_MAX_COLUMNS];  /* each column, every row; NAN = missing */
    unsigned char *filled[IMD_FFTSPEC_MAX_COLUMNS]; /* rows filled by interpolation */
    size_t nfilled[IMD_FFTSPEC_MAX_COLUMNS];
    int modified[IMD_FFTSPEC_MAX_COLUMNS];  /* written from data[], not as read */
    imd_window window;
    unsigned fftw_flags;
    imd_fft fft;                /* for the record length */
} imd_fftspec;

/* Read the stream, its times and the named columns (NULL: every column but
 * t_s and flags); choose the record window [t0, t1] (NAN: the record's end).
 * A missing sample inside the window is refused naming it, unless `fill`:
 * then it is interpolated linearly from its neighbours and marked. */
imd_status imd_fftspec_open(imd_fftspec *fs, const char *path, const char *columns, double t0,
                            double t1, int fill, imd_window window, unsigned fftw_flags,
                            imd_err *err);
void imd_fftspec_free(imd_fftspec *fs);

/* Quantities of a spectrum, as a bit set for imd_fftspec_spectra. */
enum { IMD_Q_A = 1, IMD_Q_B = 2, IMD_Q_F = 4, IMD_Q_PSD = 8, IMD_Q_FNORM = 16, IMD_Q_ALL = 31 };
extern const char imd_quantity_words[]; /* "A B F psd Fnorm", in bit order */

/* The spectra of every column over the window: f_Hz, then per column the
 * chosen quantities: A_, B_, F_ (the signal's unit), psd_..._sq_per_Hz and
 * Fnorm_..._ratio. */
imd_status imd_fftspec_spectra(imd_fftspec *fs, imd_out *out, unsigned quantities, imd_err *err);

/* The share of each column's variance at >= 0.8 of the Nyquist frequency
 * (the seed's argument for 10 Hz sampling, Sec. 3.9). */
imd_status imd_fftspec_alias(imd_fftspec *fs, double *share, imd_err *err);

/* The `npeaks` strongest modes of each column, one row each:
 * column,rank,f_Hz,amplitude (the column's unit),resolution_Hz. */
imd_status imd_fftspec_peaks(imd_fftspec *fs, imd_out *out, int npeaks, imd_err *err);

/* Partitions of `length_s` every `step_s` inside the window; a row each:
 * t0_s,t1_s, then per column its strongest mode: NAME_peak_f_Hz, NAME_peak_F. */
imd_status imd_fftspec_partitions(imd_fftspec *fs, imd_out *out, double length_s, double step_s,
                                  imd_err *err);

/* Filtering, in place on fs->data: the low-pass of column c inside the
 * window, and the bias.  imd_fftspec_mean gives the mean of a column over
 * rows [a, b) (present samples). */
void imd_fftspec_lowpass(imd_fftspec *fs, int c, double cutoff_hz, double taper_hz);
double imd_fftspec_mean(const imd_fftspec *fs, int c, size_t a, size_t b);
void imd_fftspec_add(imd_fftspec *fs, int c, double correction);

/* The stream with the columns that were filtered, corrected or filled
 * written from fs->data (the others as read, to the byte; filled samples
 * flagged I). */
void imd_fftspec_write(const imd_fftspec *fs, imd_out *out);

/* The index of a column among fs->col, or -1. */
int imd_fftspec_index(const imd_fftspec *fs, const char *name);

#endif
