/* The whole chain in a closed loop: a prescribed motion's true sensor inputs,
 * forward through the post-trial calibration curves with hysteresis and the
 * acquisition table to 12-bit codes, packed into the F8 memory, written as a
 * tape listing; then decode, calib (by each hysteresis rule) and kin; the
 * result against the truth. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "imd_calib.h"
#include "imd_decode.h"
#include "imd_kin.h"
#include "imd_listing.h"
#include "imd_motion.h"
#include "imd_table.h"
#include "imd_test.h"

static const char *const channel[8] = {"p", "q", "r", "ax", "ay", "az", "dp", "spare"};

typedef struct rows {
    int n;
    imd_kin_state s[500];
} rows;

static int keep(const imd_kin_state *s, void *u);

/* calib by `rule` and kin on decode's stream; kin's worst errors against the
 * motion's truth (rates deg/s, Euler angles deg, velocities m/s) and its rows */
static void reduce(imd_calib_set *set, char *decoded, size_t nd, imd_direction_rule rule,
                   const imd_motion *m, const double pos[3][3], double g, double rho, double F,
                   double worst[3], rows *r)
{
    imd_err err = {0};
    r->n = 0;
    worst[0] = worst[1] = worst[2] = 0;
    const char *path = imd_test_file("imd_test_chain.csv", "");
    FILE *cal = fopen(path, "w"), *fp = fmemopen(decoded, nd, "rb");
    CHECK(cal && fp);
    imd_in in;
    imd_status opened = cal && fp ? imd_in_open_file(&in, fp, "chain", &err) : IMD_EIO;
    CHECK_INT(opened, IMD_OK);
    if (opened == IMD_OK) {
        imd_out out;
        imd_channel_map map;
        imd_calib_stats st = {0};
        CHECK_INT(imd_channel_map_read(&in, &map, &err), IMD_OK);
        imd_out_init(&out, cal, path, NULL);
        CHECK_INT(imd_calib_stream(set, &map, &in, &out, rule, &st, &err), IMD_OK);
        imd_out_flush(&out, NULL);
        imd_out_free(&out);
        imd_in_close(&in);
        CHECK_INT(st.flagged_rows, 0);
    }
    if (fp)
        fclose(fp);
    if (cal)
        fclose(cal);
    if (opened != IMD_OK)
        return;

    imd_table t;
    imd_status read = imd_table_read(&t, path, &err);
    CHECK_INT(read, IMD_OK);
    if (read != IMD_OK)
        return;
    double rate = 0;
    imd_kin_signals sig;
    imd_status loaded = imd_kin_signals_load(&sig, &t, NULL, &rate, &err);
    CHECK_INT(loaded, IMD_OK); /* every sample there */
    if (loaded != IMD_OK) {
        imd_table_free(&t);
        return;
    }
    CHECK_NEAR(rate, 10, 0);
    imd_kin_config c;
    memset(&c, 0, sizeof c);
    double e0[3], ed[3];
    imd_motion_euler(m, 0, e0, ed);
    c.phi0 = e0[0], c.theta0 = e0[1], c.z0 = m->z0, c.g = g, c.rho = rho, c.F1 = F, c.F2 = 1;
    memcpy(c.accel_pos, pos, sizeof c.accel_pos);
    c.t_sub = -1, c.z_cp = c.z_ref = -3, c.z_nose = 0.4, c.step = 0.1;
    imd_kin_result res;
    CHECK_INT(imd_kin_run(&c, &sig, keep, r, &res, &err), IMD_OK);

    for (int i = 0; i < r->n; i++) {
        double ea[3], d[3], v[3], w[3];
        imd_motion_euler(m, r->s[i].t, ea, d);
        imd_motion_velocity_body(m, r->s[i].t, v);
        imd_motion_rates(m, r->s[i].t, w);
        double ge[3] = {r->s[i].phi, r->s[i].theta, r->s[i].psi};
        double gv[3] = {r->s[i].u, r->s[i].v, r->s[i].w}, gw[3] = {r->s[i].p, r->s[i].q, r->s[i].r};
        for (int k = 0; k < 3; k++) {
            worst[0] = fmax(worst[0], fabs(gw[k] - w[k]) * 180 / M_PI);
            worst[1] = fmax(worst[1], fabs(ge[k] - ea[k]) * 180 / M_PI);
            worst[2] = fmax(worst[2], fabs(gv[k] - v[k]));
        }
    }
    imd_kin_signals_free(&sig);
    imd_table_free(&t);
}

