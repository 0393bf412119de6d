#include "imd_fftspec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "imd_flags.h"

static imd_status pick_columns(imd_fftspec *fs, const char *columns, imd_err *err)
{
    const imd_in *in = &fs->table.in;
    if (!columns) {
        for (size_t i = 0; i < in->ncols; i++)
            if (strcmp(in->cols[i], "t_s") != 0 && strcmp(in->cols[i], "flags") != 0) {
                if (fs->ncols == IMD_FFTSPEC_MAX_COLUMNS)
                    return imd_err_set(err, IMD_EINPUT, in->name, 0, "more than %d columns",
                                       IMD_FFTSPEC_MAX_COLUMNS);
                fs->col[fs->ncols++] = (int)i;
            }
        return IMD_OK;
    }
    char copy[2048];
    snprintf(copy, sizeof copy, "%s", columns);
    for (char *save, *name = strtok_r(copy, ",", &save); name; name = strtok_r(NULL, ",", &save)) {
        int c = imd_in_col(in, name);
        if (c < 0)
            return imd_err_set(err, IMD_EUSAGE, in->name, 0, "no column '%s'", name);
        if (fs->ncols == IMD_FFTSPEC_MAX_COLUMNS)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0, "more than %d columns",
                               IMD_FFTSPEC_MAX_COLUMNS);
        fs->col[fs->ncols++] = c;
    }
    return IMD_OK;
}

/* Missing samples inside the window: refused, or filled linearly. */
static imd_status gaps(imd_fftspec *fs, int c, int fill, imd_err *err)
{
    double *x = fs->data[c];
    const imd_table *t = &fs->table;
    const char *name = t->in.cols[fs->col[c]];
    for (size_t r = fs->i0; r < fs->i1; r++) {
        if (!isnan(x[r]))
            continue;
        size_t a = r, b = r;
        while (b < fs->i1 && isnan(x[b]))
            b++;
        if (!fill)
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "column '%s': %zu missing samples from t = %.17g s: a spectrum "
                               "needs them all (--fill linear interpolates)",
                               name, b - a, fs->times[r]);
        if (a == fs->i0 || b == fs->i1)
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "column '%s': missing samples at the window's %s cannot be "
                               "interpolated",
                               name, a == fs->i0 ? "start" : "end");
        for (size_t k = a; k < b; k++) {
            double w = (double)(k - a + 1) / (double)(b - a + 1);
            x[k] = (1 - w) * x[a - 1] + w * x[b];
            fs->filled[c][k] = 1;
            fs->nfilled[c]++;
            fs->modified[c] = 1;
        }
        r = b;
    }
    return IMD_OK;
}

imd_status imd_fftspec_open(imd_fftspec *fs, const char *path, const char *columns, double t0,
                            double t1, int fill, imd_window window, unsigned fftw_flags,
                            imd_err *err)
{
    memset(fs, 0, sizeof *fs);
    fs->window = window;
    fs->fftw_flags = fftw_flags;
    imd_status s = imd_table_read(&fs->table, path, err);
    if (s)
        return s;
    size_t n = fs->table.nrows;
    fs->times = malloc((n ? n : 1) * sizeof *fs->times);
    if (!fs->times)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    if ((s = imd_table_times(&fs->table, fs->times, &fs->rate, err)) ||
        (s = pick_columns(fs, columns, err)))
        return s;
    fs->i0 = 0;
    fs->i1 = n;
    while (!isnan(t0) && fs->i0 < n && fs->times[fs->i0] < t0 - 1e-9 / fs->rate)
        fs->i0++;
    while (!isnan(t1) && fs->i1 > fs->i0 && fs->times[fs->i1 - 1] > t1 + 1e-9 / fs->rate)
        fs->i1--;
    if (fs->i1 - fs->i0 < 2)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the window [%g, %g] s holds %zu samples: too few", t0, t1,
                           fs->i1 - fs->i0);
    for (int c = 0; c < fs->ncols; c++) {
        size_t missing;
        fs->data[c] = malloc(n * sizeof **fs->data);
        fs->filled[c] = calloc(n, 1);
        if (!fs->data[c] || !fs->filled[c])
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        if ((s = imd_table_numbers(&fs->table, (size_t)fs->col[c], fs->data[c], &missing, err)) ||
            (s = gaps(fs, c, fill, err)))
            return s;
    }
    return imd_fft_init(&fs->fft, fs->i1 - fs->i0, fftw_flags, err);
}

