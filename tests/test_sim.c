/* imd_model, imd_sim, imd_axes: the seed's baseline result, the mechanics'
 * invariants, the mass model's known values, integration accuracy. */
#include <gsl/gsl_errno.h>

#include "imd_axes.h"
#include "imd_peaks.h"
#include "imd_sim.h"
#include "imd_test.h"

#define BASELINE IMD_SOURCE_DIR "/drops/models/baseline.ini"
enum { MAXROWS = 4001 };

typedef struct rows {
    long n;
    imd_kin_state s[MAXROWS];
} rows;

static int keep(const imd_kin_state *s, const double *y, void *user)
{
    (void)y;
    rows *r = user;
    if (r->n < MAXROWS)
        r->s[r->n++] = *s;
    return 0;
}

static rows R, R2; /* big: not on the stack */

static void fail_here(int line)
{
    imd_test_failed++;
    fprintf(stderr, "%s:%d: a run or a file failed\n", __FILE__, line);
}

static int load(imd_model *m)
{
    imd_err err = {0};
    int s = imd_model_read(m, BASELINE, &err);
    if (s)
        fprintf(stderr, "%s\n", err.msg);
    return s;
}

static int run(const imd_model *m, const imd_sim_ic *ic, rows *r, imd_sim_result *res)
{
    imd_err err = {0};
    r->n = 0;
    int s = imd_sim_run(m, ic, keep, r, res, &err);
    if (s)
        fprintf(stderr, "run: %s\n", err.msg);
    return s;
}

/* theta's peaks as the seed's post-processor takes them */
static void theta_peaks(const rows *r, imd_peaks *pk)
{
    static double t[MAXROWS], x[MAXROWS];
    for (long i = 0; i < r->n; i++)
        t[i] = r->s[i].t, x[i] = r->s[i].theta * 180 / M_PI;
    imd_err err = {0};
    imd_peaks_find(t, x, (size_t)r->n, 0, 0, pk, &err);
}

/* The seed's baseline (Sec. 2.4.2, L864, L934): a limit cycle of about 19 deg at
 * 0.184 Hz, mean damping about 0.008. */
static int baseline_holds(const imd_model *m, double f_want, double lo, double hi, int verbose)
{
    imd_sim_result res;
    imd_peaks pk;
    if (run(m, &m->ic, &R, &res) || res.stopped || R.n != 401)
        return 0;
    theta_peaks(&R, &pk);
    double last_t = pk.n ? pk.peak[pk.n - 1].t : 0;
    int ok = pk.pairs >= 8 && fabs(pk.mean_frequency / f_want - 1) <= 0.02 && last_t >= 35 &&
             last_t <= 40 && pk.last_amplitude >= lo && pk.last_amplitude <= hi;
    if (verbose)
        printf("  %zu peaks, mean frequency %.4f Hz, damping %.4f, last %.2f deg at %.1f s\n",
               pk.n, pk.mean_frequency, pk.mean_damping, pk.last_amplitude, last_t);
    if (ok && f_want == 0.184)
        ok = pk.mean_damping >= 0.004 && pk.mean_damping <= 0.010;
    imd_peaks_free(&pk);
    return ok;
}

static void test_baseline(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    printf("baseline, [A] couple:\n");
    CHECK(baseline_holds(&m, 0.184, 18.5, 21, 1));
    /* the planar start stays planar (L846): v, p, r, phi, psi, Y stay 0 */
    double off = 0;
    for (long i = 0; i < R.n; i++) {
        const imd_kin_state *s = &R.s[i];
        double v[] = {s->v, s->p, s->r, s->phi, s->psi, s->Y, s->vP};
        for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
            off = fmax(off, fabs(v[k]));
    }
    printf("  out of the plane: %.3g\n", off);
    CHECK(off <= 1e-12);
    /* the measured C_M moved to O instead of the couple (L922): 0.180 Hz, 20 deg */
    printf("baseline, measured C_M:\n");
    m.moment = IMD_MOMENT_MEASURED;
    CHECK(baseline_holds(&m, 0.180, 18.5, 21.5, 1));
    /* negative control: the opposite sign of C_N damps the motion out (sim-model.md 2.8) */
    m.moment = IMD_MOMENT_COUPLE;
    for (size_t i = 0; i < m.table.n; i++)
        m.table.cn[i] = -m.table.cn[i];
    printf("baseline, C_N of the opposite sign:\n");
    CHECK(!baseline_holds(&m, 0.184, 18.5, 21, 1));
    imd_model_free(&m);
}

