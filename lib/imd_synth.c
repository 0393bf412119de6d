#include "imd_synth.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "imd_frames.h"
#include "imd_ini.h"

/* the layout's names of the channels that carry the kin channels' inputs */
static const char *const short_name[IMD_KIN_NCH] = {"p", "q", "r", "ax", "ay", "az", "dp"};

/* synth's keys (docs/synth.md): the motion's numbers as they are stored (angles to rad), then
 * per kin channel a bias and a noise named after its column, and a noise at the converter
 * named after its layout channel (in mV, stored in V). */
enum { Y_TITLE, Y_SEED, Y_FAULTS, Y_DP_ZERO, Y_MODEL, Y_W0, Y_MOTION = Y_W0 + 3, Y_NMOTION = 14,
       Y_BIAS = Y_MOTION + Y_NMOTION,
       Y_NOISE = Y_BIAS + IMD_KIN_NCH, Y_ADC = Y_NOISE + IMD_KIN_NCH,
       Y_N = Y_ADC + IMD_KIN_NCH };

#define ANY 1, -DBL_MAX, DBL_MAX
static const imd_ini_key synth_keys[Y_BIAS] = {
    [Y_TITLE] = {"synth", "title", 0, 0, 0, 0},
    [Y_SEED] = {"synth", "seed", 0, 1, 0, 4294967295.0},
    [Y_FAULTS] = {"faults", "count", 0, 1, 0, 1e6},
    [Y_DP_ZERO] = {"sensors", "dp_zero_V", 0, ANY},
    [Y_MODEL] = {"model", "file", 0, 0, 0, 0},
    [Y_W0 + 0] = {"model", "p_rad_s", 0, 1, -10, 10},
    [Y_W0 + 1] = {"model", "q_rad_s", 0, 1, -10, 10},
    [Y_W0 + 2] = {"model", "r_rad_s", 0, 1, -10, 10},
    [Y_MOTION + 0] = {"motion", "phi_mean_deg", 0, ANY},
    [Y_MOTION + 1] = {"motion", "phi_amp_deg", 0, ANY},
    [Y_MOTION + 2] = {"motion", "phi_hz", 0, ANY},
    [Y_MOTION + 3] = {"motion", "phi_phase_deg", 0, ANY},
    [Y_MOTION + 4] = {"motion", "theta_mean_deg", 0, ANY},
    [Y_MOTION + 5] = {"motion", "theta_amp_deg", 0, ANY},
    [Y_MOTION + 6] = {"motion", "theta_hz", 0, ANY},
    [Y_MOTION + 7] = {"motion", "theta_phase_deg", 0, ANY},
    [Y_MOTION + 8] = {"motion", "psi_rate_deg_s", 0, ANY},
    [Y_MOTION + 9] = {"motion", "suspension_above_O_m", 0, ANY},
    [Y_MOTION + 10] = {"motion", "drift_X_m_s", 0, ANY},
    [Y_MOTION + 11] = {"motion", "drift_Y_m_s", 0, ANY},
    [Y_MOTION + 12] = {"motion", "descent_m_s", 0, ANY},
    [Y_MOTION + 13] = {"motion", "descent_tau_s", 0, ANY},
};
#undef ANY

typedef struct synth_reader {
    imd_synth_config *c;
    int motion_keys, rate_keys; /* how many [motion] and [model] rate keys were given */
} synth_reader;

static imd_status synth_value(imd_ini *ini, int key, const char *value, const double *v,
                              void *user)
{
    synth_reader *r = user;
    imd_synth_config *c = r->c;
    r->motion_keys += key >= Y_MOTION && key < Y_BIAS;
    r->rate_keys += key >= Y_W0 && key < Y_MOTION;
    imd_motion *m = &c->motion;
    const double deg = M_PI / 180;
    /* where each [motion] key goes, and its scale */
    struct { double *p; double scale; } motion[Y_NMOTION] = {
        {&m->phi_mean, deg}, {&m->phi_amp, deg}, {&m->phi_hz, 1}, {&m->phi_phase, deg},
        {&m->theta_mean, deg}, {&m->theta_amp, deg}, {&m->theta_hz, 1}, {&m->theta_phase, deg},
        {&m->psi_rate, deg}, {&m->z0, 1}, {&m->drift_X, 1}, {&m->drift_Y, 1},
        {&m->descent, 1}, {&m->descent_tau, 1}};
    if (key == Y_TITLE && strlen(value) >= sizeof c->title)
        return imd_ini_fail(ini, "[synth] title: longer than %zu characters", sizeof c->title - 1);
    else if (key == Y_TITLE)
        snprintf(c->title, sizeof c->title, "%s", value);
    else if (key == Y_MODEL) {
        if (!value[0])
            return imd_ini_bad(ini, "names no file");
        if (!(c->model_file = imd_ini_beside(ini->path, value)))
            return imd_err_set(ini->err, IMD_ENOMEM, NULL, 0, "out of memory");
    } else if (key >= Y_W0 && key < Y_MOTION)
        c->w0[key - Y_W0] = v[0];
    else if ((key == Y_SEED || key == Y_FAULTS) && v[0] != floor(v[0]))
        return imd_ini_fail(ini, "[%s] %s: '%s' is not a whole number", ini->section, ini->name,
                            value);
    else if (key == Y_SEED)
        c->seed = (unsigned long)v[0];
    else if (key == Y_FAULTS)
        c->faults = (int)v[0];
    else if (key == Y_DP_ZERO)
        c->dp_zero_V = v[0];
    else if (key < Y_BIAS)
        *motion[key - Y_MOTION].p = v[0] * motion[key - Y_MOTION].scale;
    else if (key < Y_NOISE)
        c->bias[key - Y_BIAS] = v[0];
    else if (key < Y_ADC)
        c->noise[key - Y_NOISE] = v[0];
    else
        c->adc_noise_V[key - Y_ADC] = v[0] * 1e-3;
    return IMD_OK;
}

