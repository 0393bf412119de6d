/* imd_calib: raw codes to physical units (seed Sec. 3.8.1, App. C4), in two
 * stages: the acquisition system (code -> volts, Table C4.9, by multiplexer
 * channel), then the sensor (volts -> rad/s, m/s^2, mm of water) through its
 * hysteresis curve, or a least-squares scale, or not at all.
 *
 * A calibration set is an INI file naming, per channel, what to do
 * (calib/post-trial.ini; format in docs/calib.md). */
#ifndef IMD_CALIB_H
#define IMD_CALIB_H

#include "imd_curve.h"
#include "imd_err.h"
#include "imd_layout.h"

#define IMD_MUX_MAX 256

typedef enum imd_sensor_kind {
    IMD_SENSOR_VOLTS,  /* no sensor curve: volts */
    IMD_SENSOR_CURVE,  /* a hysteresis curve, inverted */
    IMD_SENSOR_LINEAR  /* the zero subtracted, then a least-squares scale */
} imd_sensor_kind;

typedef struct imd_sensor {
    char channel[IMD_NAME_MAX];
    char column[48];         /* the output column, with its unit */
    char column2[48];        /* a second column (dp in Pa), or "" */
    long column_line, column2_line; /* where the set names them */
    imd_sensor_kind kind;
    char file[512];          /* the curve or calibration-point file */
    imd_curve curve;
    double curve_per_volt;   /* the curve's output unit per ADC volt (1000 for mV) */
    double per_curve_input;  /* output column unit per curve input unit (deg/s -> rad/s) */
    double scale;            /* linear: column unit per volt, least squares through zero */
    double zero_V;           /* linear: the zero offset of the drop */
    double column2_per_unit; /* the second column per unit of the first (Pa per mm H2O) */
} imd_sensor;

typedef struct imd_calib_set {
    char path[512];
    char name[160];                /* "post-trial", from the file */
    double zero_code[IMD_MUX_MAX]; /* Table C4.9, by multiplexer channel; NAN where none */
    double mV_per_code[IMD_MUX_MAX];
    int nsensors;
    imd_sensor sensor[IMD_MAX_CHANNELS];
} imd_calib_set;

/* Read a calibration set; file names in it are relative to its folder. */
imd_status imd_calib_read(imd_calib_set *set, const char *path, imd_err *err);
void imd_calib_free(imd_calib_set *set);

/* The sensor of a channel, or NULL. */
imd_sensor *imd_calib_sensor(imd_calib_set *set, const char *channel);

/* Stage 1: volts for a code on a multiplexer channel (NAN when the table has
 * no such channel). */
double imd_calib_volts(const imd_calib_set *set, int mux, int code);
/* Stage 1 inverted, for encoders: the nearest code, or -1 outside 0-4095. */
int imd_calib_code(const imd_calib_set *set, int mux, double volts);

/* Per-reading results. */
enum { IMD_CAL_OK = 0, IMD_CAL_MISSING, IMD_CAL_SATURATED, IMD_CAL_RANGE };

/* Stage 2 for one reading of a series: the physical value(s) for `volts`.
 * The hysteresis state is the series' own. */
int imd_sensor_convert(const imd_sensor *s, imd_hysteresis *h, double volts, double *value,
                       double *value2);


/* ---- the whole stream -------------------------------------------------------------------- */

#include "imd_stream.h"

typedef struct imd_calib_stats {
    long rows;
    long converted[IMD_MAX_CHANNELS];
    long missing[IMD_MAX_CHANNELS];   /* missing in the input */
    long saturated[IMD_MAX_CHANNELS]; /* code 0 or 4095 */
    long range[IMD_MAX_CHANNELS];     /* outside the curve */
    long flagged_rows;                /* rows with any M, S, X or R */
} imd_calib_stats;

/* The channels of a codes stream ("#@ channels", "#@ mux"), each with its
 * NAME_code column.  IMD_EINPUT naming what is missing. */
typedef struct imd_channel_map {
    int n;
    char name[IMD_MAX_CHANNELS][IMD_NAME_MAX];
    int mux[IMD_MAX_CHANNELS];
    int col[IMD_MAX_CHANNELS];
} imd_channel_map;

imd_status imd_channel_map_read(const imd_in *in, imd_channel_map *map, imd_err *err);

/* Mean volts of a channel over the unflagged, unsaturated readings of a
 * codes stream (a ground run: the Pitot zero). */
imd_status imd_calib_mean_volts(const imd_calib_set *set, const char *path, const char *channel,
                                double *volts, long *n, imd_err *err);

/* The letters a codes stream's flags may carry: decode's (docs/formats.md). */
#define IMD_CODES_FLAGS "MSVF"

/* How long a row waits for the turning-point rule: readings of lookahead,
 * per curve channel (102.4 s at 10 Hz).  Memory is this many rows, whatever
 * the record's length. */
#define IMD_CALIB_WINDOW 1024

/* Convert every row of `in` to `out`: the header row, then the rows, each
 * curve reading on the branch `rule` picks.  The provenance, history and
 * metadata are the caller's to write first.  A flags cell with a channel or
 * a letter a codes stream cannot have is refused; an empty code cell is a
 * missing reading, flagged M if it was not. */
imd_status imd_calib_stream(imd_calib_set *set, const imd_channel_map *map, imd_in *in,
                            imd_out *out, imd_direction_rule rule, imd_calib_stats *stats,
                            imd_err *err);

#endif