/* Fig. 2.1's inputs give the seed's derived values (sim-model.md 3.1, L963). */
static void test_mass_model(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    CHECK_NEAR(m.m, 105.80, 1e-9);
    CHECK_NEAR(m.K1, 2.90 * 0.26 + 2.90 * 3.96 + 100 * 7.92, 1e-9);
    CHECK_NEAR(m.Ixx, 6340.42, 0.01);
    double sphere = M_PI * 1.225 * pow(6.5, 3) / 6;
    CHECK_NEAR(sphere, 176.15, 0.01);
    CHECK_NEAR(m.A11, 0.25 * sphere, 1e-9);
    CHECK_NEAR(m.A33, 0.40 * sphere, 1e-9);
    CHECK_NEAR(m.A55, 163.73, 0.01);
    /* mu55 = A55 / sum(Iyy_i + m_i z_i^2) = 0.026 (L963) */
    CHECK_NEAR(m.A55 / m.Ixx, 0.026, 0.0005);
    /* the store's m_s z_s^2 is "about 98% or more" of Ixx (L637) */
    CHECK(100 * 7.92 * 7.92 / m.Ixx > 0.98);
    imd_model_free(&m);
}

/* B1.23's steady [A] couple: (A33 - A11) u w (Eqn 2.3), whose coefficient is
 * (2/3)(K33 - K11) sin 2 alpha (Eqn 2.5). */
static void test_couple(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    m.aero_off = 1, m.g = 0;
    double V = 6, alpha = 20 * M_PI / 180, u = V * sin(alpha), w = V * cos(alpha);
    double y[13] = {1, 0, 0, 0, u, 0, w, 0, 0, 0, 0, 0, 0}, dy[13];
    CHECK_INT(imd_sim_derivs(&m, 7.7, y, dy, NULL), 0);
    /* the pitch row of B1.23 with nothing but the couple: (Iyy + A55) q' + K1 u' */
    double M0 = (m.Ixx + m.A55) * dy[8] + m.K1 * dy[4];
    CHECK_NEAR(M0, (m.A33 - m.A11) * u * w, 1e-9 * fabs(M0));
    CHECK_NEAR(M0 / (m.rho * V * V * M_PI * pow(m.D_p, 3) / 8),
               2.0 / 3 * (m.K33 - m.K11) * sin(2 * alpha), 1e-12);
    /* the surge row: (m + A11) u' + K1 q' = 0 without loads */
    CHECK_NEAR((m.m + m.A11) * dy[4] + m.K1 * dy[8], 0, 1e-9);
    CHECK(dy[8] > 0); /* K33 > K11: the couple turns the axis into the flow (L490) */
    m.moment = IMD_MOMENT_MEASURED; /* the couple is the table's: none here */
    CHECK_INT(imd_sim_derivs(&m, 7.7, y, dy, NULL), 0);
    CHECK_NEAR(dy[8], 0, 1e-15);
    imd_model_free(&m);
}

/* Kinetic energy 1/2 nu^T (M_RB + A) nu and the impulse of body and fluid. */
static double energy(const imd_model *m, const imd_kin_state *s, double z_imu, double P_I[3])
{
    double u = s->u - s->q * z_imu, v = s->v + s->p * z_imu, w = s->w; /* back to O */
    double p = s->p, q = s->q, r = s->r, mu = m->m + m->A11, I = m->Ixx + m->A55;
    double P[3] = {mu * u + m->K1 * q, mu * v - m->K1 * p, (m->m + m->A33) * w}, L[3][3];
    imd_axes_lio(s->phi, s->theta, s->psi, L);
    imd_axes_to_inertial(L, P, P_I);
    return 0.5 * (mu * (u * u + v * v) + (m->m + m->A33) * w * w + I * (p * p + q * q) +
                  m->Izz * r * r) +
           m->K1 * (u * q - v * p);
}

