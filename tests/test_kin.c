/* kin against prescribed rigid-body motions whose sensor signals are computed
 * exactly (lib/imd_motion): the swinging, descending store; at rest upright;
 * a pure spin; large lever arms, where leaving their terms out must fail. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include "imd_axes.h"
#include "imd_kin.h"
#include "imd_motion.h"
#include "imd_stream.h"
#include "imd_test.h"

enum { MAXROWS = 1000 };

typedef struct rows {
    int n;
    imd_kin_state s[MAXROWS];
} rows;

static int keep(const imd_kin_state *s, void *user)
{
    rows *r = user;
    if (r->n < MAXROWS)
        r->s[r->n++] = *s;
    return 0;
}

static imd_kin_config config_for(const imd_motion *m, const double pos[3][3])
{
    imd_kin_config c;
    memset(&c, 0, sizeof c);
    double e[3], d[3];
    imd_motion_euler(m, 0, e, d);
    c.phi0 = e[0], c.theta0 = e[1], c.psi0 = e[2];
    c.z0 = m->z0;
    c.g = 9.8125;
    memcpy(c.accel_pos, pos, sizeof c.accel_pos);
    c.rho = 1.2;
    c.F1 = 1.11, c.F2 = 1;
    c.t_sub = -1;
    c.z_cp = -3, c.z_nose = 0.4, c.z_ref = -3;
    c.step = 0.1;
    c.t_ic = 8;
    return c;
}

typedef struct errors {
    double angle_deg, velocity, position;
} errors;

/* The motion's sensor signals at `rate`, n samples from t = 0, as kin's inputs. */
static imd_status sample(const imd_motion *m, const double pos[3][3], const imd_kin_config *c,
                         double rate, size_t n, imd_kin_signals *sig, imd_err *err)
{
    double *t = malloc(n * sizeof *t), *x[IMD_KIN_NCH];
    for (int k = 0; k < IMD_KIN_NCH; k++)
        x[k] = malloc(n * sizeof **x);
    for (size_t i = 0; i < n; i++) {
        double s[7];
        t[i] = (double)i / rate;
        imd_motion_sensors(m, t[i], pos, c->g, c->F1 * c->F2, c->rho, s);
        for (int k = 0; k < IMD_KIN_NCH; k++)
            x[k][i] = s[k];
    }
    imd_status st = imd_kin_signals_init(sig, n, t, x, err);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        free(x[k]);
    free(t);
    return st;
}

/* Sample at `rate` for `seconds`, run kin, compare with the truth. */
static errors run_case(const char *name, const imd_motion *m, const double pos[3][3],
                       imd_kin_config c, double rate, double seconds, rows *out)
{
    size_t n = (size_t)(seconds * rate) + 1;
    imd_kin_signals sig;
    imd_err err = {0};
    errors e = {0, 0, 0};
    CHECK_INT(sample(m, pos, &c, rate, n, &sig, &err), IMD_OK);
    imd_kin_result res;
    out->n = 0;
    CHECK_INT(imd_kin_run(&c, &sig, keep, out, &res, &err), IMD_OK);
    CHECK(out->n > 0);
    if (out->n == 0) {
        imd_kin_signals_free(&sig);
        return (errors){INFINITY, INFINITY, INFINITY};
    }
    /* the truth of P's position: O's inertial velocity integrated finely (Simpson,
     * panels of 1 ms at most) from one output row to the next */
    double XO[3] = {0, 0, 0}, tt = 0;
    for (int i = 0; i < out->n; i++) {
        const imd_kin_state *s = &out->s[i];
        if (s->t > tt) {
            imd_motion_advance(m, tt, s->t, (int)ceil((s->t - tt) / 1e-3), XO);
            tt = s->t;
        }
        double ea[3], ed[3], v[3], L[3][3];
        imd_motion_euler(m, s->t, ea, ed);
        imd_motion_velocity_body(m, s->t, v);
        imd_axes_lio(ea[0], ea[1], ea[2], L);
        double got_e[3] = {s->phi, s->theta, s->psi}, got_v[3] = {s->u, s->v, s->w};
        double got_x[3] = {s->X, s->Y, s->Z};
        for (int k = 0; k < 3; k++) {
            e.angle_deg = fmax(e.angle_deg, fabs(got_e[k] - ea[k]) * 180 / M_PI);
            e.velocity = fmax(e.velocity, fabs(got_v[k] - v[k]));
            e.position = fmax(e.position, fabs(got_x[k] - (XO[k] + L[k][2] * c.z_ref)));
        }
    }
    printf("%-34s %3d rows to t = %5.1f s: worst %.5f deg, %.5f m/s, %.4f m\n", name, out->n,
           out->s[out->n - 1].t, e.angle_deg, e.velocity, e.position);
    imd_kin_signals_free(&sig);
    return e;
}

