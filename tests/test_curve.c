/* Calibration curves: Steffen interpolation, inversion, branches, hysteresis,
 * the shipped curve files, and curve-file errors. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "imd_curve.h"
#include "imd_test.h"

static const char *write_file(const char *text)
{
    return imd_test_file("imd_test_curve.csv", text);
}

static void test_nodes_monotone_inverse(const char *file)
{
    imd_curve c;
    imd_err err = {0};
    char path[512];
    snprintf(path, sizeof path, "%s/%s", IMD_CALIB_DIR, file);
    CHECK_INT(imd_curve_read(&c, path, &err), IMD_OK);
    if (err.status) {
        fprintf(stderr, "%s\n", err.msg);
        return;
    }
    int bad_nodes = 0, overshoot = 0, inverse = 0;
    for (int d = 0; d < 2; d++) {
        const imd_branch *b = &c.branch[d];
        CHECK(b->n >= 10);
        for (size_t i = 0; i < b->n; i++) {
            double out, in;
            imd_branch_output(b, b->in[i], &out);
            imd_branch_input(b, b->out[i], &in);
            bad_nodes += fabs(out - b->out[i]) > 1e-9 * (1 + fabs(out)) ||
                         fabs(in - b->in[i]) > 1e-9 * (1 + fabs(in));
        }
        /* between nodes: inside the neighbours' outputs (no spurious extrema),
         * and the inverse gives the input back */
        for (size_t i = 0; i + 1 < b->n; i++)
            for (int k = 1; k < 20; k++) {
                double x = b->in[i] + (b->in[i + 1] - b->in[i]) * k / 20.0, y, x2;
                imd_branch_output(b, x, &y);
                double lo = fmin(b->out[i], b->out[i + 1]), hi = fmax(b->out[i], b->out[i + 1]);
                overshoot += y < lo || y > hi;
                imd_branch_input(b, y, &x2);
                inverse += fabs(x2 - x) > 1e-9 * (1 + fabs(x));
                if (fabs(x2 - x) > 1e-9 * (1 + fabs(x)) && inverse < 3)
                    fprintf(stderr, "  %s: input %.17g gave output %.17g, back %.17g\n", file, x, y, x2);
            }
    }
    /* and calib's own direction, input(output), between its nodes */
    for (int d = 0; d < 2; d++) {
        const imd_branch *b = &c.branch[d];
        for (size_t i = 0; i + 1 < b->n; i++)
            for (int k = 1; k < 20; k++) {
                double y = b->out_sorted[i] + (b->out_sorted[i + 1] - b->out_sorted[i]) * k / 20.0, x;
                imd_branch_input(b, y, &x);
                double lo = fmin(b->in_by_out[i], b->in_by_out[i + 1]),
                       hi = fmax(b->in_by_out[i], b->in_by_out[i + 1]);
                overshoot += !(x >= lo && x <= hi);
            }
    }
    CHECK_INT(bad_nodes, 0);
    CHECK_INT(overshoot, 0);
    CHECK_INT(inverse, 0);
    imd_curve_free(&c);
}

/* calib's own evaluation of a branch is GSL's Steffen interpolation to the
 * bit: every converter code through Table C4.9's scale, every node, and
 * points between them, against gsl_interp_eval_e on the same nodes. */