void imd_fftspec_free(imd_fftspec *fs)
{
    for (int c = 0; c < fs->ncols; c++) {
        free(fs->data[c]);
        free(fs->filled[c]);
    }
    free(fs->times);
    imd_fft_free(&fs->fft);
    imd_table_free(&fs->table);
    memset(fs, 0, sizeof *fs);
}

int imd_fftspec_index(const imd_fftspec *fs, const char *name)
{
    for (int c = 0; c < fs->ncols; c++)
        if (strcmp(fs->table.in.cols[fs->col[c]], name) == 0)
            return c;
    return -1;
}

static const char *name_of(const imd_fftspec *fs, int c)
{
    return fs->table.in.cols[fs->col[c]];
}

/* Modes are sought in the record less its mean: a window other than the
 * uniform one would leak the mean into the first bins as a false mode. */
static void less_mean(const double *x, size_t n, double *out)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m += x[i] / (double)n;
    for (size_t i = 0; i < n; i++)
        out[i] = x[i] - m;
}

imd_status imd_fftspec_alias(imd_fftspec *fs, double *share, imd_err *err)
{
    imd_spectrum sp;
    imd_status s = imd_spectrum_alloc(&sp, fs->fft.n, err);
    for (int c = 0; !s && c < fs->ncols; c++) {
        imd_spectrum_compute(&fs->fft, fs->data[c] + fs->i0, fs->rate, fs->window, &sp);
        share[c] = imd_spectrum_share_above(&sp, 0.8);
    }
    imd_spectrum_free(&sp);
    return s;
}

const char imd_quantity_words[] = "A B F psd Fnorm";

imd_status imd_fftspec_spectra(imd_fftspec *fs, imd_out *out, unsigned quantities, imd_err *err)
{
    size_t n = fs->fft.n;
    imd_spectrum *sp = calloc((size_t)fs->ncols, sizeof *sp);
    if (!sp)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_status s = IMD_OK;
    for (int c = 0; c < fs->ncols && !s; c++)
        if ((s = imd_spectrum_alloc(&sp[c], n, err)) == IMD_OK)
            imd_spectrum_compute(&fs->fft, fs->data[c] + fs->i0, fs->rate, fs->window, &sp[c]);
    if (!s) {
        const char **names = malloc((1 + 5 * (size_t)fs->ncols) * sizeof *names);
        char (*buf)[96] = malloc(5 * (size_t)fs->ncols * sizeof *buf);
        if (!names || !buf) {
            s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        } else {
            static const char *const fmt[5] = {"A_%s", "B_%s", "F_%s", "psd_%s_sq_per_Hz",
                                               "Fnorm_%s_ratio"};
            size_t nn = 0;
            names[nn++] = "f_Hz";
            for (int c = 0; c < fs->ncols; c++)
                for (int q = 0; q < 5; q++)
                    if (quantities & (1u << q)) {
                        snprintf(buf[nn - 1], sizeof buf[0], fmt[q], name_of(fs, c));
                        names[nn] = buf[nn - 1];
                        nn++;
                    }
            imd_out_header(out, names, nn);
            for (size_t k = 0; k < sp[0].nf; k++) {
                imd_out_double(out, (double)k * sp[0].df);
                for (int c = 0; c < fs->ncols; c++) {
                    const double *v[5] = {sp[c].A, sp[c].B, sp[c].F, sp[c].P, sp[c].Fnorm};
                    for (int q = 0; q < 5; q++)
                        if (quantities & (1u << q))
                            imd_out_double(out, v[q][k]);
                }
                imd_out_end_row(out);
            }
        }
        free(names);
        free(buf);
    }
    for (int c = 0; c < fs->ncols; c++)
        imd_spectrum_free(&sp[c]);
    free(sp);
    return s;
}