static void test_invariants(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    m.aero_off = 1, m.g = 0, m.rtol = m.atol = 1e-12;
    imd_sim_ic ic = {.phi = 0.2, .theta = 0.3, .psi = 0.1, .u = 1.5, .v = -0.7, .w = 4, .p = 0.05, .q = -0.08, .r = 0.3};
    imd_sim_result res;
    if (run(&m, &ic, &R, &res) || R.n != 401)
        { fail_here(__LINE__); return; }
    double P0[3], P1[3], T0 = energy(&m, &R.s[0], m.z_imu, P0), worst_T = 0, worst_P = 0;
    for (long i = 1; i < R.n; i++) {
        double T = energy(&m, &R.s[i], m.z_imu, P1);
        worst_T = fmax(worst_T, fabs(T / T0 - 1));
        for (int k = 0; k < 3; k++)
            worst_P = fmax(worst_P, fabs(P1[k] - P0[k]) / hypot(hypot(P0[0], P0[1]), P0[2]));
    }
    printf("without loads over 40 s: energy to %.2g, impulse to %.2g (relative)\n", worst_T,
           worst_P);
    CHECK(worst_T <= 1e-9);
    CHECK(worst_P <= 1e-9);
    imd_model_free(&m);
}

/* A start turned by psi0 about the vertical flies the same motion turned. */
static void test_rotated_start(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_result res;
    imd_sim_ic ic = m.ic;
    ic.phi = 0.1, ic.p = 0.02, ic.r = 0.05, ic.v = 0.4; /* three-dimensional */
    m.rtol = m.atol = 1e-11; /* the agreement of the motions, not of two tolerances */
    if (run(&m, &ic, &R, &res))
        { fail_here(__LINE__); return; }
    double psi0 = 0.7;
    ic.psi += psi0;
    if (run(&m, &ic, &R2, &res) || R.n != R2.n || R.n != 401)
        { fail_here(__LINE__); return; }
    double worst = 0;
    for (long i = 0; i < R.n; i++) {
        const imd_kin_state *a = &R.s[i], *b = &R2.s[i];
        double X = cos(psi0) * a->X - sin(psi0) * a->Y, Y = sin(psi0) * a->X + cos(psi0) * a->Y;
        double dpsi = remainder(b->psi - a->psi - psi0, 2 * M_PI);
        double d[] = {b->X - X, b->Y - Y, b->Z - a->Z, b->u - a->u, b->w - a->w, b->q - a->q,
                      b->theta - a->theta, b->phi - a->phi, dpsi};
        for (size_t k = 0; k < sizeof d / sizeof d[0]; k++)
            worst = fmax(worst, fabs(d[k]));
    }
    printf("turned by psi0: the motion the same, turned, to %.2g\n", worst);
    CHECK(worst <= 1e-6);
    imd_model_free(&m);
}

/* A vertical descent settles where weight = canopy drag C_T(0) q S_p + the store's. */
static void test_steady_descent(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_ic ic = {0};
    ic.w = 2;
    imd_sim_result res;
    if (run(&m, &ic, &R, &res) || R.n != 401)
        { fail_here(__LINE__); return; }
    double drag = m.table.ct[0] * m.S_p + m.C_Ts * M_PI * m.d_s * m.d_s / 4;
    double w_ss = sqrt(2 * m.m * m.g / (m.rho * drag));
    printf("steady descent: %.9f m/s, closed form %.9f m/s\n", R.s[R.n - 1].w, w_ss);
    CHECK_NEAR(R.s[R.n - 1].w, w_ss, 1e-8 * w_ss);
    CHECK_NEAR(w_ss, 5.93, 0.01); /* sim-model.md 3.1 (canopy alone: 5.93) */
    CHECK_NEAR(R.s[R.n - 1].theta, 0, 1e-15);
    imd_model_free(&m);
}

static double worst_relative(const double *a, const double *b, int n)
{
    double worst = 0;
    for (int i = 0; i < n; i++)
        worst = fmax(worst, fabs(a[i] - b[i]) / fmax(1, fabs(b[i])));
    return worst;
}

/* The state at 40 s against a run with tolerances a thousand times tighter (the
 * seed asked four figures, L807). */
static void test_accuracy(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_result a, b;
    if (run(&m, &m.ic, &R, &a))
        { fail_here(__LINE__); return; }
    m.rtol /= 1000, m.atol /= 1000;
    if (run(&m, &m.ic, &R, &b))
        { fail_here(__LINE__); return; }
    double e = worst_relative(a.y_end, b.y_end, imd_sim_dim(&m));
    printf("at 40 s, tolerances 1e-9 against 1e-12: %.2g relative\n", e);
    CHECK(e <= 1e-6);
    /* the other steppers fly the same flight: the seed's kind of Adams, Prince-Dormand */
    m.rtol *= 1000, m.atol *= 1000;
    for (int k = IMD_SIM_MSADAMS; k <= IMD_SIM_RK8PD; k++) {
        m.integrator = k;
        if (run(&m, &m.ic, &R, &a))
            fail_here(__LINE__);
        e = worst_relative(a.y_end, b.y_end, imd_sim_dim(&m));
        printf("  %s at 1e-9 against Cash-Karp at 1e-12: %.2g\n", k == IMD_SIM_MSADAMS ? "msadams" : "rk8pd", e);
        CHECK(e <= 1e-6);
    }
    imd_model_free(&m);
}