static void test_same_as_gsl(const char *file, double per_volt)
{
    imd_curve c;
    imd_err err = {0};
    char path[512];
    snprintf(path, sizeof path, "%s/%s", IMD_CALIB_DIR, file);
    CHECK_INT(imd_curve_read(&c, path, &err), IMD_OK);
    if (err.status)
        return;
    long checked = 0, differ = 0;
    for (int d = 0; d < 2; d++) {
        const imd_branch *b = &c.branch[d];
        for (int k = 0; k < 4096 + 20 * (int)b->n; k++) {
            double out;
            if (k < 4096) /* code k on the inertial channels' scale, 2064 and 1.2180 mV */
                out = (k - 2064) * 1.2180e-3 * per_volt;
            else if ((k - 4096) % 20 == 0)
                out = b->out_sorted[(k - 4096) / 20];
            else {
                size_t i = (size_t)(k - 4096) / 20;
                if (i + 1 >= b->n)
                    continue;
                out = b->out_sorted[i] + (b->out_sorted[i + 1] - b->out_sorted[i]) * ((k - 4096) % 20) / 20.0;
            }
            double mine, ref;
            int rc = imd_branch_input(b, out, &mine);
            if (rc) {
                CHECK(!(out >= b->out_lo && out <= b->out_hi));
                continue;
            }
            CHECK_INT(gsl_interp_eval_e(b->inverse, b->out_sorted, b->in_by_out, out, NULL, &ref),
                      GSL_SUCCESS);
            checked++;
            if (!imd_test_same_bits(mine, ref)) {
                if (differ++ < 3)
                    fprintf(stderr, "  %s: output %.17g: %.17g, GSL %.17g\n", file, out, mine, ref);
            }
        }
    }
    CHECK(checked > 1000);
    CHECK_INT(differ, 0);
    imd_curve_free(&c);
}

static void test_gyro_loop(void)
{
    imd_curve c;
    imd_err err = {0};
    CHECK_INT(imd_curve_read(&c, IMD_CALIB_DIR "/gyro-024-1980-01-29.csv", &err), IMD_OK);
    CHECK_INT(c.slope, -1); /* the voltage falls as the rate rises */
    /* 43 readings: 0 -> +320 -> -320 -> 0; each branch spans -320..+320 with the
     * turning points' two readings merged */
    CHECK_INT(c.branch[IMD_RISING].n, 21);
    CHECK_INT(c.branch[IMD_FALLING].n, 21);
    CHECK_NEAR(c.branch[IMD_RISING].in_hi, (320.92 + 320.95) / 2, 1e-9);
    CHECK_NEAR(c.branch[IMD_FALLING].in_lo, (-320.51 - 320.54) / 2, 1e-9);
    /* the two zero readings of the rising branch (first and last) merge too */
    CHECK_NEAR(c.branch[IMD_RISING].out[10], (6.90 + 6.00) / 2, 1e-9);
    /* hysteresis: at +192.8 deg/s rising the output is -1147.6, falling -1159.8 */
    double out;
    CHECK_INT(imd_branch_output(&c.branch[IMD_RISING], 192.85, &out), 0);
    CHECK_NEAR(out, -1147.6, 1e-6);
    CHECK_INT(imd_branch_output(&c.branch[IMD_FALLING], 192.82, &out), 0);
    CHECK_NEAR(out, -1159.8, 1e-6);

    /* branch choice on a negative slope: the output falling means the rate rising */
    imd_hysteresis h;
    imd_hysteresis_init(&h);
    double in, a, b;
    imd_branch_input(&c.branch[IMD_RISING], -1000, &a);
    imd_branch_input(&c.branch[IMD_FALLING], -1000, &b);
    CHECK(a != b);
    CHECK_INT(imd_curve_input(&c, &h, -1000, &in), 0); /* first: the mean of both */
    CHECK_NEAR(in, 0.5 * (a + b), 1e-12);
    CHECK_INT(h.direction, -1);
    imd_curve_input(&c, &h, -1100, &in); /* output down: rate up */
    CHECK_INT(h.direction, IMD_RISING);
    imd_branch_input(&c.branch[IMD_RISING], -1100, &a);
    CHECK_NEAR(in, a, 1e-12);
    imd_curve_input(&c, &h, -1100, &in); /* equal: the direction stays */
    CHECK_INT(h.direction, IMD_RISING);
    imd_curve_input(&c, &h, -1050, &in); /* output up: rate down */
    CHECK_INT(h.direction, IMD_FALLING);
    imd_branch_input(&c.branch[IMD_FALLING], -1050, &b);
    CHECK_NEAR(in, b, 1e-12);
    /* out of range: flagged, not extrapolated */
    CHECK_INT(imd_curve_input(&c, &h, -2500, &in), 1);
    CHECK(isnan(in));
    CHECK_INT(imd_branch_output(&c.branch[IMD_RISING], 400, &out), 1);
    CHECK(isnan(out));

    /* forward and back through the loop, away from the reversals */
    int dir = -1, wrong = 0;
    double prev = 0;
    imd_hysteresis_init(&h);
    for (int k = 0; k <= 400; k++) {
        double rate = 300 * sin(k * 0.03), v, back;
        if (imd_curve_output(&c, &dir, prev, rate, &v) != 0)
            continue;
        imd_curve_input(&c, &h, v, &back);
        if (k > 0 && fabs(cos(k * 0.03)) > 0.05) /* not at a turning point */
            wrong += fabs(back - rate) > 1e-6;
        prev = rate;
    }
    CHECK_INT(wrong, 0);
    imd_curve_free(&c);
}

