/* imd_model: the seed's parachute model as data (Sec. 2.3, Fig. 2.1, Sec. 4.2):
 * the model configuration (drops/models/NAME.ini; format in docs/sim.md), the
 * canopy coefficient table it names (calib/canopy/), the mass model derived
 * from them (Eqns 2.14, 2.18-2.20) and the initial conditions of a run (kin's
 * --ic file, or the model file's own [initial_conditions]).
 *
 * Axes: body Oxyz with O on the axis of symmetry at the centre of added mass
 * (A15 = 0, the centralised equations, Sec. 2.3.1), Oz along the axis from the
 * canopy towards the store; every position on the axis is a z in metres from O. */
#ifndef IMD_MODEL_H
#define IMD_MODEL_H

#include <stddef.h>

#include "imd_err.h"

/* C_N, C_T and (when the table has one) C_M against the resultant angle of
 * attack, interpolated linearly (Sec. 2.3.2.1: "input in discrete form"). */
typedef struct imd_canopy_table {
    char *name;        /* the file's #@ canopy.name, else its path */
    char *path;
    size_t n;
    double *alpha;     /* rad, strictly increasing, from 0 to pi/2 */
    double *cn, *ct;
    double *cm;        /* about the apex (#@ canopy.cm_reference apex), restoring positive; NULL if none */
} imd_canopy_table;

imd_status imd_canopy_read(imd_canopy_table *t, const char *path, imd_err *err);
void imd_canopy_free(imd_canopy_table *t);
/* The coefficients at alpha (rad, within the table); cm is 0 without a C_M column. */
void imd_canopy_eval(const imd_canopy_table *t, double alpha, double *cn, double *ct, double *cm);

typedef enum imd_moment_mode {
    IMD_MOMENT_COUPLE,   /* the [A] couples alone (the baseline, every drop: L920, L1288) */
    IMD_MOMENT_MEASURED, /* the table's C_M moved to O, without the couples (L922) */
    IMD_MOMENT_BOTH      /* both: the double count the seed shows (L930-934) */
} imd_moment_mode;

/* GSL odeiv2 steppers: Cash-Karp Runge-Kutta (4, 5), the seed's kind of variable-order
 * Adams, Prince-Dormand (8, 9) */
enum { IMD_SIM_RKCK, IMD_SIM_MSADAMS, IMD_SIM_RK8PD };

typedef enum imd_alpha_def {
    IMD_ALPHA_ATAN2,     /* atan2(sqrt(u^2 + v^2), w): the angle of attack at the cp */
    IMD_ALPHA_PRINTED    /* Eqn 2.8 as printed: atan(sqrt(u^2 + v^2) / V_rcp) */
} imd_alpha_def;

/* The initial state at a point of the axis: kin's --ic file. */
typedef struct imd_sim_ic {
    double t;                 /* s: the drop's time */
    double point_z;           /* m: the point, from the IMU's virtual origin along the axis */
    double phi, theta, psi;   /* rad */
    double u, v, w;           /* m/s: the point's velocity in body axes */
    double p, q, r;           /* rad/s */
    double X, Y, Z;           /* m: the point in inertial axes */
    const char *source;       /* the file the point was read from, and its line (for messages) */
    long line;
} imd_sim_ic;

typedef struct imd_model {
    char *name;
    char *path;
    /* canopy (2.18), rigging lines (2.19), store (2.20): sizes, masses, centres */
    double D_p, h_c, m_c, z_C, z_base, z_cp;
    double l_L, m_L, z_L;
    int lines_izz_printed;    /* 1: Eqn 2.19's I_zz as printed; 0: the frustum's (docs/sim.md) */
    double d_s, l_s, m_s, z_S, z_nose, C_Ts, C_Ns;
    double z_imu;             /* m: the IMU's virtual origin, where kin's points are measured from */
    double K11, K33, K55;     /* Eqn 2.14; K15 = 0 */
    double lp;                /* Eqn 2.13 */
    imd_moment_mode moment;
    imd_alpha_def alpha_def;
    double g, rho, wind[3];   /* m/s^2, kg/m^3, m/s in IXYZ: a steady wind carries the motion */
    double t_end, step, rtol, atol;
    int euler;                /* 1: integrate Eqn 2.21; 0: a unit quaternion */
    int integrator;           /* IMD_SIM_RKCK, IMD_SIM_MSADAMS or IMD_SIM_RK8PD */
    char *table_path;
    imd_canopy_table table;
    imd_sim_ic ic;            /* the model file's [initial_conditions], when have_ic */
    int have_ic;
    long ic_line;
    /* derived by imd_model_derive() */
    double m, K1, Ixx, Izz;   /* kg, kg m, kg m^2: about O (Sec. 2.3.3) */
    double A11, A33, A55;     /* kg, kg, kg m^2 (2.14) */
    double S_p;               /* m^2: pi D_p^2 / 4 */
    int aero_off;             /* tests of the mechanics only: no loads at all but gravity */
} imd_model;

/* Read the configuration and the table it names (a relative table path is
 * taken from the model file's folder), and derive the mass model. */
imd_status imd_model_read(imd_model *m, const char *path, imd_err *err);
void imd_model_free(imd_model *m);
/* Change one key of the configuration, "SECTION.KEY=VALUE" (the file's names),
 * check the geometry again and derive the mass model: parameter studies. */
imd_status imd_model_set(imd_model *m, const char *assignment, imd_err *err);
/* The mass model from the parameters (after a caller changed any of them). */
void imd_model_derive(imd_model *m);

/* Read the [initial_conditions] of a file kin wrote (or of the same form). */
imd_status imd_sim_ic_read(imd_sim_ic *ic, const char *path, imd_err *err);

#endif