/* Quaternion and Euler angles fly the same flight away from theta = 90 deg; near
 * it the Euler angles stop and say so, the quaternion flies on. */
static void test_attitude(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_ic ic = m.ic;
    ic.phi = 0.15, ic.p = 0.03, ic.r = 0.1, ic.v = 0.5;
    m.rtol = m.atol = 1e-11;
    imd_sim_result a, b;
    if (run(&m, &ic, &R, &a))
        { fail_here(__LINE__); return; }
    m.euler = 1;
    if (run(&m, &ic, &R2, &b) || R.n != R2.n || R.n != 401)
        { fail_here(__LINE__); return; }
    double worst = 0;
    for (long i = 0; i < R.n; i++) {
        const imd_kin_state *p = &R.s[i], *q = &R2.s[i];
        double d[] = {p->phi - q->phi, p->theta - q->theta, remainder(p->psi - q->psi, 2 * M_PI),
                      p->u - q->u, p->X - q->X, p->Z - q->Z};
        for (size_t k = 0; k < sizeof d / sizeof d[0]; k++)
            worst = fmax(worst, fabs(d[k]));
    }
    printf("quaternion against Euler angles: %.2g\n", worst);
    CHECK(worst <= 1e-6);
    /* through the vertical: a tumble from theta = 80 deg at 1 rad/s, no aerodynamics */
    m.aero_off = 1, m.g = 0;
    ic = (imd_sim_ic){0};
    ic.theta = 80 * M_PI / 180, ic.q = 1;
    CHECK_INT(run(&m, &ic, &R, &a), IMD_OK);
    CHECK(a.stopped != NULL);
    CHECK(a.t_end < 1);
    m.euler = 0;
    CHECK_INT(run(&m, &ic, &R, &b), IMD_OK);
    CHECK(b.stopped == NULL);
    CHECK_INT(R.n, 401);
    imd_model_free(&m);
}

/* Flying up the axis, the angle of attack passes 90 deg: the run stops there. */
static void test_beyond_table(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_ic ic = {0};
    ic.w = -3;
    imd_sim_result res;
    CHECK_INT(run(&m, &ic, &R, &res), IMD_OK);
    CHECK(res.stopped != NULL && strstr(res.stopped, "90 deg"));
    CHECK(R.n < 401);
    imd_model_free(&m);
}

/* The initial state's point is kin's: measured from the IMU's virtual origin. */
static void test_initial(void)
{
    imd_model m;
    if (load(&m))
        { fail_here(__LINE__); return; }
    imd_sim_ic ic = {0};
    ic.point_z = -2, ic.u = 1, ic.v = 2, ic.w = 5, ic.p = 0.1, ic.q = 0.2, ic.r = 0.3;
    double y[13], z_P;
    imd_err err = {0};
    CHECK_INT(imd_sim_initial(&m, &ic, y, &z_P, &err), IMD_OK);
    CHECK_NEAR(z_P, 7.70 - 2, 1e-12);
    CHECK_NEAR(y[4], 1 - 0.2 * z_P, 1e-12); /* u_O = u_P - q z_P */
    CHECK_NEAR(y[5], 2 + 0.1 * z_P, 1e-12); /* v_O = v_P + p z_P */
    CHECK_NEAR(y[6], 5, 0);
    imd_kin_state s;
    imd_sim_row(&m, z_P, 0, y, &s);
    CHECK_NEAR(s.uP, 1, 1e-12);
    CHECK_NEAR(s.vP, 2, 1e-12);
    CHECK_NEAR(s.u, 1 + 0.2 * 2, 1e-12); /* the IMU's origin, 2 m below P */
    ic.point_z = 5; /* 12.7 m from O: below the nose */
    CHECK_INT(imd_sim_initial(&m, &ic, y, &z_P, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "off the body") != NULL);
    imd_model_free(&m);
}