static rows buf;

static void test_swinging_descent(void)
{
    /* a 0.2 Hz swing of 10 and 6 deg, a slow spin, descending at 6 m/s: like a drop */
    imd_motion m = {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0};
    const double pos[3][3] = {{0.05, 0.01, -0.02}, {-0.01, 0.04, 0.02}, {0.01, -0.01, 0.03}};
    imd_kin_config c = config_for(&m, pos);
    errors e = run_case("swinging, spinning, descending", &m, pos, c, 10, 40.4, &buf);
    CHECK(buf.s[buf.n - 1].t > 40.1 && buf.s[buf.n - 1].t < 40.2 + 1e-9); /* stops 0.2 s early */
    CHECK(e.angle_deg < 0.01);
    CHECK(e.velocity < 0.05);
    CHECK(e.position < 0.5);
}

/* Both integrators against a run a thousand times tighter, on the swinging drop sampled at
 * 10 Hz, output at the samples and (0.25 s) between them: the inputs' cubics join at
 * every sample, which rk8pd must meet at the end of a step, not inside one. */
static void test_integrators(void)
{
    imd_motion m = {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0};
    const double pos[3][3] = {{0.05, 0.01, -0.02}, {-0.01, 0.04, 0.02}, {0.01, -0.01, 0.03}};
    const double steps_s[] = {0.1, 0.25};
    for (int k = 0; k < 2; k++) {
        imd_kin_config c = config_for(&m, pos);
        c.step = steps_s[k];
        c.t_sub = 3; /* the Pitot's substitution, with its ends and resets, as in a drop */
        enum { N = 405 };
        imd_kin_signals sig;
        CHECK_INT(sample(&m, pos, &c, 10, N, &sig, NULL), IMD_OK);
        static rows tight, got[2];
        imd_kin_result res, rt;
        c.tolerance = 1e-13;
        tight.n = 0;
        CHECK_INT(imd_kin_run(&c, &sig, keep, &tight, &rt, NULL), IMD_OK);
        c.tolerance = 0;
        const char *name[] = {"rk8pd", "msadams"};
        double worst[2][2] = {{0, 0}, {0, 0}};
        for (int a = 0; a < 2; a++) {
            c.integrator = (imd_kin_integrator)a;
            got[a].n = 0;
            CHECK_INT(imd_kin_run(&c, &sig, keep, &got[a], &res, NULL), IMD_OK);
            CHECK_INT(got[a].n, tight.n);
            for (int i = 0; i < got[a].n && i < tight.n; i++) {
                const imd_kin_state *g = &got[a].s[i], *r = &tight.s[i];
                double e[3] = {g->phi - r->phi, g->theta - r->theta, g->psi - r->psi};
                double p[3] = {g->X - r->X, g->Y - r->Y, g->Z - r->Z};
                for (int j = 0; j < 3; j++) {
                    worst[a][0] = fmax(worst[a][0], fabs(e[j]) * 180 / M_PI);
                    worst[a][1] = fmax(worst[a][1], fabs(p[j]));
                }
            }
            printf("%-7s output every %.2f s: %5lu steps for %d samples; against 1e-13 (%lu "
                   "steps): %.2g deg, %.2g m\n", name[a], c.step, res.steps, N, rt.steps,
                   worst[a][0], worst[a][1]);
            if (a == IMD_KIN_RK8PD) /* a step or two from one sample to the next */
                CHECK(res.steps < 2 * N);
        }
        CHECK(worst[IMD_KIN_RK8PD][0] < 1e-9 && worst[IMD_KIN_RK8PD][1] < 1e-8);
        CHECK(worst[IMD_KIN_MSADAMS][0] < 1e-4 && worst[IMD_KIN_MSADAMS][1] < 1e-3);
        imd_kin_signals_free(&sig);
    }
}

