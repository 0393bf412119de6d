/* Spectra against known answers: tones on and off bin, the mean, Parseval,
 * a plain DFT for small records, the low-pass filter, peaks, the alias share. */
#include <stdlib.h>

#include "imd_spectrum.h"
#include "imd_test.h"

static void test_dft_reference(void)
{
    /* an independent plain DFT for small N, odd and even */
    size_t sizes[] = {7, 8, 12, 25};
    for (size_t z = 0; z < 4; z++) {
        size_t n = sizes[z];
        double x[32];
        for (size_t i = 0; i < n; i++)
            x[i] = sin(0.7 * (double)i) + 0.3 * (double)(i % 3) - 0.1 * (double)i;
        imd_fft fft;
        imd_spectrum s;
        CHECK_INT(imd_fft_init(&fft, n, FFTW_ESTIMATE, NULL), IMD_OK);
        imd_spectrum_alloc(&s, n, NULL);
        imd_spectrum_compute(&fft, x, 10, IMD_WINDOW_UNIFORM, &s);
        double worst = 0;
        for (size_t k = 0; k < s.nf; k++) {
            double re = 0, im = 0;
            for (size_t i = 0; i < n; i++) {
                re += x[i] * cos(2 * M_PI * (double)(k * i) / (double)n);
                im += x[i] * sin(2 * M_PI * (double)(k * i) / (double)n);
            }
            double c = (k == 0 || (n % 2 == 0 && k == n / 2)) ? 1.0 / (double)n : 2.0 / (double)n;
            worst = fmax(worst, fabs(s.A[k] - c * re));
            worst = fmax(worst, fabs(s.B[k] - c * im));
        }
        CHECK(worst < 1e-12);
        CHECK_NEAR(s.df, 10.0 / (double)n, 1e-15);
        imd_spectrum_free(&s);
        imd_fft_free(&fft);
    }
}

static void test_tones(void)
{
    size_t n = 400; /* 40 s at 10 Hz: df = 0.025 Hz */
    double fs = 10, x[400];
    imd_fft fft;
    imd_spectrum s;
    imd_fft_init(&fft, n, FFTW_ESTIMATE, NULL);
    imd_spectrum_alloc(&s, n, NULL);
    /* on bin: 0.2 Hz (k = 8), amplitude 3, phase 0.6 rad, on a mean of 1.5 */
    for (size_t i = 0; i < n; i++)
        x[i] = 1.5 + 3 * cos(2 * M_PI * 0.2 * (double)i / fs + 0.6);
    imd_spectrum_compute(&fft, x, fs, IMD_WINDOW_UNIFORM, &s);
    CHECK_NEAR(s.A[0], 1.5, 1e-12);
    CHECK_NEAR(s.A[8], 3 * cos(0.6), 1e-12);
    CHECK_NEAR(s.B[8], -3 * sin(0.6), 1e-12);
    CHECK_NEAR(s.F[8], 3, 1e-12);
    CHECK_NEAR(s.Fnorm[8], 1, 1e-15);
    CHECK_NEAR(s.F[9], 0, 1e-12);
    /* Parseval: the PSD integrates to the mean square */
    double sum = 0, ms = 0;
    for (size_t k = 0; k < s.nf; k++)
        sum += s.P[k] * s.df;
    for (size_t i = 0; i < n; i++)
        ms += x[i] * x[i] / (double)n;
    CHECK_NEAR(sum, ms, 1e-12 * ms);
    /* the Nyquist bin: alternate samples */
    for (size_t i = 0; i < n; i++)
        x[i] = i % 2 ? -2 : 2;
    imd_spectrum_compute(&fft, x, fs, IMD_WINDOW_UNIFORM, &s);
    CHECK_NEAR(s.A[200], 2, 1e-12);
    CHECK_NEAR(imd_spectrum_share_above(&s, 0.8), 1, 1e-12);

    /* off bin, 0.2123 Hz, Hann: the peak is found and refined */
    for (size_t i = 0; i < n; i++)
        x[i] = 2 * sin(2 * M_PI * 0.2123 * (double)i / fs) + 0.5 * sin(2 * M_PI * 1.31 * (double)i / fs);
    imd_spectrum_compute(&fft, x, fs, IMD_WINDOW_HANN, &s);
    imd_peak peaks[4];
    int np = imd_spectrum_peaks(&s, 4, peaks);
    CHECK(np >= 2);
    CHECK_NEAR(peaks[0].f_hz, 0.2123, 0.1 * s.df);
    CHECK_NEAR(peaks[0].amplitude, 2, 0.01);
    CHECK_NEAR(peaks[1].f_hz, 1.31, 0.1 * s.df);
    CHECK_NEAR(peaks[1].amplitude, 0.5, 0.005);
    printf("off-bin Hann peaks: %.5f Hz amplitude %.4f (truth 0.2123, 2); %.5f Hz %.4f (1.31, 0.5); df %.4f\n",
           peaks[0].f_hz, peaks[0].amplitude, peaks[1].f_hz, peaks[1].amplitude, s.df);
    /* Parseval with a window: the PSD integrates to the mean square of the windowed record
     * divided by the window's mean square */
    sum = 0;
    ms = 0;
    double w2 = 0;
    for (size_t k = 0; k < s.nf; k++)
        sum += s.P[k] * s.df;
    for (size_t i = 0; i < n; i++) {
        double w = 0.5 - 0.5 * cos(2 * M_PI * (double)i / (double)n);
        ms += (x[i] * w) * (x[i] * w) / (double)n;
        w2 += w * w / (double)n;
    }
    CHECK_NEAR(sum, ms / w2, 1e-12 * ms / w2);
    imd_spectrum_free(&s);
    imd_fft_free(&fft);
}