int main(void)
{
    gsl_set_error_handler_off();
    imd_err err = {0};
    imd_layout L;
    imd_calib_set set;
    CHECK_INT(imd_layout_read(&L, IMD_CALIB_DIR "/f8-layout.ini", &err), IMD_OK);
    CHECK_INT(imd_calib_read(&set, IMD_CALIB_DIR "/post-trial.ini", &err), IMD_OK);
    if (err.status)
        return TEST_REPORT();
    uint64_t nframes = imd_frame_geometry_of(&L).frames; /* 408 */

    /* a drop-like motion: 10 and 6 deg swings at 0.2 Hz, a slow spin, 6 m/s descent */
    imd_motion m = {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0};
    const double pos[3][3] = {{0.05, 0.01, -0.02}, {-0.01, 0.04, 0.02}, {0.01, -0.01, 0.03}};
    const double g = 9.8125, rho = 1.2, F = 1.11, dp_zero_V = 0.1;
    int *codes = malloc(sizeof(int) * nframes * 8);
    int dir[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
    double prev_in[8] = {0};
    long out_of_curve = 0;
    for (uint64_t k = 0; k < nframes; k++) {
        double s[7];
        imd_motion_sensors(&m, (double)k / 10, pos, g, F, rho, s);
        for (int c = 0; c < 8; c++) {
            imd_sensor *sen = imd_calib_sensor(&set, channel[c]);
            double volts;
            if (sen->kind == IMD_SENSOR_CURVE) { /* the physical input in the curve's unit */
                double in = s[c] / sen->per_curve_input, out;
                out_of_curve += imd_curve_output(&sen->curve, &dir[c], prev_in[c], in, &out);
                prev_in[c] = in;
                volts = out / sen->curve_per_volt;
            } else if (sen->kind == IMD_SENSOR_LINEAR) {
                volts = s[c] / sen->scale + dp_zero_V;
            } else {
                volts = 0;
            }
            int code = imd_calib_code(&set, L.mux[c], volts);
            codes[k * 8 + (uint64_t)c] = code < 0 ? 0 : code;
        }
    }
    CHECK_INT(out_of_curve, 0);

    /* the listing, then decode's stream */
    uint8_t *ram = calloc(0x1400, 1);
    imd_pack_frames(&L, codes, nframes, ram, NULL);
    char *listing = NULL, *decoded = NULL;
    size_t nl = 0, nd = 0;
    FILE *fp = open_memstream(&listing, &nl);
    imd_listing_style style = imd_listing_style_f8();
    imd_listing_write(fp, &L, ram, &style, NULL);
    fclose(fp);
    fp = fmemopen(listing, nl, "rb");
    imd_decode dec;
    CHECK_INT(imd_decode_read(&dec, &L, 1, fp, "chain", &err), IMD_OK);
    fclose(fp);
    fp = open_memstream(&decoded, &nd);
    imd_out out;
    imd_out_init(&out, fp, "chain", NULL);
    imd_decode_write(&dec, &out, "chain");
    imd_out_flush(&out, NULL);
    imd_out_free(&out);
    fclose(fp);
    imd_decode_free(&dec);

    imd_calib_sensor(&set, "dp")->zero_V = dp_zero_V;
    /* The bounds, from the quantisation and the hysteresis.
     * Rates: within half a code, the most that half a converter step moves the
     * input read on either branch of a gyro's curve (about 0.18 deg/s), plus, by
     * the seed's rule, at a reversal, where the direction shows a sample late,
     * the loop's width: the largest difference between the two branches' inputs
     * at one output.  The turning points put every gyro reading of this clean
     * record on its branch: within half a code. */
    double loop = 0, half_code = 0;
    for (int gyro = 0; gyro < 3; gyro++) {
        const imd_sensor *sen = imd_calib_sensor(&set, channel[gyro]);
        const imd_curve *cu = &sen->curve;
        const imd_branch *up = &cu->branch[IMD_RISING], *down = &cu->branch[IMD_FALLING];
        double half = 0.5 * set.mV_per_code[L.mux[gyro]] * 1e-3 * sen->curve_per_volt;
        double lo = fmax(up->out_lo, down->out_lo), hi = fmin(up->out_hi, down->out_hi);
        for (int k = 0; k <= 1000; k++) {
            double o = lo + (hi - lo) * k / 1000, a, b;
            imd_branch_input(up, o, &a);
            imd_branch_input(down, o, &b);
            loop = fmax(loop, fabs(a - b));
        }
        for (int which = 0; which < 2; which++) {
            const imd_branch *br = &cu->branch[which];
            for (int k = 0; k <= 1000; k++) {
                double o = br->out_lo + half + (br->out_hi - br->out_lo - 2 * half) * k / 1000;
                double at, below, above;
                imd_branch_input(br, o, &at);
                imd_branch_input(br, o - half, &below);
                imd_branch_input(br, o + half, &above);
                half_code = fmax(half_code, fmax(fabs(at - below), fabs(above - at)));
            }
        }
    }
    /* Angles: each reversal can cost at most the loop's width for one sample,
     * all in one direction at worst: reversals x width x 0.1 s. */
    double reversals = 2 * 0.21 * 40.5 + 1; /* the faster swing, 0.21 Hz, over the record */
    double angle_bound = reversals * loop * 0.1;
    static const imd_direction_rule rules[2] = {IMD_DIRECTION_PREVIOUS, IMD_DIRECTION_TURNS};
    static const char *const names[2] = {"previous", "turns"};
    static rows r;
    for (int k = 0; k < 2; k++) {
        double worst[3]; /* rate, Euler angle, velocity */
        reduce(&set, decoded, nd, rules[k], &m, pos, g, rho, F, worst, &r);
        CHECK(r.n > 400);
        if (r.n == 0)
            break;
        /* Velocity: gravity resolved through the worst angle error for the whole
         * record, plus the z accelerometer's half code (0.0145 m/s^2) for as long. */
        double T = r.s[r.n - 1].t;
        double velocity_bound = g * sin(worst[1] * M_PI / 180) * T + 0.0145 * T;
        double rate_bound = rules[k] == IMD_DIRECTION_TURNS ? half_code : loop + half_code;
        printf("chain motion -> codes -> listing -> decode -> calib (%s) -> kin, %d rows to %.1f s:\n"
               "  worst rate %.3f deg/s, worst Euler angle %.3f deg, worst velocity %.3f m/s\n"
               "  bounds: rate %.3f deg/s (loop width %.3f, half a code %.3f), angle %.3f deg, "
               "velocity %.3f m/s\n",
               names[k], r.n, T, worst[0], worst[1], worst[2], rate_bound, loop, half_code,
               angle_bound, velocity_bound);
        CHECK(worst[0] <= rate_bound);
        CHECK(worst[1] <= angle_bound);
        CHECK(worst[2] <= velocity_bound);
    }
    free(codes);
    free(ram);
    free(listing);
    free(decoded);
    imd_calib_free(&set);
    return TEST_REPORT();
}

static int keep(const imd_kin_state *s, void *u)
{
    rows *r = u;
    if (r->n < (int)(sizeof r->s / sizeof r->s[0]))
        r->s[r->n++] = *s;
    return 0;
}