static void test_two_branch_file(void)
{
    imd_curve c;
    imd_err err = {0};
    CHECK_INT(imd_curve_read(&c, IMD_CALIB_DIR "/accel-y-c4.8.csv", &err), IMD_OK);
    CHECK_INT(c.slope, 1);
    CHECK_INT(c.branch[IMD_RISING].n, 21);
    CHECK_INT(c.branch[IMD_FALLING].n, 16); /* the five unreadable cells are left out */
    imd_curve_free(&c);
}

static void expect_error(const char *text, long line, const char *cause)
{
    imd_curve c;
    imd_err err = {0};
    CHECK_INT(imd_curve_read(&c, write_file(text), &err), IMD_EINPUT);
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: %s\n", err.msg);
    CHECK(strstr(err.msg, cause) != NULL);
}

static void test_errors(void)
{
    expect_error("input_g,output_rising_V,output_falling_V\n0,0,0\n1,1,1\n2,0.5,2\n", 4,
                 "rising branch is not strictly monotone");
    expect_error("input_g,output_rising_V,output_falling_V\n0,0,0\n1,1,1\n1,2,2\n", 4,
                 "not strictly monotone");
    expect_error("input_g,output_rising_V,output_falling_V\n0,0,0\n1,1,-1\n2,2,-2\n", 0,
                 "opposite ways");
    expect_error("a,b,c\n1,2,3\n", 1, "header");
    expect_error("input_g,output_rising_V,output_falling_V\n,1,1\n", 2, "input is missing");
    expect_error("input_g,output_rising_V,output_falling_V\n0,1,1\n", 0, "fewer than 2");
    /* found by fuzzing: a loop of one reading leaves both branches empty
     * (UBSan: qsort of a null array) */
    expect_error("step,r_deg_s,o_mV\n1,0,\n", 0, "fewer than 2");
    expect_error("input_g,output_rising_V,output_falling_V\n0,x,1\n", 2, "not a number");
    expect_error("step,rate_deg_s,out_mV\n1,0,0\n2,10,-10\n3,20,-5\n4,10,-15\n5,0,0\n", 4,
                 "branch is not strictly monotone");
}

int main(void)
{
    gsl_set_error_handler_off();
    const char *files[] = {"gyro-024-1980-01-29.csv", "gyro-066-1980-01-29.csv",
                           "gyro-025-1980-01-29.csv", "accel-x-c4.7.csv", "accel-y-c4.7.csv",
                           "accel-z-c4.7.csv", "accel-x-c4.8.csv", "accel-y-c4.8.csv",
                           "accel-z-c4.8.csv"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        test_nodes_monotone_inverse(files[i]);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        test_same_as_gsl(files[i], strncmp(files[i], "gyro", 4) == 0 ? 1000 : 1);
    test_gyro_loop();
    test_two_branch_file();
    test_errors();
    return TEST_REPORT();
}
