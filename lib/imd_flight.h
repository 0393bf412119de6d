/* imd_flight: the true motion of a synthetic drop at its frame times, and what
 * its sensors read there: from a prescribed motion (imd_motion) or flown by the
 * seed's model (imd_sim), so that the sensors, the Pitot pressure and the
 * motion obey one set of equations.  synth goes on from the sensors' inputs to
 * codes and a listing; its truth file is this motion. */
#ifndef IMD_FLIGHT_H
#define IMD_FLIGHT_H

#include <stdint.h>

#include "imd_err.h"
#include "imd_kin.h"
#include "imd_model.h"
#include "imd_motion.h"

typedef struct imd_flight {
    uint64_t n;
    double *t;                    /* s: frame k at k / rate */
    double *euler[3];             /* rad: phi, theta, psi */
    double *rate[3];              /* rad/s: p, q, r */
    double *vel[3];               /* m/s: the IMU's virtual origin (kin's O) over the ground, body axes */
    double *pos[3];               /* m: the drop configuration's reference point P, inertial */
    double *input[IMD_KIN_NCH];   /* the sensors' true inputs: p q r, the specific force along
                                   * each accelerometer's axis at its position, the Pitot dp */
} imd_flight;

void imd_flight_free(imd_flight *f);

/* The prescribed motion, the reference point's track by Simpson's rule on ten
 * panels a frame (imd_motion_advance).  The drop configuration gives the lever
 * arms, g, F1, F2 and rho. */
imd_status imd_flight_prescribed(imd_flight *f, const imd_motion *motion,
                                 const imd_kin_config *drop, double rate_hz, uint64_t n,
                                 imd_err *err);

/* The model flown from release, t = 0: the drop configuration's initial angles
 * and the body rates w0, the IMU's virtual origin at I and moving as kin
 * assumes, a pendulum about a still suspension point z0 above it (C2.8:
 * V_O = w x (0, 0, z0)).  The model must agree with the drop configuration on
 * what both describe (g, the air's density, the cp and the nose from the IMU's
 * origin): IMD_EINPUT names what differs.  A flight the model cannot finish is
 * IMD_EINPUT with the time and why. */
imd_status imd_flight_model(imd_flight *f, const imd_model *model, const double w0[3],
                            const imd_kin_config *drop, double rate_hz, uint64_t n,
                            imd_err *err);

#endif