static void test_at_rest(void)
{
    imd_motion m = {0};
    m.descent_tau = 1;
    const double pos[3][3] = {{0.05, 0, 0}, {0, 0.05, 0}, {0, 0, 0.05}};
    imd_kin_config c = config_for(&m, pos);
    errors e = run_case("upright at rest", &m, pos, c, 10, 40.4, &buf);
    CHECK(e.angle_deg < 1e-9);
    CHECK(e.velocity < 1e-9);
    CHECK(e.position < 1e-8);
}

static void test_pure_spin(void)
{
    imd_motion m = {0};
    m.psi_rate = 2.0; /* rad/s about z: the accelerometers off the axis feel the centripetal term */
    m.descent_tau = 1;
    const double pos[3][3] = {{0.06, 0.02, 0}, {0.03, 0.07, 0}, {0.02, 0.01, 0.05}};
    imd_kin_config c = config_for(&m, pos);
    errors e = run_case("pure spin about z", &m, pos, c, 10, 40.4, &buf);
    CHECK(e.angle_deg < 0.01);
    CHECK(e.velocity < 1e-6);
    CHECK(e.position < 1e-5);
    CHECK_NEAR(buf.s[100].psi, 2.0 * buf.s[100].t, 1e-6);
}

static void test_lever_arms(void)
{
    /* accelerometers half a metre from O: with their terms kin holds; without, it drifts */
    imd_motion m = {0.0, 0.25, 0.3, 0.0, 0.0, 0.2, 0.33, 0.7, 0.3, 4.0, 0.0, 0.0, 5.0, 2.0};
    const double pos[3][3] = {{0.5, 0.2, -0.3}, {-0.3, 0.5, 0.2}, {0.2, -0.4, 0.5}};
    imd_kin_config c = config_for(&m, pos);
    errors with = run_case("large lever arms, with their terms", &m, pos, c, 10, 40.4, &buf);
    c.spline_derivative = 1; /* the option: the slope of the interpolant, against TRPLS */
    errors spline = run_case("large lever arms, spline p' q' r'", &m, pos, c, 10, 40.4, &buf);
    c.spline_derivative = 0;
    CHECK(spline.position < 0.5);
    CHECK(spline.position < 0.8 * with.position);
    CHECK(spline.velocity < with.velocity);
    memset(c.accel_pos, 0, sizeof c.accel_pos);
    errors without = run_case("large lever arms, terms left out", &m, pos, c, 10, 40.4, &buf);
    /* TRPLS flattens p' q' r' at every extremum of the rates: with arms of half a
     * metre that costs this vigorous swing 0.65 m in 40 s (measured) */
    CHECK(with.velocity < 0.05);
    CHECK(with.position < 1.0);
    CHECK(without.velocity > 10 * with.velocity);
    CHECK(without.position > 1.0);
}

static void test_pitot_substitution(void)
{
    /* w_N replaces w_O for the first 5 s: the velocity must still match the truth */
    imd_motion m = {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0};
    const double pos[3][3] = {{0.05, 0.01, -0.02}, {-0.01, 0.04, 0.02}, {0.01, -0.01, 0.03}};
    imd_kin_config c = config_for(&m, pos);
    c.t_sub = 5;
    errors e = run_case("Pitot substitution until 5 s", &m, pos, c, 10, 40.4, &buf);
    int substituted = 0;
    for (int i = 0; i < buf.n; i++)
        substituted += buf.s[i].substituted;
    CHECK(substituted >= 40 && substituted <= 51); /* 0.1 .. 4.9 s, where dp > 0 */
    CHECK(e.velocity < 0.05);
    CHECK(e.position < 0.5);
}

static void test_trpls(void)
{
    double t[6] = {0, 1, 2, 3, 4, 5}, x[6] = {0, 1, 3, 2, 2, 4}, d[6];
    imd_trpls(t, x, 6, d);
    CHECK_NEAR(d[0], 1, 0);   /* one-sided at the ends */
    CHECK_NEAR(d[1], 1.5, 0); /* both slopes up: their mean */
    CHECK_NEAR(d[2], 0, 0);   /* up then down: zero */
    CHECK_NEAR(d[3], 0, 0);   /* down then flat: zero (not the same sign) */
    CHECK_NEAR(d[4], 0, 0);
    CHECK_NEAR(d[5], 2, 0);
}

