/* The calibration set: Table C4.9, the flags cell, and the closed loop:
 * physical inputs forward through the curves with hysteresis to 12-bit codes,
 * and back through calib's inversion, within the quantisation step. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "imd_calib.h"
#include "imd_flags.h"
#include "imd_test.h"

static void test_acquisition(imd_calib_set *set)
{
    /* Table C4.9: channel 8 zero 2064, 1.2180 mV per code; channel 14 2058, 2.5221 */
    CHECK_NEAR(imd_calib_volts(set, 8, 2064), 0, 0);
    CHECK_NEAR(imd_calib_volts(set, 8, 2164), 0.1218, 1e-12);
    CHECK_NEAR(imd_calib_volts(set, 14, 2058 + 1000), 2.5221, 1e-12);
    CHECK_NEAR(imd_calib_volts(set, 15, 2065 - 100), -0.32895, 1e-12);
    CHECK_INT(imd_calib_code(set, 8, 0.1218), 2164);
    CHECK_INT(imd_calib_code(set, 8, 0.1218 + 0.0006), 2164); /* rounds to the nearest */
    CHECK_INT(imd_calib_code(set, 8, 5.0), -1);               /* beyond the converter */
    CHECK(isnan(imd_calib_volts(set, 200, 2000)));
}

static void test_flags(void)
{
    imd_flagset f;
    char order[3][IMD_NAME_MAX] = {"p", "r", "az"}, buf[128];
    CHECK_INT(imd_flags_parse(&f, "az:M r:F"), 0);
    imd_flags_add(&f, "p", 'X');
    imd_flags_add(&f, "r", 'F'); /* once */
    imd_flags_add(&f, "r", 'R');
    imd_flags_write(&f, order, 3, buf, sizeof buf);
    CHECK_STR(buf, "p:X r:FR az:M");
    CHECK_INT(imd_flags_parse(&f, ""), 0);
    CHECK_INT(f.n, 0);
    CHECK_INT(imd_flags_parse(&f, "garbage"), -1);
    CHECK_INT(imd_flags_parse(&f, ":M"), -1);
}

/* One channel's loop: a swinging, decaying input sampled at 10 Hz, forward
 * to codes, back to the input.  Away from reversals (where the quantised
 * output cannot show the turn yet) the error is bounded by the curve's
 * sensitivity over half a code either side: measured, printed, asserted. */
static void closed_loop(imd_calib_set *set, const char *channel, int mux, double amplitude)
{
    imd_sensor *s = imd_calib_sensor(set, channel);
    CHECK(s != NULL);
    if (!s)
        return;
    const imd_curve *c = &s->curve;
    double lsb_V = set->mV_per_code[mux] * 1e-3;
    int dir = -1, n = 0, checked = 0, over = 0;
    double prev_in = 0, worst = 0, worst_bound = 0, prev_x = 0;
    int prev_code = -1;
    imd_hysteresis h;
    imd_hysteresis_init(&h);
    for (int k = 0; k < 400; k++, n++) {
        double t = k / 10.0;
        double x = amplitude * exp(-t / 30) * sin(2 * M_PI * 0.23 * t); /* curve input units */
        double out, back;
        if (imd_curve_output(c, &dir, prev_in, x, &out) != 0)
            continue;
        int code = imd_calib_code(set, mux, out / s->curve_per_volt);
        double v = imd_calib_volts(set, mux, code), phys, phys2;
        int rc = imd_sensor_convert(s, &h, v, &phys, &phys2);
        /* reversals: the input turned within the last two samples, or the code did not move */
        int turning = (x - prev_in) * (prev_in - prev_x) <= 0 || code == prev_code;
        prev_x = prev_in;
        prev_in = x;
        prev_code = code;
        if (k < 2 || turning || rc != 0)
            continue;
        back = phys / s->per_curve_input;
        /* the bound: how far the input moves over half a code either side, on this branch */
        const imd_branch *b = &c->branch[h.direction];
        double lo, hi;
        imd_branch_input(b, out - 0.5 * lsb_V * s->curve_per_volt, &lo);
        imd_branch_input(b, out + 0.5 * lsb_V * s->curve_per_volt, &hi);
        double bound = fmax(fabs(lo - x), fabs(hi - x)) * 1.0001 + 1e-9;
        double e = fabs(back - x);
        over += !(e <= bound) || isnan(lo) || isnan(hi);
        if (e > worst) {
            worst = e;
            worst_bound = bound;
        }
        checked++;
    }
    printf("closed loop %-3s: %d of %d samples checked, worst error %.4g (bound there %.4g) in curve units\n",
           channel, checked, n, worst, worst_bound);
    CHECK(checked > 300);
    CHECK_INT(over, 0);
}

static void test_closed_loops(imd_calib_set *set)
{
    closed_loop(set, "p", 8, 250);   /* deg/s */
    closed_loop(set, "q", 9, 250);   /* deg/s: the y gyro saturates the converter beyond ~+-300 */
    closed_loop(set, "r", 10, 380);  /* deg/s */
    closed_loop(set, "ax", 11, 2.5); /* g */
    closed_loop(set, "ay", 12, 2.5);
    closed_loop(set, "az", 13, 5.5);
}

static void test_hysteresis_gain(imd_calib_set *set)
{
    /* the hysteresis rule against one branch only: on a swinging input the
     * two-branch inversion must do better on the gyros, whose loops are wide */
    imd_sensor *s = imd_calib_sensor(set, "p");
    const imd_curve *c = &s->curve;
    int dir = -1;
    double prev = 0, sum_rule = 0, sum_one = 0;
    imd_hysteresis h;
    imd_hysteresis_init(&h);
    for (int k = 1; k < 400; k++) {
        double x = 200 * sin(2 * M_PI * 0.2 * k / 10.0), out, a, b;
        imd_curve_output(c, &dir, prev, x, &out);
        prev = x;
        imd_curve_input(c, &h, out, &a);
        imd_branch_input(&c->branch[IMD_RISING], out, &b);
        sum_rule += fabs(a - x);
        sum_one += fabs(b - x);
    }
    printf("hysteresis on p: mean error %.4f deg/s with the rule, %.4f with the rising branch alone\n",
           sum_rule / 399, sum_one / 399);
    CHECK(sum_rule < 0.5 * sum_one);
}

int main(void)
{
    gsl_set_error_handler_off();
    imd_calib_set set;
    imd_err err = {0};
    CHECK_INT(imd_calib_read(&set, IMD_CALIB_DIR "/post-trial.ini", &err), IMD_OK);
    if (err.status) {
        fprintf(stderr, "%s:%ld: %s\n", err.file, err.line, err.msg);
        return TEST_REPORT();
    }
    CHECK_STR(set.name, "post-trial");
    CHECK_INT(set.nsensors, 8);
    /* the nominal Setra 239E: 0.02 psi = 14.0614 mm of water over 5 V */
    CHECK_NEAR(imd_calib_sensor(&set, "dp")->scale, 14.061391592782 / 5, 1e-8);
    test_acquisition(&set);
    test_flags();
    test_closed_loops(&set);
    test_hysteresis_gain(&set);
    imd_calib_free(&set);

    /* set-file errors name the file and line */
    CHECK_INT(imd_calib_read(&set, IMD_SOURCE_DIR "/tests/data/bad-layout.ini", &err), IMD_EINPUT);
    CHECK(strstr(err.file, "bad-layout.ini") != NULL);
    CHECK_INT(err.line, 2); /* [memory] ram: not a key of a calibration set */
    return TEST_REPORT();
}