imd_status imd_synth_config_read(imd_synth_config *c, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(c, 0, sizeof *c);
    c->motion.descent_tau = 1;
    imd_ini_key keys[Y_N];
    char names[3][IMD_KIN_NCH][40];
    memcpy(keys, synth_keys, sizeof synth_keys);
    for (int k = 0; k < IMD_KIN_NCH; k++) {
        snprintf(names[0][k], sizeof names[0][k], "bias_%s", imd_kin_channel[k]);
        snprintf(names[1][k], sizeof names[1][k], "noise_%s", imd_kin_channel[k]);
        snprintf(names[2][k], sizeof names[2][k], "adc_noise_%s_mV", short_name[k]);
        keys[Y_BIAS + k] = (imd_ini_key){"sensors", names[0][k], 0, 1, -DBL_MAX, DBL_MAX};
        keys[Y_NOISE + k] = (imd_ini_key){"sensors", names[1][k], 0, 1, 0, DBL_MAX};
        keys[Y_ADC + k] = (imd_ini_key){"sensors", names[2][k], 0, 1, 0, DBL_MAX};
    }
    synth_reader r = {c, 0, 0};
    imd_status s =
        imd_ini_read(path, "synthetic drop configuration", keys, Y_N, synth_value, &r, err);
    if (!s && r.motion_keys && c->model_file)
        s = imd_err_set(err, IMD_EINPUT, path, 0,
                        "[motion] and [model] both given: the drop is flown by one of them");
    if (!s && r.rate_keys && !c->model_file)
        s = imd_err_set(err, IMD_EINPUT, path, 0, "[model] gives rates but no file");
    if (!s && !(c->motion.descent_tau > 0))
        s = imd_err_set(err, IMD_EINPUT, path, 0, "[motion] descent_tau_s must be positive");
    if (s)
        imd_synth_config_free(c); /* the model's path, where one was read */
    return s;
}

void imd_synth_config_free(imd_synth_config *c)
{
    free(c->model_file);
    c->model_file = NULL;
}

void imd_synth_free(imd_synth_truth *t)
{
    imd_flight_free(&t->flight);
    free(t->codes);
    free(t->faulty);
    free(t->branch);
    memset(t, 0, sizeof *t);
}

/* The flight: the model's from release when the configuration names one,
 * the prescribed motion's otherwise. */
static imd_status fly(const imd_synth_config *c, const imd_kin_config *drop, double rate_hz,
                      uint64_t n, imd_flight *f, imd_err *err)
{
    if (!c->model_file)
        return imd_flight_prescribed(f, &c->motion, drop, rate_hz, n, err);
    imd_model m;
    imd_status s = imd_model_read(&m, c->model_file, err);
    if (!s)
        s = imd_flight_model(f, &m, c->w0, drop, rate_hz, n, err);
    imd_model_free(&m);
    return s;
}