/* kin's interpolation of its inputs is GSL's Steffen interpolation to the bit
 * (imd_steffen): every series (the seven channels and the three TRPLS rate
 * derivatives) and its slope, at every sample, between samples and outside the
 * record, against gsl_interp_eval and gsl_interp_eval_deriv on the same nodes;
 * on decode's uniform times (the interval guessed from the step) and on times
 * that are not uniform (the guess off by many intervals: the bisection). */
static void test_same_as_gsl(void)
{
    enum { N = 120 };
    for (int shape = 0; shape < 2; shape++) {
        double t[N], *x[IMD_KIN_NCH];
        for (int k = 0; k < IMD_KIN_NCH; k++)
            x[k] = malloc(N * sizeof **x);
        unsigned long seed = 12345;
        for (int i = 0; i < N; i++) {
            /* 10 Hz from 0.3 s; or steps of 0.01 to 1 s, bunched at the start */
            t[i] = shape == 0 ? (3 + i) / 10.0 : 0.01 * i + 0.0008 * i * i;
            for (int k = 0; k < IMD_KIN_NCH; k++) {
                seed = seed * 6364136223846793005UL + 1442695040888963407UL;
                double noise = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
                x[k][i] = sin(0.37 * (k + 1) * t[i]) + 0.3 * noise; /* extrema and flats */
            }
        }
        x[IMD_KIN_AZ][5] = x[IMD_KIN_AZ][6] = x[IMD_KIN_AZ][7]; /* a flat stretch */
        imd_kin_signals sig;
        imd_err err = {0};
        CHECK_INT(imd_kin_signals_init(&sig, N, t, x, &err), IMD_OK);
        long checked = 0, differ = 0;
        for (int k = 0; k < IMD_KIN_NCH + 3; k++) {
            const double *y = k < IMD_KIN_NCH ? x[k] : sig.rate_dot[k - IMD_KIN_NCH];
            gsl_interp *ip = gsl_interp_alloc(gsl_interp_steffen, N);
            CHECK_INT(gsl_interp_init(ip, t, y, N), GSL_SUCCESS);
            for (int j = 0; j < 20 * N + 40; j++) {
                int i = j / 20 - 1; /* 20 times before the record, 20 in each interval, 40 after */
                double at;
                if (i < 0)
                    at = t[0] - (20 - j) * 0.01;
                else if (i + 1 >= N)
                    at = t[N - 1] + (j - 20 * N) * 0.01;
                else
                    at = t[i] + (t[i + 1] - t[i]) * (j % 20) / 20.0;
                double ref = at <= t[0] ? y[0] : at >= t[N - 1] ? y[N - 1]
                                                                : gsl_interp_eval(ip, t, y, at, NULL);
                double ref_slope = at <= t[0] || at >= t[N - 1]
                                       ? 0 : gsl_interp_eval_deriv(ip, t, y, at, NULL);
                double slope, v = imd_kin_signal_at(&sig, k, at, &slope);
                checked++;
                if (!imd_test_same_bits(v, ref) || !imd_test_same_bits(slope, ref_slope))
                    if (differ++ < 3)
                        fprintf(stderr, "  series %d at %.17g: %.17g %.17g, GSL %.17g %.17g\n", k,
                                at, v, slope, ref, ref_slope);
            }
            gsl_interp_free(ip);
        }
        CHECK_INT(checked, (IMD_KIN_NCH + 3) * (20 * N + 40));
        CHECK_INT(differ, 0);
        imd_kin_signals_free(&sig);
        for (int k = 0; k < IMD_KIN_NCH; k++)
            free(x[k]);
    }
    /* times that do not increase are refused, as GSL refused them */
    double t[4] = {0, 0.1, 0.1, 0.3}, v[4] = {0, 1, 2, 3}, *x[IMD_KIN_NCH] = {v, v, v, v, v, v, v};
    imd_kin_signals sig;
    imd_err err = {0};
    CHECK_INT(imd_kin_signals_init(&sig, 4, t, x, &err), IMD_EINPUT);
    CHECK_STR(err.msg, "times must increase strictly");
}

