#include "imd_spectrum.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char imd_window_words[] = "uniform hann";

imd_status imd_fft_init(imd_fft *f, size_t n, unsigned flags, imd_err *err)
{
    memset(f, 0, sizeof *f);
    if (n < 2)
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "a record of %zu samples has no spectrum", n);
    f->n = n;
    int halfcomplex = n <= IMD_FFT_HALFCOMPLEX_MAX && (flags & FFTW_ESTIMATE);
    f->x = fftw_malloc(n * sizeof *f->x);
    f->X = fftw_malloc((n / 2 + 1) * sizeof *f->X);
    f->hc = halfcomplex ? fftw_malloc(n * sizeof *f->hc) : NULL;
    if (!f->x || !f->X || (halfcomplex && !f->hc)) {
        imd_fft_free(f);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory for %zu samples", n);
    }
    if (halfcomplex) {
        f->forward = fftw_plan_r2r_1d((int)n, f->x, f->hc, FFTW_R2HC, flags);
        f->backward = fftw_plan_r2r_1d((int)n, f->hc, f->x, FFTW_HC2R, flags);
    } else {
        f->forward = fftw_plan_dft_r2c_1d((int)n, f->x, f->X, flags);
        f->backward = fftw_plan_dft_c2r_1d((int)n, f->X, f->x, flags);
    }
    if (!f->forward || !f->backward) {
        imd_fft_free(f);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "FFTW made no plan for %zu samples", n);
    }
    return IMD_OK;
}

void imd_fft_free(imd_fft *f)
{
    if (f->forward)
        fftw_destroy_plan(f->forward);
    if (f->backward)
        fftw_destroy_plan(f->backward);
    fftw_free(f->x);
    fftw_free(f->X);
    fftw_free(f->hc);
    memset(f, 0, sizeof *f);
}

/* X = the DFT of x */
static void fft_forward(imd_fft *f)
{
    fftw_execute(f->forward);
    if (!f->hc)
        return;
    size_t n = f->n;
    f->X[0][0] = f->hc[0], f->X[0][1] = 0;
    for (size_t k = 1; k < (n + 1) / 2; k++)
        f->X[k][0] = f->hc[k], f->X[k][1] = f->hc[n - k];
    if (n % 2 == 0)
        f->X[n / 2][0] = f->hc[n / 2], f->X[n / 2][1] = 0;
}

/* x = n times the inverse DFT of X (FFTW's inverse is unnormalised) */
static void fft_backward(imd_fft *f)
{
    if (f->hc) {
        size_t n = f->n;
        f->hc[0] = f->X[0][0];
        for (size_t k = 1; k < (n + 1) / 2; k++)
            f->hc[k] = f->X[k][0], f->hc[n - k] = f->X[k][1];
        if (n % 2 == 0)
            f->hc[n / 2] = f->X[n / 2][0];
    }
    fftw_execute(f->backward);
}

imd_status imd_wisdom_load(const char *path, imd_err *err)
{
    imd_status s = imd_writable(path, "FFTW wisdom", err);
    if (s)
        return s;
    struct stat st;
    if (stat(path, &st) != 0 || st.st_size == 0)
        return IMD_OK; /* none yet: the first run writes it */
    if (!fftw_import_wisdom_from_filename(path))
        return imd_err_set(err, IMD_EINPUT, path, 0,
                           "not FFTW wisdom: left as it is (name another file for --wisdom)");
    return IMD_OK;
}

imd_status imd_wisdom_save(const char *path, imd_err *err)
{
    size_t n = strlen(path) + 32;
    char *tmp = malloc(n);
    if (!tmp)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    snprintf(tmp, n, "%s.%ld.tmp", path, (long)getpid());
    /* open() applies the umask, as creating the file itself would; an existing
     * file keeps its mode */
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
    struct stat st;
    if (fd >= 0 && stat(path, &st) == 0)
        (void)fchmod(fd, st.st_mode & 07777);
    FILE *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
    imd_status s = IMD_OK;
    if (!fp) {
        s = imd_err_set(err, IMD_EIO, path, 0, "cannot write FFTW wisdom: %s", strerror(errno));
        if (fd >= 0)
            close(fd);
    } else {
        fftw_export_wisdom_to_file(fp);
        int failed = ferror(fp) != 0;
        failed |= fclose(fp) != 0;
        if (failed || rename(tmp, path) != 0)
            s = imd_err_set(err, IMD_EIO, path, 0, "cannot write FFTW wisdom: %s",
                            strerror(errno));
    }
    if (s && fd >= 0)
        remove(tmp);
    free(tmp);
    return s;
}

imd_status imd_spectrum_alloc(imd_spectrum *s, size_t n, imd_err *err)
{
    memset(s, 0, sizeof *s);
    s->n = n;
    s->nf = n / 2 + 1;
    double *block = calloc(5 * s->nf, sizeof *block);
    if (!block)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    s->A = block;
    s->B = block + s->nf;
    s->F = block + 2 * s->nf;
    s->P = block + 3 * s->nf;
    s->Fnorm = block + 4 * s->nf;
    return IMD_OK;
}