/* The Euler angles, quaternion and L_IO agree (Eqn 2.23). */
static void test_axes(void)
{
    double e[3] = {0.3, -0.4, 2.5}, q[4], L1[3][3], L2[3][3], back[3];
    imd_axes_lio(e[0], e[1], e[2], L1);
    imd_axes_quat(e, q);
    imd_axes_quat_lio(q, L2);
    double worst = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            worst = fmax(worst, fabs(L1[i][j] - L2[i][j]));
    CHECK(worst < 1e-15);
    imd_axes_euler(L2, back);
    CHECK_NEAR(back[0], e[0], 1e-14);
    CHECK_NEAR(back[1], e[1], 1e-14);
    CHECK_NEAR(back[2], e[2], 1e-14);
    /* theta alone: the axis (0, 0, 1) turns to (sin theta, 0, cos theta) */
    imd_axes_lio(0, 0.5, 0, L1);
    CHECK_NEAR(L1[0][2], sin(0.5), 1e-16);
    CHECK_NEAR(L1[2][0], -sin(0.5), 1e-16);
    /* q' of a pure roll rate is the derivative of the roll quaternion */
    double w[3] = {0.8, 0, 0}, qd[4], e0[3] = {0.2, 0, 0};
    imd_axes_quat(e0, q);
    imd_axes_quat_rates(q, w, qd);
    CHECK_NEAR(qd[0], -0.4 * sin(0.1), 1e-15);
    CHECK_NEAR(qd[1], 0.4 * cos(0.1), 1e-15);
}

/* The seed's runs of each table with the [A] couple (Sec. 2.4.4.1, L924-926): with
 * Ayres' tables the frequency falls and the limit cycle grows with porosity, to
 * 26 deg at 4 %; Heinrich & Haak's 1 % and 4.2 % flexible sets oscillate
 * symmetrically at about 21 and 12 deg. */
static void test_tables(void)
{
    static const struct { const char *table; double amplitude; } runs[] = {
        {"ayres-0", 19}, {"ayres-2", NAN}, {"ayres-4", 26}, {"hh-1.0-flex", 21}, {"hh-4.2-flex", 12}};
    double f_prev = INFINITY, a_prev = 0;
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        imd_model m;
        imd_err err = {0};
        char set[128];
        if (load(&m)) {
            fail_here(__LINE__);
            return;
        }
        snprintf(set, sizeof set, "canopy.table=../../calib/canopy/%s.csv", runs[i].table);
        imd_sim_result res;
        imd_peaks pk;
        if (imd_model_set(&m, set, &err) || run(&m, &m.ic, &R, &res) || res.stopped) {
            fail_here(__LINE__);
            imd_model_free(&m);
            return;
        }
        theta_peaks(&R, &pk);
        printf("%-12s %.4f Hz, damping %.4f, last peak %.2f deg\n", runs[i].table,
               pk.mean_frequency, pk.mean_damping, pk.last_amplitude);
        if (!isnan(runs[i].amplitude))
            CHECK_NEAR(pk.last_amplitude, runs[i].amplitude, 1.5);
        if (runs[i].table[0] == 'a') { /* Ayres: by porosity */
            CHECK(pk.mean_frequency < f_prev);
            CHECK(pk.last_amplitude > a_prev);
            f_prev = pk.mean_frequency, a_prev = pk.last_amplitude;
        }
        imd_peaks_free(&pk);
        imd_model_free(&m);
    }
}

/* A steady wind moves the whole motion with it (V - V_wind in the loads): a start
 * with the wind's velocity added flies the still-air flight, carried by the wind. */
static void test_wind(void)
{
    imd_model m;
    if (load(&m)) {
        fail_here(__LINE__);
        return;
    }
    m.rtol = m.atol = 1e-11;
    imd_sim_ic ic = m.ic;
    ic.phi = 0.1, ic.p = 0.02, ic.v = 0.4;
    imd_sim_result res;
    if (run(&m, &ic, &R, &res) || R.n != 401) {
        fail_here(__LINE__);
        return;
    }
    double W[3] = {3, -1, 0.5}, L[3][3], Wb[3];
    memcpy(m.wind, W, sizeof W);
    imd_axes_lio(ic.phi, ic.theta, ic.psi, L);
    imd_axes_to_body(L, W, Wb);
    ic.u += Wb[0], ic.v += Wb[1], ic.w += Wb[2];
    if (run(&m, &ic, &R2, &res) || R2.n != 401) {
        fail_here(__LINE__);
        return;
    }
    double worst = 0;
    for (long i = 0; i < R.n; i++) {
        const imd_kin_state *a = &R.s[i], *b = &R2.s[i];
        double d[] = {b->X - W[0] * b->t - a->X, b->Y - W[1] * b->t - a->Y,
                      b->Z - W[2] * b->t - a->Z, b->theta - a->theta, b->phi - a->phi,
                      b->Vcp - a->Vcp, b->alpha_cp - a->alpha_cp};
        for (size_t k = 0; k < sizeof d / sizeof d[0]; k++)
            worst = fmax(worst, fabs(d[k]));
    }
    printf("in a wind of (3, -1, 0.5) m/s: the still-air flight, carried, to %.2g\n", worst);
    CHECK(worst <= 1e-6);
    imd_model_free(&m);
}