static void test_lowpass(void)
{
    size_t n = 400;
    double fs = 10, x[400], want[400];
    imd_fft fft;
    imd_fft_init(&fft, n, FFTW_ESTIMATE, NULL);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / fs;
        want[i] = 0.7 + 2 * cos(2 * M_PI * 0.5 * t + 0.3);
        x[i] = want[i] + 0.4 * sin(2 * M_PI * 3 * t); /* both on bin */
    }
    imd_lowpass(&fft, x, fs, 2.5, 0);
    double worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, fabs(x[i] - want[i]));
    CHECK(worst < 1e-12);
    /* a tone inside the taper band is scaled by the raised cosine: 2.25 Hz with a
     * 0.5 Hz taper below 2.5 Hz has gain 0.5 + 0.5 cos(pi * 0.25 / 0.5) = 0.5 */
    for (size_t i = 0; i < n; i++)
        x[i] = sin(2 * M_PI * 2.25 * (double)i / fs);
    imd_lowpass(&fft, x, fs, 2.5, 0.5);
    worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, fabs(x[i] - 0.5 * sin(2 * M_PI * 2.25 * (double)i / fs)));
    CHECK(worst < 1e-12);
    /* the cut-off itself is removed ("at and above") */
    for (size_t i = 0; i < n; i++)
        x[i] = cos(2 * M_PI * 2.5 * (double)i / fs);
    imd_lowpass(&fft, x, fs, 2.5, 0);
    worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, fabs(x[i]));
    CHECK(worst < 1e-12);
    imd_fft_free(&fft);
}

/* Both of imd_fft's layouts (halfcomplex up to IMD_FFT_HALFCOMPLEX_MAX samples, r2c
 * above) give the same known answers: on-bin tones' amplitudes and phases, and the
 * low-pass that keeps one and removes the other; odd and even lengths. */
static void test_layouts(void)
{
    const size_t sizes[] = {401, 400, IMD_FFT_HALFCOMPLEX_MAX, IMD_FFT_HALFCOMPLEX_MAX + 1,
                            IMD_FFT_HALFCOMPLEX_MAX + 4};
    for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
        size_t n = sizes[z];
        double fs = 10, *x = malloc(n * sizeof *x), *want = malloc(n * sizeof *want);
        size_t k1 = n / 20, k2 = n / 3; /* on bin: 0.5 Hz and 3.3 Hz near */
        for (size_t i = 0; i < n; i++) {
            double a = 2 * M_PI * (double)i / (double)n;
            want[i] = 0.7 + 2 * cos((double)k1 * a + 0.3);
            x[i] = want[i] + 0.4 * sin((double)k2 * a);
        }
        imd_fft fft;
        imd_spectrum s;
        CHECK_INT(imd_fft_init(&fft, n, FFTW_ESTIMATE, NULL), IMD_OK);
        CHECK_INT(fft.hc != NULL, n <= IMD_FFT_HALFCOMPLEX_MAX);
        CHECK_INT(imd_spectrum_alloc(&s, n, NULL), IMD_OK);
        imd_spectrum_compute(&fft, x, fs, IMD_WINDOW_UNIFORM, &s);
        CHECK_NEAR(s.A[0], 0.7, 1e-12);
        CHECK_NEAR(s.A[k1], 2 * cos(0.3), 1e-11);
        CHECK_NEAR(s.B[k1], -2 * sin(0.3), 1e-11);
        CHECK_NEAR(s.A[k2], 0, 1e-11);
        CHECK_NEAR(s.B[k2], 0.4, 1e-11);
        imd_lowpass(&fft, x, fs, (double)(k1 + k2) / 2 * s.df, 0);
        double worst = 0;
        for (size_t i = 0; i < n; i++)
            worst = fmax(worst, fabs(x[i] - want[i]));
        CHECK(worst < 1e-11);
        imd_spectrum_free(&s);
        imd_fft_free(&fft);
        free(x);
        free(want);
    }
}

/* Edge effects: the truncated series treats the window as one period, so a
 * record whose ends differ rings at both ends; inside it the filter is good.
 * A raised-cosine taper lowers the ripple inside. Measured, printed, asserted. */
static void test_edges(void)
{
    size_t n = 400;
    double fs = 10, x[400], y[400];
    imd_fft fft;
    imd_fft_init(&fft, n, FFTW_ESTIMATE, NULL);
    double edge[2], middle[2];
    for (int taper = 0; taper < 2; taper++) {
        for (size_t i = 0; i < n; i++) /* a slow ramp: smooth, but its ends differ by 1 */
            x[i] = y[i] = (double)i / (double)n;
        imd_lowpass(&fft, x, fs, 1.0, taper ? 0.5 : 0);
        edge[taper] = middle[taper] = 0;
        for (size_t i = 0; i < n; i++) {
            double e = fabs(x[i] - y[i]);
            if (i < n / 20 || i >= n - n / 20)
                edge[taper] = fmax(edge[taper], e);
            else if (i >= n / 4 && i < 3 * n / 4)
                middle[taper] = fmax(middle[taper], e);
        }
    }
    printf("low-pass of a ramp at 1 Hz: worst error at the ends %.3f, in the middle half %.4f; "
           "with a 0.5 Hz taper %.3f and %.4f\n", edge[0], middle[0], edge[1], middle[1]);
    CHECK(edge[0] > 0.3);              /* the ends ring: half the jump of 1 */
    CHECK(middle[0] < 0.05);           /* the middle follows the ramp */
    CHECK(middle[1] < 0.5 * middle[0]); /* the taper halves the ripple at least */
    imd_fft_free(&fft);
}

int main(void)
{
    test_edges();
    test_dft_reference();
    test_tones();
    test_lowpass();
    test_layouts();
    fftw_cleanup();
    return TEST_REPORT();
}