void imd_spectrum_free(imd_spectrum *s)
{
    free(s->A);
    memset(s, 0, sizeof *s);
}

static double window_weight(imd_window w, size_t i, size_t n)
{
    if (w == IMD_WINDOW_HANN) /* periodic Hann: its mean is exactly 1/2 */
        return 0.5 - 0.5 * cos(2 * M_PI * (double)i / (double)n);
    return 1;
}

void imd_spectrum_compute(imd_fft *f, const double *x, double fs, imd_window window,
                          imd_spectrum *s)
{
    size_t n = f->n;
    double sum_w = 0, sum_w2 = 0;
    for (size_t i = 0; i < n; i++) {
        double w = window_weight(window, i, n);
        f->x[i] = x[i] * w;
        sum_w += w;
        sum_w2 += w * w;
    }
    fft_forward(f);
    double gain = sum_w / (double)n;   /* coherent gain: amplitudes */
    double power = sum_w2 / (double)n; /* mean square: the PSD */
    s->fs = fs;
    s->df = fs / (double)n;
    s->window = window;
    double fmax = 0;
    for (size_t k = 0; k < s->nf; k++) {
        double re = f->X[k][0], im = f->X[k][1];
        int edge = k == 0 || (n % 2 == 0 && k == n / 2); /* no mirror image */
        double c = (edge ? 1.0 : 2.0) / ((double)n * gain);
        s->A[k] = c * re;
        s->B[k] = -c * im + 0.0; /* + 0.0: no "-0" at the edges, where im is 0 */
        s->F[k] = hypot(s->A[k], s->B[k]);
        s->P[k] = (edge ? 1.0 : 2.0) * (re * re + im * im) / ((double)n * fs * power);
        if (k >= 1 && s->F[k] > fmax)
            fmax = s->F[k];
    }
    for (size_t k = 0; k < s->nf; k++)
        s->Fnorm[k] = fmax > 0 ? s->F[k] / fmax : 0;
}

void imd_lowpass(imd_fft *f, double *x, double fs, double cutoff, double taper)
{
    size_t n = f->n;
    memcpy(f->x, x, n * sizeof *x);
    fft_forward(f);
    for (size_t k = 0; k < n / 2 + 1; k++) {
        double fk = (double)k * fs / (double)n, g = 1;
        if (fk >= cutoff)
            g = 0;
        else if (taper > 0 && fk > cutoff - taper)
            g = 0.5 + 0.5 * cos(M_PI * (fk - (cutoff - taper)) / taper);
        f->X[k][0] *= g;
        f->X[k][1] *= g;
    }
    fft_backward(f);
    for (size_t i = 0; i < n; i++)
        x[i] = f->x[i] / (double)n;
}

int imd_spectrum_peaks(const imd_spectrum *s, int max, imd_peak *peaks)
{
    int found = 0;
    for (size_t k = 1; k < s->nf; k++) {
        double left = k > 1 ? s->F[k - 1] : 0, right = k + 1 < s->nf ? s->F[k + 1] : 0;
        if (!(s->F[k] > left && s->F[k] >= right) || s->F[k] <= 0)
            continue;
        imd_peak p = {(double)k * s->df, s->F[k], k};
        /* a parabola through the log amplitudes; not for a tone on its bin, whose
         * neighbours are rounding noise */
        if (left > 1e-6 * s->F[k] && right > 1e-6 * s->F[k]) {
            double a = log(left), b = log(s->F[k]), c = log(right), d = a - 2 * b + c;
            if (d < 0) {
                double delta = 0.5 * (a - c) / d;
                p.f_hz = ((double)k + delta) * s->df;
                double x = M_PI * fabs(delta), response = x > 1e-9 ? sin(x) / x : 1;
                if (s->window == IMD_WINDOW_HANN)
                    response /= 1 - delta * delta;
                p.amplitude = s->F[k] / response;
            }
        }
        /* keep the strongest `max`, sorted */
        int at;
        if (found < max)
            at = found++;
        else if (max > 0 && p.amplitude > peaks[max - 1].amplitude)
            at = max - 1;
        else
            continue;
        peaks[at] = p;
        while (at > 0 && peaks[at - 1].amplitude < peaks[at].amplitude) {
            imd_peak t = peaks[at - 1];
            peaks[at - 1] = peaks[at];
            peaks[at] = t;
            at--;
        }
    }
    while (found > 1 && peaks[found - 1].amplitude < 1e-6 * peaks[0].amplitude)
        found--; /* rounding noise beside a clean tone is no mode */
    return found;
}

double imd_spectrum_share_above(const imd_spectrum *s, double fraction)
{
    double total = 0, above = 0, nyquist = s->fs / 2;
    for (size_t k = 1; k < s->nf; k++) {
        total += s->P[k];
        if ((double)k * s->df >= fraction * nyquist)
            above += s->P[k];
    }
    return total > 0 ? above / total : 0;
}
