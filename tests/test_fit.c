/* The bias fit (lib/imd_fit) on prescribed motions whose sensor signals are
 * exact (lib/imd_motion), with known biases added: recovered where the
 * residuals see them, refused plainly where they cannot, too few rows, no
 * convergence; and on accelerometer noise, the reported standard errors. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "imd_axes.h"
#include "imd_fit.h"
#include "imd_motion.h"
#include "imd_test.h"

#define DEG (M_PI / 180)

/* The demo drop's reduction configuration, with a constant Pitot factor (the
 * motion's sensors take F1 F2 as one number) and no biases. */
static imd_kin_config demo_config(void)
{
    imd_kin_config c;
    imd_err err = {0};
    CHECK_INT(imd_kin_config_read(&c, IMD_SOURCE_DIR "/tests/data/e2e/motion-drop.ini", &err), IMD_OK);
    CHECK_NEAR(c.release_altitude, 304.8, 1e-9); /* 1000 ft */
    c.F2 = 1;
    memset(c.bias, 0, sizeof c.bias);
    return c;
}

/* drops/demo/synth.ini's swing and spin, descending at 6.5 m/s, in still air
 * (a steady wind: the drift residuals' model) */
static const imd_motion swing = {0, 8 * DEG, 0.2, 0, 0, 5 * DEG, 0.19, 0, 3 * DEG, 4.0,
                                 0, 0, 6.5, 1.5};

typedef struct drop {
    size_t n;
    double t[408], v[IMD_KIN_NCH][408];
    imd_kin_signals sig;
} drop;

/* 40.8 s at 10 Hz of the motion's exact sensor signals plus bias[k] and white
 * noise of noise[k] (rng may be NULL when there is none). */
static void make(drop *d, const imd_motion *m, const imd_kin_config *c, const double *bias,
                 const double *noise, gsl_rng *rng)
{
    imd_err err = {0};
    double *x[IMD_KIN_NCH];
    d->n = 408;
    for (size_t i = 0; i < d->n; i++) {
        double s[7];
        d->t[i] = (double)i / 10;
        imd_motion_sensors(m, d->t[i], c->accel_pos, c->g, c->F1 * c->F2, c->rho, s);
        for (int k = 0; k < IMD_KIN_NCH; k++)
            d->v[k][i] = s[k] + bias[k] + (noise && noise[k] > 0 ? gsl_ran_gaussian(rng, noise[k]) : 0);
    }
    for (int k = 0; k < IMD_KIN_NCH; k++)
        x[k] = d->v[k];
    CHECK_INT(imd_kin_signals_init(&d->sig, d->n, d->t, x, &err), IMD_OK);
}

static int is_free(const imd_fit_result *r, int k)
{
    for (int j = 0; j < r->npar; j++)
        if (r->ch[j] == k)
            return j;
    return -1;
}

/* Only the biases unknown, everything else exact: each free correction is
 * the bias's negative within tol[k], inside its 95 % interval. */
