/* imd_compare: tracks with known motions laid over each other. */
#include "imd_compare.h"
#include "imd_test.h"

enum { N = 2000 };

/* A track of n samples from t0 every h: psi turning through +-180 deg, theta a sine,
 * Z falling at `descent`, the rest still. */
static void make(imd_track *tr, const char *name, size_t n, double t0, double h, double descent)
{
    memset(tr, 0, sizeof *tr);
    tr->name = name, tr->n = n;
    tr->t = malloc(n * sizeof *tr->t);
    for (int k = 0; k < IMD_CMP_NCOLS; k++)
        tr->col[k] = calloc(n, sizeof **tr->col);
    for (size_t i = 0; i < n; i++) {
        double t = t0 + h * (double)i;
        tr->t[i] = t;
        tr->col[IMD_CMP_PSI][i] = remainder(170 + 5 * t, 360); /* crosses 180 at t = 2 s */
        tr->col[IMD_CMP_THETA][i] = 10 * sin(t);
        tr->col[IMD_CMP_ZP][i] = descent * t;
    }
}

static void test_same_grid(void)
{
    imd_track a, b;
    make(&a, "a", 101, 0, 0.1, 5);
    make(&b, "b", 61, 2, 0.1, 4); /* starts later, on the same grid */
    imd_comparison c;
    imd_err err = {0};
    CHECK_INT(imd_compare_run(&a, &b, -INFINITY, INFINITY, 0.5, &c, &err), IMD_OK);
    CHECK_INT(c.resampled, 0);
    CHECK_INT(c.n, 61);
    CHECK_NEAR(c.t0, 2, 1e-12);
    CHECK_NEAR(c.t1, 8, 1e-12);
    CHECK_NEAR(c.rms[IMD_CMP_THETA], 0, 1e-12);
    CHECK_NEAR(c.rms[IMD_CMP_PSI], 0, 0);
    CHECK_NEAR(c.descent[0], 5, 1e-12);
    CHECK_NEAR(c.descent[1], 4, 1e-12);
    CHECK_NEAR(c.fallen[0], 40, 1e-12);     /* from the measured start, t = 0 */
    CHECK_NEAR(c.fallen[1], 32, 1e-12);
    CHECK_NEAR(c.window_fallen[0], 30, 1e-12);
    CHECK(isnan(c.rms[IMD_CMP_VCP]) == 0);  /* both have it: compared */
    imd_comparison_free(&c);
    imd_track_free(&a);
    imd_track_free(&b);
}

/* Off the grid: Steffen's cubic through psi unwrapped, the differences wrapped. */
static void test_resampled(void)
{
    imd_track a, b;
    make(&a, "a", 101, 0, 0.1, 5);
    make(&b, "b", 150, -0.03, 0.07, 5);
    imd_comparison c;
    imd_err err = {0};
    CHECK_INT(imd_compare_run(&a, &b, 1, 9, 0.5, &c, &err), IMD_OK);
    CHECK_INT(c.resampled, 1);
    CHECK_INT(c.n, 81);
    printf("resampled: theta rms %.3g deg, psi rms %.3g deg (through 180), Z rms %.3g m\n",
           c.rms[IMD_CMP_THETA], c.rms[IMD_CMP_PSI], c.rms[IMD_CMP_ZP]);
    CHECK(c.rms[IMD_CMP_THETA] < 1e-3); /* Steffen 5.1e-4 here; straight lines 3.3e-3 */
    CHECK(c.rms[IMD_CMP_PSI] < 1e-9);     /* a straight line in psi: exact, once unwrapped */
    CHECK(c.rms[IMD_CMP_ZP] < 1e-9);
    for (size_t i = 0; i < c.n; i++)
        CHECK(fabs(c.simulated[IMD_CMP_PSI][i]) <= 180);
    imd_comparison_free(&c);
    /* no common window */
    CHECK_INT(imd_compare_run(&a, &b, 20, 30, 0.5, &c, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "no common time of two samples") != NULL);
    imd_track_free(&a);
    imd_track_free(&b);
}

/* Each stream's oscillation, as peaks counts it. */
static void test_oscillation(void)
{
    imd_track a, b;
    make(&a, "a", 401, 0, 0.1, 5);
    make(&b, "b", 401, 0, 0.1, 5);
    for (size_t i = 0; i < 401; i++)
        b.col[IMD_CMP_THETA][i] = 10 * sin(1.1 * b.t[i]);
    imd_comparison c;
    imd_err err = {0};
    CHECK_INT(imd_compare_run(&a, &b, -INFINITY, INFINITY, 0.5, &c, &err), IMD_OK);
    CHECK_NEAR(c.osc[0][IMD_CMP_OSC_THETA].mean_frequency, 1 / (2 * M_PI), 1e-3);
    CHECK_NEAR(c.osc[1][IMD_CMP_OSC_THETA].mean_frequency, 1.1 / (2 * M_PI), 1e-3);
    CHECK_NEAR(c.osc[0][IMD_CMP_OSC_THETA].mean_amplitude, 10, 0.01);
    CHECK_INT(c.osc[0][IMD_CMP_OSC_PHI].n, 0); /* phi stands still */
    imd_comparison_free(&c);
    imd_track_free(&a);
    imd_track_free(&b);
}

int main(void)
{
    test_same_grid();
    test_resampled();
    test_oscillation();
    return TEST_REPORT();
}
