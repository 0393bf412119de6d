/* imd_fftspec: what the fftspec tool does with a stream (docs/fftspec.md):
 * spectra, dominant modes, partitioned spectra, and the filtered and
 * bias-corrected stream.  Spectra are computed over a record window of
 * whole samples; FFTW plans are made once per record length.
 *
 * The tool's habit is GMT's: the options are parsed into imd_fftspec_opts
 * and checked (imd_fftspec_opts_check) before any input is read; then
 * imd_fftspec_open reads the stream and checks every window against the
 * record, imd_fftspec_compute makes every number (and refuses one that
 * overflows a double), and the writers write. */
#ifndef IMD_FFTSPEC_H
#define IMD_FFTSPEC_H

#include "imd_buf.h"
#include "imd_spectrum.h"
#include "imd_table.h"

/* ---- options ---------------------------------------------------------------------------- */

enum { IMD_FFTSPEC_SPECTRUM, IMD_FFTSPEC_PEAKS, IMD_FFTSPEC_PARTITIONS, IMD_FFTSPEC_FILTER };
extern const char imd_fftspec_mode_words[]; /* "spectrum peaks partitions filter" */

/* Quantities of a spectrum, as a bit set. */
enum { IMD_Q_A = 1, IMD_Q_B = 2, IMD_Q_F = 4, IMD_Q_PSD = 8, IMD_Q_FNORM = 16, IMD_Q_ALL = 31 };
extern const char imd_quantity_words[]; /* "A B F psd Fnorm", in bit order */

/* "COL=VALUE,...": --lowpass, --bias-to, --bias-add. */
typedef struct imd_assignment {
    char *column;
    double value;
} imd_assignment;

typedef struct imd_assignments {
    imd_assignment *a;
    int n;
} imd_assignments;

typedef struct imd_fftspec_opts {
    int mode;                 /* IMD_FFTSPEC_* */
    char **columns;           /* --columns; NULL: every column but t_s and flags (in filter
                                 mode: the columns it changes) */
    int ncolumns;
    double t0, t1;            /* the record window, s; NAN: the record's start, end */
    imd_window window;
    int fill;                 /* bridge missing samples linearly (flag I) */
    unsigned quantities;      /* IMD_Q_* */
    int npeaks;
    double part_len, part_step; /* s */
    imd_assignments lowpass, bias_to, bias_add;
    double taper;             /* Hz */
    double bias_t0, bias_t1;  /* the bias window, s; NAN: the record window's */
    double alias_limit;
    unsigned fftw_flags;
} imd_fftspec_opts;

/* The defaults (the option table's): spectrum mode, all quantities, 3 peaks,
 * partitions of 12.5 s every 6.25 s (the seed's Fig. 3.71), windows NAN. */
void imd_fftspec_opts_init(imd_fftspec_opts *o);
void imd_fftspec_opts_free(imd_fftspec_opts *o);

/* Option values, each refused (IMD_EUSAGE naming `option`) when it is empty,
 * names a column twice, names t_s (the time) or flags (text), or holds a
 * value that is not a finite number.  `list` NULL leaves the output empty. */
imd_status imd_fftspec_parse_columns(const char *option, const char *list, imd_fftspec_opts *o,
                                     imd_err *err);
imd_status imd_fftspec_parse_assignments(const char *option, const char *list,
                                         imd_assignments *out, imd_err *err);
imd_status imd_fftspec_parse_quantities(const char *option, const char *list, unsigned *out,
                                        imd_err *err);
imd_status imd_fftspec_parse_partition(const char *option, const char *text, double *len,
                                       double *step, imd_err *err);

/* What the options say together, before any input: the windows' ends in
 * order, cut-offs above 0 and wider than the taper, the filter options in
 * filter mode only and one of them there, a column corrected both ways,
 * every filtered column among --columns. */
imd_status imd_fftspec_opts_check(const imd_fftspec_opts *o, imd_err *err);

/* ---- the work --------------------------------------------------------------------------- */

typedef struct imd_fftspec_column {
    int col;                 /* in the table */
    double *data;            /* every row; NAN = missing */
    unsigned char *missing;  /* rows missing as read and not filled */
    unsigned char *filled;   /* rows filled by interpolation */
    size_t nfilled;
    int modified;            /* written from data, not as read */
    double largest;          /* the largest magnitude read, for messages */
    double alias_share;      /* spectrum mode */
    imd_spectrum sp;         /* spectrum mode: over the window */
    imd_peak *peaks;         /* peaks mode */
    int npeaks;
} imd_fftspec_column;

typedef struct imd_fftspec_bias {
    int c;                   /* the column */
    double mean, correction;
    int given;               /* --bias-add; else --bias-to */
} imd_fftspec_bias;

typedef struct imd_fftspec {
    const imd_fftspec_opts *opts;
    imd_table table;
    double *times, rate;
    size_t i0, i1;           /* the record window: rows [i0, i1) */
    size_t b0, b1;           /* the bias window: rows [b0, b1) */
    size_t part_len, part_step, nparts; /* partitions, samples */
    double *parts;           /* nparts rows of 2 + 2 ncols numbers */
    int ncols;
    imd_fftspec_column *c;
    imd_fftspec_bias *bias;
    int nbias;
    imd_fft fft;             /* for the record length */
} imd_fftspec;

/* Read the stream (path NULL: standard input), its times and the columns;
 * choose the record window, the bias and partition windows.  A window that
 * lies outside the record, holds too few samples or does not fit is
 * IMD_EUSAGE naming its option; a missing sample inside the record window
 * is refused naming it, unless opts->fill.  `opts` must outlive fs. */
imd_status imd_fftspec_open(imd_fftspec *fs, const char *path, const imd_fftspec_opts *opts,
                            imd_err *err);
void imd_fftspec_free(imd_fftspec *fs);

/* Every number the mode writes: the spectra and aliasing shares, the peaks,
 * the partitions' modes, or the filtered and corrected columns.  A number
 * that overflows a double (values near 1e308, or huge beside small) is
 * IMD_EINPUT naming the column: never written as an empty cell. */
imd_status imd_fftspec_compute(imd_fftspec *fs, imd_err *err);

/* The history line's summary. */
void imd_fftspec_summary(const imd_fftspec *fs, imd_buf *b);
/* The "#@ fftspec.*" lines (after the history line). */
void imd_fftspec_write_meta(const imd_fftspec *fs, imd_out *out);
/* The header and rows of the mode: spectra (the chosen quantities), peaks,
 * partitions, or the stream with the columns that were filtered, corrected
 * or filled written from their data (the others as read, to the byte;
 * filled samples flagged I). */
void imd_fftspec_write_body(const imd_fftspec *fs, imd_out *out);
/* Spectrum mode: the spectra with the given quantities (the plot's file). */
void imd_fftspec_write_spectra(const imd_fftspec *fs, imd_out *out, unsigned quantities);

/* The name of column c. */
const char *imd_fftspec_name(const imd_fftspec *fs, int c);

#endif
