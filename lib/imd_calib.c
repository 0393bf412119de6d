#include "imd_calib.h"

#include "imd_ini.h"

#include <float.h>
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <gsl/gsl_fit.h>

#include "imd_stream.h"

typedef struct set_ctx {
    imd_calib_set *set;
    char dir[512];
    char daq[512];
} set_ctx;

/* A calibration set's keys (docs/calib.md): one [channel NAME] section per channel. */
enum { S_NAME, S_TABLE, S_COLUMN, S_COLUMN2, S_CURVE, S_LINEAR, S_CURVE_PER_VOLT,
       S_PER_CURVE_INPUT, S_COLUMN2_PER_UNIT, S_N };
static const imd_ini_key set_keys[S_N] = {
    [S_NAME] = {"set", "name", 0, 0, 0, 0},
    [S_TABLE] = {"acquisition", "table", IMD_INI_REQUIRED, 0, 0, 0},
    [S_COLUMN] = {"channel *", "column", 0, 0, 0, 0},
    [S_COLUMN2] = {"channel *", "column2", 0, 0, 0, 0},
    [S_CURVE] = {"channel *", "curve", 0, 0, 0, 0},
    [S_LINEAR] = {"channel *", "linear", 0, 0, 0, 0},
    [S_CURVE_PER_VOLT] = {"channel *", "curve_per_volt", 0, 1, -DBL_MAX, DBL_MAX},
    [S_PER_CURVE_INPUT] = {"channel *", "per_curve_input", 0, 1, -DBL_MAX, DBL_MAX},
    [S_COLUMN2_PER_UNIT] = {"channel *", "column2_per_unit", 0, 1, -DBL_MAX, DBL_MAX},
};

/* dir/name into dst; -1 when it does not fit. */
static int join_path(char *dst, size_t size, const char *dir, const char *name)
{
    int n = snprintf(dst, size, "%s/%s", dir, name);
    return n < 0 || (size_t)n >= size ? -1 : 0;
}

static imd_sensor *sensor_for(imd_calib_set *set, const char *channel)
{
    imd_sensor *s = imd_calib_sensor(set, channel);
    if (s || set->nsensors == IMD_MAX_CHANNELS || strlen(channel) >= IMD_NAME_MAX)
        return s;
    s = &set->sensor[set->nsensors++];
    memset(s, 0, sizeof *s);
    snprintf(s->channel, sizeof s->channel, "%s", channel);
    s->curve_per_volt = 1;
    s->per_curve_input = 1;
    return s;
}

static imd_status set_value(imd_ini *ini, int key, const char *value, const double *v,
                            void *user)
{
    set_ctx *ctx = user;
    if (key == S_NAME) {
        snprintf(ctx->set->name, sizeof ctx->set->name, "%s", value);
        return IMD_OK;
    }
    if (key == S_TABLE)
        return join_path(ctx->daq, sizeof ctx->daq, ctx->dir, value) != 0
                   ? imd_ini_bad(ini, "path too long")
                   : IMD_OK;
    imd_sensor *s = sensor_for(ctx->set, ini->section + 8); /* "channel NAME" */
    if (!s)
        return imd_ini_bad(ini, "too many channels, or a name too long");
    switch (key) {
    case S_COLUMN:
    case S_COLUMN2: {
        char *col = key == S_COLUMN2 ? s->column2 : s->column;
        if (strlen(value) >= sizeof s->column)
            return imd_ini_bad(ini, "a column name of 48 characters or more");
        snprintf(col, sizeof s->column, "%s", value);
        *(key == S_COLUMN2 ? &s->column2_line : &s->column_line) = ini->line;
        break;
    }
    case S_CURVE:
    case S_LINEAR:
        s->kind = key == S_CURVE ? IMD_SENSOR_CURVE : IMD_SENSOR_LINEAR;
        if (join_path(s->file, sizeof s->file, ctx->dir, value) != 0)
            return imd_ini_bad(ini, "path too long");
        break;
    default: /* S_CURVE_PER_VOLT, S_PER_CURVE_INPUT, S_COLUMN2_PER_UNIT */
        if (v[0] == 0)
            return imd_ini_bad(ini, "not a non-zero number");
        *(key == S_CURVE_PER_VOLT    ? &s->curve_per_volt
          : key == S_PER_CURVE_INPUT ? &s->per_curve_input
                                     : &s->column2_per_unit) = v[0];
    }
    return IMD_OK;
}

