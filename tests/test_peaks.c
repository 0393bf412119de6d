/* imd_peaks: the seed's post-processor on signals with a known frequency and damping. */
#include "imd_peaks.h"
#include "imd_test.h"

enum { N = 4001 };
static double t[N], x[N];

/* x = a exp(-zeta w t) cos(w_d t + phase), sampled every h */
static void damped(size_t n, double h, double a, double f, double zeta, double phase)
{
    double w = 2 * M_PI * f / sqrt(1 - zeta * zeta), wd = 2 * M_PI * f;
    for (size_t i = 0; i < n; i++) {
        t[i] = (double)i * h;
        x[i] = a * exp(-zeta * w * t[i]) * cos(wd * t[i] + phase);
    }
}

static void test_damped(void)
{
    /* 0.184 Hz, zeta 0.008, as the seed's baseline, at its 0.1 s output step */
    damped(401, 0.1, 30, 0.184, 0.008, 0.4);
    imd_peaks pk;
    imd_err err = {0};
    CHECK_INT(imd_peaks_find(t, x, 401, 0, 0, &pk, &err), IMD_OK);
    CHECK_INT(pk.n, 14); /* 40 s / (2.72 s a half period), the first at t ~ 2.5 s */
    CHECK_INT(pk.first, 1);
    CHECK_INT(pk.pairs, pk.n - 3);
    CHECK_NEAR(pk.mean_frequency, 0.184, 0.0005);
    CHECK_NEAR(pk.mean_damping, 0.008, 0.0003);
    for (size_t i = 0; i + 1 < pk.n; i++)
        CHECK(pk.peak[i].sign == -pk.peak[i + 1].sign);
    /* the last peak's amplitude is the envelope there */
    double tl = pk.peak[pk.n - 1].t, w = 2 * M_PI * 0.184 / sqrt(1 - 0.008 * 0.008);
    CHECK_NEAR(pk.last_amplitude, 30 * exp(-0.008 * w * tl), 0.02);
    CHECK(isnan(pk.peak[0].period)); /* counted from the second peak */
    CHECK(isnan(pk.peak[pk.n - 1].period) && isnan(pk.peak[pk.n - 2].period));
    imd_peaks_free(&pk);

    /* a limit cycle: no damping, the mean amplitude is the amplitude */
    damped(401, 0.1, 20, 0.2, 0, 0);
    CHECK_INT(imd_peaks_find(t, x, 401, 0, 0, &pk, &err), IMD_OK);
    CHECK_NEAR(pk.mean_damping, 0, 1e-4);
    CHECK_NEAR(pk.mean_amplitude, 20, 0.05); /* the parabola's vertex, not the sample */
    CHECK_NEAR(pk.mean_frequency, 0.2, 1e-4);
    imd_peaks_free(&pk);
}

/* Noise crossing the reference makes peaks without a band, none with one. */
static void test_band(void)
{
    damped(401, 0.1, 10, 0.2, 0.01, 0);
    for (size_t i = 0; i < 401; i++)
        x[i] += 1.5 * sin(2 * M_PI * 4.3 * t[i]) + 5; /* 4.3 Hz "noise", about 5 */
    imd_peaks pk;
    imd_err err = {0};
    CHECK_INT(imd_peaks_find(t, x, 401, 5, 0, &pk, &err), IMD_OK);
    size_t noisy = pk.n;
    imd_peaks_free(&pk);
    /* a band beyond the noise's peak to peak */
    CHECK_INT(imd_peaks_find(t, x, 401, 5, 3.2, &pk, &err), IMD_OK);
    CHECK(noisy > pk.n);
    CHECK_INT(pk.n, 15); /* 2.5, 5, ..., 37.5 s: those at 0 and 40 s are the record's cuts */
    CHECK_NEAR(pk.mean_frequency, 0.2, 0.005);
    imd_peaks_free(&pk);
}

/* An extreme at either end is the record's cut, not a peak; a record that never
 * turns has none; fewer than four peaks give no means. */
static void test_edges(void)
{
    imd_peaks pk;
    imd_err err = {0};
    damped(101, 0.1, 30, 0.184, 0, 0); /* starts at its peak of 30 */
    CHECK_INT(imd_peaks_find(t, x, 101, 0, 0, &pk, &err), IMD_OK);
    CHECK(pk.n > 0 && fabs(pk.peak[0].t - 1 / (2 * 0.184)) < 0.01); /* the first is the trough */
    CHECK_INT(pk.n, 3);
    CHECK_INT(pk.pairs, 0);
    CHECK(isnan(pk.mean_frequency) && isnan(pk.mean_damping));
    CHECK(!isnan(pk.mean_amplitude));
    imd_peaks_free(&pk);
    for (size_t i = 0; i < 50; i++)
        t[i] = (double)i, x[i] = (double)i;
    CHECK_INT(imd_peaks_find(t, x, 50, 0, 0, &pk, &err), IMD_OK);
    CHECK_INT(pk.n, 0);
    CHECK(isnan(pk.last_amplitude));
    imd_peaks_free(&pk);
    CHECK_INT(imd_peaks_find(t, x, 0, 0, 0, &pk, &err), IMD_OK);
    CHECK_INT(pk.n, 0);
    imd_peaks_free(&pk);
}

/* A flat top is a plateau's middle, never an overshoot; a time step of 1e-300 s or
 * values of 1e300 give finite answers. */
static void test_plateau_and_scale(void)
{
    static const double v[] = {0, 5, 10, 10, 10, 5, 0, -5, -10, -5, 0, 5, 10, 5, 0};
    size_t n = sizeof v / sizeof v[0];
    for (size_t i = 0; i < n; i++)
        t[i] = 0.1 * (double)i, x[i] = v[i];
    imd_peaks pk;
    imd_err err = {0};
    CHECK_INT(imd_peaks_find(t, x, n, 0, 0, &pk, &err), IMD_OK);
    CHECK_INT(pk.n, 3);
    CHECK_NEAR(pk.peak[0].t, 0.3, 1e-12);
    CHECK_NEAR(pk.peak[0].value, 10, 0);
    imd_peaks_free(&pk);
    damped(401, 0.1, 1, 0.184, 0.008, 0.4); /* the same flight at 1e-300 s and 1e300 */
    CHECK_INT(imd_peaks_find(t, x, 401, 0, 0, &pk, &err), IMD_OK);
    imd_peaks ref = pk;
    damped(401, 1e-300, 1e300, 0.184e299, 0.008, 0.4);
    CHECK_INT(imd_peaks_find(t, x, 401, 0, 0, &pk, &err), IMD_OK);
    CHECK(isfinite(pk.mean_frequency) && isfinite(pk.mean_damping) && isfinite(pk.mean_amplitude));
    CHECK_INT(pk.n, ref.n);
    CHECK_NEAR(pk.mean_frequency / 1e299 / ref.mean_frequency, 1, 1e-9);
    CHECK_NEAR(pk.mean_damping, ref.mean_damping, 1e-9);
    CHECK_NEAR(pk.mean_amplitude / 1e300 / ref.mean_amplitude, 1, 1e-9);
    imd_peaks_free(&pk);
    imd_peaks_free(&ref);
}

int main(void)
{
    test_damped();
    test_band();
    test_edges();
    test_plateau_and_scale();
    return TEST_REPORT();
}