static void recover(const char *name, const double *bias, const int *want, const double *tol)
{
    imd_kin_config c = demo_config();
    drop *d = calloc(1, sizeof *d);
    make(d, &swing, &c, bias, NULL, NULL);
    imd_fit_config f;
    imd_fit_defaults(&f, &c);
    f.mc = 4; /* exact signals: the sensors' share is all but nil */
    memset(f.free, 0, sizeof f.free);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        f.free[k] = want[k];
    imd_fit_result r;
    imd_err err = {0};
    CHECK_INT(imd_fit_run(&c, &d->sig, &f, &r, &err), IMD_OK);
    if (err.msg[0])
        fprintf(stderr, "%s: %s\n", name, err.msg);
    for (int k = 0; k < IMD_KIN_NCH; k++) {
        int j = is_free(&r, k);
        CHECK_INT(j >= 0, want[k]);
        if (j < 0)
            continue;
        double e = r.value[j] + bias[k];
        printf("%s: %s %.6f (bias %.4f): error %.2e, standard error %.2e (fit %.2e, "
               "sensors %.2e)\n",
               name, imd_kin_channel[k], r.value[j], bias[k], e, r.se[j], r.se_fit[j],
               r.se_sensors[j]);
        CHECK(fabs(e) < tol[k]);
        CHECK(r.se[j] > 0 && isfinite(r.se[j]));
        CHECK(fabs(e) < 1.96 * r.se[j]);
    }
    /* the residuals fell: the drift in level axes is the swing alone */
    CHECK(r.rms_fit[IMD_FIT_DRIFT_X] < 0.5 * r.rms_start[IMD_FIT_DRIFT_X]);
    CHECK(r.rms_fit[IMD_FIT_DRIFT_Y] < 0.5 * r.rms_start[IMD_FIT_DRIFT_Y]);
    CHECK(r.iterations <= 6);
    printf("%s: %ld runs, %ld iterations, rms drift X %.3f -> %.3f m/s\n", name, r.runs,
           r.iterations, r.rms_start[IMD_FIT_DRIFT_X], r.rms_fit[IMD_FIT_DRIFT_X]);
    /* the distance fallen: P's Z against the motion's (O's descent plus the
     * change of P's place on the tilted axis) */
    double X[3] = {0, 0, 0}, e0[3], e1[3], dd[3], L0[3][3], L1[3][3];
    imd_motion_advance(&swing, 0, r.t_last, 4000, X);
    imd_motion_euler(&swing, 0, e0, dd);
    imd_motion_euler(&swing, r.t_last, e1, dd);
    imd_axes_lio(e0[0], e0[1], e0[2], L0);
    imd_axes_lio(e1[0], e1[1], e1[2], L1);
    double fallen = X[2] + (L1[2][2] - L0[2][2]) * c.z_ref;
    printf("%s: fallen %.2f m, the truth %.2f m\n", name, r.fallen_fit, fallen);
    CHECK_NEAR(r.fallen_fit, fallen, 0.5);
    imd_fit_free(&r);
    imd_kin_signals_free(&d->sig);
    free(d);
}

static void expect_no_fit(const char *name, imd_kin_config c, const imd_fit_config *f,
                          const double *bias, const double *noise, const char *want)
{
    drop *d = calloc(1, sizeof *d);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    make(d, &swing, &c, bias, noise, rng);
    gsl_rng_free(rng);
    imd_fit_result r;
    imd_err err = {0};
    CHECK_INT(imd_fit_run(&c, &d->sig, f, &r, &err), IMD_EINPUT);
    printf("%s: %s\n", name, err.msg);
    CHECK(strstr(err.msg, want) != NULL);
    imd_fit_free(&r);
    imd_kin_signals_free(&d->sig);
    free(d);
}

static void no_fits(void)
{
    const double bias[IMD_KIN_NCH] = {0, 0, 0, 0.4, -0.3, 0.05, 0};
    imd_kin_config c = demo_config();
    imd_fit_config f;
    imd_fit_defaults(&f, &c);

    /* w_N replaces w_O always (the seed's drop 25): no Pitot rows; and
     * without them a_z's correction moves nothing but the rows before dp
     * rises (w_O is w_N wherever there is an airspeed) */
    imd_kin_config always = c;
    always.t_sub = INFINITY;
    expect_no_fit("always substituted", always, &f, bias, NULL, "too few valid Pitot samples: 0 rows");
    imd_fit_config g = f;
    g.weight[IMD_FIT_PITOT] = 0;
    g.free[IMD_KIN_AZ] = 1;
    expect_no_fit("a_z unseen", always, &g, bias, NULL,
                  "the residuals do not see the correction of az_m_s2");

    /* a rigid-body window of 2 s, noisy accelerometers: a_x and a_y cannot
     * be told from the tilts that p and q make (a ramp and a parabola over so
     * short a time) */
    const double noise[IMD_KIN_NCH] = {0, 0, 0, 0.1, 0.1, 0.1, 0};
    g = f;
    g.drift_t0 = 8, g.drift_t1 = 10;
    g.weight[IMD_FIT_PITOT] = g.weight[IMD_FIT_VCP] = 0;
    g.free[IMD_KIN_P] = g.free[IMD_KIN_Q] = 1;
    expect_no_fit("a short window", c, &g, bias, noise, "the residuals cannot tell the correction of");

    g = f;
    g.drift_t0 = 39;
    expect_no_fit("too few rows", c, &g, bias, NULL, "the rigid-body window 39-40.5 s holds 16 rows");

    /* one iteration from 3 m/s^2 off: not converged, and said so */
    g = f;
    g.max_iter = 1;
    imd_kin_config far = c;
    far.bias[IMD_KIN_AX] = 3;
    expect_no_fit("one iteration", far, &g, bias, NULL, "the fit did not converge in 1 iteration ");
}