static void test_touchdown(void)
{
    /* the record ends at touchdown (Sec. 3.8.5, 4.3): drop 2's 37.35 s in a 40.8 s record at 10 Hz */
    double t[408];
    for (int i = 0; i < 408; i++)
        t[i] = i * 0.1;
    imd_kin_config c;
    memset(&c, 0, sizeof c);
    CHECK_INT(imd_kin_until_touchdown(&c, t, 408), 408); /* none given: every sample */
    c.t_touchdown = 37.35;
    CHECK_INT(imd_kin_until_touchdown(&c, t, 408), 374); /* 0 ... 37.3 s */
    c.t_touchdown = 37.3;
    CHECK_INT(imd_kin_until_touchdown(&c, t, 408), 374); /* a sample at touchdown is kept */
    c.t_touchdown = 44.05;
    CHECK_INT(imd_kin_until_touchdown(&c, t, 408), 408); /* the memory filled before the landing */
}

/* The first output row for constant rates p, q (r = 0), a_z = -g and the initial angles and z0
 * given: the pendulum's initial velocity, and the angles as they start. */
static imd_kin_state first_row(double p, double q, double phi_deg, double theta_deg,
                               double psi_deg, double z0)
{
    double t[3] = {0, 0.1, 0.2}, ps[3] = {p, p, p}, qs[3] = {q, q, q}, zero[3] = {0},
           az[3] = {-9.8125, -9.8125, -9.8125};
    double *x[IMD_KIN_NCH] = {ps, qs, zero, zero, zero, az, NULL};
    imd_kin_signals sig;
    imd_kin_signals_init(&sig, 3, t, x, NULL);
    imd_motion m = {0};
    const double pos[3][3] = {{0}};
    imd_kin_config c = config_for(&m, pos);
    const double deg = M_PI / 180;
    c.phi0 = phi_deg * deg, c.theta0 = theta_deg * deg, c.psi0 = psi_deg * deg;
    c.z0 = z0;
    imd_kin_result res;
    rows r = {0};
    imd_kin_run(&c, &sig, keep, &r, &res, NULL);
    imd_kin_signals_free(&sig);
    CHECK(r.n >= 1);
    return r.s[0];
}

/* gamma (the axis's azimuth in IXY) and gamma_printed (Eqn 2.29 as printed) at fixed angles:
 * no rates, so the initial angles stand at the first row */
static imd_kin_state fixed_angles(double phi_deg, double theta_deg, double psi_deg)
{
    return first_row(0, 0, phi_deg, theta_deg, psi_deg, 0);
}

static void test_gamma(void)
{
    const double d = 180 / M_PI;
    /* phi 30, theta 20 deg: printed atan(-sin 30 cot 20) = -53.95 deg; the axis (cf st, -sf, ...)
     * points at atan2(-0.5, 0.866 x 0.342) = -59.35 deg */
    imd_kin_state s = fixed_angles(30, 20, 0);
    CHECK_NEAR(s.gamma_printed * d, atan(-0.5 / tan(20 / d)) * d, 1e-9);
    CHECK_NEAR(s.gamma_printed * d, -53.95, 0.01);
    CHECK_NEAR(s.gamma * d, -59.35, 0.01);
    /* small angles, psi = 0: the two agree (1 and 2 deg: -26.56 and -26.57 deg) */
    s = fixed_angles(1, 2, 0);
    CHECK_NEAR(s.gamma_printed * d, s.gamma * d, 0.02);
    /* psi turns the inertial azimuth, not the printed body angle */
    imd_kin_state t = fixed_angles(1, 2, 40);
    CHECK_NEAR(t.gamma * d, s.gamma * d + 40, 1e-9);
    CHECK_NEAR(t.gamma_printed * d, s.gamma_printed * d, 1e-12);
    /* the axis vertical: 0/0, no value */
    s = fixed_angles(0, 0, 0);
    CHECK(isnan(s.gamma_printed));
}

static void test_pendulum_ic(void)
{
    /* C2.8: V_O(0) = w(0) x (0, 0, z0): p = 0.1, q = -0.2 rad/s, z0 = 4 m: u = -0.8, v = -0.4 */
    imd_kin_state s = first_row(0.1, -0.2, 0, 0, 0, 4);
    CHECK_NEAR(s.u, -0.2 * 4, 1e-12);
    CHECK_NEAR(s.v, -0.1 * 4, 1e-12);
    CHECK_NEAR(s.w, 0, 0);
}