imd_status imd_synth_make(const imd_synth_config *c, const imd_kin_config *drop,
                          const imd_layout *L, const imd_calib_set *set, imd_synth_truth *truth,
                          imd_err *err)
{
    memset(truth, 0, sizeof *truth);
    uint64_t n = imd_frame_geometry_of(L).frames;
    imd_status s = fly(c, drop, L->rate_hz, n, &truth->flight, err);
    if (s)
        return s;
    truth->t = truth->flight.t;
    for (int k = 0; k < IMD_KIN_NCH; k++)
        truth->input[k] = truth->flight.input[k];
    int nch = L->nchannels;
    truth->frames = n;
    truth->codes = malloc(n * (uint64_t)nch * sizeof *truth->codes);
    truth->faulty = malloc(n * (uint64_t)nch * sizeof *truth->faulty);
    truth->branch = malloc(n * (uint64_t)nch * sizeof *truth->branch);
    /* the noise at the converter's input has a generator of its own, so that
     * turning it on leaves the sensors' noise as it was */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937), *adc_rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!truth->codes || !truth->faulty || !truth->branch || !rng || !adc_rng) {
        if (rng)
            gsl_rng_free(rng);
        if (adc_rng)
            gsl_rng_free(adc_rng);
        imd_synth_free(truth);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    gsl_rng_set(rng, c->seed);
    gsl_rng_set(adc_rng, c->seed ^ 0x9E3779B9UL);
    /* which layout channel carries which input, and its sensor */
    int input_of[IMD_MAX_CHANNELS];
    const imd_sensor *sensor[IMD_MAX_CHANNELS];
    int dir[IMD_MAX_CHANNELS];
    double prev[IMD_MAX_CHANNELS];
    for (int ch = 0; ch < nch; ch++) {
        input_of[ch] = -1;
        for (int k = 0; k < IMD_KIN_NCH; k++)
            if (strcmp(L->channel[ch], short_name[k]) == 0)
                input_of[ch] = k;
        sensor[ch] = imd_calib_sensor((imd_calib_set *)set, L->channel[ch]);
        dir[ch] = -1;
        prev[ch] = 0;
    }
    for (uint64_t i = 0; i < n; i++) {
        for (int ch = 0; ch < nch; ch++) {
            int k = input_of[ch];
            const imd_sensor *sen = sensor[ch];
            double value = k >= 0 ? truth->input[k][i] + c->bias[k] + gsl_ran_gaussian(rng, c->noise[k]) : 0;
            if (k == IMD_KIN_DP && value < 0)
                value = 0;
            double volts = 0;
            signed char branch = -1;
            if (sen && sen->kind == IMD_SENSOR_CURVE) {
                double in = value / sen->per_curve_input, out;
                if (imd_curve_output(&sen->curve, &dir[ch], prev[ch], in, &out) != 0) {
                    /* beyond the calibrated range: the output runs on past the curve's end */
                    int above = in > sen->curve.branch[IMD_RISING].in_hi;
                    out = (above == (sen->curve.slope > 0)) ? INFINITY : -INFINITY;
                }
                prev[ch] = in;
                branch = (signed char)dir[ch];
                volts = out / sen->curve_per_volt;
            } else if (sen && sen->kind == IMD_SENSOR_LINEAR) {
                volts = value / sen->scale + c->dp_zero_V;
            }
            if (k >= 0 && c->adc_noise_V[k] > 0)
                volts += gsl_ran_gaussian(adc_rng, c->adc_noise_V[k]);
            truth->branch[i * (uint64_t)nch + (uint64_t)ch] = branch;
            /* beyond the converter's range (or the curve's): it saturates */
            int code = isinf(volts) ? -1 : imd_calib_code(set, L->mux[ch], volts);
            if (code < 0)
                code = volts > 0 ? IMD_CODE_MAX : 0;
            truth->saturated += code == 0 || code == IMD_CODE_MAX;
            truth->codes[i * (uint64_t)nch + (uint64_t)ch] = code;
        }
    }
    memcpy(truth->faulty, truth->codes, n * (uint64_t)nch * sizeof *truth->codes);
    /* the bit-8 fault: readings of fault channels built from a byte in the region */
    /* the fault channels in turn, each at a random frame */
    int fault_ch[IMD_MAX_CHANNELS], nfault = 0;
    for (int ch = 0; ch < nch; ch++)
        if (L->fault_channel[ch])
            fault_ch[nfault++] = ch;
    for (int f = 0, tries = 0; nfault && f < c->faults && tries < 100000; tries++) {
        int ch = fault_ch[f % nfault];
        uint64_t r = gsl_rng_uniform_int(rng, (unsigned long)n) * (uint64_t)nch + (uint64_t)ch;
        uint64_t b0 = L->data.first + r / 2 * 3 + r % 2; /* no reserved regions assumed here */
        int in_region = (b0 >= L->fault_region.first && b0 <= L->fault_region.last) ||
                        (b0 + 1 >= L->fault_region.first && b0 + 1 <= L->fault_region.last);
        if (!L->fault_channel[ch] || !in_region || L->nreserved || truth->faulty[r] != truth->codes[r] ||
            truth->codes[r] + L->fault_added > IMD_CODE_MAX)
            continue;
        truth->faulty[r] += L->fault_added;
        f++;
        truth->nfaults++;
    }
    gsl_rng_free(rng);
    gsl_rng_free(adc_rng);
    return IMD_OK;
}