/* Accelerometer noise with exact gyros: over 4 drops the true biases fall
 * inside the reported 95 % intervals, and the intervals are not five times
 * wider than the errors (the rms of error / standard error above 0.2; 1 if
 * the standard errors were exact). */
static void noise_bounds(void)
{
    imd_kin_config c = demo_config();
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    int inside = 0, total = 0;
    double z2 = 0;
    for (unsigned long seed = 1; seed <= 4; seed++) {
        gsl_rng_set(rng, seed);
        double bias[IMD_KIN_NCH] = {0}, noise[IMD_KIN_NCH] = {0, 0, 0, 0.05, 0.05, 0.05, 0.02};
        bias[IMD_KIN_AX] = 2 * gsl_rng_uniform(rng) - 1;
        bias[IMD_KIN_AY] = 2 * gsl_rng_uniform(rng) - 1;
        drop *d = calloc(1, sizeof *d);
        make(d, &swing, &c, bias, noise, rng);
        imd_fit_config f;
        imd_fit_defaults(&f, &c);
        imd_fit_result r;
        imd_err err = {0};
        CHECK_INT(imd_fit_run(&c, &d->sig, &f, &r, &err), IMD_OK);
        for (int j = 0; j < r.npar; j++) {
            double z = (r.value[j] + bias[r.ch[j]]) / r.se[j];
            inside += fabs(z) <= 1.96;
            total++;
            z2 += z * z;
        }
        imd_fit_free(&r);
        imd_kin_signals_free(&d->sig);
        free(d);
    }
    gsl_rng_free(rng);
    double rms_z = sqrt(z2 / total);
    printf("accelerometer noise 0.05 m/s^2: %d of %d inside the 95 %% intervals, rms of "
           "error / standard error %.2f\n",
           inside, total, rms_z);
    CHECK(inside >= total - 1);
    CHECK(rms_z > 0.2 && rms_z < 1.5); /* measured 0.35: the two shares overlap a little */
}

int main(void)
{
    gsl_set_error_handler_off();
    const double accel[IMD_KIN_NCH] = {0, 0, 0, 0.4, -0.3, 0, 0};
    const int xy[IMD_KIN_NCH] = {0, 0, 0, 1, 1, 0, 0};
    const double tol[IMD_KIN_NCH] = {2e-4, 2e-4, 2e-4, 0.01, 0.01, 0.01, 0};
    recover("a_x, a_y", accel, xy, tol);
    const double withz[IMD_KIN_NCH] = {0, 0, 0, 0.4, -0.3, 0.05, 0};
    const int xyz[IMD_KIN_NCH] = {0, 0, 0, 1, 1, 1, 0};
    recover("a_x, a_y, a_z", withz, xyz, tol);
    const double gyro[IMD_KIN_NCH] = {0.002, 0, 0, 0.4, -0.3, 0, 0};
    const int pxy[IMD_KIN_NCH] = {1, 0, 0, 1, 1, 0, 0};
    recover("p, a_x, a_y", gyro, pxy, tol);
    no_fits();
    noise_bounds();
    return TEST_REPORT();
}