static void test_theta_ninety(void)
{
    /* the store pitching over past 90 deg: kin stops and says so, with no NaN */
    imd_motion m = {0};
    m.theta_amp = 1.7, m.theta_hz = 0.02, m.descent_tau = 1;
    const double pos[3][3] = {{0}};
    imd_kin_config c = config_for(&m, pos);
    size_t n = 400;
    double t[400], *x[IMD_KIN_NCH];
    for (int k = 0; k < IMD_KIN_NCH; k++)
        x[k] = calloc(n, sizeof **x);
    for (size_t i = 0; i < n; i++) {
        double s[7];
        t[i] = (double)i / 10;
        imd_motion_sensors(&m, t[i], pos, c.g, 1.11, 1.2, s);
        for (int k = 0; k < IMD_KIN_NCH; k++)
            x[k][i] = s[k];
    }
    imd_kin_signals sig;
    imd_kin_signals_init(&sig, n, t, x, NULL);
    imd_kin_result res;
    buf.n = 0;
    CHECK_INT(imd_kin_run(&c, &sig, keep, &buf, &res, NULL), IMD_OK);
    CHECK(res.stopped_theta);
    CHECK(fabs(fabs(res.theta_stop) - M_PI / 2) < 0.01);
    int nan = 0;
    for (int i = 0; i < buf.n; i++)
        nan += isnan(buf.s[i].phi) || isnan(buf.s[i].theta) || isnan(buf.s[i].u);
    CHECK_INT(nan, 0);
    printf("theta ramp: stopped at theta = %.3f deg, t = %.1f s, %d rows, none NaN\n",
           res.theta_stop * 180 / M_PI, res.t_end, buf.n);
    imd_kin_signals_free(&sig);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        free(x[k]);
}

/* L_IO of Eqn 2.23 against matrices worked by hand, not through the function under test (the
 * reference model of the cases above calls imd_axes_lio too, so an error in it would cancel). */
static void check_matrix(const char *name, double phi, double theta, double psi,
                         const double want[3][3])
{
    double L[3][3];
    const double deg = M_PI / 180;
    imd_axes_lio(phi * deg, theta * deg, psi * deg, L);
    int bad = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (fabs(L[i][j] - want[i][j]) > 1e-15)
                bad++;
    if (bad)
        fprintf(stderr, "L_IO(%s): %d elements differ from the hand-worked matrix\n", name, bad);
    CHECK_INT(bad, 0);
}

