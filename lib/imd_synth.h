/* imd_synth: a synthetic drop with known truth, the inverse of the chain.
 * The flight (imd_flight: a prescribed motion, or the seed's model flown from
 * release) gives each sensor's true input; biases and
 * seeded Gaussian noise are added; the inputs go backwards through the
 * calibration curves with hysteresis (imd_curve_output) and the acquisition
 * table (imd_calib_code) to 12-bit codes; the bit-8 fault may be injected
 * into readings that lie in the fault region.  Packing and the listing are
 * imd_listing's. */
#ifndef IMD_SYNTH_H
#define IMD_SYNTH_H

#include <stdint.h>

#include "imd_calib.h"
#include "imd_flight.h"
#include "imd_kin.h"
#include "imd_layout.h"
#include "imd_motion.h"

typedef struct imd_synth_config {
    unsigned long seed;
    imd_motion motion;          /* [motion]: the prescribed motion, when no model flies */
    char *model_file;           /* [model] file: the model that flies the drop (malloc'd, beside
                                   the configuration), NULL for the prescribed motion */
    double w0[3];               /* [model]: the body rates at release, rad/s */
    double bias[IMD_KIN_NCH];   /* added to the true inputs, in the channels' units */
    double noise[IMD_KIN_NCH];  /* standard deviations, same units */
    double adc_noise_V[IMD_KIN_NCH]; /* the standard deviation of the noise at the converter's
                                        input (the sensor's output, after its curve), V: the
                                        seed's 3 mV peak to peak (L1791) */
    double dp_zero_V;           /* the Pitot transducer's zero offset */
    int faults;                 /* readings of fault channels in the region to hit */
    char title[96];
} imd_synth_config;

imd_status imd_synth_config_read(imd_synth_config *c, const char *path, imd_err *err);
void imd_synth_config_free(imd_synth_config *c);

typedef struct imd_synth_truth {
    uint64_t frames;
    imd_flight flight;           /* the true motion and the sensors' true inputs */
    const double *t;             /* flight.t */
    const double *input[IMD_KIN_NCH]; /* flight.input: the true inputs, before bias and noise */
    int *codes;                  /* frames x channels, before the fault */
    int *faulty;                 /* the same after it */
    signed char *branch;         /* frames x channels: the curve's branch each reading was made
                                    on (IMD_RISING, IMD_FALLING; -1: none, or the mean of both) */
    int nfaults;
    long saturated;              /* readings that reached 0 or 4095 */
} imd_synth_truth;

/* Fly the drop and make the codes of every frame of the layout.  The drop
 * configuration gives the lever arms, g, the Pitot factors and rho; its
 * initial angles and z0 must be the motion's at t = 0, and a model must agree
 * with it on what both describe (imd_flight; IMD_EINPUT says which differs). */
imd_status imd_synth_make(const imd_synth_config *c, const imd_kin_config *drop,
                          const imd_layout *layout, const imd_calib_set *set,
                          imd_synth_truth *truth, imd_err *err);
void imd_synth_free(imd_synth_truth *truth);

#endif
