/* imd_sim: the seed's six-degree-of-freedom parachute model (Sec. 2, App. B1),
 * a single rigid axisymmetric body of canopy, lines and store with the added
 * masses of the centralised equations B1.22/B1.23, integrated by GSL odeiv2
 * through the driver: Cash-Karp Runge-Kutta by default, the quickest to the
 * seed's accuracy on these loads (docs/sim.md), or msadams, the seed's kind of
 * Adams predictor-corrector.
 *
 * The state: the attitude (a unit quaternion, or the Euler angles of Eqn 2.21),
 * the body velocity (u, v, w) of O through the air and the body rates (p, q, r),
 * and the inertial position of the point P whose motion is the output (Sec.
 * 2.3.4).  A steady wind carries the whole motion: the equations of the seed
 * hold in the air's frame, and P's track over the ground adds the wind. */
#ifndef IMD_SIM_H
#define IMD_SIM_H

#include "imd_err.h"
#include "imd_kin.h"
#include "imd_model.h"

enum { IMD_SIM_MAXDIM = 13 };

/* The loads and angles of one evaluation, for output and for tests. */
typedef struct imd_sim_loads {
    double F[3], M[3];   /* N, N m: every external load, about O in body axes */
    double alpha;        /* rad: the resultant angle of attack at the cp the tables are read at */
    double V_cp;         /* m/s: the airspeed there */
    int beyond_table;    /* alpha lies past 90 deg, where no table reaches */
} imd_sim_loads;

/* The state vector's length for the model's attitude: 13 (quaternion) or 12. */
int imd_sim_dim(const imd_model *m);

/* The state at the initial conditions, P placed at the ic's point.  The point
 * is measured from the IMU's virtual origin (kin's convention): IMD_EINPUT when
 * it falls off the body, so that no state is guessed.  *z_P is P's z from O. */
imd_status imd_sim_initial(const imd_model *m, const imd_sim_ic *ic, double *y, double *z_P,
                           imd_err *err);

/* dy/dt at y (B1.22/B1.23 solved for the accelerations in two 2x2 blocks and two
 * scalars; the loads of Eqns 2.9, 2.13, 2.15-2.17 and gravity); loads may be NULL.
 * Returns -1 where the Euler angles are singular (theta = +-90 deg). */
int imd_sim_derivs(const imd_model *m, double z_P, const double *y, double *dy,
                   imd_sim_loads *loads);

/* The output row at (t, y): the quantities kin writes, named as kin names them
 * (O is the IMU's virtual origin, as in kin; P is z_P from the model's origin). */
void imd_sim_row(const imd_model *m, double z_P, double t, const double *y, imd_kin_state *s);

/* Each row, and the state vector it was made from (for imd_sim_derivs). */
/* A run writes at most this many rows: what the file and the options ask is checked. */
enum { IMD_SIM_MAX_ROWS = 10000000 };
/* The rows of a span of time (s) at a step (s). */
double imd_sim_rows(double span, double step);

typedef int (*imd_sim_sink)(const imd_kin_state *s, const double *y, void *user);

typedef struct imd_sim_result {
    double t_end;        /* the last row's time */
    long rows;
    const char *stopped; /* NULL when the run reached its end, else why it stopped */
    double t_stop;
    double y_end[IMD_SIM_MAXDIM];
    double z_P;          /* m: P, from O */
} imd_sim_result;

/* Run from the initial conditions to m->t_end, a row every m->step.  A run
 * that leaves the tables' range, the Euler angles' domain or the integrator's
 * reach stops with the rows so far and res->stopped set (IMD_OK); a sink that
 * fails is IMD_EIO. */
imd_status imd_sim_run(const imd_model *m, const imd_sim_ic *ic, imd_sim_sink sink, void *user,
                       imd_sim_result *res, imd_err *err);

#endif
