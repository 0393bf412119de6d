/* imd_flight: a drop flown by the model, its sensors read at the frames, and kin
 * given those readings: the kinematics come back as the model flew them (the
 * loop closed at the sensors, before any calibration curve or code). */
#include <gsl/gsl_errno.h>

#include "imd_flight.h"
#include "imd_kin.h"
#include "imd_test.h"

#define DROP02 IMD_SOURCE_DIR "/drops/models/drop02.ini"
enum { MAXROWS = 500 };

typedef struct rows {
    int n;
    imd_kin_state s[MAXROWS];
} rows;
static rows R;

static int keep(const imd_kin_state *s, void *user)
{
    rows *r = user;
    if (r->n < MAXROWS)
        r->s[r->n++] = *s;
    return 0;
}

/* The drop configuration kin would read for this model: its geometry, no Pitot
 * substitution, no biases. */
static void drop_for(const imd_model *m, imd_kin_config *c)
{
    memset(c, 0, sizeof *c);
    c->phi0 = 0.05, c->theta0 = 0.15, c->z0 = m->z_imu; /* swinging about the canopy's O */
    c->g = m->g, c->rho = m->rho, c->F1 = c->F2 = 1, c->t_sub = -1;
    c->z_cp = m->z_cp - m->z_imu, c->z_nose = m->z_nose - m->z_imu, c->z_ref = 0;
    c->step = 0.1, c->t_ic = 8;
    c->accel_pos[0][0] = 0.1; /* a lever arm, to see C2.7's terms work both ways */
    c->accel_pos[2][1] = -0.05;
}

static void test_model_loop(double rate_hz)
{
    imd_model m;
    imd_err err = {0};
    if (imd_model_read(&m, DROP02, &err) != IMD_OK) {
        fprintf(stderr, "%s\n", err.msg);
        CHECK(0);
        return;
    }
    imd_kin_config drop;
    drop_for(&m, &drop);
    const double w0[3] = {0.02, -0.05, 0.1};
    uint64_t n = (uint64_t)(40 * rate_hz) + 1;
    imd_flight f;
    CHECK_INT(imd_flight_model(&f, &m, w0, &drop, rate_hz, n, &err), IMD_OK);
    if (!f.n) {
        fprintf(stderr, "flight: %s\n", err.msg);
        imd_model_free(&m);
        return;
    }
    CHECK_NEAR(f.t[n - 1], 40, 1e-12);
    CHECK_NEAR(f.input[IMD_KIN_P][0], 0.02, 0);
    CHECK_NEAR(f.vel[0][0], -0.05 * drop.z0, 1e-12); /* C2.8 */
    imd_kin_signals sig;
    CHECK_INT(imd_kin_signals_init(&sig, (size_t)n, f.t, f.input, &err), IMD_OK);
    imd_kin_result res;
    R.n = 0;
    CHECK_INT(imd_kin_run(&drop, &sig, keep, &R, &res, &err), IMD_OK);
    double ea = 0, ev = 0, ex = 0;
    for (int i = 0; i < R.n; i++) {
        const imd_kin_state *s = &R.s[i];
        uint64_t k = (uint64_t)llround(s->t * rate_hz);
        double de[3] = {s->phi - f.euler[0][k], s->theta - f.euler[1][k],
                        remainder(s->psi - f.euler[2][k], 2 * M_PI)};
        double dv[3] = {s->u - f.vel[0][k], s->v - f.vel[1][k], s->w - f.vel[2][k]};
        double dx[3] = {s->X - f.pos[0][k], s->Y - f.pos[1][k], s->Z - f.pos[2][k]};
        for (int j = 0; j < 3; j++) {
            ea = fmax(ea, fabs(de[j]) * 180 / M_PI);
            ev = fmax(ev, fabs(dv[j]));
            ex = fmax(ex, fabs(dx[j]));
        }
    }
    printf("the model's flight through kin at %g Hz: %d rows, angles %.3g deg, velocity %.3g "
           "m/s, position %.3g m; fallen %.1f m\n",
           rate_hz, R.n, ea, ev, ex, f.pos[2][n - 1]);
    CHECK(R.n >= 395);
    CHECK(ea < 0.01); /* measured 0.0015 deg at 10 Hz */
    CHECK(ev < 0.01); /* 0.0026 m/s */
    CHECK(ex < 0.1);  /* 0.019 m */
    imd_kin_signals_free(&sig);
    imd_flight_free(&f);
    imd_model_free(&m);
}

/* The model must describe the same drop as the configuration. */
static void test_disagreement(void)
{
    imd_model m;
    imd_err err = {0};
    if (imd_model_read(&m, DROP02, &err) != IMD_OK) {
        CHECK(0);
        return;
    }
    imd_kin_config drop;
    drop_for(&m, &drop);
    imd_flight f;
    const double w0[3] = {0, 0, 0};
    drop.g = 9.8125;
    CHECK_INT(imd_flight_model(&f, &m, w0, &drop, 10, 100, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "g (m/s^2): the model has 9.81") != NULL);
    drop_for(&m, &drop);
    drop.z_nose += 0.1;
    CHECK_INT(imd_flight_model(&f, &m, w0, &drop, 10, 100, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "the nose's z") != NULL);
    imd_model_free(&m);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_model_loop(10);
    test_model_loop(20);
    test_disagreement();
    return TEST_REPORT();
}