static imd_status read_daq(imd_calib_set *set, const char *path, imd_err *err)
{
    for (int i = 0; i < IMD_MUX_MAX; i++)
        set->zero_code[i] = set->mV_per_code[i] = NAN;
    imd_in in;
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    int cm = imd_in_col(&in, "mux_channel"), cz = imd_in_col(&in, "zero_offset_code"),
        cs = imd_in_col(&in, "scale_mV_per_code");
    if (cm < 0 || cz < 0 || cs < 0) {
        s = imd_err_set(err, IMD_EINPUT, path, 1,
                        "want columns mux_channel, zero_offset_code, scale_mV_per_code");
        imd_in_close(&in);
        return s;
    }
    int row;
    while ((row = imd_in_row(&in, err)) > 0) {
        double m, z, k;
        int mm, mz, mk;
        if ((s = imd_in_double(&in, (size_t)cm, &m, &mm, err)) ||
            (s = imd_in_double(&in, (size_t)cz, &z, &mz, err)) ||
            (s = imd_in_double(&in, (size_t)cs, &k, &mk, err)))
            break;
        if (mm || mz || mk || m != (int)m || m < 0 || m >= IMD_MUX_MAX || !(k > 0)) {
            s = imd_err_set(err, IMD_EINPUT, path, in.row_line,
                            "want a channel 0-255, a zero offset and a positive scale");
            break;
        }
        set->zero_code[(int)m] = z;
        set->mV_per_code[(int)m] = k;
    }
    if (!s && row < 0)
        s = err->status;
    imd_in_close(&in);
    return s;
}

/* The seed's "simple scale factor (linear least-squares fit)" (Sec. 3.8.1):
 * through the origin, after the zero is subtracted. */
static imd_status read_linear(imd_sensor *s, imd_err *err)
{
    imd_in in;
    imd_status st = imd_in_open(&in, s->file, err);
    if (st)
        return st;
    double x[256], y[256];
    size_t n = 0;
    int row;
    if (in.ncols != 2) {
        st = imd_err_set(err, IMD_EINPUT, s->file, 1, "want two columns: output, input");
        goto done;
    }
    while ((row = imd_in_row(&in, err)) > 0) {
        int m0, m1;
        if (n == 256) {
            st = imd_err_set(err, IMD_EINPUT, s->file, in.row_line, "more than 256 points");
            goto done;
        }
        if ((st = imd_in_double(&in, 0, &x[n], &m0, err)) ||
            (st = imd_in_double(&in, 1, &y[n], &m1, err)))
            goto done;
        if (!m0 && !m1)
            n++;
    }
    if (row < 0) {
        st = err->status;
        goto done;
    }
    double c1, cov, sumsq;
    if (n < 2 || gsl_fit_mul(x, 1, y, 1, n, &c1, &cov, &sumsq) != 0 || !isfinite(c1))
        st = imd_err_set(err, IMD_EINPUT, s->file, 0, "fewer than 2 points, or no fit");
    else
        s->scale = c1;
done:
    imd_in_close(&in);
    return st;
}

/* The columns a set writes: names of letters, digits and _ (docs/formats.md:
 * a name carries its unit), each written once, and neither t_s nor flags,
 * which the stream has already. */