static void test_lio_known(void)
{
    const double r2 = sqrt(2), r3 = sqrt(3), r6 = sqrt(6);
    const double identity[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    /* psi = 90 deg: the body x axis along inertial Y, body y along -X */
    const double yaw[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
    /* theta = 90 deg: the body x axis up (-Z, with Z down), body z along X */
    const double pitch[3][3] = {{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}};
    /* phi = 90 deg: the body y axis down (Z), body z along -Y */
    const double roll[3][3] = {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    /* phi 30, theta 45, psi 60 deg: Rz(60) Ry(45) Rx(30) multiplied out with
     * sin 30 = 1/2, cos 30 = sin 60 = r3/2, sin 45 = cos 45 = r2/2, cos 60 = 1/2 */
    const double general[3][3] = {
        {r2 / 4, r2 / 8 - 0.75, r6 / 8 + r3 / 4},
        {r6 / 4, r6 / 8 + r3 / 4, 3 * r2 / 8 - 0.25},
        {-r2 / 2, r2 / 4, r6 / 4}};
    check_matrix("0, 0, 0", 0, 0, 0, identity);
    check_matrix("0, 0, 90", 0, 0, 90, yaw);
    check_matrix("0, 90, 0", 0, 90, 0, pitch);
    check_matrix("90, 0, 0", 90, 0, 0, roll);
    check_matrix("30, 45, 60", 30, 45, 60, general);
    /* -30, 45, 60: only the terms odd in sin phi change sign */
    const double mirrored[3][3] = {
        {r2 / 4, -r2 / 8 - 0.75, r6 / 8 - r3 / 4},
        {r6 / 4, -r6 / 8 + r3 / 4, 3 * r2 / 8 + 0.25},
        {-r2 / 2, -r2 / 4, r6 / 4}};
    check_matrix("-30, 45, 60", -30, 45, 60, mirrored);
}

/* The output times: exact decimals, and the records and steps that give none. */
static void test_grid(void)
{
    enum { N = 408 };
    double t[N], zero[N], az[N];
    double *x[IMD_KIN_NCH] = {zero, zero, zero, zero, zero, az, NULL};
    for (int i = 0; i < N; i++)
        t[i] = i / 10.0, zero[i] = 0, az[i] = -9.8125;
    imd_kin_signals sig;
    imd_err err = {0};
    CHECK_INT(imd_kin_signals_init(&sig, N, t, x, &err), IMD_OK);
    imd_kin_config c;
    memset(&c, 0, sizeof c);
    c.step = 0.1;
    imd_kin_grid g;
    char text[40];
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    CHECK_INT(g.n, 406); /* 0 to 40.5 s: 0.2 s before the last sample, 40.7 s */
    CHECK_NEAR(g.t_end, 40.5, 0);
    int inexact = 0;
    for (size_t k = 0; k < g.n; k++) {
        imd_format_double(text, sizeof text, imd_kin_grid_time(&g, k));
        inexact += strlen(text) > 4;
    }
    CHECK_INT(inexact, 0);
    CHECK(imd_kin_grid_time(&g, 3) == 0.3); /* 0 + 3 * 0.1 is 0.30000000000000004 */
    size_t k;
    c.t_ic = 8;
    CHECK_INT(imd_kin_ic_row(&c, &g, &k, &err), IMD_OK);
    CHECK_INT(k, 80);
    c.t_ic = 40.5;
    CHECK_INT(imd_kin_ic_row(&c, &g, &k, &err), IMD_OK);
    CHECK_INT(k, 405);
    c.t_ic = -0.1;
    CHECK_INT(imd_kin_ic_row(&c, &g, &k, &err), IMD_EUSAGE);
    CHECK(strstr(err.msg, "before the output's start") != NULL);
    c.t_ic = 40.6;
    CHECK_INT(imd_kin_ic_row(&c, &g, &k, &err), IMD_EUSAGE);
    CHECK(strstr(err.msg, "past the output's end (40.5 s)") != NULL);
    c.t_ic = 8.05;
    CHECK_INT(imd_kin_ic_row(&c, &g, &k, &err), IMD_EUSAGE);
    CHECK(strstr(err.msg, "not an output time") != NULL);
    c.step = 0.025; /* a step of three decimals */
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    imd_format_double(text, sizeof text, imd_kin_grid_time(&g, 7));
    CHECK_STR(text, "0.175");
    c.step = 1.0 / 3; /* no decimal: t0 + k step */
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    CHECK_INT(g.decimal, 0);
    CHECK_INT(g.n, 122);
    CHECK(imd_kin_grid_time(&g, 3) == 3 * (1.0 / 3));
    c.step = 50; /* longer than the record */
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_EUSAGE);
    CHECK(strstr(err.msg, "longer than the record (40.7 s)") != NULL);
    c.step = 1e-4; /* 405001 rows: within the limit */
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    CHECK_INT(g.n, 405001);
    imd_kin_signals_free(&sig);

    /* a record 1e9 s from 0, and one that starts between two steps */
    for (int i = 0; i < N; i++)
        t[i] = 1e9 + i / 10.0;
    CHECK_INT(imd_kin_signals_init(&sig, N, t, x, &err), IMD_OK);
    c.step = 0.1;
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    imd_format_double(text, sizeof text, imd_kin_grid_time(&g, 3));
    CHECK_STR(text, "1000000000.3");
    imd_kin_signals_free(&sig);
    for (int i = 0; i < N; i++)
        t[i] = 0.05 + i / 10.0;
    CHECK_INT(imd_kin_signals_init(&sig, N, t, x, &err), IMD_OK);
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_OK);
    imd_format_double(text, sizeof text, imd_kin_grid_time(&g, 2));
    CHECK_STR(text, "0.25");
    imd_kin_signals_free(&sig);

    /* 0.15 s at 100 Hz: shorter than the 0.2 s kin leaves off the end */
    for (int i = 0; i < 16; i++)
        t[i] = i / 100.0;
    CHECK_INT(imd_kin_signals_init(&sig, 16, t, x, &err), IMD_OK);
    c.step = 0.01;
    CHECK_INT(imd_kin_grid_make(&c, &sig, &g, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "the record is 0.15 s long") != NULL);
    imd_kin_signals_free(&sig);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_lio_known();
    test_grid();
    test_trpls();
    test_same_as_gsl();
    test_touchdown();
    test_gamma();
    test_pendulum_ic();
    test_at_rest();
    test_pure_spin();
    test_swinging_descent();
    test_lever_arms();
    test_pitot_substitution();
    test_theta_ninety();
    test_integrators();
    return TEST_REPORT();
}