imd_status imd_fftspec_peaks(imd_fftspec *fs, imd_out *out, int npeaks, imd_err *err)
{
    imd_spectrum sp;
    imd_peak *peaks = malloc((size_t)npeaks * sizeof *peaks);
    if (!peaks)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_status s = imd_spectrum_alloc(&sp, fs->fft.n, err);
    if (s) {
        free(peaks);
        return s;
    }
    double *x = malloc(fs->fft.n * sizeof *x);
    if (!x) {
        imd_spectrum_free(&sp);
        free(peaks);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    const char *names[] = {"column", "rank", "f_Hz", "amplitude", "resolution_Hz"};
    imd_out_header(out, names, 5);
    for (int c = 0; c < fs->ncols; c++) {
        less_mean(fs->data[c] + fs->i0, fs->fft.n, x);
        imd_spectrum_compute(&fs->fft, x, fs->rate, fs->window, &sp);
        int np = imd_spectrum_peaks(&sp, npeaks, peaks);
        for (int i = 0; i < np; i++) {
            imd_out_text(out, name_of(fs, c));
            imd_out_int(out, i + 1);
            imd_out_double(out, peaks[i].f_hz);
            imd_out_double(out, peaks[i].amplitude);
            imd_out_double(out, sp.df);
            imd_out_end_row(out);
        }
    }
    imd_spectrum_free(&sp);
    free(peaks);
    free(x);
    return IMD_OK;
}

imd_status imd_fftspec_partitions(imd_fftspec *fs, imd_out *out, double length_s, double step_s,
                                  imd_err *err)
{
    size_t len = (size_t)llround(length_s * fs->rate), step = (size_t)llround(step_s * fs->rate);
    if (len < 2 || step < 1 || len > fs->i1 - fs->i0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "partitions of %g s every %g s do not fit the window of %zu samples",
                           length_s, step_s, fs->i1 - fs->i0);
    imd_fft fft;
    imd_spectrum sp;
    double *x = malloc(len * sizeof *x);
    if (!x)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_status s = imd_fft_init(&fft, len, fs->fftw_flags, err);
    if (!s && (s = imd_spectrum_alloc(&sp, len, err)))
        imd_fft_free(&fft);
    if (s) {
        free(x);
        return s;
    }
    const char *names[2 + 2 * IMD_FFTSPEC_MAX_COLUMNS];
    char buf[2 * IMD_FFTSPEC_MAX_COLUMNS][96];
    names[0] = "t0_s";
    names[1] = "t1_s";
    for (int c = 0; c < fs->ncols; c++) {
        snprintf(buf[2 * c], sizeof buf[0], "%s_peak_f_Hz", name_of(fs, c));
        snprintf(buf[2 * c + 1], sizeof buf[0], "%s_peak_F", name_of(fs, c));
        names[2 + 2 * c] = buf[2 * c];
        names[3 + 2 * c] = buf[2 * c + 1];
    }
    imd_out_header(out, names, 2 + 2 * (size_t)fs->ncols);
    for (size_t a = fs->i0; a + len <= fs->i1; a += step) {
        imd_out_double(out, fs->times[a]);
        imd_out_double(out, fs->times[a + len - 1]);
        for (int c = 0; c < fs->ncols; c++) {
            imd_peak p;
            less_mean(fs->data[c] + a, len, x);
            imd_spectrum_compute(&fft, x, fs->rate, fs->window, &sp);
            if (imd_spectrum_peaks(&sp, 1, &p) == 1) {
                imd_out_double(out, p.f_hz);
                imd_out_double(out, p.amplitude);
            } else {
                imd_out_missing(out);
                imd_out_missing(out);
            }
        }
        imd_out_end_row(out);
    }
    imd_spectrum_free(&sp);
    imd_fft_free(&fft);
    free(x);
    return IMD_OK;
}

void imd_fftspec_lowpass(imd_fftspec *fs, int c, double cutoff_hz, double taper_hz)
{
    imd_lowpass(&fs->fft, fs->data[c] + fs->i0, fs->rate, cutoff_hz, taper_hz);
    fs->modified[c] = 1;
}

double imd_fftspec_mean(const imd_fftspec *fs, int c, size_t a, size_t b)
{
    double sum = 0;
    size_t n = 0;
    for (size_t r = a; r < b; r++)
        if (!isnan(fs->data[c][r])) {
            sum += fs->data[c][r];
            n++;
        }
    return n ? sum / (double)n : NAN;
}

void imd_fftspec_add(imd_fftspec *fs, int c, double correction)
{
    for (size_t r = 0; r < fs->table.nrows; r++)
        fs->data[c][r] += correction; /* NAN stays NAN: missing stays missing */
    fs->modified[c] = 1;
}

void imd_fftspec_write(const imd_fftspec *fs, imd_out *out)
{
    const imd_table *t = &fs->table;
    size_t nc = t->in.ncols;
    int flags_col = imd_in_col(&t->in, "flags");
    int any_filled = 0;
    for (int c = 0; c < fs->ncols; c++)
        any_filled |= fs->nfilled[c] > 0;
    int *which = malloc(nc * sizeof *which); /* the data[] of a column, or -1: as read */
    const char **names = malloc((nc + 1) * sizeof *names);
    if (!names || !which) {
        free(which);
        free(names);
        out->failed = 1;
        return;
    }
    for (size_t i = 0; i < nc; i++)
        which[i] = -1;
    for (int c = 0; c < fs->ncols; c++)
        if (fs->modified[c])
            which[fs->col[c]] = c;
    for (size_t i = 0; i < nc; i++)
        names[i] = t->in.cols[i];
    size_t ncols_out = nc;
    if (flags_col < 0 && any_filled)
        names[ncols_out++] = "flags";
    imd_out_header(out, names, ncols_out);
    free(names);
    char order[IMD_MAX_CHANNELS][IMD_NAME_MAX] = {{0}}, cell[512];
    for (size_t r = 0; r < t->nrows; r++) {
        imd_flagset f = {0};
        int flagged = 0;
        for (int c = 0; c < fs->ncols; c++)
            if (fs->filled[c][r])
                flagged = 1;
        if (flagged && flags_col >= 0)
            imd_flags_parse(&f, imd_table_cell(t, r, (size_t)flags_col));
        for (int c = 0; flagged && c < fs->ncols; c++)
            if (fs->filled[c][r]) {
                char channel[IMD_NAME_MAX];
                const char *name = t->in.cols[fs->col[c]], *u = strchr(name, '_');
                snprintf(channel, sizeof channel, "%.*s", (int)(u ? u - name : (long)strlen(name)),
                         name);
                imd_flags_add(&f, channel, 'I');
            }
        if (flagged)
            imd_flags_write(&f, order, 0, cell, sizeof cell);
        for (size_t i = 0; i < nc; i++) {
            if ((int)i == flags_col && flagged)
                imd_out_text(out, cell);
            else if (which[i] >= 0)
                imd_out_double(out, fs->data[which[i]][r]);
            else
                imd_out_text(out, imd_table_cell(t, r, i));
        }
        if (flags_col < 0 && any_filled) {
            if (flagged)
                imd_out_text(out, cell);
            else
                imd_out_missing(out);
        }
        imd_out_end_row(out);
    }
    free(which);
}