static imd_status check_columns(const imd_calib_set *set, imd_err *err)
{
    for (int i = 0; i < set->nsensors; i++)
        for (int k = 0; k < 2; k++) {
            const imd_sensor *x = &set->sensor[i];
            const char *col = k ? x->column2 : x->column, *key = k ? "column2" : "column";
            long line = k ? x->column2_line : x->column_line;
            if (!col[0])
                continue;
            if (col[strspn(col, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")])
                return imd_err_set(err, IMD_EINPUT, set->path, line,
                                   "[channel %s] %s: '%s' is not a column name (letters, digits, _)",
                                   x->channel, key, col);
            if (strcmp(col, "t_s") == 0 || strcmp(col, "flags") == 0)
                return imd_err_set(err, IMD_EINPUT, set->path, line,
                                   "[channel %s] %s: '%s' is a column calib passes through",
                                   x->channel, key, col);
            for (int j = 0; j <= i; j++)
                for (int l = 0; l < 2; l++) {
                    const imd_sensor *y = &set->sensor[j];
                    if ((j == i && l >= k) || strcmp(col, l ? y->column2 : y->column) != 0)
                        continue;
                    return imd_err_set(err, IMD_EINPUT, set->path, line,
                                       "[channel %s] %s: '%s' is written by [channel %s] already",
                                       x->channel, key, col, y->channel);
                }
        }
    return IMD_OK;
}

imd_status imd_calib_read(imd_calib_set *set, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(set, 0, sizeof *set);
    snprintf(set->path, sizeof set->path, "%s", path);
    set_ctx ctx = {.set = set};
    char copy[512];
    snprintf(copy, sizeof copy, "%s", path);
    snprintf(ctx.dir, sizeof ctx.dir, "%s", dirname(copy));
    imd_status s = imd_ini_read(path, "calibration set", set_keys, S_N, set_value, &ctx, err);
    if (!s)
        s = read_daq(set, ctx.daq, err);
    if (!s)
        s = check_columns(set, err);
    for (int i = 0; !s && i < set->nsensors; i++) {
        imd_sensor *x = &set->sensor[i];
        if (!x->column[0])
            s = imd_err_set(err, IMD_EINPUT, path, 0, "[channel %s] has no column", x->channel);
        else if (x->column2[0] && x->column2_per_unit == 0)
            s = imd_err_set(err, IMD_EINPUT, path, 0, "[channel %s] column2 needs column2_per_unit",
                            x->channel);
        else if (x->kind == IMD_SENSOR_CURVE)
            s = imd_curve_read(&x->curve, x->file, err);
        else if (x->kind == IMD_SENSOR_LINEAR)
            s = read_linear(x, err);
    }
    if (s)
        imd_calib_free(set);
    return s;
}

void imd_calib_free(imd_calib_set *set)
{
    for (int i = 0; i < set->nsensors; i++)
        if (set->sensor[i].kind == IMD_SENSOR_CURVE)
            imd_curve_free(&set->sensor[i].curve);
    set->nsensors = 0;
}

imd_sensor *imd_calib_sensor(imd_calib_set *set, const char *channel)
{
    for (int i = 0; i < set->nsensors; i++)
        if (strcmp(set->sensor[i].channel, channel) == 0)
            return &set->sensor[i];
    return NULL;
}

double imd_calib_volts(const imd_calib_set *set, int mux, int code)
{
    if (mux < 0 || mux >= IMD_MUX_MAX)
        return NAN;
    return ((double)code - set->zero_code[mux]) * set->mV_per_code[mux] * 1e-3;
}

int imd_calib_code(const imd_calib_set *set, int mux, double volts)
{
    if (mux < 0 || mux >= IMD_MUX_MAX || !isfinite(volts))
        return -1;
    double code = round(volts * 1e3 / set->mV_per_code[mux] + set->zero_code[mux]);
    return code >= 0 && code <= 4095 ? (int)code : -1;
}

/* A sensor's value: volts, or the linear scale's; a curve sensor's from its
 * curve's input (in: ignored otherwise); the second column from the first. */
static void sensor_value(const imd_sensor *s, double volts, double in, double *value,
                         double *value2)
{
    *value = s->kind == IMD_SENSOR_VOLTS    ? volts
             : s->kind == IMD_SENSOR_LINEAR ? s->scale * (volts - s->zero_V)
                                            : in * s->per_curve_input;
    *value2 = s->column2[0] ? *value * s->column2_per_unit : NAN;
}

int imd_sensor_convert(const imd_sensor *s, imd_hysteresis *h, double volts, double *value,
                       double *value2)
{
    double in = NAN;
    if (s->kind == IMD_SENSOR_CURVE &&
        imd_curve_input(&s->curve, h, volts * s->curve_per_volt, &in)) {
        *value = *value2 = NAN;
        return IMD_CAL_RANGE;
    }
    sensor_value(s, volts, in, value, value2);
    return IMD_CAL_OK;
}

/* ---- the whole stream -------------------------------------------------------------------- */

#include "imd_flags.h"

imd_status imd_channel_map_read(const imd_in *in, imd_channel_map *map, imd_err *err)
{
    memset(map, 0, sizeof *map);
    const char *names = imd_in_meta(in, "channels"), *mux = imd_in_meta(in, "mux");
    if (!names || !mux)
        return imd_err_set(err, IMD_EINPUT, in->name, 0,
                           "no '#@ channels' and '#@ mux' metadata: not a stream from decode");
    for (const char *t = names + strspn(names, " "); *t; t += strspn(t, " ")) {
        size_t len = strcspn(t, " ");
        if (map->n == IMD_MAX_CHANNELS || len >= IMD_NAME_MAX)
            return imd_err_set(err, IMD_EINPUT, in->name, 0,
                               "'#@ channels': more than %d channels, or a name of %d characters or more",
                               IMD_MAX_CHANNELS, IMD_NAME_MAX);
        memcpy(map->name[map->n], t, len);
        map->name[map->n][len] = '\0';
        for (int i = 0; i < map->n; i++)
            if (strcmp(map->name[i], map->name[map->n]) == 0)
                return imd_err_set(err, IMD_EINPUT, in->name, 0, "'#@ channels' names '%s' twice",
                                   map->name[i]);
        map->n++;
        t += len;
    }
    if (map->n == 0)
        return imd_err_set(err, IMD_EINPUT, in->name, 0, "'#@ channels' names no channel");
    const char *p = mux;
    for (int i = 0; i < map->n; i++) {
        char *end;
        long m = strtol(p, &end, 10);
        if (end == p || m < 0 || m >= IMD_MUX_MAX)
            return imd_err_set(err, IMD_EINPUT, in->name, 0,
                               "'#@ mux' does not give a multiplexer channel 0-%d for each of the %d channels",
                               IMD_MUX_MAX - 1, map->n);
        map->mux[i] = (int)m;
        p = end;
    }
    if (p[strspn(p, " ")])
        return imd_err_set(err, IMD_EINPUT, in->name, 0,
                           "'#@ mux' gives more multiplexer channels than '#@ channels' names");
    for (int i = 0; i < map->n; i++) {
        char col[IMD_NAME_MAX + 8];
        snprintf(col, sizeof col, "%s_code", map->name[i]);
        if ((map->col[i] = imd_in_col(in, col)) < 0)
            return imd_err_set(err, IMD_EINPUT, in->name, 0, "no column '%s'", col);
    }
    return IMD_OK;
}

static int saturated(int code)
{
    return code == 0 || code == 4095;
}

/* A flags cell of a codes stream: channels of the stream, each with letters
 * decode sets (docs/formats.md); anything else is refused, not carried. */
static int flags_known(const imd_flagset *f, const imd_channel_map *map, char *why, size_t size)
{
    for (int i = 0; i < f->n; i++) {
        int c = 0;
        while (c < map->n && strcmp(map->name[c], f->channel[i]) != 0)
            c++;
        if (c == map->n) {
            snprintf(why, size, "no channel '%s' in '#@ channels'", f->channel[i]);
            return -1;
        }
        if (!f->letters[i][0]) {
            snprintf(why, size, "'%s:' has no letters", f->channel[i]);
            return -1;
        }
        for (const char *l = f->letters[i]; *l; l++)
            if (!strchr(IMD_CODES_FLAGS, *l)) {
                snprintf(why, size, "'%c' of '%s' is not a letter of decode's (%s)", *l,
                         f->channel[i], IMD_CODES_FLAGS);
                return -1;
            }
    }
    return 0;
}

static int has_flag(const imd_flagset *f, const char *channel, char letter)
{
    for (int i = 0; i < f->n; i++)
        if (strcmp(f->channel[i], channel) == 0)
            return strchr(f->letters[i], letter) != NULL;
    return 0;
}

/* The flags cell of the current row (none: empty), checked. */
static imd_status read_flags(const imd_in *in, int col, const imd_channel_map *map,
                             imd_flagset *f, imd_err *err)
{
    char why[160];
    f->n = 0;
    if (col < 0)
        return IMD_OK;
    if (imd_flags_parse(f, in->fields[col]) != 0)
        snprintf(why, sizeof why, "not CHANNEL:LETTERS ...");
    else if (flags_known(f, map, why, sizeof why) == 0)
        return IMD_OK;
    return imd_err_set(err, IMD_EINPUT, in->name, in->row_line, "flags: '%s': %s",
                       IMD_QUOTE(in->fields[col]), why);
}

imd_status imd_calib_mean_volts(const imd_calib_set *set, const char *path, const char *channel,
                                double *volts, long *n, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    imd_in in;
    imd_channel_map map;
    /* a device never ends (/dev/zero was read into memory for ever) */
    struct stat st;
    if (path && stat(path, &st) == 0 && (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)))
        return imd_err_set(err, IMD_EINPUT, path, 0, "a device, not a ground-run codes stream");
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    if ((s = imd_channel_map_read(&in, &map, err)) != IMD_OK)
        goto done;
    int c = 0;
    while (c < map.n && strcmp(map.name[c], channel) != 0)
        c++;
    if (c == map.n) {
        s = imd_err_set(err, IMD_EINPUT, path, 0, "no channel '%s'", channel);
        goto done;
    }
    int flags_col = imd_in_col(&in, "flags"), row;
    double sum = 0;
    *n = 0;
    while ((row = imd_in_row(&in, err)) > 0) {
        int code, got = imd_code_cell(&in, map.col[c], &code, err);
        if (got < 0) {
            s = err->status;
            goto done;
        }
        imd_flagset f;
        if ((s = read_flags(&in, flags_col, &map, &f, err)) != IMD_OK)
            goto done;
        for (int i = 0; i < f.n; i++)
            if (strcmp(f.channel[i], channel) == 0)
                got = 0;
        if (got && !saturated(code)) {
            sum += imd_calib_volts(set, map.mux[c], code);
            (*n)++;
        }
    }
    if (row < 0)
        s = err->status;
    else if (*n == 0)
        s = imd_err_set(err, IMD_EINPUT, path, 0, "no clean reading of '%s'", channel);
    else
        *volts = sum / (double)*n;
done:
    imd_in_close(&in);
    return s;
}

/* A row waiting for its curve channels' branches (the turning-point rule
 * decides a reading a window of readings later).  A drop's every row waits, and
 * each slot's first touch is a page fault's share: the slot is small, its flags
 * (516 bytes) held apart and only for a row that has some, its values only for
 * the stream's channels. */
typedef struct row_slot {
    char *text;         /* the text cells passed through (no unit: seldom any), each with its NUL */
    size_t cap;
    imd_flagset *flags; /* NULL or n = 0: none */
    signed char state[IMD_MAX_CHANNELS]; /* 0 a reading, 1 missing, 2 saturated */
    double v[];         /* channels without a curve: v[c], and v[nch + c] the second column;
                           from v[2 nch], the numeric cells passed through, as read */
} row_slot;

enum { ROW_READING = 0, ROW_MISSING, ROW_SATURATED };

typedef struct calib_run {
    const imd_calib_set *set;
    const imd_channel_map *map;
    imd_sensor *sensor[IMD_MAX_CHANNELS];
    imd_series series[IMD_MAX_CHANNELS];
    int nseries;
    char *slots;        /* nslot slots of slot_size bytes */
    size_t nslot, slot_size;
    uint64_t rows_in, rows_out;
    size_t npass;
    char *pass_text; /* per cell passed: 1 when its column is text (no unit) */
    imd_out *out;
    imd_calib_stats *stats;
} calib_run;

static row_slot *slot_at(const calib_run *r, uint64_t row)
{
    return (row_slot *)(r->slots + (size_t)(row % r->nslot) * r->slot_size);
}

/* Write the oldest waiting row: its cells passed through, every channel's
 * value(s), and the flags with calib's X and R. */
static void write_row(calib_run *r)
{
    row_slot *w = slot_at(r, r->rows_out++);
    imd_flagset flags = {0};
    if (w->flags)
        flags = *w->flags;
    const char *t = w->text; /* (NULL: no text cells to pass) */
    const double *num = &w->v[2 * r->map->n];
    for (size_t i = 0; i < r->npass; i++) {
        if (r->pass_text[i]) {
            imd_out_text(r->out, t);
            t += strlen(t) + 1;
        } else {
            imd_out_double(r->out, *num++); /* t_s and the like: a number as calib writes one */
        }
    }
    for (int c = 0; c < r->map->n; c++) {
        const imd_sensor *sen = r->sensor[c];
        double v = w->v[c], v2 = w->v[r->map->n + c];
        if (!sen) { /* (not so: imd_calib_stream found every channel's sensor first) */
            imd_out_missing(r->out);
            continue;
        }
        if (sen->kind == IMD_SENSOR_CURVE) {
            double in;
            int outside = imd_series_pop(&r->series[c], &in);
            v = v2 = NAN;
            if (w->state[c] == ROW_READING) {
                if (outside) {
                    r->stats->range[c]++;
                    imd_flags_add(&flags, r->map->name[c], 'R');
                } else {
                    r->stats->converted[c]++;
                    sensor_value(sen, NAN, in, &v, &v2);
                }
            }
        }
        imd_out_double(r->out, v);
        if (sen->column2[0])
            imd_out_double(r->out, v2);
    }
    char cell[IMD_MAX_CHANNELS * (2 * IMD_NAME_MAX + 2) + 1];
    imd_flags_write(&flags, (char(*)[IMD_NAME_MAX])r->map->name, r->map->n, cell, sizeof cell);
    if (strpbrk(cell, "MSXR"))
        r->stats->flagged_rows++;
    if (cell[0])
        imd_out_text(r->out, cell);
    else
        imd_out_missing(r->out);
    imd_out_end_row(r->out);
}

/* Write the rows whose every curve reading is decided (all of them at the end). */
static void write_ready(calib_run *r, int end)
{
    while (r->rows_out < r->rows_in) {
        int ready = 1;
        for (int c = 0; c < r->map->n; c++)
            if (r->sensor[c] && r->sensor[c]->kind == IMD_SENSOR_CURVE &&
                !imd_series_ready(&r->series[c], end))
                ready = 0;
        if (!ready)
            break;
        write_row(r);
    }
}

static void run_free(calib_run *r)
{
    for (int c = 0; c < r->nseries; c++)
        imd_series_free(&r->series[c]);
    /* only the slots rows went through: the others were never touched, and reading
     * them would fault in pages the size of the window (a third of a drop's run) */
    for (uint64_t i = 0; r->slots && i < r->nslot && i <= r->rows_in; i++) {
        free(slot_at(r, i)->text);
        free(slot_at(r, i)->flags);
    }
    free(r->slots);
}

imd_status imd_calib_stream(imd_calib_set *set, const imd_channel_map *map, imd_in *in,
                            imd_out *out, imd_direction_rule rule, imd_calib_stats *stats,
                            imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(stats, 0, sizeof *stats);
    calib_run r = {.set = set, .map = map, .out = out, .stats = stats};
    const int nch = map->n;
    const size_t ncols = in->ncols;
    imd_status st = IMD_OK;
    int *pass = NULL;
    const char **names = NULL;
    for (int c = 0; c < nch; c++) {
        if (!(r.sensor[c] = imd_calib_sensor(set, map->name[c])))
            return imd_err_set(err, IMD_EINPUT, set->path, 0,
                               "no [channel %s] for the stream's channel '%s'", map->name[c],
                               map->name[c]);
        if (isnan(set->zero_code[map->mux[c]]))
            return imd_err_set(err, IMD_EINPUT, set->path, 0,
                               "the acquisition table has no multiplexer channel %d (%s)",
                               map->mux[c], map->name[c]);
    }
    /* each curve channel's series; rows wait as long as the series' window */
    size_t window = 1;
    for (int c = 0; c < nch; c++, r.nseries = c) {
        if (r.sensor[c]->kind != IMD_SENSOR_CURVE)
            continue;
        double step = set->mV_per_code[map->mux[c]] * 1e-3 * r.sensor[c]->curve_per_volt;
        if ((st = imd_series_init(&r.series[c], &r.sensor[c]->curve, rule, IMD_CALIB_WINDOW,
                                  step, err)) != IMD_OK) {
            r.nseries = c;
            goto done;
        }
        if (r.series[c].window > window)
            window = r.series[c].window;
    }
    r.nseries = nch;
    /* the header: the columns passed through, then the physical ones, then flags */
    int flags_col = imd_in_col(in, "flags");
    pass = calloc(ncols + 1, sizeof *pass);
    r.pass_text = calloc(ncols + 1, 1);
    names = calloc(ncols + 2 * (size_t)nch + 1, sizeof *names);
    if (!pass || !r.pass_text || !names) {
        st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    size_t nnames = 0, npass_num = 0;
    for (size_t i = 0; i < ncols; i++) {
        int is_code = 0;
        for (int c = 0; c < nch; c++)
            is_code |= map->col[c] == (int)i;
        if (!is_code && (int)i != flags_col) {
            r.pass_text[r.npass] = (char)imd_col_is_text(in->cols[i]);
            npass_num += !r.pass_text[r.npass];
            pass[r.npass++] = (int)i;
            names[nnames++] = in->cols[i];
        }
    }
    r.nslot = window;
    r.slot_size = sizeof(row_slot) + (2 * (size_t)nch + npass_num) * sizeof(double);
    if (!(r.slots = calloc(r.nslot, r.slot_size))) {
        st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int c = 0; c < nch; c++) {
        for (size_t i = 0; i < r.npass; i++) {
            const char *col = in->cols[pass[i]];
            if (strcmp(col, r.sensor[c]->column) == 0 || strcmp(col, r.sensor[c]->column2) == 0) {
                st = imd_err_set(err, IMD_EINPUT, set->path, 0,
                                 "[channel %s] writes column '%s', which the stream has already",
                                 map->name[c], col);
                goto done;
            }
        }
        names[nnames++] = r.sensor[c]->column;
        if (r.sensor[c]->column2[0])
            names[nnames++] = r.sensor[c]->column2;
    }
    names[nnames++] = "flags";
    imd_out_header(out, names, nnames);

    int row, t_col = imd_in_col(in, "t_s"), have_t = 0;
    double t_prev = 0;
    while ((row = imd_in_row(in, err)) > 0) {
        stats->rows++;
        /* the hysteresis rules read the series in time order: it must be one */
        if (t_col >= 0 && imd_in_time_order(in, t_col, &t_prev, &have_t, err) != IMD_OK) {
            st = err->status;
            goto done;
        }
        row_slot *w = slot_at(&r, r.rows_in);
        imd_flagset flags;
        if ((st = read_flags(in, flags_col, map, &flags, err)) != IMD_OK)
            goto done;
        /* the cells passed through, kept: the row waits; a numeric one (a unit in its
         * column's name) must be a number, as every stream's (docs/formats.md), and is
         * kept as the number read (t_s's by imd_in_time_order, in t_prev) */
        size_t need = 0;
        double *num = &w->v[2 * nch];
        for (size_t i = 0; i < r.npass; i++) {
            int missing;
            if (r.pass_text[i])
                need += strlen(in->fields[pass[i]]) + 1;
            else if (pass[i] == t_col)
                *num++ = t_prev;
            else if ((st = imd_in_double(in, (size_t)pass[i], num++, &missing, err)) != IMD_OK)
                goto done;
        }
        if (need > w->cap) {
            char *g = realloc(w->text, need);
            if (!g) {
                st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
                goto done;
            }
            w->text = g;
            w->cap = need;
        }
        for (size_t i = 0, at = 0; need && i < r.npass; i++) { /* (need: w->text is there) */
            if (!r.pass_text[i])
                continue;
            size_t len = strlen(in->fields[pass[i]]) + 1;
            memcpy(w->text + at, in->fields[pass[i]], len);
            at += len;
        }
        for (int c = 0; c < nch; c++) {
            int code, got = imd_code_cell(in, map->col[c], &code, err);
            const imd_sensor *sen = r.sensor[c];
            double out_curve = NAN;
            double *v2 = &w->v[nch + c];
            w->v[c] = *v2 = NAN;
            if (got < 0) {
                st = err->status;
                goto done;
            }
            if (!got) {
                /* an empty cell is a missing reading, flagged as one if decode did not */
                w->state[c] = ROW_MISSING;
                stats->missing[c]++;
                if (!has_flag(&flags, map->name[c], 'M'))
                    imd_flags_add(&flags, map->name[c], 'M');
            } else if (saturated(code)) {
                w->state[c] = ROW_SATURATED;
                stats->saturated[c]++;
                imd_flags_add(&flags, map->name[c], 'X');
            } else {
                w->state[c] = ROW_READING;
                double volts = imd_calib_volts(set, map->mux[c], code);
                if (sen->kind == IMD_SENSOR_CURVE) {
                    out_curve = volts * sen->curve_per_volt;
                } else {
                    sensor_value(sen, volts, NAN, &w->v[c], v2);
                    stats->converted[c]++;
                }
            }
            if (sen->kind == IMD_SENSOR_CURVE)
                imd_series_push(&r.series[c], out_curve);
        }
        if (flags.n && !w->flags && !(w->flags = malloc(sizeof *w->flags))) {
            st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            goto done;
        }
        if (w->flags)
            *w->flags = flags; /* (n = 0 where this row has none) */
        r.rows_in++;
        write_ready(&r, 0);
    }
    if (row < 0) {
        st = err->status;
        goto done;
    }
    if (stats->rows == 0) {
        st = imd_err_set(err, IMD_EINPUT, in->name, in->line, "no data rows after the header");
        goto done;
    }
    for (int c = 0; c < nch; c++)
        if (r.sensor[c]->kind == IMD_SENSOR_CURVE)
            imd_series_end(&r.series[c]);
    write_ready(&r, 1);
done:
    free(pass);
    free(r.pass_text);
    free(names);
    run_free(&r);
    return st;
}