/* The baseline turned into the roll plane flies the same flight: phi = -theta,
 * p = -q, v = u, Y = X (the lateral forces and moments, every one of them). */
static void test_lateral(void)
{
    imd_model m;
    if (load(&m)) {
        fail_here(__LINE__);
        return;
    }
    imd_sim_result res;
    imd_sim_ic ic = m.ic;
    if (run(&m, &ic, &R, &res))
        fail_here(__LINE__);
    ic.phi = -ic.theta, ic.theta = 0, ic.v = ic.u, ic.u = 0;
    if (run(&m, &ic, &R2, &res) || R.n != R2.n || R.n != 401) {
        fail_here(__LINE__);
        return;
    }
    double worst = 0;
    for (long i = 0; i < R.n; i++) {
        const imd_kin_state *a = &R.s[i], *b = &R2.s[i];
        double d[] = {b->phi + a->theta, b->p + a->q, b->v - a->u, b->vP - a->uP, b->Y - a->X,
                      b->Z - a->Z, b->theta, b->X};
        for (size_t k = 0; k < sizeof d / sizeof d[0]; k++)
            worst = fmax(worst, fabs(d[k]));
    }
    printf("the baseline in the roll plane: the same flight to %.2g\n", worst);
    CHECK(worst <= 1e-9);
    imd_model_free(&m);
}

/* The measured moment: Ayres' C_MA moved from the apex to O (L922), C_M0 = C_MA -
 * (l_AO / D_p) C_N with l_AO = 0.75 h_c; and the printed Eqn 2.8's angle. */
static void test_measured_moment(void)
{
    imd_model m;
    if (load(&m)) {
        fail_here(__LINE__);
        return;
    }
    m.g = 0, m.C_Ns = m.C_Ts = 0, m.moment = IMD_MOMENT_MEASURED;
    double alpha = 20 * M_PI / 180, V = 6, u = V * sin(alpha), w = V * cos(alpha);
    double y[13] = {1, 0, 0, 0, u, 0, w, 0, 0, 0, 0, 0, 0}, dy[13];
    imd_sim_loads ld;
    CHECK_INT(imd_sim_derivs(&m, 7.7, y, dy, &ld), 0);
    double cn, ct, cm, qSD = 0.5 * m.rho * V * V * m.S_p * m.D_p;
    imd_canopy_eval(&m.table, alpha, &cn, &ct, &cm);
    CHECK_NEAR(ld.alpha, alpha, 1e-12);
    CHECK_NEAR(ld.M[1], (cm - 0.75 * m.h_c / m.D_p * cn) * qSD, 1e-9 * qSD);
    CHECK_NEAR(ld.F[0], cn * qSD / m.D_p, 1e-9 * qSD);
    CHECK_NEAR(ld.F[2], -ct * qSD / m.D_p, 1e-9 * qSD);
    m.moment = IMD_MOMENT_COUPLE; /* the forces at the cp, O: no moment from them */
    CHECK_INT(imd_sim_derivs(&m, 7.7, y, dy, &ld), 0);
    CHECK_NEAR(ld.M[1], 0, 1e-12);
    m.alpha_def = IMD_ALPHA_PRINTED; /* atan(sqrt(u^2 + v^2) / V_rcp) */
    CHECK_INT(imd_sim_derivs(&m, 7.7, y, dy, &ld), 0);
    CHECK_NEAR(ld.alpha, atan(sin(alpha)), 1e-12);
    imd_model_free(&m);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_axes();
    test_mass_model();
    test_couple();
    test_initial();
    test_baseline();
    test_invariants();
    test_rotated_start();
    test_steady_descent();
    test_accuracy();
    test_attitude();
    test_beyond_table();
    test_tables();
    test_wind();
    test_lateral();
    test_measured_moment();
    return TEST_REPORT();
}
